"""The explicit time loop: one cycle is

    predict + drift -> walls -> h update -> (re-sort + ghosts + neighbour list when due)
    -> EOS -> ghost refresh -> pair pass -> correct -> health check

Python drives the cycle; every per-particle loop is a Numba kernel.
"""
from __future__ import annotations

import math
import time

import numpy as np

from . import boundaries, cycle, forces, grid, integrate, kernels, monitor, smoothing, solid
from .eos import compression_energy as eos_compression_energy
from .eos import update_pressure
from .errors import RunError
import numba
from numba import njit, prange

# The neighbour list's margin, a fraction of the largest reach, per dimension; the list is
# reused while particles and h stay within it (docs/smoothing.md). A wider margin means fewer
# rebuilds but more candidate pairs in every pass, (1 + skin)^d of them; measured on the
# swirl of bench.step (2D: 0.1 -> 0.3 cuts the step 20 %; 3D gains nothing past 0.15).
SKIN = {1: 0.3, 2: 0.3, 3: 0.15}

# The SPH critical step is CFL_SPH x min h / (c + |v|); dt = TSSFAC x that. 0.3 is Monaghan's
# classic factor; the leapfrog here goes unstable near 0.5 (measured: docs/theory.md).
CFL_SPH = 0.3


class Simulation:
    def __init__(self, cfg, st, skin=None, resort_every=None, fused=True):
        self.cfg = cfg
        # fused: the cycle's sweeps as cycle.py's three parallel regions; False runs each
        # term as its own kernel (the same bits; tests and benchmarks compare the two).
        # Fused is 1.27x faster a step at 3,200 particles on two threads (each region saved
        # is a wake-up of the workers), 2 % slower on one (the separate kernels' loops
        # vectorise better), and compiles 8-17 s sooner at a fresh install
        # (docs/performance.md)
        self.fused = fused
        self._signal = (-1, np.inf)
        self.st = st
        self.t = 0.0
        self.cycle = 0
        self.dt = 0.0
        self.skin_frac = SKIN[cfg.dim] if skin is None else skin
        # The list is exact at every cycle: it is rebuilt as soon as its margin could miss a
        # pair, so LS-DYNA's NCBS (re-sort every NCBS cycles, because its list has no
        # margin) would only add cost. resort_every forces a cadence anyway (benchmarks).
        self.resort_every = resort_every
        n, dim = st.n, cfg.dim
        self.acc = np.zeros((n, dim))
        self.v_half = np.zeros((n, dim))
        self.drho = np.zeros(n)
        self.drho_old = np.zeros(n)
        self.de = np.zeros(n)
        self.de_old = np.zeros(n)
        self.divv = np.zeros(n)
        self.nnb = np.zeros(n, dtype=np.int64)
        self.active = np.ones(n, dtype=bool)
        # particles deactivated for good (*CONTROL_SPH MAXV): they stop where they are and
        # take no further part, as LS-DYNA deactivates them
        self.dead = np.zeros(n, dtype=bool)
        self.deactivated: list[str] = []   # one line per deactivation event, for the log
        self.has_fixed = bool(st.fixed.any())
        v2 = np.einsum("ij,ij->i", st.v, st.v) if n else np.zeros(0)
        self.v0_max = float(np.sqrt(v2.max())) if n else 0.0
        self.rebuilds = 0
        # wall time per stage, for the benchmark's breakdown (perf_counter is ~50 ns)
        self.timers = {"grid": 0.0, "pairs": 0.0, "update": 0.0}
        self.since_sort = 0
        self.warned_parts: set[int] = set()
        self.warned_pairing: set[int] = set()
        self.warnings: list[str] = []
        self.body = np.zeros(dim)
        self.body3 = np.zeros(3)
        # the work of the body loads on the particles and the energy *DAMPING_GLOBAL took
        # out (integrate.predict), and the energy at the start (glstat's energy ratio)
        self.external_work = 0.0
        self.damping_energy = 0.0
        self._e0 = None
        self.q_peak = float(kernels.Q_PEAK[cfg.kern])
        self.packed = np.empty((0, forces.NPACK))
        self._no_dp = np.zeros(1)
        self._buf = np.empty((0, 0, forces.NACC))
        self._update_windows(force=True)
        self._outside = np.zeros(n, dtype=bool)
        if cfg.maxv < 1e15:
            self._deactivate(cfg.maxv)  # already too fast at the start: before any force
        if cfg.sph_box is not None:
            self._leave_box()
        self._update_loads()
        self._rebuild()
        self._rates()
        self._nearest_at = (-1, None)
        self.pair0 = float(self._nearest().min()) if n else np.inf

    def __setstate__(self, state):
        """A checkpoint read back: pickling copies each array, so the real rows are made
        views of the arrays that also hold the ghosts again (as _rebuild leaves them)."""
        self.__dict__.update(state)
        st = self.st
        n = st.n
        for name in ("x", "v", "rho", "h", "mass", "visc", "pid"):
            setattr(st, name, getattr(self, name + "_all")[:n])
        self.active = self.active_all[:n]
        if st.solid is not None:
            st.solid.S = st.solid.S_all[:n]

    # ---- neighbour list and ghosts -------------------------------------------------------
    def _rebuild(self):
        """Ghosts for the current positions, one grid build over real + ghost particles,
        then the real particles re-sorted by cell and kept in rows 0..n-1, ghosts after."""
        t0 = time.perf_counter()
        cfg, st = self.cfg, self.st
        n = st.n
        reach = cfg.supp * float(st.h.max()) if n else 0.0
        self.skin = self.skin_frac * reach
        plane_p, plane_n, member = cfg.plane_p, cfg.plane_n, st.member
        struct = st.structures
        if struct is not None and struct.plane_p.shape[0]:
            # the fixed rigid surfaces mirror the particles near them, as symmetry planes
            member = st.member.copy()
            struct.members(st.x, plane_p.shape[0], reach + self.skin, member)
            sp, sn = struct.current_planes()
            plane_p = np.concatenate([plane_p, sp])
            plane_n = np.concatenate([plane_n, sn])
        if plane_p.shape[0]:
            g_src, g_R, g_t, xg, g_chain = boundaries.make_ghosts(st.x, member, plane_p,
                                                                  plane_n, reach + self.skin)
        else:
            g_src = g_chain = np.zeros(0, dtype=np.int64)
            g_R = np.zeros((0, cfg.dim, cfg.dim))
            g_t = xg = np.zeros((0, cfg.dim))
        g = g_src.shape[0]
        order, nl = grid.build(np.concatenate([st.x, xg]),
                               np.concatenate([st.h, st.h[g_src]]), cfg.supp, self.skin)
        is_real = order < n
        perm_real = order[is_real]
        perm_ghost = order[~is_real] - n
        newpos = np.empty(n + g, dtype=np.int64)
        newpos[is_real] = np.arange(n)
        newpos[~is_real] = n + np.arange(g)
        start, nbr, x0, h0 = _relabel(nl.start, nl.nbr, nl.x0, nl.h0, newpos)
        self.nl = nl._replace(start=start, nbr=nbr, x0=x0, h0=h0)

        st.permute(perm_real)
        for name in ("acc", "v_half", "drho", "drho_old", "de", "de_old", "divv", "nnb",
                     "active", "dead", "_outside"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[perm_real]))
        rank = np.empty(n, dtype=np.int64)
        rank[perm_real] = np.arange(n)
        self.g_src = np.ascontiguousarray(rank[g_src[perm_ghost]])
        self.g_R = np.ascontiguousarray(g_R[perm_ghost])
        self.g_t = np.ascontiguousarray(g_t[perm_ghost])
        self.g_chain = np.ascontiguousarray(g_chain[perm_ghost])
        # the real state lives in rows 0..n-1 of arrays that also hold the ghosts
        for name in ("x", "v", "rho", "h", "mass", "visc", "pid"):
            a = getattr(st, name)
            full = np.empty((n + g,) + a.shape[1:], dtype=a.dtype)
            full[:n] = a
            setattr(self, name + "_all", full)
            setattr(st, name, full[:n])
        if st.solid is not None:
            st.solid.with_ghosts(n, g)
        if struct is not None and struct.moving_ghosts:
            # every ghost mirrors across the moving body's planes: keep the maps of now and
            # where the body stands, to move the maps with it (rigid.ghost_maps)
            b = struct.bodies[struct.ghost_body]
            self._ghost0 = (self.g_R.copy(), self.g_t.copy(), (b.c.copy(), b.R.copy()))
        self.p_all = np.zeros(n + g)
        self.c_all = np.zeros(n + g)
        act = np.empty(n + g, dtype=bool)
        act[:n] = self.active
        self.active_all = act
        self.active = act[:n]
        self._refresh_ghosts()
        self.rebuilds += 1
        self.since_sort = 0
        self.timers["grid"] += time.perf_counter() - t0

    def _refresh_ghosts(self):
        struct = self.st.structures
        moving = struct is not None and struct.moving_ghosts and self.g_src.shape[0]
        if moving:
            R0, t0, frame = self._ghost0
            self.g_R, self.g_t = struct.ghost_maps(R0, t0, frame)
        if self.g_src.shape[0]:
            boundaries.refresh_ghosts(self.st.n, self.g_src, self.g_R, self.g_t, self.x_all,
                                      self.v_all, self.rho_all, self.p_all, self.c_all,
                                      self.h_all, self.mass_all, self.visc_all, self.pid_all,
                                      self.active_all, self.body, self.st.loaded)
        if moving:
            n = self.st.n
            src = self.g_src
            self.v_all[n:] = struct.ghost_velocity(self.x_all[src], self.v_all[src],
                                                    self.x_all[n:], self.g_R)

    # ---- time-dependent switches ---------------------------------------------------------
    def _update_windows(self, force=False):
        w = self.cfg.windows
        on = (self.t >= w[:, 0]) & (self.t < w[:, 1])
        if force or not np.array_equal(on, getattr(self, "_on", None)):
            self._on = on
            self.active[:] = on[self.st.part] & ~self.dead

    def _update_loads(self):
        cfg = self.cfg
        self.body[:] = 0.0
        for lb in cfg.body_loads:
            # LS-DYNA's convention: a positive load accelerates the model towards -axis
            self.body[lb.dof] -= lb.value(self.t)
        self.body3[: cfg.dim] = self.body
        self.damp = cfg.damping_curve(self.t) if cfg.damping_curve is not None else cfg.damping

    # ---- rates ---------------------------------------------------------------------------
    def _rates(self):
        cfg, st = self.cfg, self.st
        n = st.n
        t0 = time.perf_counter()
        sol = st.solid
        m = self.x_all.shape[0]
        if self.packed.shape[0] != m:
            self.packed = np.empty((m, forces.NPACK))
        struct = st.structures
        if self.fused and sol is None and not (struct is not None and struct.moving_ghosts):
            cycle.prepare(n, m, st.eos_row, cfg.eos_kind, cfg.eos_prm, st.rho0, st.e, st.pcut,
                          st.cfloor2, self.g_src, self.g_R, self.g_t, self.x_all, self.v_all,
                          self.rho_all, self.p_all, self.c_all, self.h_all, self.mass_all,
                          self.visc_all, self.pid_all, self.active_all, self.body, st.loaded,
                          self.packed, cycle.chunks(m, numba.get_num_threads()))
        else:
            update_pressure(n, st.eos_row, cfg.eos_kind, cfg.eos_prm, st.rho, st.rho0, st.e,
                            st.pcut, st.cfloor2, self.p_all, self.c_all)
            if sol is not None:
                solid.solid_sound_speed(n, sol.G, st.rho, self.c_all)
            self._refresh_ghosts()
            forces.pack(m, self.x_all, self.v_all, self.mass_all, self.rho_all, self.p_all,
                        self.c_all, self.h_all, self.visc_all, self.packed)
        all_active = bool(self.active_all.all())
        if sol is None:
            forces.pair_pass(n, self.nl.start, self.nl.nbr, self.packed, cfg.dim, self.pid_all,
                             self.active_all, all_active, cfg.supp, cfg.kern,
                             cfg.alpha, cfg.beta, cfg.with_av, cfg.with_visc, cfg.with_energy,
                             cfg.cross_parts, cfg.delta, st.diffuse, st.rho0, st.c0sq,
                             self.body3, self.q_peak, self._pair_buffer(n), self.acc,
                             self.drho, self.de, self.divv, self.nnb)
        else:
            with_as = cfg.artificial_stress > 0.0
            if with_as:
                solid.artificial_stress(n, sol.S, self.p_all, st.rho, sol.G,
                                        cfg.artificial_stress, sol.R_all)
            if self.g_src.shape[0]:
                solid.mirror_ghost_stress(n, self.g_src, self.g_R, sol.S_all)
                if with_as:
                    solid.mirror_ghost_stress(n, self.g_src, self.g_R, sol.R_all)
            # each row's spacing (m/rho)^(1/d), for the artificial stress's W(dp)
            dp = self.packed[:, forces.PVOL] ** (1.0 / cfg.dim) if with_as else self._no_dp
            solid.stress_pass(n, self.nl.start, self.nl.nbr, self.packed, sol.S_all, cfg.dim,
                              self.pid_all, self.active_all, all_active, cfg.supp, cfg.kern,
                              cfg.alpha, cfg.beta, cfg.with_av, cfg.with_visc,
                              cfg.with_energy, cfg.cross_parts, cfg.delta, st.diffuse,
                              st.rho0, st.c0sq, self.body3, self.q_peak, self.acc, self.drho,
                              self.de, self.divv, self.nnb, sol.L, with_as, sol.R_all, dp,
                              cfg.gradient_correction)
            solid.stress_rate(n, sol.L, sol.S, sol.G, self.active, sol.sdot, sol.eps_dot)
        if st.structures is not None:
            # the rigid parts' surfaces push the particles (rigid.py); the step to come is
            # not known yet, the last one stands for it
            dt = self.dt if self.dt > 0 else self.stable_dt()
            st.structures.forces(self.t, st.x, st.v, st.mass, self.acc, dt,
                                 float(st.h.max()) if n else 0.0,
                                 exact_ghosts=cfg.plane_p.shape[0] == 0)
        self.timers["pairs"] += time.perf_counter() - t0

    def _pair_buffer(self, n):
        """One block of per-row sums per thread (forces.pair_pass)."""
        blocks = max(1, min(numba.get_num_threads(), n // 64 or 1))
        if self._buf.shape[:2] != (blocks, n):
            self._buf = np.empty((blocks, n, forces.NACC))
        return self._buf

    def tssfac(self):
        """TSSFAC now: the constant, or the curve -TSSFAC of time (*CONTROL_TIMESTEP)."""
        cfg = self.cfg
        return cfg.tssfac_curve(self.t) if cfg.tssfac_curve is not None else cfg.tssfac

    def stable_dt(self):
        cfg, st = self.cfg, self.st
        n = st.n
        tss = self.tssfac()
        at, bound = self._signal
        if not self.fused or at != self.cycle:
            # not the bound the cycle's last sweep took (cycle.finish): unfused, before the
            # first cycle, or after particles were stopped
            bound = integrate.signal_dt(n, st.h, self.c_all[:n], st.v)
        dt = tss * CFL_SPH * bound
        if cfg.with_visc:
            nu = st.visc / st.rho
            numax = float(nu.max())
            if numax > 0:
                dt = min(dt, tss * 0.125 * float(st.h.min()) ** 2 / numax)
        if cfg.dt_max_curve is not None:
            dt = min(dt, cfg.dt_max_curve(self.t))  # LCTM: the largest step allowed at t
        if self.cycle == 0 and cfg.dtinit > 0:
            dt = min(dt, cfg.dtinit)
        return dt

    # ---- one cycle -----------------------------------------------------------------------
    def step(self, dt):
        cfg, st = self.cfg, self.st
        n = st.n
        t0 = time.perf_counter()
        has_fixed = self.has_fixed
        struct = st.structures
        fused = self.fused
        if struct is not None:
            x_old = st.x.copy()
            hmax_old = float(st.h.max()) if n else 0.0
        user = cfg.user_parts[st.part] if cfg.user_h is not None else None
        hmask = self.active if user is None else self.active & ~user
        # the margin is known at the end of the sweep only when nothing moves a particle
        # or changes an h after it (the structures' guard, a user's h function)
        margin_rows = self.x_all.shape[0] if struct is None and user is None else 0
        if fused:
            work, damped, margin = cycle.advance(
                n, margin_rows, dt, self.x_all, st.v, self.v_half, self.acc, self.body,
                st.loaded, self.damp, cfg.damping_scale, st.fixed, has_fixed, st.rho,
                self.drho, st.e, self.de, cfg.with_energy, self.active, st.mass, st.member,
                cfg.plane_p, cfg.plane_n, cfg.plane_fric, self.h_all, self.divv, cfg.deriv,
                st.hmin, st.hmax, hmask, self.nl.x0, self.nl.h0, 0.5 * self.nl.support,
                cycle.chunks(max(n, margin_rows), numba.get_num_threads()))
        else:
            work, damped = integrate.predict(
                n, dt, st.x, st.v, self.v_half, self.acc, self.body, st.loaded, self.damp,
                cfg.damping_scale, st.fixed, has_fixed, st.rho, self.drho, st.e, self.de,
                cfg.with_energy, self.active, st.mass)
            if cfg.plane_p.shape[0]:
                boundaries.enforce_planes(n, st.x, st.v, self.v_half, st.member, cfg.plane_p,
                                          cfg.plane_n, cfg.plane_fric)
            smoothing.update_h(st.h, self.divv, dt, cfg.dim, cfg.deriv, st.hmin, st.hmax,
                               hmask)
            margin = grid.used_margin(self.nl, self.x_all, self.h_all) if margin_rows else 0.0
        self.external_work += work
        self.damping_energy += damped
        sol = st.solid
        if sol is not None:
            solid.advance_stress(n, dt, sol.S, sol.sdot, sol.sdot_old, True, self.active,
                                 sol.G)
            sol.sdot, sol.sdot_old = sol.sdot_old, sol.sdot
        if struct is not None:
            struct.advance(self.t, dt, self.body3)
            struct.guard(self.t, st.x, x_old, st.v, self.v_half, st.mass, hmax_old)
        if user is not None:
            smoothing.apply_user_h(cfg.user_h, self.t, dt, st.h, self.divv, st.rho, st.mass,
                                   st.x, st.v, st.h0, st.hmin, st.hmax, self.active & user)
        self.t += dt
        self.cycle += 1
        self.dt = dt
        self._update_windows()
        self._update_loads()
        self.since_sort += 1
        self.drho, self.drho_old = self.drho_old, self.drho
        self.de, self.de_old = self.de_old, self.de
        self.timers["update"] += time.perf_counter() - t0
        if not margin_rows:
            margin = grid.used_margin(self.nl, self.x_all, self.h_all)
        if (self.resort_every and self.since_sort >= self.resort_every) or margin > self.nl.skin:
            self._rebuild()
        self._rates()
        if st.structures is not None:
            st.structures.accumulate(dt)
        t0 = time.perf_counter()
        if fused:
            ok, vmax2, rmin, bound = cycle.finish(
                n, dt, st.x, st.v, self.v_half, self.acc, self.body, st.loaded, self.damp,
                cfg.damping_scale, st.fixed, has_fixed, st.rho, self.drho, self.drho_old,
                st.e, self.de, self.de_old, cfg.with_energy, self.active, st.h, self.c_all,
                cycle.chunks(n, numba.get_num_threads()))
            self._signal = (self.cycle, bound)
        else:
            integrate.correct(n, dt, st.v, self.v_half, self.acc, self.body, st.loaded,
                              self.damp, cfg.damping_scale, st.fixed, has_fixed, st.rho,
                              self.drho, self.drho_old, st.e, self.de, self.de_old,
                              cfg.with_energy, self.active)
        if sol is not None:
            solid.advance_stress(n, dt, sol.S, sol.sdot, sol.sdot_old, False, self.active,
                                 sol.G)
            solid.radial_return(n, sol.S, sol.back, sol.eps_p, sol.G, sol.tab_a, sol.tab_b,
                                sol.tab_x, sol.tab_y, sol.kin, sol.src, sol.srp, sol.eps_dot,
                                self.active, sol.dwp)
            sol.plastic_work += float(np.dot(sol.dwp, st.mass / st.rho))
            if sol.with_fs:
                solid.strain_failure(n, sol.eps_p, sol.fs, sol.failed, sol.S, sol.G, st.pcut,
                                     self.active)
            if sol.with_jc:
                solid.jc_return(n, sol.S, sol.eps_p, sol.G, sol.jc_row, sol.jc, st.rho,
                                self.p_all, st.pcut, sol.eps_dot, sol.temp, sol.dmg,
                                sol.failed, self.active, sol.dwp)
                sol.plastic_work += float(np.dot(sol.dwp, st.mass / st.rho))
            if sol.with_fs or sol.with_jc:
                self._note_failures(sol)
        # the health check reads x, v and rho, which the solid updates above leave alone
        self._check_health((ok, vmax2, rmin) if fused else None)
        self.timers["update"] += time.perf_counter() - t0

    def _deactivate(self, maxv):
        """*CONTROL_SPH MAXV: particles faster than MAXV are deactivated (LS-DYNA): each
        stops where it is (velocity 0, every DOF held) and no longer interacts."""
        st = self.st
        fast = (np.einsum("ij,ij->i", st.v, st.v) > maxv * maxv) & ~self.dead
        if not fast.any():
            return
        rows = np.flatnonzero(fast)
        speed = np.sqrt(np.einsum("ij,ij->i", st.v[rows], st.v[rows]))
        k = int(np.argmax(speed))
        self.deactivated.append(
            f"t={self.t:.6g} (cycle {self.cycle}): {rows.size} particle(s) faster than MAXV "
            f"{maxv:g} deactivated, the fastest node {int(st.nid[rows[k]])} at "
            f"{speed[k]:.4g} (*CONTROL_SPH MAXV); {int(self.dead.sum()) + rows.size} in all")
        self._stop(rows)

    def _leave_box(self):
        """*CONTROL_SPH BOXID: a particle that has left the box is deactivated (LS-DYNA).
        Returns how many left this time."""
        cfg, st = self.cfg, self.st
        count = integrate.outside_box(st.n, st.x, cfg.sph_box[0], cfg.sph_box[1], self.dead,
                                      self._outside)
        if count == 0:
            return 0
        rows = np.flatnonzero(self._outside)
        self.deactivated.append(
            f"t={self.t:.6g} (cycle {self.cycle}): {rows.size} particle(s) left the SPH box "
            f"(*CONTROL_SPH BOXID), deactivated, node {int(st.nid[rows[0]])} among them; "
            f"{int(self.dead.sum()) + rows.size} in all")
        self._stop(rows)
        return count

    def _stop(self, rows):
        st = self.st
        self._signal = (-1, np.inf)   # the CFL bound of the cycle saw these speeds
        self.dead[rows] = True
        self.active[rows] = False
        st.v[rows] = 0.0
        self.v_half[rows] = 0.0
        st.fixed[rows] = True
        self.has_fixed = True

    def _note_failures(self, sol):
        """Log newly failed particles; with *CONTROL_SPH IEROD 1 or 2 they are deactivated
        too, as LS-DYNA's erosion does."""
        count = int(sol.failed.sum())
        if count == sol.failed_count:
            return
        new = count - sol.failed_count
        sol.failed_count = count
        erode = self.cfg.ierod in (1, 2)
        self.deactivated.append(
            f"t={self.t:.6g} (cycle {self.cycle}): {new} particle(s) failed "
            f"({self._failure_cause(sol)}), {count} in all; "
            + ("deactivated (IEROD " + str(self.cfg.ierod) + ")" if erode else
               "they keep their pressure in compression, no shear, no tension"))
        if erode:
            rows = np.flatnonzero(sol.failed & ~self.dead)
            self.dead[rows] = True
            self.active[rows] = False

    @staticmethod
    def _failure_cause(sol):
        causes = []
        if sol.with_fs:
            causes.append("plastic strain FS/FAIL")
        if sol.with_jc:
            causes.append("*MAT_JOHNSON_COOK damage or spall")
        return " or ".join(causes)

    def _check_health(self, state=None):
        """state: (all finite, max |v|^2, min rho) when the cycle's last sweep found them."""
        st, cfg = self.st, self.cfg
        ok, vmax2, rmin = state if state is not None else integrate.health(st.n, st.x, st.v,
                                                                            st.rho)
        if ok and cfg.maxv < 1e15 and vmax2 > cfg.maxv * cfg.maxv:
            self._deactivate(cfg.maxv)
            ok, vmax2, rmin = integrate.health(st.n, st.x, st.v, st.rho)
        if ok and cfg.sph_box is not None and self._leave_box():
            ok, vmax2, rmin = integrate.health(st.n, st.x, st.v, st.rho)
        reason = None
        advice = "reduce TSSFAC in *CONTROL_TIMESTEP (now {:.3g})".format(self.tssfac())
        if not ok:
            reason = "non-finite positions, velocities or densities"
        elif rmin <= 0:
            reason = "a density became zero or negative"
        elif cfg.c_ref > 0 and math.sqrt(vmax2) > 50.0 * cfg.c_ref:
            i = int(np.argmax(np.einsum("ij,ij->i", st.v, st.v)))
            reason = (f"node {int(st.nid[i])} moves at {math.sqrt(vmax2):.3g}, over 50 x the "
                      f"largest sound speed ({cfg.c_ref:.3g})")
            if self.v0_max > 50.0 * cfg.c_ref:
                # not a step too large: the deck starts a particle that fast
                advice = (f"the initial velocities already reach {self.v0_max:.3g}: check "
                          "them (*INITIAL_VELOCITY...), or set *CONTROL_SPH MAXV to "
                          "deactivate particles faster than it")
        if reason:
            raise RunError(f"the run became unstable at t={self.t:.6g} (cycle {self.cycle}, "
                           f"dt={self.dt:.3g}): {reason}; {advice}")

    # ---- output --------------------------------------------------------------------------
    def _nearest(self):
        """Nearest real-neighbour distances, computed once per cycle (output times only)."""
        if self._nearest_at[0] != self.cycle:
            self._nearest_at = (self.cycle, monitor.nearest_distance(
                self.st.n, self.x_all, self.nl.start, self.nl.nbr))
        return self._nearest_at[1]

    def point_data(self):
        cfg, st = self.cfg, self.st
        n = st.n
        sr = np.zeros((n, 6))
        forces.strain_rate(n, self.nl.start, self.nl.nbr, self.x_all, self.v_all, self.mass_all,
                           self.rho_all, self.h_all, self.active_all, cfg.supp, cfg.kern, sr)
        acc = self.acc + np.where(st.loaded[:, None], self.body[None, :], 0.0)
        return {
            "h": st.h.copy(), "density": st.rho.copy(), "pressure": self.p_all[:n].copy(),
            "velocity": st.v.copy(), "displacement": st.x - st.x0, "acceleration": acc,
            "mass": st.mass.copy(), "part_id": st.pid.copy(), "internal_energy": st.e.copy(),
            "neighbours": self.nnb.copy(), "div_v": self.divv.copy(), "strain_rate": sr,
            "node_id": st.nid.copy(),
            # 0 once a particle is deactivated (MAXV) or outside its SPH time window
            "active": self.active.astype(np.uint8),
            # NaN where a particle has no neighbour at all
            "nearest_distance": np.where(np.isfinite(nn := self._nearest()), nn, np.nan),
            **self._solid_point_data(),
        }

    def _solid_point_data(self):
        sol = self.st.solid
        if sol is None:
            return {}
        n = self.st.n
        stress = sol.S.copy()
        stress[:, :3] -= self.p_all[:n, None]
        out = {"stress": stress, "von_mises": solid.von_mises(sol.S),
               "effective_plastic_strain": sol.eps_p.copy(), "stress_rate": sol.sdot.copy()}
        if sol.with_jc:
            out.update(temperature=sol.temp.copy(), damage=sol.dmg.copy())
        if sol.with_jc or sol.with_fs:
            out["failed"] = sol.failed.astype(np.uint8)
        return out

    def probes(self, pts):
        """Pressure, density, velocity and the kernel sum at each probe point (rows of
        pts, [k, 3]) from the real particles (monitor.probe_values)."""
        cfg, st = self.cfg, self.st
        n, dim = st.n, cfg.dim
        out = np.empty((pts.shape[0], 3 + dim))
        monitor.probe_values(np.ascontiguousarray(pts[:, :dim]), st.x, st.h, st.mass, st.rho,
                             self.p_all[:n], st.v, dim, cfg.kern, cfg.supp, out)
        return out

    def glstat(self):
        row = monitor.glstat_row(self.t, self.cycle, self.dt, self.st, self.nnb, self.body)
        st, cfg = self.st, self.cfg
        row["damping_energy"] = self.damping_energy
        row["external_work"] = self.external_work
        # without the energy equation (no EOS needs e, no *DATABASE_GLSTAT) the internal
        # energy of compression is not integrated: it is the EOS's own integral
        row["compression_energy"] = 0.0 if cfg.with_energy else eos_compression_energy(
            st.n, st.eos_row, cfg.eos_kind, cfg.eos_prm, st.rho, st.rho0, st.pcut, st.mass)
        # the same for solids: without the energy equation the stress work is not in e, so
        # the deviatoric elastic energy and the plastic work are counted apart
        sol = st.solid
        stored = 0.0
        if sol is not None:
            row["plastic_work"] = sol.plastic_work
            row["strain_energy"] = solid.strain_energy(sol.S, sol.G, st.mass / st.rho)
            if not cfg.with_energy:
                stored = row["strain_energy"] + sol.plastic_work
        # LS-DYNA's energy ratio: (kinetic + internal + damping energy) over the initial
        # kinetic and internal energy plus the external work done since
        if self._e0 is None:
            self._e0 = row["kinetic_energy"] + row["internal_energy"] + \
                row["compression_energy"] + stored
        denom = self._e0 + self.external_work
        num = row["kinetic_energy"] + row["internal_energy"] + row["compression_energy"] + \
            self.damping_energy + stored
        row["energy_ratio"] = num / denom if denom != 0.0 else (1.0 if num == 0.0 else np.inf)
        if self.st.structures is not None:
            row["rigid_kinetic_energy"] = self.st.structures.kinetic_energy()
        return row

    def starvation(self):
        """One warning per starved part: (pid, mean, min) the first time it is seen."""
        cfg = self.cfg
        mean, mins = monitor.part_neighbours(self.st, self.nnb, len(cfg.parts))
        out = []
        for k, part in enumerate(cfg.parts):
            if part.pid in self.warned_parts:
                continue
            if mean[k] < monitor.STARVED[cfg.dim]:
                self.warned_parts.add(part.pid)
                out.append(
                    f"part {part.pid} is starved of neighbours (mean {mean[k]:.1f}, minimum "
                    f"{int(mins[k])}; a healthy {cfg.dim}D part has more than "
                    f"{monitor.STARVED[cfg.dim]:.0f}): its smoothing length is too small. "
                    f"Raise HMIN (now {part.hmin:g}) and HMAX (now {part.hmax:g}) in "
                    f"*SECTION_SPH, or CSLH (now {part.cslh:g})")
        return out

    def wall_forces(self):
        """The force of the particles on each rigid wall (*DATABASE_RWFORC): [(plane index,
        force [3])]. The pair pass itself is run over the ghost pairs of each mirroring chain
        only (the ghosts of one wall, or of a corner), so the force is the one those ghosts
        exert this cycle, reversed (Newton's third law). A corner's force is split along the
        normals of its walls (the rest, tangential to all of them, shared evenly). The
        no-penetration clamp's impulses are not in it. Strength parts: not computed."""
        cfg, st = self.cfg, self.st
        n, dim = st.n, cfg.dim
        walls = np.flatnonzero(cfg.wall_number > 0)
        total = {int(k): np.zeros(3) for k in walls}
        if walls.size == 0 or st.solid is not None or self.g_chain.size == 0:
            return list(total.items())
        start, nbr = self.nl.start, self.nl.nbr
        rows = np.repeat(np.arange(n), np.diff(start[:n + 1]))
        nb = nbr[:start[n]]
        chain = np.zeros(nb.shape, dtype=np.int64)
        ghost = nb >= n
        chain[ghost] = self.g_chain[nb[ghost] - n]
        acc = np.zeros((n, dim))
        scratch = [np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64)]
        all_active = bool(self.active_all.all())
        wanted = sum(1 << int(k) for k in walls)
        for mask in np.unique(chain[ghost]):
            if not mask & wanted:
                continue
            sel = chain == mask
            start_k = np.zeros(n + 1, dtype=np.int64)
            np.cumsum(np.bincount(rows[sel], minlength=n), out=start_k[1:])
            forces.pair_pass(n, start_k, np.ascontiguousarray(nb[sel]), self.packed, dim,
                             self.pid_all, self.active_all, all_active, cfg.supp, cfg.kern,
                             cfg.alpha, cfg.beta, cfg.with_av, cfg.with_visc, cfg.with_energy,
                             cfg.cross_parts, cfg.delta, st.diffuse, st.rho0, st.c0sq,
                             self.body3, self.q_peak, self._pair_buffer(n), acc, *scratch)
            f = -(st.mass[:, None] * acc).sum(axis=0)
            planes = [k for k in range(cfg.plane_n.shape[0]) if mask >> k & 1]
            if len(planes) == 1:
                parts = [f]
            else:
                N = cfg.plane_n[planes].T                  # [dim, planes]
                coef = np.linalg.lstsq(N, f, rcond=None)[0]
                rest = (f - N @ coef) / len(planes)
                parts = [coef[i] * N[:, i] + rest for i in range(len(planes))]
            for k, fk in zip(planes, parts):
                if k in total:
                    total[k][:dim] += fk
        return list(total.items())

    def part_pair_distances(self):
        """Each part's minimum real pair distance (inf for a part with no pair)."""
        st = self.st
        out = np.full(len(self.cfg.parts), np.inf)
        if st.n:
            np.minimum.at(out, st.part, self._nearest())
        return out

    def pairing(self):
        """(minimum real pair distance, its initial value, the largest paired fraction of a
        part, one warning per part the first time more than PAIRED_FRACTION of it pairs)."""
        cfg, st = self.cfg, self.st
        nn = self._nearest()
        dmin = float(nn.min()) if st.n else np.inf
        frac, _ = monitor.paired_fraction(nn, st.mass, st.rho, st.part, len(cfg.parts), cfg.dim)
        out = []
        for k, part in enumerate(cfg.parts):
            if part.pid in self.warned_pairing or frac[k] <= monitor.PAIRED_FRACTION:
                continue
            self.warned_pairing.add(part.pid)
            head = (f"part {part.pid} is pairing: {100 * frac[k]:.1f} % of its particles have a "
                    f"neighbour closer than {monitor.PAIRED:g} x their spacing "
                    f"(m/rho)^(1/{cfg.dim}) (minimum pair distance {dmin:.3g}, initially "
                    f"{self.pair0:.3g}). ")
            if part.solid and cfg.artificial_stress <= 0.0:
                out.append(head + "In a solid this is the tensile instability of SPH (Swegle "
                           "et al. 1995): add the deck line '$ sphdyna: artificial_stress = "
                           "0.3' (Monaghan's artificial stress; docs/theory.md)")
            elif part.solid:
                out.append(head + "In a solid this is the tensile instability of SPH: raise "
                           f"artificial_stress (now {cfg.artificial_stress:g}; Gray et al. "
                           f"use 0.3) or lower CSLH (now {part.cslh:g})")
            else:
                out.append(head + "This is the pairing (tensile) instability of the kernel at "
                           f"large h: lower CSLH (now {part.cslh:g}; the cubic spline keeps a "
                           "lattice up to about 1.2) or use the quintic kernel (SPHKERN = 1 in "
                           "*SECTION_SPH, CSLH about 1.0)")
        return dmin, self.pair0, float(frac.max()) if frac.size else 0.0, out


@njit(cache=True, parallel=True)
def _relabel(start, nbr, x0, h0, newpos):
    """The CSR list with row p moved to row newpos[p] and every index mapped likewise."""
    # plain loops, not np.zeros / np.cumsum / row slices: inside a parallel function each of
    # those is a parallel loop or a shape-checked copy of its own, and compiling them took
    # most of this kernel's 6 s
    m = start.shape[0] - 1
    dim = x0.shape[1]
    new_start = np.empty(m + 1, dtype=np.int64)
    new_start[0] = 0
    for p in range(m):
        new_start[newpos[p] + 1] = start[p + 1] - start[p]
    for q in range(m):
        new_start[q + 1] += new_start[q]
    new_nbr = np.empty(nbr.shape[0], dtype=nbr.dtype)
    x0n = np.empty((x0.shape[0], dim))
    h0n = np.empty(h0.shape[0])
    for p in prange(m):
        q = newpos[p]
        o = new_start[q]
        for k in range(start[p], start[p + 1]):
            new_nbr[o] = newpos[nbr[k]]
            o += 1
        for a in range(dim):
            x0n[q, a] = x0[p, a]
        h0n[q] = h0[p]
    return new_start, new_nbr, x0n, h0n
