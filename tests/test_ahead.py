"""The kernel list a first run's helper compiles (sphdyna/engine/ahead.py) still names what
the engine calls, with the argument types it calls them with. When this fails, the list is
stale: `python -m bench.ahead_list` records it again."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from sphdyna.engine import ahead

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)   # the recorder's deck table, bench/ahead_list.py
from bench.ahead_list import DECKS  # noqa: E402

# the kernels that take most of a first run's compile, each called by every kind's run
BIG = {"advance", "finish", "_passes.<locals>.count_pass", "_passes.<locals>.fill_pass"}
PASS = {"": {"prepare", "pair_pass"}, "-rigid": {"prepare", "pair_pass"},
        "-solid": {"stress_pass"}, "-fe": {"prepare", "pair_pass"},
        "-rigid-fe": {"pair_pass"}}   # its Gruneisen EOS takes the unfused path


def _calls(deck, kind):
    r = subprocess.run([sys.executable, "-m", "bench.ahead_list", "--calls", deck, kind],
                       cwd=ROOT, capture_output=True, text=True,
                       env=dict(os.environ, SPHDYNA_COMPILE_AHEAD="0"))
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


# the FE kind runs four decks (the others one or two): the slow tier's
@pytest.mark.parametrize("kind", [pytest.param(k, marks=pytest.mark.slow) if k == "3-fe" else k
                                  for k in sorted(DECKS)])
def test_each_list_is_what_a_first_run_of_its_kind_calls(kind):
    """Both ways: every kernel (and argument types) the first run of each of the kind's
    decks calls is in the list, so that `sphdyna warm` leaves a first run nothing to
    compile; and every listed entry of a kernel that was called is called with those types
    by one of the decks, so that the list holds nothing stale."""
    dim = int(kind[0])
    listed = ahead.entries(kind)
    assert listed
    for module, qualname, args in listed:
        sig = tuple(ahead.decode(a) for a in args)
        assert tuple(ahead.decode(ahead.encode(t)) for t in sig) == sig
        ahead.resolve(module, qualname, dim)
    called, checked = [], set()
    for deck in DECKS[kind]:
        got = _calls(os.path.join(ROOT, deck), kind)
        assert not got["unnamed"], f"{deck}: kernels no list can hold: {got['unnamed']}"
        missing = [e for e in got["called"] if e not in listed]
        assert not missing, f"{deck}: called but not listed: {missing}"
        called += got["called"]
        checked |= {tuple(e) for e in got["checked"]}
    stale = [e for e in listed if tuple(e[:2]) in checked and e not in called]
    assert not stale, f"listed, never called so: {stale}"
    want = BIG | PASS[kind[1:]]
    assert want <= {q for _, q in checked}, want - {q for _, q in checked}


def test_a_kind_no_deck_recorded_takes_the_lists_of_its_parts(tmp_path, monkeypatch):
    a, b, c, d = ([["m", n, ["int64"]]] for n in "abcd")
    path = tmp_path / "list.json"
    path.write_text(json.dumps({"3": a + b, "3-solid": b + c, "3-rigid": d, "2": a}))
    monkeypatch.setattr(ahead, "LIST", str(path))
    assert ahead.entries("3-solid") == b + c                  # recorded: its own
    assert ahead.entries("3-solid-rigid") == a + b + c + d    # each once, in the lists' order
    assert ahead.entries("3-fe") == a + b
    assert ahead.entries("2-rigid") == a
    assert ahead.every_entry() == [(3, e) for e in a + b + c + d] + [(2, a[0])]


def test_compile_notes_say_the_first_compile_and_then_how_far():
    import numba
    from sphdyna.runner import CompileNotes
    from sphdyna.runner.compiling import FIRST
    lines = []

    @numba.njit
    def one(x):
        return x + 1

    @numba.njit
    def two(x):
        return one(x) * 2

    with CompileNotes(lines.append, every=0.0) as notes:
        assert two(3) == 8
    assert lines[0] == FIRST and "sphdyna warm" in FIRST
    assert len(lines) == 2 and lines[1].startswith("compiling kernels: 0 done in ")
    assert lines[1].endswith("now test_ahead.one")    # the callee starts inside the caller
    assert notes.count == 2
    n = len(lines)
    with CompileNotes(lines.append) as quiet:
        assert two(4) == 10                           # compiled already: nothing said
    assert len(lines) == n and quiet.count == 0


@pytest.mark.slow
def test_warm_marks_the_cache_and_a_second_call_does_nothing():
    """`sphdyna warm` (make install runs it) goes through every list in two processes and
    leaves its marker in the keyed cache folder; the marker names the list, so a changed
    list is warmed again. On a warm cache each entry is loaded, not compiled."""
    from sphdyna.runner import warm
    cmd = [sys.executable, "-m", "sphdyna", "warm", "-j", "2"]
    r = subprocess.run(cmd + ["--force"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    n = len(ahead.every_entry())
    assert f"kernels compiled: {n} in " in r.stderr
    assert warm.is_warm()
    mark = json.load(open(os.path.join(os.environ["NUMBA_CACHE_DIR"], warm.MARK)))
    assert mark["entries"] == n and mark["jobs"] == 2
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and "already compiled: nothing to do" in r.stderr, r.stderr


def test_the_helper_skips_what_it_cannot_compile(tmp_path, monkeypatch):
    good = next(e for e in ahead.entries("2") if e[1] == "_stable_sort")
    bad = [["sphdyna.engine.grid", "no_such_kernel", ["int64"]],
           ["sphdyna.engine.grid", "_stable_sort", ["int64"]]]   # one argument of two
    path = tmp_path / "list.json"
    path.write_text(json.dumps({"2": [good] + bad}))
    monkeypatch.setattr(ahead, "LIST", str(path))
    assert ahead.compile_all("2") == 1
    monkeypatch.setenv(ahead.ENV, "0")
    assert ahead.start("2") is None
    # the kernel the helper compiled works
    k = np.array([3.0, 1.0, 2.0])
    v = np.arange(3, dtype=np.int64)
    from sphdyna.engine import grid
    grid._stable_sort(k, v)
    assert list(v) == [1, 2, 0]
