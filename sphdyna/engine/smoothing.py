"""Smoothing length: h0 per part, the dh/dt laws (DERIV 0/1), clamps, user hook.

See ``docs/smoothing.md`` for the maths and every "our choice".
"""

import importlib
import importlib.util
import os
import sys

import numba as nb
import numpy as np

from . import kernels as K
from .grid import nearest_same_part

# --------------------------------------------------------------------------- h0


class H0Error(ValueError):
    """h0 cannot be computed for one part; ``part`` is its index in 0..P-1."""

    def __init__(self, part, message):
        super().__init__(f"part {part}: {message}")
        self.part = part
        self.reason = message


def initial_h(x, part_index, cslh, sphini, nearest=None):
    """h0 per part: CSLH * max_i(nearest same-part distance), or SPHINI when > 0.

    x float64[N, dim]; part_index int[N] in 0..P-1; cslh, sphini float64[P].
    Returns float64[P].  Parts whose h0 comes from SPHINI are not searched.
    An empty part gets SPHINI (or 0.0: it has no particle to use it).
    Raises ValueError for a part of one particle without SPHINI (no nearest
    neighbour exists) or whose particles all coincide (h0 would be 0).
    ``nearest``: a float64[N] array to receive each particle's nearest same-part distance
    (NaN where the part's h0 comes from SPHINI).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    part_index = np.asarray(part_index, dtype=np.int64)
    cslh = np.asarray(cslh, dtype=np.float64)
    sphini = np.asarray(sphini, dtype=np.float64)
    p = cslh.shape[0]
    if sphini.shape != (p,):
        raise ValueError("cslh and sphini must both have one value per part")
    if part_index.size and (part_index.min() < 0 or part_index.max() >= p):
        raise ValueError("part_index out of range 0..P-1")
    h0 = np.where(sphini > 0.0, sphini, 0.0)
    need = sphini <= 0.0
    sel = need[part_index]
    if sel.any():
        d = nearest_same_part(x[sel], part_index[sel])
        if nearest is not None:
            nearest[:] = np.nan
            nearest[sel] = d
        dsml = np.full(p, -np.inf)
        np.maximum.at(dsml, part_index[sel], d)  # one vector op, no python loop over particles
        for q in np.flatnonzero(need):
            if dsml[q] == -np.inf:
                continue  # empty part
            if not np.isfinite(dsml[q]):
                raise H0Error(int(q), "a single particle has no nearest neighbour; set SPHINI")
            if dsml[q] <= 0.0:
                raise H0Error(int(q), "coincident particles give h0 = 0; set SPHINI")
            h0[q] = cslh[q] * dsml[q]
    return h0


def h_bounds(h0_part, hmin, hmax, part_index):
    """Per-particle bounds (HMIN*h0, HMAX*h0) and starting h for ``update_h``."""
    part_index = np.asarray(part_index)
    h0 = np.asarray(h0_part, np.float64)[part_index]
    return (np.asarray(hmin, np.float64)[part_index] * h0,
            np.asarray(hmax, np.float64)[part_index] * h0,
            h0.copy())


# --------------------------------------------------------------------------- pair pass


@nb.njit(cache=True, inline="always")
def _pair_geom(x, v, i, j, dim):
    # r^2 and (v_i - v_j) . (x_i - x_j), written out for 2D/3D so LLVM vectorises
    if dim == 3:
        a = x[i, 0] - x[j, 0]
        b = x[i, 1] - x[j, 1]
        c = x[i, 2] - x[j, 2]
        return (a * a + b * b + c * c,
                (v[i, 0] - v[j, 0]) * a + (v[i, 1] - v[j, 1]) * b + (v[i, 2] - v[j, 2]) * c)
    if dim == 2:
        a = x[i, 0] - x[j, 0]
        b = x[i, 1] - x[j, 1]
        return a * a + b * b, (v[i, 0] - v[j, 0]) * a + (v[i, 1] - v[j, 1]) * b
    r2 = 0.0
    dvx = 0.0
    for k in range(dim):
        a = x[i, k] - x[j, k]
        r2 += a * a
        dvx += (v[i, k] - v[j, k]) * a
    return r2, dvx


@nb.njit(cache=True, parallel=True, fastmath=True)
def density_rate_divv(start, nbr, x, v, mass, rho, h, dim, kern, drho_out, divv_out):
    """Continuity rate and SPH velocity divergence over a CSR neighbour list.

    drho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij(h_ij),  h_ij = (h_i + h_j)/2
    div v_i   = (1/rho_i) sum_j m_j (v_j - v_i) . grad_i W_ij = -drho_i/dt / rho_i

    Listed pairs beyond support*h_ij (the list's skin) contribute exactly 0.
    """
    n = x.shape[0]
    if kern == K.CUBIC:
        # the default kernel: branch-free body (the kernel is 0 past q = 2 by
        # itself), one division for 1/h_ij; LLVM vectorises it over j
        for i in nb.prange(n):
            acc = 0.0
            hi = h[i]
            for p in range(start[i], start[i + 1]):
                j = nbr[p]
                r2, dvx = _pair_geom(x, v, i, j, dim)
                ih = 2.0 / (hi + h[j])
                acc += mass[j] * dvx * K.dwdr_over_r_cubic_ih(np.sqrt(r2), ih, dim)
            drho_out[i] = acc
            divv_out[i] = -acc / rho[i]
    else:
        s = K.support(kern)
        for i in nb.prange(n):
            acc = 0.0
            hi = h[i]
            for p in range(start[i], start[i + 1]):
                j = nbr[p]
                r2, dvx = _pair_geom(x, v, i, j, dim)
                hij = 0.5 * (hi + h[j])
                rs = s * hij
                if r2 < rs * rs:
                    acc += mass[j] * dvx * K.dwdr_over_r(np.sqrt(r2), hij, dim, kern)
            drho_out[i] = acc
            divv_out[i] = -acc / rho[i]


# --------------------------------------------------------------------------- h update

DERIV_DIVV = 0
DERIV_CBRT = 1


@nb.njit(cache=True, parallel=True)
def update_h(h, divv, dt, dim, deriv, hmin_abs, hmax_abs, active):
    """Advance h in place over one step, then clamp to [hmin_abs, hmax_abs].

    DERIV 0: dh/dt = h div v / d;  DERIV 1: dh/dt = h cbrt(div v) / d.
    Both are integrated exactly for div v held constant over the step,
    h <- h exp(g dt / d) with g = div v or cbrt(div v), so h stays positive
    under any compression and the law's closed form is reproduced exactly.
    Particles with ``active[i]`` False keep their h (no clamp either).
    """
    n = h.shape[0]
    for i in nb.prange(n):
        if active[i]:
            h_row(i, h, divv, dt, dim, deriv, hmin_abs, hmax_abs)


@nb.njit(cache=True, inline="always")
def h_row(i, h, divv, dt, dim, deriv, hmin_abs, hmax_abs):
    """h_i over one step (``update_h``)."""
    g = divv[i]
    if deriv == DERIV_CBRT:
        g = np.cbrt(g)
    hn = h[i] * np.exp(g * dt * (1.0 / dim))
    if hn < hmin_abs[i]:
        hn = hmin_abs[i]
    if hn > hmax_abs[i]:
        hn = hmax_abs[i]
    h[i] = hn


@nb.njit(cache=True, parallel=True)
def _merge_user_h(h, new_h, hmin_abs, hmax_abs, mask):
    for i in nb.prange(h.shape[0]):
        if mask[i]:
            hn = new_h[i]
            if hn < hmin_abs[i]:
                hn = hmin_abs[i]
            if hn > hmax_abs[i]:
                hn = hmax_abs[i]
            h[i] = hn


# --------------------------------------------------------------------------- user hook

#: the argument types the engine passes to a user h function (all C-contiguous)
USER_H_SIGNATURE = (
    nb.float64,  # t
    nb.float64,  # dt
    nb.float64[::1],  # h (current, read only by convention)
    nb.float64[::1],  # divv
    nb.float64[::1],  # rho
    nb.float64[::1],  # mass
    nb.float64[:, ::1],  # x [N, dim]
    nb.float64[:, ::1],  # v [N, dim]
    nb.float64[::1],  # h0 (per particle, of its part)
    nb.float64[::1],  # out_h: the function writes the new h here
)


def _load_module(modname, search_dir):
    search_dir = os.path.abspath(search_dir or ".")
    cands = []
    if modname.endswith(".py") or os.sep in modname or "/" in modname:
        cands.append(modname if os.path.isabs(modname) else os.path.join(search_dir, modname))
    else:
        cands.append(os.path.join(search_dir, *modname.split(".")) + ".py")
    for path in cands:
        if os.path.isfile(path):
            name = "sphdyna_user_" + os.path.splitext(os.path.basename(path))[0]
            spec = importlib.util.spec_from_file_location(name, path)
            mod = importlib.util.module_from_spec(spec)
            sys.modules[name] = mod
            spec.loader.exec_module(mod)
            return mod
    return importlib.import_module(modname)


def load_user_h(spec, search_dir="."):
    """Load ``module:function`` and compile it with Numba for the user-h hook.

    The module is looked up as a file in ``search_dir`` (the deck's folder)
    first, then on the import path.  The function must be Numba-compilable
    with the signature ``func(t, dt, h, divv, rho, mass, x, v, h0, out_h)``
    (types in ``USER_H_SIGNATURE``) and write the new h of every particle into
    ``out_h``.  A plain Python function is wrapped with ``numba.njit``; an
    existing Numba dispatcher is used as is.  It is compiled here, so a
    function that does not compile fails at load time with ValueError.
    """
    if not isinstance(spec, str) or ":" not in spec:
        raise ValueError(f"user smoothing-length routine {spec!r}: expected 'module:function'")
    modname, funcname = spec.rsplit(":", 1)
    try:
        mod = _load_module(modname.strip(), search_dir)
    except Exception as exc:  # noqa: BLE001 - any import failure is an input error
        raise ValueError(f"user smoothing-length routine {spec!r}: cannot import {modname!r}: {exc}") from exc
    func = getattr(mod, funcname.strip(), None)
    if func is None:
        raise ValueError(f"user smoothing-length routine {spec!r}: no function {funcname!r} in {modname!r}")
    from numba.core.registry import CPUDispatcher

    disp = func if isinstance(func, CPUDispatcher) else nb.njit(func)
    try:
        disp.compile(USER_H_SIGNATURE)
    except Exception as exc:  # noqa: BLE001
        raise ValueError(f"user smoothing-length routine {spec!r} does not compile with numba: {exc}") from exc
    return disp


def apply_user_h(func, t, dt, h, divv, rho, mass, x, v, h0, hmin_abs, hmax_abs, mask, work=None):
    """Call the user hook, then take its h where ``mask`` (user section and active), clamped.

    HMIN/HMAX still bound a user-computed h (our choice: the section card's
    bounds hold for every SPH section).  ``work`` is an optional float64[N]
    scratch array reused between cycles.
    """
    if work is None:
        work = np.empty_like(h)
    work[:] = h
    func(float(t), float(dt), h, divv, rho, mass, x, v, h0, work)
    _merge_user_h(h, work, hmin_abs, hmax_abs, mask)
    return h
