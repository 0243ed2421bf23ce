"""Nodal and pressure loads on deformable parts (sphdyna/engine/fe/loads.py): a segment's
follower pressure against its area vector, the shell cantilever of tests/decks/
fe_cantilever.k under a tip force and a uniform pressure against Euler-Bernoulli's static
deflection, the loads' work in glstat's energy ratio, and the cards refused."""
import csv
import os

import numpy as np
import pytest

from cli import sphdyna
from sphdyna.engine.fe.loads import Loads, area_vectors, segment_forces

DECKS = os.path.join(os.path.dirname(__file__), "decks")
# the strip of fe_cantilever.k: length, width, thickness, E (nu 0: no plate-strip modulus)
L, W, T, E = 0.5, 0.0625, 0.01, 2.0e11
EI = E * W * T ** 3 / 12.0
TIP = (17, 117, 217)


# ------------------------------------------------------------------ one segment

QUAD = np.array([[0.1, 0.2, 0.3], [0.6, 0.2, 0.3], [0.6, 0.5, 0.3], [0.1, 0.5, 0.3]])


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_quad_pressure_is_minus_p_area_normal_and_moment_free():
    """A flat 0.5 x 0.3 quad, nodes counter-clockwise seen from +z (normal +z): the four
    nodes take -p A n / 4 each, in all -p A n to round-off, and no moment about the
    nodes' centroid."""
    p = 2.5e3
    conn, tri = np.array([[0, 1, 2, 3]]), np.array([False])
    f = segment_forces(QUAD, conn, tri, np.array([p]))[0]
    assert np.allclose(f.sum(axis=0), [0.0, 0.0, -p * 0.15], rtol=1e-14, atol=1e-12)
    assert np.allclose(f, f[0])                              # a quarter each
    c = QUAD.mean(axis=0)
    assert np.allclose(np.cross(QUAD - c, f).sum(axis=0), 0.0, atol=1e-12)
    # the other order is the other normal: the force turns over
    rev = segment_forces(QUAD, conn[:, ::-1], tri, np.array([p]))[0]
    assert np.allclose(rev.sum(axis=0), [0.0, 0.0, p * 0.15])


def test_triangle_pressure_thirds_and_right_hand_sign():
    """Nodes 0, 1, 2 of QUAD (area 0.075, normal +z), N4 = N3: a third each of -p A n on
    N1-N3, nothing on the repeated N4; a negative pressure pulls along the normal."""
    conn, tri = np.array([[0, 1, 2, 2]]), np.array([True])
    for p in (4.0, -4.0):
        f = segment_forces(QUAD, conn, tri, np.array([p]))[0]
        assert np.allclose(f[:3], [0.0, 0.0, -p * 0.075 / 3.0], rtol=1e-14)
        assert np.all(f[3] == 0.0)
    A = area_vectors(QUAD, conn, tri)[0]
    assert np.allclose(A, [0.0, 0.0, 0.075])


def test_pressure_follows_the_segment_as_it_turns():
    """The quad and the triangle turned by 40 degrees about (1, 2, 3) about a point: the
    total force turns with them (-p R A), its size p |A| unchanged."""
    R = _rotation((1.0, 2.0, 3.0), np.radians(40.0))
    x = (QUAD - 0.3) @ R.T + 0.3
    conn = np.array([[0, 1, 2, 3], [0, 1, 2, 2]])
    tri = np.array([False, True])
    p = np.array([7.0, 7.0])
    f0 = segment_forces(QUAD, conn, tri, p).sum(axis=1)
    f1 = segment_forces(x, conn, tri, p).sum(axis=1)
    assert np.allclose(f1, f0 @ R.T, rtol=1e-13, atol=1e-13)
    assert np.allclose(np.linalg.norm(f1, axis=1), [7.0 * 0.15, 7.0 * 0.075])


def test_loads_apply_sums_nodal_loads_and_pressures_at_the_curves_time():
    """Two nodal forces on one node add; a moment goes to mom; SF x curve(t) and a constant
    (no curve) entry; the segment's pressure at t, spread on its nodes."""
    def ramp(t):
        return 10.0 * t
    loads = Loads(rows=[1, 1, 2], dof=[2, 2, 4], sf=[1.0, 2.0, 3.0], curve=[0, -1, 0],
                  conn=[[0, 1, 2, 3]], tri=[False], seg_sf=[2.0], seg_curve=[0],
                  curves=[ramp])
    f, mom = np.zeros((4, 3)), np.zeros((4, 3))
    loads.apply(0.5, QUAD, f, mom)
    p = 2.0 * 5.0
    seg = -p * 0.15 / 4.0
    assert np.allclose(f[:, :2], 0.0)
    assert np.allclose(f[:, 2], [seg, 1.0 * 5.0 + 2.0 + seg, seg, seg])
    assert np.allclose(mom, [[0, 0, 0], [0, 0, 0], [0, 15.0, 0], [0, 0, 0]])


# ------------------------------------------------------------------ the cantilever deck

def _deck(tmp_path, extra, name="loaded.k"):
    """fe_cantilever.k at rest (its initial velocities taken out) with ``extra`` cards."""
    text = open(os.path.join(DECKS, "fe_cantilever.k")).read()
    text = text[:text.index("*INITIAL_VELOCITY_NODE")] + extra + "*END\n"
    p = tmp_path / name
    p.write_text(text)
    return p


STEP = ("*DEFINE_CURVE\n         7\n                 0.0                 1.0\n"
        "                10.0                 1.0\n")
HISTORY = ("*DATABASE_NODOUT\n    0.0001\n*DATABASE_GLSTAT\n    0.0005\n"
           "*DATABASE_HISTORY_NODE\n        17       117       217\n")


def _tip(out, stem="loaded"):
    """(time, the tip nodes' mean z displacement) of nodout."""
    rows = list(csv.DictReader(open(out / f"{stem}_nodout.csv")))
    t = np.array(sorted({float(w["time"]) for w in rows}))
    dz = {}
    for w in rows:
        dz.setdefault(float(w["time"]), []).append(float(w["dz"]))
    return t, np.array([np.mean(dz[k]) for k in t])


def _static_part(t, z):
    """a of the least-squares fit z = a + b cos(w t) + c sin(w t) over the best w: a step
    load swings the strip about its static deflection a, with the first period 2 pi / w
    (the higher modes, 6 and more times faster, average out of the fit)."""
    best = None
    for w in np.linspace(0.8, 1.2, 801) * 2 * np.pi / 0.0307:
        M = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
        coef, res, *_ = np.linalg.lstsq(M, z, rcond=None)
        r = float(np.sum((M @ coef - z) ** 2))
        if best is None or r < best[0]:
            best = (r, coef[0], 2 * np.pi / w)
    return best[1], best[2]


def _run(tmp_path, extra, end="0.0615"):
    deck = _deck(tmp_path, STEP + extra + HISTORY)
    out = tmp_path / "o"
    r = sphdyna("run", deck, "--out", out, "--end-time", end)
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.slow
def test_tip_force_swings_about_the_euler_bernoulli_deflection(tmp_path):
    """P = 24 N down at the tip, a step, shared as a uniform edge load's nodal shares:
    P / 4 on the corners 17 and 217 (*LOAD_NODE_SET), P / 2 on 117 (*LOAD_NODE_POINT),
    over two first periods: the static deflection P L^3 / (3 EI) = 0.960 mm (shear adds
    P L / (k G A) = 0.03 %). Measured -0.13 %; band 0.5 %, the mesh's own error at 16
    elements (its first period is +0.33 % off Euler-Bernoulli, test_run_fe). The energy ratio stays within 1e-4 of 1 (measured 5.3e-5: the step rings
    the highest modes, which the central difference books least well): the load's work
    is booked."""
    P = 24.0
    out = _run(tmp_path, "*SET_NODE_LIST\n         5\n        17       217\n"
                         f"*LOAD_NODE_SET\n         5         3         7{-P / 4:10.4f}\n"
                         f"*LOAD_NODE_POINT\n       117         3         7{-P / 2:10.4f}\n")
    t, z = _tip(out)
    a, period = _static_part(t, z)
    ref = -P * L ** 3 / (3.0 * EI)
    print(f"tip force: static {a:.6e} m, Euler-Bernoulli {ref:.6e} m, {a / ref - 1:+.3%}; "
          f"period {period:.6f} s")
    assert abs(a / ref - 1.0) < 0.005, (a, ref)
    rows = list(csv.DictReader(open(out / "loaded_glstat.csv")))
    ratio = np.array([float(w["energy_ratio"]) for w in rows[1:]])
    work = np.array([float(w["external_work"]) for w in rows])
    print(f"energy ratio {ratio.min():.7f} .. {ratio.max():.7f}")
    assert work.max() > 0.0
    assert np.abs(ratio - 1.0).max() < 1e-4, ratio


@pytest.mark.slow
def test_uniform_pressure_swings_about_the_euler_bernoulli_deflection(tmp_path):
    """p = 2 kPa on every shell (*LOAD_SHELL_SET of *SET_SHELL_LIST_GENERATE 1-32), a step:
    the normals are +z (N1 N2 N3 N4 counter-clockwise seen from +z), so the strip bends
    down, q = p W per length, q L^4 / (8 EI) = 0.9375 mm. Measured +0.07 %; band 0.5 %, the
    mesh's own error at 16 elements (the nodes take lumped shares of the pressure)."""
    p = 2000.0
    out = _run(tmp_path, "*SET_SHELL_LIST_GENERATE\n         3\n         1        32\n"
                         f"*LOAD_SHELL_SET\n         3         7{p:10.1f}\n")
    t, z = _tip(out)
    a, period = _static_part(t, z)
    ref = -p * W * L ** 4 / (8.0 * EI)
    print(f"pressure: static {a:.6e} m, Euler-Bernoulli {ref:.6e} m, {a / ref - 1:+.3%}; "
          f"period {period:.6f} s")
    assert abs(a / ref - 1.0) < 0.005, (a, ref)


# ------------------------------------------------------------------ refusals

def _refused(tmp_path, extra, *words, command="run"):
    deck = _deck(tmp_path, STEP + extra)
    r = sphdyna(command, deck, "--out", tmp_path / "o") if command == "run" else \
        sphdyna(command, deck)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if "error" in ln]
    assert lines, r.stderr
    for w in words:
        assert w in r.stderr, (w, r.stderr)
    return r.stderr


@pytest.mark.parametrize("extra, words", [
    ("*LOAD_NODE_POINT\n        17         4         7       1.0\n",
     ("*LOAD_NODE_POINT field DOF", "DOF 4", "follower")),
    ("*LOAD_NODE_POINT\n        17         8         7       1.0\n",
     ("*LOAD_NODE_POINT field DOF", "DOF 8")),
    ("*LOAD_SEGMENT\n         7       1.0     0.001         1         2       102       101\n",
     ("*LOAD_SEGMENT field AT", "AT 0.001", "arrival time")),
    ("*LOAD_SHELL_ELEMENT\n         3         7       1.0      0.01\n",
     ("*LOAD_SHELL_ELEMENT field AT", "AT 0.01")),
    ("*LOAD_SEGMENT_SET\n        42         7       1.0\n",
     ("*LOAD_SEGMENT_SET field SSID", "SSID 42 does not name any *SET_SEGMENT")),
    ("*LOAD_SHELL_SET\n        42         7       1.0\n",
     ("*LOAD_SHELL_SET field ESID", "ESID 42 does not name any *SET_SHELL")),
    ("*LOAD_NODE_SET\n        42         3         7       1.0\n",
     ("*LOAD_NODE_SET field NSID", "NSID 42 does not name any *SET_NODE")),
    ("*LOAD_NODE_POINT\n        17         3        99       1.0\n",
     ("*LOAD_NODE_POINT field LCID", "LCID 99 does not name any *DEFINE_CURVE")),
    ("*LOAD_SHELL_ELEMENT\n        99         7       1.0\n",
     ("*LOAD_SHELL_ELEMENT field EID", "EID 99 does not name any *ELEMENT_SHELL")),
    ("*LOAD_SEGMENT\n         7       1.0       0.0         1         2      5555\n",
     ("*LOAD_SEGMENT field N3", "N3 5555 does not name any node")),
    ("*SET_SHELL_LIST\n         3\n         1        77\n",
     ("*SET_SHELL_LIST", "set 3 lists shell 77")),
])
def test_refused_at_the_card(tmp_path, extra, words):
    _refused(tmp_path, extra, *words, command="check")


@pytest.mark.parametrize("extra, words", [
    ("*NODE\n     999             0.2             0.2             0.1\n"
     "*LOAD_SEGMENT\n         7       1.0       0.0         1         2       999       101\n",
     ("*LOAD_SEGMENT field N3", "node 999 is not a node of a deformable part")),
    ("*NODE\n     999             0.2             0.2             0.1\n"
     "*LOAD_NODE_POINT\n       999         1         7       1.0\n",
     ("*LOAD_NODE_POINT field NID", "node 999 is not a node of a deformable part")),
    ("*NODE\n     999             0.2             0.2             0.1\n*SET_SEGMENT\n"
     "         9\n         1         2       102       101\n         2         3       999"
     "\n*LOAD_SEGMENT_SET\n         9         7       1.0\n",
     ("*LOAD_SEGMENT_SET field SSID", "set 9, segment 2: node 999 is not a node of a "
      "deformable part")),
])
def test_refused_where_the_parts_are_built(tmp_path, extra, words):
    _refused(tmp_path, extra, *words)


@pytest.mark.parametrize("command", ["check", "run"])
def test_a_load_without_a_deformable_part_is_refused(tmp_path, command):
    """workbench_zeros.k: water particles only; a nodal load on particle 7."""
    text = open(os.path.join(DECKS, "workbench_zeros.k")).read()
    deck = tmp_path / "w.k"
    deck.write_text(text.replace("*END", STEP + "*LOAD_NODE_POINT\n         7         1"
                                 "         7       1.0\n*END"))
    r = sphdyna(command, deck, *(("--out", tmp_path / "o") if command == "run" else ()))
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert "*LOAD_NODE_POINT field NID" in r.stderr and "the scene has none" in r.stderr


@pytest.mark.slow
def test_tip_moment_bends_the_strip_as_euler_bernoulli(tmp_path):
    """M = 1 N m about +y at the tip (DOF 6 on the shell nodes: M / 4, M / 2, M / 4), a
    step: a moment about +y turns +x towards -z, so the tip goes down by M L^2 / (2 EI) =
    0.120 mm. Measured -0.11 %; band 0.5 %, the mesh's own error at 16 elements. (A step
    moment on the tip's small rotary inertia rings the highest modes, whose energy the
    central difference books to O(1): the energy ratio is held by the ramped load of
    test_ramped_loads_keep_the_energy_ratio.)"""
    M = 1.0
    out = _run(tmp_path, "*SET_NODE_LIST\n         5\n        17       217\n"
                         f"*LOAD_NODE_SET\n         5         6         7{M / 4:10.4f}\n"
                         f"*LOAD_NODE_POINT\n       117         6         7{M / 2:10.4f}\n")
    t, z = _tip(out)
    a, period = _static_part(t, z)
    ref = -M * L ** 2 / (2.0 * EI)
    print(f"tip moment: static {a:.6e} m, Euler-Bernoulli {ref:.6e} m, {a / ref - 1:+.3%}; "
          f"period {period:.6f} s")
    assert abs(a / ref - 1.0) < 0.005, (a, ref)


RAMP = ("*DEFINE_CURVE\n         7\n                 0.0                 0.0\n"
        "                0.01                 1.0\n                10.0                 1.0\n")


@pytest.mark.slow
@pytest.mark.parametrize("dof, sf, measured", [(3, -24.0, 8.2e-7), (6, 1.0, 3.5e-7)])
def test_ramped_loads_keep_the_energy_ratio(tmp_path, dof, sf, measured):
    """A tip force (DOF 3) or moment (DOF 6) ramped up over 10 ms, FEModel's own cycle over
    30 ms at TSSFAC 0.9: kinetic + internal + hourglass over the loads' work stays within
    1e-5 of 1 from 5 ms on (measured 8.2e-7 and 3.5e-7, and a quarter of that at half the
    step: the central difference's O(dt^2)); the work is the trapezoid of the loads on
    dt v(n+1/2), of the moments on dt w(n+1/2)."""
    m = _built(tmp_path, "*SET_NODE_LIST\n         5\n        17       217\n"
                         f"*LOAD_NODE_SET\n         5         {dof}         7{sf / 4:10.4f}\n"
                         f"*LOAD_NODE_POINT\n       117         {dof}         7{sf / 2:10.4f}\n",
               "ramp.k", curve=RAMP)
    dt = 0.9 * m.critical_dt()[0]
    m.start()
    worst = 0.0
    for n in range(int(0.03 / dt)):
        m.step(dt)
        if n % 50 == 49 and m.t > 0.005:
            e = m.energies()
            worst = max(worst, abs((e["internal"] + e["hourglass"] + e["kinetic"])
                                   / e["external"] - 1.0))
    print(f"DOF {dof}: worst energy ratio - 1 {worst:.2e} (measured {measured:.1e})")
    assert e["external"] > 0.0
    assert worst < 1e-5


def _built(tmp_path, extra, name, curve=STEP):
    """The FEModel of the cantilever at rest with ``extra`` cards and the curve 7."""
    from sphdyna.deck.reader import DeckReader
    from sphdyna.engine.fe.build import build
    return build(DeckReader(str(_deck(tmp_path, curve + extra, name))).read())


def _faces(eids):
    """*SET_SEGMENT 9 of the cantilever shells' nodes in their elements' order."""
    text = open(os.path.join(DECKS, "fe_cantilever.k")).read()
    block = text[text.index("*ELEMENT_SHELL"):text.index("*SET_NODE_LIST")].splitlines()
    rows = {int(ln.split()[0]): ln.split()[2:6] for ln in block[2:] if ln.strip()}
    return "*SET_SEGMENT\n         9\n" + "".join(
        "".join(f"{n:>10}" for n in rows[e]) + "\n" for e in eids)


def test_segment_set_segment_and_shell_loads_agree(tmp_path):
    """The same pressure three ways gives the same nodal forces at the start and the same
    motion over 200 cycles: *LOAD_SHELL_SET on every shell against *LOAD_SEGMENT_SET on
    their faces, *LOAD_SHELL_ELEMENT on shell 5 against *LOAD_SEGMENT on its nodes."""
    every = range(1, 33)
    models = [
        _built(tmp_path, "*SET_SHELL_LIST_GENERATE\n         3\n         1        32\n"
                         "*LOAD_SHELL_SET\n         3         7    2000.0\n", "a.k"),
        _built(tmp_path, _faces(every) + "*LOAD_SEGMENT_SET\n         9         7    2000.0\n",
               "b.k"),
        _built(tmp_path, "*LOAD_SHELL_ELEMENT\n         5         7    2000.0\n", "c.k"),
        _built(tmp_path, "*LOAD_SEGMENT\n         7    2000.0       0.0         5         6"
                         "       106       105\n", "d.k"),
    ]
    dt = 0.9 * models[0].critical_dt()[0]
    for m in models:
        m.start()
    assert np.allclose(models[0].f[:, 2].sum(), -2000.0 * L * W, rtol=1e-12)
    assert np.allclose(models[2].f[:, 2].sum(), -2000.0 * L / 16 * W / 2, rtol=1e-12)
    for m in models:
        for _ in range(200):
            m.step(dt)
    for a, b in ((0, 1), (2, 3)):
        assert np.array_equal(models[a].x, models[b].x)
        assert np.abs(models[a].x - models[a].x0).max() > 0


def test_an_eroded_shell_takes_no_more_pressure_and_the_loads_pickle(tmp_path):
    """*LOAD_SHELL_SET on every shell, shell 5 eroded: the rest's pressure alone,
    -p (L W - L W / 32); a checkpoint's copy of the model (pickle) carries on as the model
    itself does."""
    import pickle
    m = _built(tmp_path, "*SET_SHELL_LIST\n         3\n         1         2         3"
                         "         4         5         6         7         8\n"
                         "         9        10        11        12        13        14"
                         "        15        16\n        17        18        19        20"
                         "        21        22        23        24\n        25        26"
                         "        27        28        29        30        31        32\n"
                         "*LOAD_SHELL_SET\n         3         7    2000.0\n", "e.k")
    (block,) = m.shells
    block.elements.eroded[np.flatnonzero(block.eid == 5)] = 1
    m.start()
    assert np.isclose(m.f[:, 2].sum(), -2000.0 * L * W * 31 / 32, rtol=1e-12)
    dt = 0.9 * m.critical_dt()[0]
    copy = pickle.loads(pickle.dumps(m))
    for model in (m, copy):
        for _ in range(50):
            model.step(dt)
    assert np.array_equal(m.x, copy.x) and m.external_work == copy.external_work > 0


def test_a_moment_on_a_solid_node_is_refused(tmp_path):
    """fe_bar.k's hexahedra: node 1001 has no rotation to take a moment (DOF 5)."""
    text = open(os.path.join(DECKS, "fe_bar.k")).read()
    deck = tmp_path / "bar.k"
    deck.write_text(text.replace("*END", STEP + "*LOAD_NODE_POINT\n      1001         5"
                                 "         7       1.0\n*END"))
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert "*LOAD_NODE_POINT field DOF" in r.stderr and "no shell holds" in r.stderr


def test_a_load_on_a_node_a_rigid_body_carries_is_refused(tmp_path):
    """A rigid shell (part 2, *MAT_RIGID) on the clamped end's nodes 1, 2, 102, 101: node 2
    moves with the rigid body, so a force on it is refused at its card."""
    rigid = ("*PART\nhub\n         2         1         2\n*MAT_RIGID\n         2    7850.0"
             "    2.0E11       0.0\n       0.0\n*ELEMENT_SHELL\n      99       2       1"
             "       2     102     101\n")
    deck = _deck(tmp_path, STEP + rigid + "*LOAD_NODE_POINT\n         2         3         7"
                 "       1.0\n")
    r = sphdyna("run", deck, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert "*LOAD_NODE_POINT field NID" in r.stderr and "moves with a rigid body" in r.stderr
