"""The physics passes a cycle is assembled from, chosen once at set-up (`assemble`).

`loop.Simulation.step` is a fixed sequence of named stages; each pass takes part in the
stages it declares (`stages()`), in the order of the pass list, so a scene pays only for
what it has and the cycle itself has no branch on a scene's kind:

    begin           before the drift: what the pass must keep of the old state
    drifted         after predict + walls + h: the pass's own half-step updates
    rates           the pair pass (fluid or solid), then the forces other passes add
    rated           after every rate, before the correction
    corrected       after the correction
    mirror          at a rebuild: extra mirror planes and which particles they mirror
    ghosts_made     at a rebuild: per-ghost arrays of the pass
    ghost_maps      before the ghosts are refreshed from their sources
    ghost_velocity  after they are refreshed
    restored        a checkpoint read back

Exactly one of `Fluid` and `Solid` computes the rates of the particles; `Rigid` couples the
rigid parts (rigid.py), `FE` steps the deformable parts (fe/model.py) and `FEContact`
couples them to the particles (fe/contact.py), `UserH` applies a SECTION_SPH_USER h function and `RigidWalls`
the *RIGIDWALL_PLANAR stonewalls. The physics is
in the modules the passes call; a pass only says when it runs.
"""
from __future__ import annotations

import numba
import numpy as np

from . import boundaries, cycle, forces, smoothing, solid
from .eos import update_pressure

STAGES = ("begin", "drifted", "rates", "rated", "corrected", "mirror", "ghosts_made",
          "ghost_maps", "ghost_velocity", "restored")


class Pass:
    """One pass of the cycle. `moves_after_advance`: it changes a position or an h after the
    fused advance sweep, so the sweep cannot measure the neighbour list's used margin."""
    name = "pass"
    moves_after_advance = False

    def stages(self, sim) -> dict:
        return {}


class Fluid(Pass):
    """The fluid, by LS-DYNA's central difference, as the solids (Theory Manual, *Time
    integration*; docs/theory.md, *Time integration*): the drift's v_{n+1/2} at x_{n+1}
    gives the continuity and energy rates of the first pair pass (``sweep`` on rho_n,
    e_n), which take rho and e to n+1; the second pass gives the accelerations of
    p(rho_{n+1}, e_{n+1}) and the energy rate that completes the trapezoid of e. rho and e
    are advanced here: the loop's own continuity and energy rates stay zero, so its
    kick-drift-kick moves only x and v. Against the predictor-corrector it replaces (one
    pass on rho predicted from the rates at n) it is stable at LS-DYNA's own step, 4.8 x
    as long on the dam break, for a second pass (docs/theory.md, *Time step*)."""
    name = "fluid"

    def __init__(self):
        self._scratch = None

    def stages(self, sim):
        return {"rates": self.rates}

    @staticmethod
    def sweep(sim, acc, drho, de, vol_rho=None):
        """The EOS, the ghosts' refresh and the pack (fused in cycle.prepare unless the
        ghosts follow a moving body, whose velocity is set after the refresh), then the pair
        pass into acc, drho, de; with vol_rho, the volumes and densities of the pass are
        vol_rho's, the pressures those of rho."""
        cfg, st = sim.cfg, sim.st
        n, m = st.n, sim.x_all.shape[0]
        if sim.fused and not sim.stage_calls("ghost_velocity"):
            cycle.prepare(n, m, st.eos_row, cfg.eos_kind, cfg.eos_prm, st.rho0, st.e, st.pcut,
                          st.cfloor2, sim.g_src, sim.g_R, sim.g_t, sim.x_all, sim.v_all,
                          sim.rho_all, sim.p_all, sim.c_all, sim.h_all, sim.mass_all,
                          sim.visc_all, sim.pid_all, sim.active_all, sim.body, st.loaded,
                          sim.packed, cycle.chunks(m, numba.get_num_threads()))
        else:
            update_pressure(n, st.eos_row, cfg.eos_kind, cfg.eos_prm, st.rho, st.rho0, st.e,
                            st.pcut, st.cfloor2, sim.p_all, sim.c_all)
            sim.refresh_ghosts()
            forces.pack(m, sim.x_all, sim.v_all, sim.mass_all, sim.rho_all, sim.p_all,
                        sim.c_all, sim.h_all, sim.visc_all, sim.packed)
        if vol_rho is not None:
            forces.repack_volumes(n, m, sim.g_src, sim.mass_all, vol_rho, sim.packed)
        sim.fluid_pairs(sim.nl.start, sim.nl.nbr, acc, drho, de, sim.divv, sim.nnb)

    def _buffers(self, sim):
        n, dim = sim.st.n, sim.acc.shape[1]
        if self._scratch is None or self._scratch[0].shape != (n, dim):
            self._scratch = (np.zeros((n, dim)), np.zeros(n), np.zeros(n), np.zeros(n),
                             np.zeros(n), np.zeros((n, dim)), np.zeros((n, dim)))
        return self._scratch

    def rates(self, sim):
        st = sim.st
        acc1, drho1, de1, de2, rho_mid, v_keep, x_keep = self._buffers(sim)
        v_keep[:] = st.v
        x_keep[:] = st.x
        dt = sim.dt
        if dt > 0.0:
            # before the first step there is no v_{1/2}: the initial rates take v_0
            st.v[:] = sim.v_half
        with_e = sim.cfg.terms.with_energy
        # the first sweep: the step's continuity and e's first half on the configuration
        # of n+1/2 (x_{n+1} - dt/2 v_{n+1/2}; volumes m / rho predicted there by the last
        # rate) with p_n. On x_{n+1} with p predicted to n+1 the energy was first order in
        # the distance a particle moves in a step: +9.2 % by the end of the dam break at NX
        # 20, 2.5 % now; on x_n the dam break went unstable at TSSFAC 0.9
        cycle.half_step_back(st.n, dt, st.x, sim.v_half, st.rho, sim.drho_last, sim.active,
                             rho_mid)
        self.sweep(sim, acc1, drho1, de1, vol_rho=rho_mid)
        st.x[:] = x_keep
        cycle.central_density(st.n, dt, st.rho, rho_mid, drho1, st.e, de1, with_e,
                              sim.active)
        self.sweep(sim, sim.acc, sim.drho_last, de2)
        if with_e:
            solid.energy_half(st.n, dt, st.e, de2, de1, sim.active)
        st.v[:] = v_keep


class Solid(Pass):
    """Parts of strength (solid.py), by LS-DYNA's central difference (Theory Manual, *Time
    integration*; docs/theory.md, *Solids*): the drift's v_{n+1/2} gives the strain rate
    D_{n+1/2} at x_{n+1} (``strain_rate``: the first stress pass, with sigma_n), the
    element update takes rho, the stress and the hypoelastic pressure to n+1 and returns
    the stress to its yield surface (``element_update``), and the accelerations are those
    of sigma_{n+1} (``forces``: the second stress pass). rho and e are advanced here: the
    loop's own continuity and energy rates stay zero, so its predictor-corrector moves
    only x and v, the central difference's kick-drift-kick."""
    name = "solid"

    def stages(self, sim):
        return {"rates": self.rates, "corrected": self.corrected,
                "ghosts_made": self.ghosts_made, "restored": self.restored}

    @staticmethod
    def ghosts_made(sim, n, g):
        sim.st.solid.with_ghosts(n, g)

    @staticmethod
    def restored(sim):
        sol = sim.st.solid
        sol.S = sol.S_all[:sim.st.n]

    def rates(self, sim):
        st = sim.st
        sol = st.solid
        acc1, drho1, de1, drho2, de2 = sol.scratch(st.n, sim.cfg.dim)
        v_keep = st.v.copy()
        if sim.dt > 0.0:
            # before the first step there is no v_{1/2}: the initial rates take v_0
            st.v[:] = sim.v_half
        self.strain_rate(sim, acc1, drho1, de1)
        self.element_update(sim, drho1, de1)
        self.forces(sim, drho2, de2)
        if sim.cfg.terms.with_energy:
            solid.energy_half(st.n, sim.dt, st.e, de2, de1, sim.active)
        st.v[:] = v_keep

    @staticmethod
    def pressure(sim):
        """p and c of the rows now: the EOS of rho (and e), the hypoelastic rows' own p,
        the longitudinal wave speed."""
        cfg, st = sim.cfg, sim.st
        sol = st.solid
        n = st.n
        update_pressure(n, st.eos_row, cfg.eos_kind, cfg.eos_prm, st.rho, st.rho0, st.e,
                        st.pcut, st.cfloor2, sim.p_all, sim.c_all)
        if sol.any_hypo:
            solid.hypo_pressure(n, sol.hypo, sol.p, st.pcut, sim.p_all)
        solid.solid_sound_speed(n, sol.G, st.rho, sim.c_all)

    @staticmethod
    def sweep(sim, acc, drho, de):
        """The stress pass on the state as it stands: accelerations, continuity and energy
        rates into acc, drho, de, grad v into solid.L."""
        cfg, st = sim.cfg, sim.st
        sol = st.solid
        n, m = st.n, sim.x_all.shape[0]
        Solid.pressure(sim)
        sim.refresh_ghosts()
        forces.pack(m, sim.x_all, sim.v_all, sim.mass_all, sim.rho_all, sim.p_all, sim.c_all,
                    sim.h_all, sim.visc_all, sim.packed)
        tm = cfg.terms
        with_as = tm.artificial_stress > 0.0
        if with_as:
            solid.artificial_stress(n, sol.S, sim.p_all, st.rho, sol.G, tm.artificial_stress,
                                    sol.R_all)
        if sim.g_src.shape[0]:
            solid.mirror_ghost_stress(n, sim.g_src, sim.g_R, sol.S_all)
            if with_as:
                solid.mirror_ghost_stress(n, sim.g_src, sim.g_R, sol.R_all)
        # each row's spacing (m/rho)^(1/d), for the artificial stress's W(dp)
        dp = sim.packed[:, forces.PVOL] ** (1.0 / cfg.dim) if with_as else sim.no_dp
        solid.stress_pass(n, sim.nl.start, sim.nl.nbr, sim.packed, sol.S_all, cfg.dim,
                          sim.pid_all, sim.active_all, bool(sim.active_all.all()), tm.supp,
                          tm.kern, tm.alpha, tm.beta, tm.with_av, tm.with_visc, tm.with_energy,
                          tm.cross_parts, tm.delta, st.diffuse, st.rho0, st.c0sq, sim.body3,
                          sim.q_peak, acc, drho, de, sim.divv, sim.nnb, sol.L,
                          with_as, sol.R_all, dp, tm.gradient_correction, sol.hypo)

    @staticmethod
    def strain_rate(sim, acc, drho, de):
        """D_{n+1/2} (solid.L) of v_{n+1/2} at x_{n+1}, with the continuity rate and the
        energy rate of sigma_n; its accelerations are not used."""
        Solid.sweep(sim, acc, drho, de)

    def element_update(self, sim, drho, de):
        """rho, S, the hypoelastic p and e's first half to n+1 (solid.central_update), then
        the return mapping and failure on the new stress (Johnson-Cook's with p_{n+1})."""
        cfg, st = sim.cfg, sim.st
        sol = st.solid
        n = st.n
        solid.central_update(n, sim.dt, sol.L, sol.S, sol.G, sol.sdot, sol.eps_dot, sol.hypo,
                             sol.K, sol.p, st.pcut, st.rho, drho, st.e, de,
                             cfg.terms.with_energy, sim.active)
        solid.radial_return(n, sol.S, sol.back, sol.eps_p, sol.G, sol.tab_a, sol.tab_b,
                            sol.tab_x, sol.tab_y, sol.kin, sol.src, sol.srp, sol.eps_dot,
                            sim.active, sol.dwp)
        sol.plastic_work += float(np.dot(sol.dwp, st.mass / st.rho))
        if sol.with_fs:
            solid.strain_failure(n, sol.eps_p, sol.fs, sol.failed, sol.S, sol.G, st.pcut,
                                 sim.active)
        if sol.with_jc:
            self.pressure(sim)
            solid.jc_return(n, sol.S, sol.eps_p, sol.G, sol.jc_row, sol.jc, st.rho, sim.p_all,
                            st.pcut, sol.eps_dot, sol.temp, sol.dmg, sol.failed, sim.active,
                            sol.dwp)
            sol.plastic_work += float(np.dot(sol.dwp, st.mass / st.rho))
        if cfg.terms.with_energy and sol.any_hypo:
            solid.stress_power_half(n, sim.dt, sol.L, sol.S, sol.hypo, sol.p, st.pcut, st.rho,
                                    st.e, sim.active)

    @staticmethod
    def forces(sim, drho, de):
        """The accelerations of sigma_{n+1} (sim.acc) and its energy rate; the continuity
        rate is not used (rho_{n+1} is set)."""
        Solid.sweep(sim, sim.acc, drho, de)

    def corrected(self, sim, dt):
        sol = sim.st.solid
        if sol.with_fs or sol.with_jc:
            self._note_failures(sim, sol)

    def _note_failures(self, sim, sol):
        """Log newly failed particles; with *CONTROL_SPH IEROD 1 or 2 they are deactivated
        too, as LS-DYNA's erosion does."""
        count = int(sol.failed.sum())
        if count == sol.failed_count:
            return
        new = count - sol.failed_count
        sol.failed_count = count
        ierod = sim.cfg.limits.ierod
        erode = ierod in (1, 2)
        sim.deactivated.append(
            f"t={sim.t:.6g} (cycle {sim.cycle}): {new} particle(s) failed "
            f"({failure_cause(sol)}), {count} in all; "
            + ("deactivated (IEROD " + str(ierod) + ")" if erode else
               "they keep their pressure in compression, no shear, no tension"))
        if erode:
            rows = np.flatnonzero(sol.failed & ~sim.dead)
            sim.dead[rows] = True
            sim.active[rows] = False


def failure_cause(sol):
    causes = []
    if sol.with_fs:
        causes.append("plastic strain FS/FAIL")
    if sol.with_jc:
        causes.append("*MAT_JOHNSON_COOK damage or spall")
    return " or ".join(causes)


class Rigid(Pass):
    """Rigid parts (rigid.py): body motion after the drift, the no-leak guard, the penalty
    contact forces on the particles, and the mirror planes of fixed surfaces (which the
    ghosts of a body on a prescribed path follow)."""
    name = "rigid"
    moves_after_advance = True   # the guard moves particles back out of the surfaces

    def stages(self, sim):
        struct = sim.st.structures
        out = {"begin": self.begin, "drifted": self.drifted, "rates": self.rates,
               "rated": self.rated}
        if struct.plane_p.shape[0]:
            out["mirror"] = self.mirror
        if struct.moving_ghosts:
            out.update(ghosts_made=self.ghosts_made, ghost_maps=self.ghost_maps,
                       ghost_velocity=self.ghost_velocity)
        return out

    def begin(self, sim, dt):
        st = sim.st
        self.x_old = st.x.copy()
        self.hmax_old = float(st.h.max()) if st.n else 0.0

    def drifted(self, sim, dt):
        st = sim.st
        struct = st.structures
        struct.advance(sim.t, dt, sim.body3)
        struct.guard(sim.t, st.x, self.x_old, st.v, sim.v_half, st.mass, self.hmax_old)

    @staticmethod
    def rates(sim):
        # the step to come is not known yet, the last one stands for it
        st, cfg = sim.st, sim.cfg
        dt = sim.dt if sim.dt > 0 else sim.stable_dt()
        st.structures.forces(sim.t, st.x, st.v, st.mass, sim.acc, dt,
                             float(st.h.max()) if st.n else 0.0,
                             exact_ghosts=not (cfg.walls.plane_kind
                                               == boundaries.SYMMETRY).any())

    @staticmethod
    def rated(sim, dt):
        sim.st.structures.accumulate(dt)

    @staticmethod
    def mirror(sim, reach, member, plane_p, plane_n):
        """The fixed rigid surfaces mirror the particles near them, as symmetry planes."""
        st = sim.st
        struct = st.structures
        member = member.copy()
        struct.members(st.x, plane_p.shape[0], reach, member)
        sp, sn = struct.current_planes()
        return member, np.concatenate([plane_p, sp]), np.concatenate([plane_n, sn])

    @staticmethod
    def ghosts_made(sim, n, g):
        # every ghost mirrors across the moving body's planes: keep the maps of now and
        # where the body stands, to move the maps with it (rigid.ghost_maps)
        struct = sim.st.structures
        b = struct.bodies[struct.ghost_body]
        sim.ghost0 = (sim.g_R.copy(), sim.g_t.copy(), (b.c.copy(), b.R.copy()))

    @staticmethod
    def ghost_maps(sim):
        if sim.g_src.shape[0]:
            R0, t0, frame = sim.ghost0
            sim.g_R, sim.g_t = sim.st.structures.ghost_maps(R0, t0, frame)

    @staticmethod
    def ghost_velocity(sim):
        if sim.g_src.shape[0]:
            n = sim.st.n
            src = sim.g_src
            sim.v_all[n:] = sim.st.structures.ghost_velocity(sim.x_all[src], sim.v_all[src],
                                                             sim.x_all[n:], sim.g_R)


class UserH(Pass):
    """A SECTION_SPH_USER h function (smoothing.apply_user_h) for the parts that name one;
    the h law of the fused sweep leaves those parts alone (`h_mask`)."""
    name = "user_h"
    moves_after_advance = True

    def stages(self, sim):
        return {"drifted": self.drifted}

    @staticmethod
    def rows(sim):
        return sim.cfg.user_parts[sim.st.part]

    def drifted(self, sim, dt):
        cfg, st = sim.cfg, sim.st
        smoothing.apply_user_h(cfg.user_h, sim.t, dt, st.h, sim.divv, st.rho, st.mass, st.x,
                               st.v, st.h0, st.hmin, st.hmax, sim.active & self.rows(sim))


class RigidWalls(Pass):
    """*RIGIDWALL_PLANAR: LS-DYNA's stonewall (boundaries.stonewall) on each wall's slave
    nodes after the drift, while the wall is alive (BIRTH <= t < DEATH). Keeps per plane
    the energy the walls took (glstat's stonewall_energy) and the force of the last cycle,
    the impulse given to the wall / dt (*DATABASE_RWFORC)."""
    name = "rigid_walls"
    moves_after_advance = True   # a stopped node goes back to its old normal distance

    def __init__(self, cfg):
        k, dim = cfg.walls.plane_p.shape
        self.energy = np.zeros(k)
        self.force = np.zeros((k, dim))

    def stages(self, sim):
        return {"drifted": self.drifted}

    def drifted(self, sim, dt):
        cfg, st = sim.cfg, sim.st
        w = cfg.walls
        t = sim.t + dt
        on = (w.plane_kind == boundaries.RIGID) & (w.wall_window[:, 0] <= t) & \
            (t < w.wall_window[:, 1])
        sums = boundaries.stonewall(st.n, dt, st.x, st.v, sim.v_half, st.wall_member,
                                    w.plane_p, w.plane_n, w.plane_fric, on, st.mass,
                                    cycle.chunks(st.n, numba.get_num_threads()))
        self.energy += sums[:, boundaries.SW_ENERGY]
        self.force = sums[:, boundaries.SW_IMPULSE:] / dt if dt > 0.0 else 0.0 * self.force


class FE(Pass):
    """The deformable structure parts (fe/model.py): their nodes take the particles'
    kick-drift-kick, LS-DYNA's central difference, each half in its stage; the elements'
    forces are the FE's own rates (`FEContact`, after it, adds the particles' contact).
    Nodes a rigid body carries (fe/tied.py) are placed by it after the drift and the
    correction, and give it their forces once every pass has its rates."""
    name = "fe"

    def stages(self, sim):
        out = {"drifted": self.drifted, "rates": self.rates, "corrected": self.corrected}
        if sim.st.fe.tied is not None:
            out["rated"] = self.rated
        return out

    @staticmethod
    def drifted(sim, dt):
        fe = sim.st.fe
        fe.drift(dt)
        if fe.tied is not None:   # the rigid bodies stepped first (the Rigid pass)
            fe.tied.place(fe, sim.st.structures)

    @staticmethod
    def rates(sim):
        fe = sim.st.fe
        if sim.dt > 0.0:
            fe.rates(sim.dt)
        else:
            fe.start()
            if fe.tied is not None:
                fe.tied.start(fe)

    @staticmethod
    def rated(sim, dt):
        # after every pass's rates: the contacts' reactions on the tied nodes count too
        sim.st.fe.tied.load(sim.st.fe, sim.st.structures, dt)

    @staticmethod
    def corrected(sim, dt):
        fe = sim.st.fe
        fe.correct(dt)
        if fe.tied is not None:
            fe.tied.place(fe, sim.st.structures)


class FEContact(Pass):
    """The particles' contact with the deformable parts (fe/contact.py): after both drifts
    the no-leak guard against the segments where they are now; at the rates, after the
    elements' forces, the penalty forces on the particles and their reactions on the
    nodes, which the correction then applies."""
    name = "fe_contact"
    moves_after_advance = True   # the guard moves particles back out of the surfaces

    def stages(self, sim):
        return {"begin": self.begin, "drifted": self.drifted, "rates": self.rates,
                "rated": self.rated}

    def begin(self, sim, dt):
        st = sim.st
        st.fe_contact.begin(st.x, st.fe)
        self.hmax_old = float(st.h.max()) if st.n else 0.0

    def drifted(self, sim, dt):
        st = sim.st
        st.fe_contact.guard(sim.t, st.x, st.v, sim.v_half, st.mass, st.fe, self.hmax_old,
                            sim.dead)

    @staticmethod
    def rates(sim):
        st = sim.st
        dt = sim.dt if sim.dt > 0 else sim.stable_dt()
        st.fe_contact.forces(sim.t, st.x, st.v, st.mass, sim.acc, dt, st.fe,
                             float(st.h.max()) if st.n else 0.0, sim.dead)

    @staticmethod
    def rated(sim, dt):
        sim.st.fe_contact.accumulate(dt)


def assemble(cfg, st) -> list[Pass]:
    """The passes a scene needs, in stage order: its particles' rates, then the couplings."""
    # a scene of structures alone has no particles and no pair pass
    passes: list[Pass] = [] if st.n == 0 else \
        [Solid() if st.solid is not None else Fluid()]
    if st.structures is not None:
        passes.append(Rigid())
    if st.fe is not None:
        passes.append(FE())
    if st.fe_contact is not None:
        passes.append(FEContact())
    if cfg.user_h is not None:
        passes.append(UserH())
    if (cfg.walls.plane_kind == boundaries.RIGID).any():
        passes.append(RigidWalls(cfg))
    return passes


def stage_table(sim, passes) -> dict:
    """Stage name -> the calls it makes, in pass order (no call for a stage no pass has)."""
    table = {name: [] for name in STAGES}
    for p in passes:
        for name, fn in p.stages(sim).items():
            table[name].append(fn)
    return {name: tuple(fns) for name, fns in table.items()}
