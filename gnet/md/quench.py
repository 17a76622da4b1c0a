"""The end of a stage: the mechanical equilibrium of the normal forces, by FIRE.

Why. The paper has kinetic friction only: "the frictional force is zero at mechanical
equilibrium", so at rest the normal contact forces alone balance on every disc and on
the walls. With the paper's damping (λ_trans/m_D = 1, λ_ang/I_D = 4.1) and gnet's
viscously capped friction, the soft modes of a packing near jamming are strongly
overdamped: a packing that meets the paper's kinetic criterion (and a vanishing *net*
force) still creeps at |v| ~ 1e-5 a_D per unit time, its normal-force imbalance held
by friction and contact damping. Measured at Π₀ (N = 256, seed 3): the largest normal
imbalance is 0.25 𝓕̄ (0.21 of the disc's own Σ𝓕) when the paper's criterion is met
after 196 000 steps, and the paper's dynamics needs 1.7 million more steps to bring it
below 1e-3 𝓕̄; at N = 1024 it is still 0.026 𝓕̄ after 4 million more (see
``benchmarks/md.md``).

What. :meth:`gnet.md.Simulation.quench` takes the discs and walls from the state the
paper's criterion accepted to the nearest equilibrium of the frictionless, undamped
system (the rest state of the paper's dynamics has the same forces: friction and
damping vanish at rest), i.e. to a local minimum of the enthalpy
H = Σ_contacts U(|δr|) + F_wall (y_bottom − y_top), with FIRE (Bitzek et al., PRL 97,
170201 (2006); the FIRE 2.0 variant of Guénolé et al., Comput. Mater. Sci. 175, 109584
(2020): semi-implicit Euler, half-step back-off on uphill moves). Degrees of freedom:
disc positions (mass 1) and the two wall heights (mass m_W); rotations carry no force
without friction and are set to zero. Parameters: N_min = 5, f_inc = 1.1,
f_dec = 0.5, α₀ = 0.1, f_α = 0.99, Δt from the MD step, Δt_min = Δt/50 and
Δt_max = 5 Δt: the usual 10 Δt is close to the stability limit of the undamped
contacts, and on the N = 1024 Π₀ packing it needed 870 000 steps against 46 000.

The cost is that of the rearrangements the creeping packing still had to make (the
tolerance hardly matters: from 1e-2 to 1e-6 takes a few thousand steps); it grows at
low pressure, where the forces that drive them are weak.

Converged when every disc and both walls balance: max_i |Σ_c 𝓕_c n̂_c| <= tol 𝓕̄
(𝓕̄ the mean normal contact force, rattlers included) and |Σ 𝓕 on a wall − F_wall|
<= tol F_wall.
"""

from __future__ import annotations

import numba
import numpy as np

from gnet.md.forces import compute_forces
from gnet.md.neighbors import build_pairs, max_displacement

#: FIRE parameters (module docstring).
N_MIN = 5
F_INC = 1.1
F_DEC = 0.5
ALPHA0 = 0.1
F_ALPHA = 0.99
DT_MAX = 5.0
DT_MIN = 0.02


@numba.njit(cache=True)
def normal_forces(pos, radius, wall_y, box_x, pi, pj, law, k_dd, k_dw, D, wall_mass, vel,
                  omega, wall_v, force, torque, wall_force, dummy_i, dummy_f):
    """The normal contact forces alone, into ``force``, ``torque``, ``wall_force``:
    :func:`compute_forces` with friction and damping 0; returns its (n_contacts, worst
    overlap, total normal force)."""
    return compute_forces(pos, vel, omega, radius, wall_y, wall_v, box_x, pi, pj, law, k_dd,
                          k_dw, 0.0, 0.0, 0.0, 1.0, D, wall_mass, force, torque, wall_force,
                          False, dummy_i, dummy_i, dummy_f, dummy_f, dummy_f)


@numba.njit(cache=True)
def force_residuals(force, wall_force, f_wall, nc, total):
    """(max_i |F_i| / 𝓕̄, max over walls |Σ𝓕 − F_wall| / F_wall)."""
    fmax = 0.0
    for k in range(force.shape[0]):
        fmax = max(fmax, force[k, 0] ** 2 + force[k, 1] ** 2)
    fmax = np.sqrt(fmax)
    mean = total / nc if nc > 0 else 0.0
    disc = fmax / mean if mean > 0.0 else (0.0 if fmax == 0.0 else np.inf)
    wall = max(abs(wall_force[0] + f_wall), abs(wall_force[1] - f_wall))
    wall = wall / f_wall if f_wall > 0.0 else wall
    return disc, wall


@numba.njit(cache=True)
def fire(pos, vel, omega, radius, wall_y, wall_v, box_x, max_steps, dt0, f_wall, tol,
         law, k_dd, k_dw, D, wall_mass, skin, blowup, pi, pj, ref, force, torque,
         wall_force, dummy_i, dummy_f):
    """FIRE descent of the enthalpy (module docstring), in place.

    On return ``vel``, ``omega``, ``wall_v`` are zero and ``force``, ``torque``,
    ``wall_force`` hold the normal forces of the final positions. Returns (status,
    steps, pi, pj, contacts, worst relative overlap, Σ𝓕, disc residual, wall
    residual): status 0 converged, 1 overlap blow-up, 3 ``max_steps`` reached.
    """
    n = pos.shape[0]
    vel[:, :] = 0.0
    omega[:] = 0.0
    wall_v[:] = 0.0
    ext0 = f_wall
    ext1 = -f_wall
    dt = dt0
    alpha = ALPHA0
    npos = 0
    nc, worst, total = normal_forces(pos, radius, wall_y, box_x, pi, pj, law, k_dd, k_dw, D,
                               wall_mass, vel, omega, wall_v, force, torque, wall_force,
                               dummy_i, dummy_f)
    status = 3
    steps = 0
    for step in range(max_steps + 1):
        res, wres = force_residuals(force, wall_force, f_wall, nc, total)
        if res <= tol and wres <= tol:
            status = 0
            steps = step
            break
        if step == max_steps:
            steps = step
            break
        g0 = wall_force[0] + ext0
        g1 = wall_force[1] + ext1
        power = g0 * wall_v[0] + g1 * wall_v[1]
        for k in range(n):
            power += force[k, 0] * vel[k, 0] + force[k, 1] * vel[k, 1]
        if power > 0.0:
            npos += 1
            if npos > N_MIN:
                dt = min(dt * F_INC, DT_MAX * dt0)
                alpha *= F_ALPHA
        else:
            npos = 0
            dt = max(dt * F_DEC, DT_MIN * dt0)
            alpha = ALPHA0
            for k in range(n):
                pos[k, 0] -= 0.5 * dt * vel[k, 0]
                pos[k, 1] -= 0.5 * dt * vel[k, 1]
                vel[k, 0] = 0.0
                vel[k, 1] = 0.0
            wall_y[0] -= 0.5 * dt * wall_v[0]
            wall_y[1] -= 0.5 * dt * wall_v[1]
            wall_v[:] = 0.0
        for k in range(n):
            vel[k, 0] += dt * force[k, 0]
            vel[k, 1] += dt * force[k, 1]
        wall_v[0] += dt * g0 / wall_mass
        wall_v[1] += dt * g1 / wall_mass
        if power > 0.0:
            vnorm = wall_v[0] ** 2 + wall_v[1] ** 2
            fnorm = g0 * g0 + g1 * g1
            for k in range(n):
                vnorm += vel[k, 0] ** 2 + vel[k, 1] ** 2
                fnorm += force[k, 0] ** 2 + force[k, 1] ** 2
            if fnorm > 0.0:
                scale = alpha * np.sqrt(vnorm / fnorm)
                for k in range(n):
                    vel[k, 0] = (1.0 - alpha) * vel[k, 0] + scale * force[k, 0]
                    vel[k, 1] = (1.0 - alpha) * vel[k, 1] + scale * force[k, 1]
                wall_v[0] = (1.0 - alpha) * wall_v[0] + scale * g0
                wall_v[1] = (1.0 - alpha) * wall_v[1] + scale * g1
        for k in range(n):
            pos[k, 0] += dt * vel[k, 0]
            pos[k, 1] += dt * vel[k, 1]
            if pos[k, 0] < 0.0 or pos[k, 0] >= box_x:
                pos[k, 0] -= box_x * np.floor(pos[k, 0] / box_x)
        wall_y[0] += dt * wall_v[0]
        wall_y[1] += dt * wall_v[1]
        if max_displacement(pos, ref, box_x) > 0.5 * skin:
            pi, pj = build_pairs(pos, radius, box_x, skin)
            ref[:, :] = pos
        nc, worst, total = normal_forces(pos, radius, wall_y, box_x, pi, pj, law, k_dd, k_dw, D,
                                   wall_mass, vel, omega, wall_v, force, torque, wall_force,
                                   dummy_i, dummy_f)
        if worst > blowup:
            status = 1
            steps = step + 1
            break
    vel[:, :] = 0.0
    wall_v[:] = 0.0
    res, wres = force_residuals(force, wall_force, f_wall, nc, total)
    return status, steps, pi, pj, nc, worst, total, res, wres
