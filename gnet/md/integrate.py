"""Time integration: velocity Verlet with a Verlet pair list, all in one numba loop.

One step (the scheme LAMMPS uses for granular systems; it is the symplectic velocity
Verlet whenever the forces do not depend on velocities):

    v ← v + F dt/2m,  ω ← ω + τ dt/2I,  v_W ← v_W + F_W dt/2m_W
    x ← x + v dt,     θ ← θ + ω dt,     y_W ← y_W + v_W dt      (x wrapped into [0, L))
    rebuild the pair list if a disc moved more than skin/2 since the last build
    F, τ, F_W ← forces(x, v)            (velocity-dependent terms use the half-step v)
    v ← v + F dt/2m, ...

Wall equation: m_W dv_W/dt = F_contacts + F_ext − λ_W v_W with F_ext = +F_wall on the top
wall (pushing down, +y) and −F_wall on the bottom wall.

Time step (:func:`time_step`): the contact half-period t_c = π/ω*, ω* = √(k*/m_ij)
for two discs (m_ij = ½) with the stiffest expected contact stiffness k* (linear:
K_ij; Hertz: the stiffness at a force ten times the mean contact force 2a_DΠ), split in
50 steps, and at most a quarter of 1/Γ, Γ = max(λ_trans/m_D, λ_ang/I_D, 3γ_f) the
fastest two-body damping rate. :func:`stability_limit` (2/ω*, 2/Γ) is the two-body
limit of the explicit scheme; a larger ``dt`` is refused.

A blow-up stops the run with :class:`BlowUpError`: a non-finite velocity, or a
overlap |δr| above ``MDParams.blowup_overlap`` times the smaller radius.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from gnet.md.contact import HERTZ, pair_stiffness
from gnet.md.forces import compute_forces
from gnet.md.neighbors import build_pairs, max_displacement
from gnet.md.quench import fire, force_residuals, normal_forces
from gnet.md.system import MDParams, State

#: Steps per contact half-period in the default time step.
STEPS_PER_CONTACT = 50


class BlowUpError(RuntimeError):
    """The integration became unstable (NaN or an overlap beyond the blow-up limit)."""


def _k_star(params: MDParams, pressure: float) -> float:
    k_lin = float(max(pair_stiffness(params.K, params.K), pair_stiffness(params.K, params.K_wall)))
    if params.law_code != HERTZ:
        return k_lin
    f_star = 10.0 * 2.0 * pressure
    c = 1.0 / (params.hertz_D * math.sqrt(2.0))  # two mean discs
    overlap = (f_star / c) ** (2.0 / 3.0)
    return 1.5 * c * math.sqrt(overlap)


def _damping_rate(params: MDParams) -> float:
    return max(params.damping_trans, params.damping_ang, 3.0 * params.friction_rate)


def stability_limit(params: MDParams, pressure: float) -> float:
    """The two-body stability limit min(2/ω*, 2/Γ) of the explicit scheme (see module)."""
    omega = math.sqrt(_k_star(params, pressure) / 0.5)
    return min(2.0 / omega, 2.0 / _damping_rate(params))


def time_step(params: MDParams, pressure: float) -> float:
    """The time step for a stage at ``pressure``: ``params.dt`` if given (checked
    against :func:`stability_limit`), else min(t_c/50, 1/(4Γ)) (see module)."""
    limit = stability_limit(params, pressure)
    if params.dt is not None:
        if params.dt > limit:
            raise ValueError(
                f"dt: {params.dt:g} is above the stability limit {limit:.4g} of the "
                f"{params.law} law at pressure {pressure:.4g} (2/ω of the stiffest contact, "
                f"2/rate of the fastest damping); use dt <= {limit:.4g} or leave dt unset "
                f"for the default {STEPS_PER_CONTACT}-steps-per-contact step")
        return params.dt
    t_c = math.pi / math.sqrt(_k_star(params, pressure) / 0.5)
    return min(t_c / STEPS_PER_CONTACT, 0.25 / _damping_rate(params))


@numba.njit(cache=True)
def _advance(pos, vel, theta, omega, radius, wall_y, wall_v, box_x, n_steps, dt, f_wall,
             law, k_dd, k_dw, mu, g_t, g_a, g_f, D, wall_mass, g_w, skin, blowup,
             pi, pj, ref, force, torque, wall_force, dummy_i, dummy_f):
    """Advance ``n_steps`` in place. Returns (status, steps done, pi, pj, rebuilds,
    contacts, worst relative overlap, Σ𝓕, kinetic energy): status 0 ok, 1 overlap
    blow-up, 2 non-finite velocity."""
    n = pos.shape[0]
    inv_i = 2.0 / (radius * radius)
    h = 0.5 * dt
    f_ext0 = f_wall
    f_ext1 = -f_wall
    rebuilds = 0
    nc = 0
    worst = 0.0
    total = 0.0
    ke = 0.0
    for step in range(n_steps):
        for k in range(n):
            vel[k, 0] += h * force[k, 0]
            vel[k, 1] += h * force[k, 1]
            omega[k] += h * torque[k] * inv_i[k]
            pos[k, 0] += dt * vel[k, 0]
            pos[k, 1] += dt * vel[k, 1]
            theta[k] += dt * omega[k]
            if pos[k, 0] < 0.0 or pos[k, 0] >= box_x:
                pos[k, 0] -= box_x * np.floor(pos[k, 0] / box_x)
        a0 = (wall_force[0] + f_ext0) / wall_mass - g_w * wall_v[0]
        a1 = (wall_force[1] + f_ext1) / wall_mass - g_w * wall_v[1]
        wall_v[0] += h * a0
        wall_v[1] += h * a1
        wall_y[0] += dt * wall_v[0]
        wall_y[1] += dt * wall_v[1]
        if max_displacement(pos, ref, box_x) > 0.5 * skin:
            pi, pj = build_pairs(pos, radius, box_x, skin)
            ref[:, :] = pos
            rebuilds += 1
        nc, worst, total = compute_forces(pos, vel, omega, radius, wall_y, wall_v, box_x, pi,
                                          pj, law, k_dd, k_dw, mu, g_t, g_a, g_f, D, wall_mass,
                                          force, torque, wall_force, False, dummy_i, dummy_i,
                                          dummy_f, dummy_f, dummy_f)
        ke = 0.0
        for k in range(n):
            vel[k, 0] += h * force[k, 0]
            vel[k, 1] += h * force[k, 1]
            omega[k] += h * torque[k] * inv_i[k]
            ke += vel[k, 0] ** 2 + vel[k, 1] ** 2 + omega[k] ** 2 / inv_i[k]
        # the wall damping is explicit in the half-step velocity, as the contact damping
        a0 = (wall_force[0] + f_ext0) / wall_mass - g_w * wall_v[0]
        a1 = (wall_force[1] + f_ext1) / wall_mass - g_w * wall_v[1]
        wall_v[0] += h * a0
        wall_v[1] += h * a1
        if not np.isfinite(ke + wall_v[0] + wall_v[1]):
            return 2, step + 1, pi, pj, rebuilds, nc, worst, total, 0.5 * ke
        if worst > blowup:
            return 1, step + 1, pi, pj, rebuilds, nc, worst, total, 0.5 * ke
    return 0, n_steps, pi, pj, rebuilds, nc, worst, total, 0.5 * ke


def kinetic_energy(vel, omega, radius) -> float:
    """Σ ½ m v² + ½ I ω² over the discs (m = 1, I = ½ a²)."""
    return float(0.5 * np.sum(vel**2) + 0.25 * np.sum(radius**2 * omega**2))


class Simulation:
    """A running simulation: the numba state arrays, the pair list and the forces.

    Not frozen (it is the stepping engine); :attr:`state` returns a frozen
    :class:`~gnet.md.system.State` snapshot. The forces are computed once on
    construction from the state's full-step velocities, then carried from step to step,
    so that how a run is chunked into :meth:`run` calls does not change it.

    Parameters
    ----------
    state : State
    params : MDParams
    pressure : float
        Π (> 0 for a compression; 0 allowed: walls free); F_wall = Π L.
    """

    def __init__(self, state: State, params: MDParams, pressure: float):
        if not isinstance(state, State):
            raise ValueError(f"state: expected a gnet.md.State, got {type(state).__name__}")
        if not isinstance(params, MDParams):
            raise ValueError(f"params: expected a gnet.md.MDParams, got {type(params).__name__}")
        if isinstance(pressure, bool) or not isinstance(pressure, (int, float)) or not (
                math.isfinite(pressure) and pressure >= 0):
            raise ValueError(f"pressure: expected a finite number >= 0, got {pressure!r}")
        self.params = params
        self.pressure = float(pressure)
        self.dt = time_step(params, max(self.pressure, 1e-12))
        self.box_x = state.box_x
        self.f_wall = self.pressure * state.box_x
        self.pos = np.array(state.pos)
        self.pos[:, 0] -= self.box_x * np.floor(self.pos[:, 0] / self.box_x)
        self.vel = np.array(state.vel)
        self.theta = np.array(state.theta)
        self.omega = np.array(state.omega)
        self.radius = np.array(state.radius)
        self.wall_y = np.array(state.wall_y)
        self.wall_v = np.array(state.wall_v)
        self.time = state.time
        self.steps = state.steps
        n = state.n
        self.force = np.zeros((n, 2))
        self.torque = np.zeros(n)
        self.wall_force = np.zeros(2)
        self.pi, self.pj = build_pairs(self.pos, self.radius, self.box_x, params.skin)
        self.ref = self.pos.copy()
        self.rebuilds = 0
        self._dummy_i = np.zeros(0, np.int64)
        self._dummy_f = np.zeros(0)
        p = params
        self._kw = (p.law_code, float(pair_stiffness(p.K, p.K)),
                    float(pair_stiffness(p.K, p.K_wall)), p.mu,
                    p.damping_trans, p.damping_ang, p.friction_rate, p.hertz_D, p.wall_mass)
        self.n_contacts, self.worst, self.total_fn = compute_forces(
            self.pos, self.vel, self.omega, self.radius, self.wall_y, self.wall_v, self.box_x,
            self.pi, self.pj, *self._kw, self.force, self.torque, self.wall_force, False,
            self._dummy_i, self._dummy_i, self._dummy_f, self._dummy_f, self._dummy_f)
        self.kinetic = kinetic_energy(self.vel, self.omega, self.radius)
        if self.worst > params.blowup_overlap:
            raise BlowUpError(
                f"the starting state has an overlap of {self.worst:.3g} times the smaller radius, "
                f"above blowup_overlap = {params.blowup_overlap:g}; separate the discs or raise "
                f"blowup_overlap")

    def run(self, n_steps: int) -> None:
        """Advance ``n_steps`` steps; raise :class:`BlowUpError` on a blow-up."""
        p = self.params
        out = _advance(self.pos, self.vel, self.theta, self.omega, self.radius, self.wall_y,
                       self.wall_v, self.box_x, int(n_steps), self.dt, self.f_wall,
                       *self._kw, p.wall_damping, p.skin, p.blowup_overlap, self.pi, self.pj,
                       self.ref, self.force, self.torque, self.wall_force, self._dummy_i,
                       self._dummy_f)
        status, done, self.pi, self.pj, rebuilds, nc, worst, total, ke = out
        self.rebuilds += rebuilds
        self.steps += done
        self.time += done * self.dt
        self.n_contacts, self.worst, self.total_fn, self.kinetic = nc, worst, total, ke
        self._check(status, worst)

    def _check(self, status, worst):
        p = self.params
        if status == 1:
            raise BlowUpError(
                f"blow-up at step {self.steps} (t = {self.time:.6g}): an overlap of {worst:.3g} "
                f"times the smaller radius exceeds blowup_overlap = {p.blowup_overlap:g}; "
                f"the pressure {self.pressure:.4g} is too high for the {p.law} law or dt = "
                f"{self.dt:.4g} is too large")
        if status == 2:
            raise BlowUpError(
                f"blow-up at step {self.steps} (t = {self.time:.6g}): a velocity became NaN or "
                f"infinite; reduce dt (now {self.dt:.4g})")

    def normal_residuals(self) -> tuple[np.ndarray, float, float]:
        """The force balance of the normal contact forces alone (friction and damping
        left out): returns the per-disc resultant |Σ_c 𝓕_c n̂_c| (N,), its maximum
        relative to the mean normal contact force 𝓕̄ (rattlers included), and the walls'
        max |Σ𝓕 − F_wall| / F_wall. At mechanical rest both vanish (see
        :mod:`gnet.md.quench`)."""
        f = np.zeros_like(self.force)
        w = np.zeros(2)
        nc, _, total = normal_forces(self.pos, self.radius, self.wall_y, self.box_x, self.pi,
                               self.pj, self._kw[0], self._kw[1], self._kw[2], self._kw[7],
                               self._kw[8], self.vel, self.omega, self.wall_v, f,
                               np.zeros_like(self.torque), w, self._dummy_i, self._dummy_f)
        disc, wall = force_residuals(f, w, self.f_wall, nc, total)
        return np.hypot(f[:, 0], f[:, 1]), float(disc), float(wall)

    def quench(self, tol: float, max_steps: int) -> dict:
        """Move the discs and walls to the nearest mechanical equilibrium of the normal
        forces by FIRE (:mod:`gnet.md.quench`), in place: afterwards velocities and spins
        are zero, and every disc and wall balances to ``tol`` (relative to 𝓕̄ and
        F_wall) unless ``max_steps`` FIRE steps did not suffice. ``steps`` and ``time``
        (the MD clock) are not advanced.

        Returns ``{"steps", "converged", "normal_residual", "wall_residual"}``.
        """
        p = self.params
        k = self._kw
        out = fire(self.pos, self.vel, self.omega, self.radius, self.wall_y, self.wall_v,
                   self.box_x, int(max_steps), self.dt, self.f_wall, float(tol), k[0], k[1],
                   k[2], k[7], k[8], p.skin, p.blowup_overlap, self.pi, self.pj, self.ref,
                   self.force, self.torque, self.wall_force, self._dummy_i, self._dummy_f)
        status, done, self.pi, self.pj, _, worst, _, res, wres = out
        self._check(status, worst)
        # the MD forces of the quenched state (zero velocities: the normal forces)
        self.n_contacts, self.worst, self.total_fn = compute_forces(
            self.pos, self.vel, self.omega, self.radius, self.wall_y, self.wall_v, self.box_x,
            self.pi, self.pj, *self._kw, self.force, self.torque, self.wall_force, False,
            self._dummy_i, self._dummy_i, self._dummy_f, self._dummy_f, self._dummy_f)
        self.kinetic = 0.0
        return {"steps": int(done), "converged": status == 0, "normal_residual": float(res),
                "wall_residual": float(wres)}

    def contacts(self) -> dict:
        """The current contacts: arrays i, j (walls −2 top, −1 bottom), fn, overlap,
        stiffness (linear: K_ij; Hertz: d𝓕/d|δr|), dx, dy (branch vector i → j, minimum
        image; for a wall, vertical from the disc centre to the wall surface)."""
        size = len(self.pi) + 2 * len(self.radius)
        rec_i = np.empty(size, np.int64)
        rec_j = np.empty(size, np.int64)
        rec = [np.empty(size) for _ in range(3)]
        f = np.zeros_like(self.force)
        t = np.zeros_like(self.torque)
        w = np.zeros(2)
        nc, _, _ = compute_forces(self.pos, self.vel, self.omega, self.radius, self.wall_y,
                                  self.wall_v, self.box_x, self.pi, self.pj, *self._kw, f, t,
                                  w, True, rec_i, rec_j, *rec)
        i, j = rec_i[:nc], rec_j[:nc]
        fn, ov, k = (r[:nc] for r in rec)
        disc = j >= 0
        jj = np.where(disc, j, 0)
        dx = np.where(disc, self.pos[jj, 0] - self.pos[i, 0], 0.0)
        dx -= self.box_x * np.round(dx / self.box_x)
        wall_y = np.where(j == -2, self.wall_y[0], self.wall_y[1])
        dy = np.where(disc, self.pos[jj, 1] - self.pos[i, 1], wall_y - self.pos[i, 1])
        return {"i": i, "j": j, "fn": fn, "overlap": ov, "stiffness": k, "dx": dx, "dy": dy}

    @property
    def state(self) -> State:
        return State(pos=self.pos, vel=self.vel, theta=self.theta, omega=self.omega,
                     radius=self.radius, wall_y=self.wall_y, wall_v=self.wall_v,
                     box_x=self.box_x, time=self.time, steps=self.steps)
