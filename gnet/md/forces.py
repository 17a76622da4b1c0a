"""Contact forces and torques (paper Sec. III.B "MD interaction rules"), numba loops over
the Verlet pairs and the two walls, with a plain numpy reference for the tests.

For a contact between disc i and body j (a disc, or a wall = a disc of infinite
radius), with n̂ = (r_i − r_j)/|r_i − r_j| (from j to i; for the top wall n̂ = +ŷ, for
the bottom wall −ŷ, y pointing down), overlap |δr| = a_i + a_j − |r_i − r_j| > 0 and
t̂ = ẑ × n̂ = (−n_y, n_x), the force on i is

    F_i = 𝓕(|δr|) n̂ − γ_t m_ij (v_i − v_j) + f t̂,

and F_j = −F_i (so momentum is conserved exactly):

* 𝓕: the normal law (:mod:`gnet.md.contact`), compressive positive;
* −γ_t m_ij (v_i − v_j) with γ_t = λ_trans/m_D and the reduced mass m_ij: the paper's
  damping −λ_trans v'_i of the velocity relative to the pair's centre of mass (exact
  for equal masses, momentum-conserving for disc–wall contacts too);
* f t̂, kinetic friction against the contact-point slip
  s = (v_i − v_j)·t̂ − (a_i ω_i + a_j ω_j), i.e. the velocity of i's surface relative
  to j's at the contact point: f = −sign(s) min(μ𝓕, γ_f m_ij |s|). (The paper writes
  "+(a_i ω_i + a_j ω_j) × r̂", which is the same formula with r̂ pointing from i to j;
  gnet's sign makes a disc rolling without slipping on a wall feel no friction.)

Torques (z, counter-clockwise positive in the (x, y) frame): friction acts at the
contact point, τ_i = −a_i f, τ_j = −a_j f; angular damping
τ_i = −γ_a I_ij (ω_i − ω_j) = −τ_j with γ_a = λ_ang/I_D and the reduced moment of
inertia I_ij (I_wall = ∞, ω_wall = 0). A wall moves only in y: it receives the y
component of −F_i; the x component is taken by its guide.
"""

from __future__ import annotations

import numba
import numpy as np

from gnet.md.contact import normal_force


@numba.njit(cache=True)
def contact(law, overlap, nx, ny, vx, vy, w, k_ij, a_i, a_j, m_ij, mu, g_t, g_f, D):
    """One contact: returns (F_x, F_y) on i, the friction f along t̂, 𝓕 and stiffness.

    ``(vx, vy)`` = v_i − v_j, ``w`` = a_i ω_i + a_j ω_j (a_i ω_i for a wall).
    """
    fn, k = normal_force(law, overlap, k_ij, a_i, a_j, D)
    tx = -ny
    ty = nx
    s = vx * tx + vy * ty - w
    f = min(mu * fn, g_f * m_ij * abs(s))
    if s > 0.0:
        f = -f
    elif s == 0.0:
        f = 0.0
    fx = fn * nx - g_t * m_ij * vx + f * tx
    fy = fn * ny - g_t * m_ij * vy + f * ty
    return fx, fy, f, fn, k


@numba.njit(cache=True)
def compute_forces(pos, vel, omega, radius, wall_y, wall_v, box_x, pi, pj, law, k_dd, k_dw,
                   mu, g_t, g_a, g_f, D, wall_mass, force, torque, wall_force,
                   record, rec_i, rec_j, rec_fn, rec_ov, rec_k):
    """Fill ``force`` (N, 2), ``torque`` (N,) and ``wall_force`` (2,: y force of the
    contacts on the top and bottom walls) in place.

    Disc mass 1, I_i = ½ a_i². ``k_dd``, ``k_dw``: linear-law K_ij of disc–disc and
    disc–wall contacts. With ``record`` true, contact i, j (walls −2 top, −1 bottom),
    𝓕, |δr| and stiffness are written to the ``rec_*`` arrays (size >= len(pi) + 2N).
    Returns (number of contacts, largest overlap relative to the smaller radius, Σ𝓕).
    """
    n = pos.shape[0]
    force[:, :] = 0.0
    torque[:] = 0.0
    wall_force[:] = 0.0
    nc = 0
    worst = 0.0
    total = 0.0
    for p in range(pi.shape[0]):
        i = pi[p]
        j = pj[p]
        dx = pos[i, 0] - pos[j, 0]
        dx -= box_x * np.round(dx / box_x)
        dy = pos[i, 1] - pos[j, 1]
        r2 = dx * dx + dy * dy
        s = radius[i] + radius[j]
        if r2 >= s * s:
            continue
        r = np.sqrt(r2)
        ov = s - r
        nx = dx / r
        ny = dy / r
        ii = 0.5 * radius[i] ** 2
        ij = 0.5 * radius[j] ** 2
        iij = ii * ij / (ii + ij)
        fx, fy, f, fn, k = contact(law, ov, nx, ny, vel[i, 0] - vel[j, 0], vel[i, 1] - vel[j, 1],
                                   radius[i] * omega[i] + radius[j] * omega[j], k_dd,
                                   radius[i], radius[j], 0.5, mu, g_t, g_f, D)
        damp = g_a * iij * (omega[i] - omega[j])
        force[i, 0] += fx
        force[i, 1] += fy
        force[j, 0] -= fx
        force[j, 1] -= fy
        torque[i] += -radius[i] * f - damp
        torque[j] += -radius[j] * f + damp
        worst = max(worst, ov / min(radius[i], radius[j]))
        total += fn
        if record:
            rec_i[nc] = i
            rec_j[nc] = j
            rec_fn[nc] = fn
            rec_ov[nc] = ov
            rec_k[nc] = k
        nc += 1
    m_w = wall_mass / (1.0 + wall_mass)
    for i in range(n):
        a = radius[i]
        for side in range(2):
            if side == 0:
                ov = a - (pos[i, 1] - wall_y[0])
                ny = 1.0
            else:
                ov = a - (wall_y[1] - pos[i, 1])
                ny = -1.0
            if ov <= 0.0:
                continue
            fx, fy, f, fn, k = contact(law, ov, 0.0, ny, vel[i, 0], vel[i, 1] - wall_v[side],
                                       a * omega[i], k_dw, a, np.inf, m_w, mu, g_t, g_f, D)
            force[i, 0] += fx
            force[i, 1] += fy
            torque[i] += -a * f - g_a * 0.5 * a * a * omega[i]
            wall_force[side] -= fy
            worst = max(worst, ov / a)
            total += fn
            if record:
                rec_i[nc] = i
                rec_j[nc] = -2 if side == 0 else -1
                rec_fn[nc] = fn
                rec_ov[nc] = ov
                rec_k[nc] = k
            nc += 1
    return nc, worst, total


def forces_reference(pos, vel, omega, radius, wall_y, wall_v, box_x, *, law, k_dd, k_dw, mu,
                     g_t, g_a, g_f, D, wall_mass):
    """The same forces by brute force over all pairs, in numpy (tests only).

    Returns ``(force (N, 2), torque (N,), wall_force (2,))``.
    """
    pos, vel, omega, radius = (np.asarray(a, float) for a in (pos, vel, omega, radius))
    n = len(radius)
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    wall_force = np.zeros(2)
    i, j = np.triu_indices(n, k=1)
    d = pos[i] - pos[j]
    d[:, 0] -= box_x * np.round(d[:, 0] / box_x)
    r = np.hypot(d[:, 0], d[:, 1])
    ov = radius[i] + radius[j] - r
    keep = ov > 0
    i, j, d, r, ov = i[keep], j[keep], d[keep], r[keep], ov[keep]
    nhat = d / r[:, None]
    inertia = 0.5 * radius**2

    def law_force(ov, ai, aj, k):
        if law == "hertz":
            return ov**1.5 / (D * np.sqrt(1 / ai + 1 / aj))
        return k * ov

    def one(nhat, ov, vrel, w, ai, aj, k, m):
        fn = law_force(ov, ai, aj, k)
        t = np.column_stack([-nhat[:, 1], nhat[:, 0]])
        s = np.einsum("ij,ij->i", vrel, t) - w
        f = -np.sign(s) * np.minimum(mu * fn, g_f * m * np.abs(s))
        F = fn[:, None] * nhat - g_t * m * vrel + f[:, None] * t
        return F, f

    F, f = one(nhat, ov, vel[i] - vel[j], radius[i] * omega[i] + radius[j] * omega[j],
               radius[i], radius[j], k_dd, 0.5)
    iij = inertia[i] * inertia[j] / (inertia[i] + inertia[j])
    damp = g_a * iij * (omega[i] - omega[j])
    np.add.at(force, i, F)
    np.add.at(force, j, -F)
    np.add.at(torque, i, -radius[i] * f - damp)
    np.add.at(torque, j, -radius[j] * f + damp)
    m_w = wall_mass / (1 + wall_mass)
    for side, (ov, ny) in enumerate([(radius - (pos[:, 1] - wall_y[0]), 1.0),
                                     (radius - (wall_y[1] - pos[:, 1]), -1.0)]):
        k = np.flatnonzero(ov > 0)
        nhat = np.tile([0.0, ny], (len(k), 1))
        vrel = vel[k] - np.array([0.0, wall_v[side]])
        F, f = one(nhat, ov[k], vrel, radius[k] * omega[k], radius[k], np.inf, k_dw, m_w)
        np.add.at(force, k, F)
        np.add.at(torque, k, -radius[k] * f - g_a * inertia[k] * omega[k])
        wall_force[side] -= F[:, 1].sum()
    return force, torque, wall_force
