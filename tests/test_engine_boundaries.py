"""Mirror ghosts: positions and maps from make_ghosts, and the state refresh_ghosts copies,
against hand-computed mirrors."""
import numpy as np
import pytest

from sphdyna.engine import boundaries


def test_corner_ghosts_and_maps():
    # floor y = 0 and wall x = 0, both tracking every particle; reach 0.3
    x = np.array([[0.1, 0.2], [0.5, 0.1], [0.9, 0.9]])
    member = np.full(3, 0b11, dtype=np.int64)
    pp = np.array([[0.0, 0.0], [0.0, 0.0]])
    pn = np.array([[0.0, 1.0], [1.0, 0.0]])
    src, R, t, pos, chain = boundaries.make_ghosts(x, member, pp, pn, 0.3)
    # plane 0 (floor): particles 0, 1; plane 1 (wall): particle 0 and the floor ghost of 0
    assert src.tolist() == [0, 1, 0, 0]
    assert chain.tolist() == [1, 1, 2, 3]   # the corner's ghost: mirrored in both planes
    expect = np.array([[0.1, -0.2], [0.5, -0.1], [-0.1, 0.2], [-0.1, -0.2]])
    assert np.allclose(pos, expect)
    for g in range(4):
        assert np.allclose(R[g] @ x[src[g]] + t[g], pos[g])


def test_refresh_gives_loaded_ghosts_their_hydrostatic_pressure():
    n = 2
    x = np.array([[0.3, 0.05], [0.02, 0.4], [0.0, 0.0], [0.0, 0.0]])
    v = np.array([[1.0, -2.0], [0.5, 0.25], [0.0, 0.0], [0.0, 0.0]])
    src = np.array([0, 1], dtype=np.int64)
    # ghost 0: particle 0 mirrored in the floor y = 0; ghost 1: particle 1 in the wall x = 0
    R = np.array([[[1.0, 0.0], [0.0, -1.0]], [[-1.0, 0.0], [0.0, 1.0]]])
    t = np.zeros((2, 2))
    rho = np.array([1001.0, 1002.0, 0.0, 0.0])
    p = np.array([4000.0, 900.0, 0.0, 0.0])
    c, h, mass, visc = (np.ones(4) for _ in range(4))
    pid = np.zeros(4, dtype=np.int64)
    active = np.ones(4, dtype=bool)
    body = np.array([0.0, -9.81])
    for loaded, p_floor in ((True, 4000.0 + 1001.0 * 9.81 * 0.1), (False, 4000.0)):
        boundaries.refresh_ghosts(n, src, R, t, x, v, rho, p, c, h, mass, visc, pid, active,
                                  body, np.array([loaded, loaded]))
        assert np.allclose(x[2], [0.3, -0.05]) and np.allclose(v[2], [1.0, 2.0])
        assert np.allclose(x[3], [-0.02, 0.4]) and np.allclose(v[3], [-0.5, 0.25])
        # below the floor: 2 y = 0.1 deeper; beside the wall: the same depth
        assert p[2] == pytest.approx(p_floor, rel=1e-14)
        assert p[3] == pytest.approx(900.0, rel=1e-14)
        assert rho[2] == 1001.0 and rho[3] == 1002.0
