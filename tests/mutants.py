"""`make mutants`: does wrong physics fail the suite?

Each mutant is the engine with one physical quantity off by 10-20 % (gravity, viscosity,
sound speed, Young's modulus, yield stress, the gas constant, the time-step factor, a kernel
constant) or the d3plot writer's particle order frozen at the first state. For each one the
tree is copied, the change made in the copy's source, and the tests most likely to see it run
there until the first failure; when none of them fails, the whole validation tier (the slow
tests and the closed-form oracles) runs. A mutant no test catches is a hole in the suite.

Each test that fails under a mutant runs again on the unchanged copy and must pass there, or
the catch is no catch. The unchanged copy's kernels are compiled first (`sphdyna warm`); a
mutant whose files no other kernel module imports starts from them (numba recompiles the
kernels of the changed file itself, from its own stamp); one that changes what other kernels
compile in starts from an empty kernel cache.

    python tests/mutants.py [--only NAME ...] [--work DIR] [--out docs/mutants.md]

Writes the table of mutants, the test that caught each and the time it took to docs/mutants.md
(the results kept in docs/mutants.json, so `--only` updates its rows) and exits 1 when a
mutant was not caught (or no longer applies to the source).
"""
from __future__ import annotations

import argparse
import ast
import datetime
import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# the fallback: the validation tier (the warm test recompiles the whole kernel list and
# says nothing about the physics)
TIER = ["-m", "slow", "tests", "tests/test_oracles.py", "--deselect",
        "tests/test_ahead.py::test_warm_marks_the_cache_and_a_second_call_does_nothing"]


@dataclass
class Mutant:
    name: str
    file: str                 # relative to the repository root
    edits: list               # [(old, new)] in file, or [(other file, old, new)]: each old
    tests: list               # occurs exactly once; then the pytest ids tried first, in order
    why: str = ""             # what the mutant stands for
    result: dict = field(default_factory=dict)

    def changes(self):
        """[(file, old, new)]"""
        return [e if len(e) == 3 else (self.file, *e) for e in self.edits]

    def files(self):
        return sorted({f for f, _, _ in self.changes()})


MUTANTS = [
    Mutant("gravity +10 %", "sphdyna/engine/setup.py",
           [("        return self.sf * (self.curve(t)", "        return 1.1 * self.sf * (self.curve(t)"),
            ("sphdyna/engine/fe/model.py", "        return self.sf * (self.curve(t)",
             "        return 1.1 * self.sf * (self.curve(t)")],
           ["tests/test_run_outputs.py::test_rwforc_of_a_settled_tank_is_its_weight",
            "tests/test_run_tank.py"],
           "every *LOAD_BODY acceleration, particles and elements"),
    Mutant("artificial viscosity +20 %", "sphdyna/engine/setup.py",
           [("alpha, beta = float(bv.q2), float(bv.q1)",
             "alpha, beta = 1.2 * float(bv.q2), 1.2 * float(bv.q1)")],
           ["tests/test_validation_cases.py::test_dam_break_front_against_koshizuka_oka",
            "tests/test_run_solids.py::test_oscillating_plate_against_theory_and_pysph"],
           "Monaghan's alpha and beta (Q2, Q1)"),
    Mutant("sound speed of *EOS_MURNAGHAN +10 %", "sphdyna/engine/setup.py",
           [("prm[0], prm[1] = e.gamma, e.k0", "prm[0], prm[1] = e.gamma, 1.21 * e.k0")],
           ["tests/test_run_structures.py::test_sloshing_period_against_linear_theory",
            "tests/test_validation_cases.py::test_dam_break_front_against_koshizuka_oka",
            "tests/test_run_tank.py"],
           "K0 x 1.21: c0 x 1.1"),
    Mutant("sound speed of *EOS_GRUNEISEN +10 %", "sphdyna/engine/setup.py",
           [("prm[:6] = [e.c, e.s1,", "prm[:6] = [1.1 * e.c, e.s1,")],
           ["tests/test_run_structures.py::test_wilbeck_pressures_on_a_fixed_plate",
            "tests/test_run_structures.py::test_projectile_on_a_fixed_plate"],
           "C of the shock Hugoniot"),
    Mutant("gas constant +10 %", "sphdyna/engine/setup.py",
           [("prm[0], prm[1] = e.cv0, e.cp0", "prm[0], prm[1] = e.cv0, e.cv0 + 1.1 * (e.cp0 - e.cv0)")],
           ["tests/test_validation_cases.py::test_sod_l1_density"],
           "R = CP0 - CV0 of *EOS_IDEAL_GAS"),
    Mutant("Young's modulus of SPH solids +20 %", "sphdyna/engine/setup.py",
           [("    return mat.e / (3.0 * (1.0 - 2.0 * mat.pr)), mat.e / (2.0 * (1.0 + mat.pr))",
             "    return 1.2 * mat.e / (3.0 * (1.0 - 2.0 * mat.pr)), 1.2 * mat.e / (2.0 * (1.0 + mat.pr))")],
           ["tests/test_run_solids.py::test_elastic_wave_speed",
            "tests/test_run_solids.py::test_oscillating_plate_against_theory_and_pysph"],
           "K and G from E and PR"),
    Mutant("Young's modulus of shells +20 %", "sphdyna/engine/fe/build.py",
           [("return shell.elastic(mat.e,", "return shell.elastic(1.2 * mat.e,"),
            ("return shell.plastic_kinematic(mat.e,", "return shell.plastic_kinematic(1.2 * mat.e,"),
            ("return shell.piecewise_linear(mat.e,", "return shell.piecewise_linear(1.2 * mat.e,")],
           ["tests/test_run_fe.py::test_cantilever_deck_runs_alone_with_euler_bernoulli_period",
            "tests/test_validation_cases.py::test_elastic_gate_tip_against_antoci"],
           "E of *MAT_001/003/024 on *ELEMENT_SHELL"),
    Mutant("yield stress of SPH solids +15 %", "sphdyna/engine/setup.py",
           [("t.tab_y += [float(v) for v in ys]", "t.tab_y += [1.15 * float(v) for v in ys]")],
           ["tests/test_run_solids.py::test_a_perfectly_plastic_bar_holds_its_stress_on_the_yield_surface",
            "tests/test_run_solids.py::test_lsdyna_unit_test_against_lsdyna"],
           "every hardening curve (SIGY, ETAN, LCSS) of the particles"),
    Mutant("yield stress of shells +15 %", "sphdyna/engine/fe/build.py",
           [("shell.plastic_kinematic(mat.e, mat.pr, mat.ro, mat.sigy,",
             "shell.plastic_kinematic(mat.e, mat.pr, mat.ro, 1.15 * mat.sigy,"),
            ("shell.piecewise_linear(mat.e, mat.pr, mat.ro, mat.sigy,",
             "shell.piecewise_linear(mat.e, mat.pr, mat.ro, 1.15 * mat.sigy,"),
            ("return np.asarray(c.abscissa(), float), np.asarray(c.ordinate(), float)",
             "return np.asarray(c.abscissa(), float), 1.15 * np.asarray(c.ordinate(), float)")],
           ["tests/test_run_fe.py::test_a_perfectly_plastic_strip_pulled_past_yield_stays_on_the_yield_surface",
            "tests/test_fe_hughes_liu.py::test_lsdyna_bird_strike_deck_runs_to_its_end_with_its_energy"],
           "SIGY and LCSS of *MAT_003/024 on *ELEMENT_SHELL"),
    Mutant("time-step factor +20 %", "sphdyna/engine/loop.py",
           [("        return tc.tssfac_curve(self.t) if tc.tssfac_curve is not None else tc.tssfac",
             "        return 1.2 * (tc.tssfac_curve(self.t) if tc.tssfac_curve is not None else tc.tssfac)")],
           ["tests/test_run_solids.py::test_lsdyna_unit_test_against_lsdyna",
            "tests/test_rigidwall.py"],
           "TSSFAC of *CONTROL_TIMESTEP"),
    Mutant("cubic spline's 2D constant +10 %", "sphdyna/engine/kernels.py",
           [("_C2 = 10.0 / (7.0 * math.pi)", "_C2 = 11.0 / (7.0 * math.pi)"),
            ("[0.0, 2.0 / 3.0, 10.0 / (7.0 * math.pi), 1.0 / math.pi],",
             "[0.0, 2.0 / 3.0, 11.0 / (7.0 * math.pi), 1.0 / math.pi],")],
           ["tests/test_oracles.py", "tests/test_engine_kernels.py"],
           "sigma_2 = 10 / (7 pi) (Monaghan & Lattanzio 1985)"),
    Mutant("d3plot particle order frozen", "sphdyna/io/d3plot.py",
           [('        rows = np.argsort(nid, kind="stable")\n'
             '        if not np.array_equal(nid[rows], self.sph_ids):',
             '        rows = self.__dict__.setdefault("_rows0", np.argsort(nid, kind="stable"))\n'
             '        if not np.array_equal(np.sort(nid), self.sph_ids):')],
           ["tests/test_d3plot.py"],
           "each state written in the first state's row order"),
]


def _tracked(root):
    out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=root,
                         capture_output=True, text=True, check=True).stdout.split("\n")
    return [p for p in out if p and (os.path.isfile(os.path.join(root, p))
                                     or os.path.islink(os.path.join(root, p)))]


def _copy_tree(work):
    """The working tree (tracked and new files, as they are now) at ``work``, mtimes kept;
    the kernel cache of an earlier copy stays (its folders are keyed by the sources), and
    the mutants' pytest logs (.logs)."""
    if os.path.exists(work):
        for name in os.listdir(work):
            if name not in (".numba_cache", ".logs"):
                path = os.path.join(work, name)
                if os.path.isdir(path) and not os.path.islink(path):
                    shutil.rmtree(path)
                else:
                    os.remove(path)
    for rel in _tracked(ROOT):
        src, dst = os.path.join(ROOT, rel), os.path.join(work, rel)
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        if os.path.islink(src):     # decks -> sphdyna/decks: a link again, not its target
            os.symlink(os.readlink(src), dst)
        else:
            shutil.copy2(src, dst)


def _module(rel):
    return rel[:-3].replace("/", ".").removesuffix(".__init__")


def _imports(path, module):
    """The modules a package file imports (relative imports resolved)."""
    tree = ast.parse(open(path).read())
    pkg = module.rsplit(".", 1)[0] if not path.endswith("__init__.py") else module
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            out.add(base)
            out |= {f"{base}.{a.name}" for a in node.names}
    return out


def kernel_free_of(rel):
    """True when no kernel module other than ``rel`` itself imports it: then no cached
    kernel of another file carries its code or constants, and the kernels compiled from the
    unchanged tree still hold for the changed one."""
    target = _module(rel)
    for other in _tracked(ROOT):
        if not (other.startswith("sphdyna/") and other.endswith(".py")) or other == rel:
            continue
        path = os.path.join(ROOT, other)
        if "njit" in open(path).read() and target in _imports(path, _module(other)):
            return False
    return True


def _digest(work):
    r = subprocess.run([sys.executable, "-c", "import sphdyna, os; "
                        "print(os.path.basename(os.environ['NUMBA_CACHE_DIR']))"],
                       cwd=work, env=_env(work), capture_output=True, text=True, check=True)
    return r.stdout.strip()


def _env(work):
    env = dict(os.environ, PYTHONPATH=work, NUMBA_CACHE_DIR=os.path.join(work, ".numba_cache"))
    env.pop("SPHDYNA_DEBUG", None)
    return env


def _pytest(work, args, jobs):
    """(failed ids, seconds, output tail) of a pytest run in the copy that stops at the first
    failure."""
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--maxfail=1",
           "-rfE", "-n", str(jobs), "--dist", "load", *args]
    t0 = time.time()
    r = subprocess.run(cmd, cwd=work, env=_env(work), capture_output=True, text=True)
    failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", r.stdout, flags=re.M)
    why = re.findall(r"^(?:FAILED|ERROR) \S+ - (.*)$", r.stdout, flags=re.M)
    if r.returncode not in (0, 1) and not failed:
        failed = [f"(pytest exit {r.returncode})"]
    return failed, time.time() - t0, (why[0][:200] if why else "") + "\n" + r.stdout[-6000:]


def _apply(work, m):
    """The copy's files changed as the mutant says, or why they cannot be; their texts
    and times before, to put back."""
    texts = {f: open(os.path.join(work, f)).read() for f in m.files()}
    saved = {f: (texts[f], os.stat(os.path.join(work, f)).st_mtime_ns) for f in texts}
    for f, old, new in m.changes():
        if texts[f].count(old) != 1:
            return f"does not apply: {old[:60]!r} occurs {texts[f].count(old)} times in {f}", {}
        texts[f] = texts[f].replace(old, new)
    for f, text in texts.items():
        with open(os.path.join(work, f), "w") as fh:
            fh.write(text)
    return None, saved


def _restore(work, saved):
    """The files as they were, times included (the kept kernels' stamps)."""
    for f, (text, mtime) in saved.items():
        path = os.path.join(work, f)
        with open(path, "w") as fh:
            fh.write(text)
        os.utime(path, ns=(mtime, mtime))


def run_mutant(work, m, base_key, jobs):
    problem, saved = _apply(work, m)
    if problem:
        m.result = dict(caught=None, note=problem, seconds=0.0)
        return
    try:
        cache = os.path.join(work, ".numba_cache")
        key = _digest(work)
        seeded = all(kernel_free_of(f) for f in m.files())
        if seeded and base_key:
            shutil.rmtree(os.path.join(cache, key), ignore_errors=True)
            shutil.copytree(os.path.join(cache, base_key), os.path.join(cache, key))
        failed, secs, tail = _pytest(work, m.tests, jobs)
        where = "listed"
        if not failed:
            failed, more, tail = _pytest(work, TIER, jobs)
            secs += more
            where = "tier"
        m.result = dict(caught=failed[0] if failed else None, where=where, seconds=secs,
                        cache="kept" if seeded else "empty", why=tail.split("\n", 1)[0])
        slug = re.sub(r"[^a-z0-9]+", "_", m.name.lower()).strip("_")
        os.makedirs(os.path.join(work, ".logs"), exist_ok=True)
        with open(os.path.join(work, ".logs", f"{slug}.log"), "w") as fh:
            fh.write(tail)
        shutil.rmtree(os.path.join(cache, key), ignore_errors=True)
    finally:
        _restore(work, saved)
    if m.result.get("caught"):
        # the test that failed passes on the unchanged tree, or the catch is no catch
        again, more, tail = _pytest(work, [m.result["caught"]], 1)
        m.result["seconds"] += more
        if again:
            m.result.update(caught=None, note=f"({m.result['caught']} fails on the unchanged "
                            f"tree too: {tail.split(chr(10), 1)[0]})")


def report(path, results):
    """docs/mutants.md: every mutant of MUTANTS with its latest result (``results``: name ->
    result with the commit and date it was run at); a mutant not run yet says so."""
    lines = ["# Mutants: wrong physics against the suite", "",
             "Generated by `make mutants` (`python tests/mutants.py`; `--only WORD` reruns "
             "the mutants whose name has the word and keeps the others' rows).", "",
             "Each row is the engine with one change (tests/mutants.py holds the edits). "
             "\"Caught by\" is the first test that failed with the change made: the listed "
             "tests run first, the whole validation tier (`-m slow` and the closed-form "
             "oracles) when none of them fails; the test that failed then passed again on "
             "the unchanged tree. Minutes on 2 shared cores, compiling included.", "",
             "| mutant | what it changes | files | caught by | minutes | run at |",
             "|---|---|---|---|---|---|"]
    for m in MUTANTS:
        r = results.get(m.name)
        files = ", ".join(f"`{f}`" for f in m.files())
        if r is None:
            lines.append(f"| {m.name} | {m.why} | {files} | not run yet | | |")
            continue
        got = f"`{r['caught']}`" if r.get("caught") else f"**not caught** {r.get('note', '')}"
        lines.append(f"| {m.name} | {m.why} | {files} | {got} | "
                     f"{r.get('seconds', 0) / 60:.1f} | {r['commit']}, {r['date']} |")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="*", help="mutant names (a word of each) to run")
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "mutants"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "mutants.md"))
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--baseline", action="store_true",
                    help="first run every listed test on the unchanged tree (each catch is "
                    "checked there anyway)")
    ap.add_argument("--report", action="store_true",
                    help="only write the table again from the kept results")
    a = ap.parse_args(argv)
    store = os.path.splitext(a.out)[0] + ".json"
    if a.report:
        report(a.out, json.load(open(store)))
        return
    chosen = [m for m in MUTANTS if not a.only or any(w.lower() in m.name.lower() for w in a.only)]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    _copy_tree(a.work)
    base_key = _digest(a.work)
    t0 = time.time()
    # the unchanged tree's kernels, which the mutants of kernel-free files start from
    subprocess.run([sys.executable, "-m", "sphdyna", "warm", "-q"], cwd=a.work,
                   env=_env(a.work), check=True)
    if a.baseline:
        listed = sorted({t for m in chosen for t in m.tests})
        failed, secs, tail = _pytest(a.work, listed, a.jobs)
        if failed:
            sys.exit(f"the unchanged tree fails {failed[0]}: no mutant can be judged\n{tail}")
        print(f"unchanged tree: {len(listed)} listed test groups pass ({secs / 60:.1f} min)",
              flush=True)
    for m in chosen:
        run_mutant(a.work, m, base_key, a.jobs)
        r = m.result
        print(f"{m.name}: {r.get('caught') or 'NOT CAUGHT ' + r.get('note', '')} "
              f"({r['seconds'] / 60:.1f} min, kernel cache {r.get('cache', '-')})", flush=True)
    results = json.load(open(store)) if os.path.exists(store) else {}
    for m in chosen:
        results[m.name] = dict(m.result) | dict(
            commit=commit, date=datetime.date.today().isoformat())
    results = {k: v for k, v in results.items() if k in {m.name for m in MUTANTS}}
    with open(store, "w") as fh:
        json.dump(results, fh, indent=1, sort_keys=True)
    report(a.out, results)
    print(f"{len(chosen)} mutants in {(time.time() - t0) / 60:.0f} min: {a.out}")
    missed = [m.name for m in chosen if not m.result.get("caught")]
    if missed:
        sys.exit(f"not caught: {', '.join(missed)}")


if __name__ == "__main__":
    main()
