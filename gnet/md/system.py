"""The MD system of the paper (Sec. III.B "MD implementation"): parameters, state and
the initial configuration.

Reduced units throughout: lengths in the mean radius a_D, masses in the disc mass
m_D, stiffness in the disc spring constant K, hence time in √(m_D/K), forces in K a_D
and pressure Π = F_wall / L in K. y points down; the top wall is at small y.

Choices where the paper is silent (all parameters of :class:`MDParams`):

* **Wall mass** m_W = 1 m_D (the paper gives only λ_W/m_W = 1). A light wall
  approaches the packing fastest (terminal speed F_wall/λ_W = Π L/m_W) and its
  oscillation on the packing, ω ≈ √(K/2m_W), is close to critically damped.
* **Wall stiffness**: a wall is a disc of infinite radius made of the same material,
  K_W = K, so a disc–wall contact has K_iW = (1/K + 1/K_W)⁻¹ = K/2, like two discs.
* **Moment of inertia** of disc i: I_i = ½ m_D a_i² (the paper's I_D for a_i = a_D).
* **Damping** (momentum-conserving, see :mod:`gnet.md.forces`): the force on disc i of
  a contact is −(λ_trans/m_D) m_ij (v_i − v_j), m_ij the reduced mass, which for
  equal masses is exactly the paper's −λ_trans (v_i − v_cm); the torque is
  −(λ_ang/I_D) I_ij (ω_i − ω_j), I_ij the reduced moment of inertia (I_W = ∞).
* **Kinetic friction**: the paper's μ𝓕 against the contact-point velocity is
  discontinuous at zero slip, which makes an explicit integrator chatter around rest.
  gnet caps it by a viscous term, as LAMMPS' ``gran/hooke`` does:
  |f| = min(μ𝓕, γ_f m_ij |v_cp|), with γ_f = ``friction_rate`` (default 1 per unit
  time). Friction therefore vanishes at rest and equals the paper's μ𝓕 at any slip
  faster than μ𝓕 / (γ_f m_ij).
* **Time step** (:func:`gnet.md.integrate.time_step`): a fiftieth of the undamped
  contact half-period π√(m_ij/k) at the stiffest expected contact, and at most a
  quarter of the inverse of the fastest pair damping rate.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from gnet._validate import as_array, as_int, as_positive, as_rng
from gnet.md.contact import hertz_D, law_code

#: The paper's box size per √N: L = 2.273 a_D √N.
BOX_PER_ROOT_N = 2.273


@dataclasses.dataclass(frozen=True)
class MDParams:
    """Interaction and integration parameters (reduced units, see the module docstring).

    Parameters
    ----------
    law : {"linear", "hertz"}
        Normal force law.
    K : float
        Disc spring constant (1 in reduced units).
    K_wall : float or None
        Spring constant of a wall (None: equal to ``K``).
    mu : float
        Kinetic friction coefficient μ (>= 0), disc–disc and disc–wall.
    damping_trans, damping_ang : float
        λ_trans/m_D and λ_ang/I_D (>= 0; paper: 1 and 4.1).
    wall_mass, wall_damping : float
        m_W (> 0) and λ_W/m_W (>= 0; paper: 1).
    friction_rate : float
        γ_f (> 0), the viscous cap of the friction force (see module docstring).
    hertz_D : float or None
        D of the Hertz law (None: :func:`gnet.md.contact.hertz_D`).
    dt : float or None
        Time step (None: :func:`gnet.md.integrate.time_step` for the stage pressure).
    skin : float
        Verlet-list skin in a_D (> 0).
    blowup_overlap : float
        An overlap |δr| above this fraction of the smaller radius stops the run
        (0 < x < 1; default ½).
    """

    law: str = "linear"
    K: float = 1.0
    K_wall: float | None = None
    mu: float = 0.2
    damping_trans: float = 1.0
    damping_ang: float = 4.1
    wall_mass: float = 1.0
    wall_damping: float = 1.0
    friction_rate: float = 1.0
    hertz_D: float | None = None
    dt: float | None = None
    skin: float = 0.4
    blowup_overlap: float = 0.5

    def __post_init__(self):
        law_code(self.law)
        s = object.__setattr__
        s(self, "K", as_positive("K", self.K))
        s(self, "K_wall", self.K if self.K_wall is None else as_positive("K_wall", self.K_wall))
        for name in ("mu", "damping_trans", "damping_ang", "wall_damping"):
            v = getattr(self, name)
            if (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                    or v < 0):
                raise ValueError(f"{name}: expected a finite number >= 0, got {v!r}")
            s(self, name, float(v))
        for name in ("wall_mass", "friction_rate", "skin"):
            s(self, name, as_positive(name, getattr(self, name)))
        s(self, "hertz_D", hertz_D(self.K) if self.hertz_D is None
          else as_positive("hertz_D", self.hertz_D))
        if self.dt is not None:
            s(self, "dt", as_positive("dt", self.dt))
        b = as_positive("blowup_overlap", self.blowup_overlap)
        if b >= 1:
            raise ValueError(f"blowup_overlap: expected a fraction 0 < x < 1, got {b!r}")
        s(self, "blowup_overlap", b)

    @property
    def law_code(self) -> int:
        return law_code(self.law)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass(frozen=True, eq=False)
class State:
    """The dynamical state of N discs and two walls (arrays are copied, read-only).

    pos (N, 2), vel (N, 2), theta (N,), omega (N,), radius (N,) in reduced units;
    ``wall_y`` = (top, bottom) surface positions and ``wall_v`` their velocities (y
    down); ``box_x`` the periodic width; ``time`` and ``steps`` since the start. Disc
    mass is m_D = 1 and I_i = ½ a_i².
    """

    pos: np.ndarray
    vel: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    wall_y: np.ndarray
    wall_v: np.ndarray
    box_x: float
    time: float = 0.0
    steps: int = 0

    def __post_init__(self):
        s = object.__setattr__
        pos = as_array("pos", self.pos, shape=(None, 2))
        n = pos.shape[0]
        s(self, "pos", pos)
        s(self, "vel", as_array("vel", self.vel, shape=(n, 2)))
        s(self, "theta", as_array("theta", self.theta, shape=(n,)))
        s(self, "omega", as_array("omega", self.omega, shape=(n,)))
        s(self, "radius", as_array("radius", self.radius, shape=(n,), positive=True))
        s(self, "wall_y", as_array("wall_y", self.wall_y, shape=(2,)))
        s(self, "wall_v", as_array("wall_v", self.wall_v, shape=(2,)))
        s(self, "box_x", as_positive("box_x", self.box_x))
        if self.wall_y[0] >= self.wall_y[1]:
            raise ValueError(f"wall_y: the top wall (y={self.wall_y[0]}) must lie above "
                             f"(smaller y than) the bottom wall (y={self.wall_y[1]})")
        s(self, "time", float(self.time))
        s(self, "steps", as_int("steps", self.steps, minimum=0))

    @property
    def n(self) -> int:
        return int(self.pos.shape[0])

    def replace(self, **changes) -> "State":
        return dataclasses.replace(self, **changes)


def box_size(n: int) -> float:
    """L = 2.273 a_D √N, the paper's box width and initial height."""
    return BOX_PER_ROOT_N * math.sqrt(n)


def initial_state(n: int = 1024, *, seed=0, sigma_a: float = 0.1) -> State:
    """The paper's initial configuration of ``n`` discs at rest.

    Radii are gaussian with mean a_D = 1 and standard deviation ``sigma_a`` (drawn
    from ``seed`` in id order). Disc id = n_y √N + n_x sits at
    (L(n_x + 0.05)/√N, L(n_y + 0.5)/√N) for odd n_y and (L(n_x + 0.55)/√N, ...) for
    even n_y, n_x, n_y = 0..√N−1; walls at y = 0 (top) and y = L (bottom). With
    σ_a = 0.1 a few horizontal neighbours (and discs next to a wall) overlap slightly
    at the start (the paper says they do not); the dynamics resolves it.

    Raises ValueError if ``n`` is not a perfect square >= 4 or a radius is not > 0.
    """
    n = as_int("n", n, minimum=1)
    side = math.isqrt(n)
    if side * side != n or side < 2:
        raise ValueError(f"n: expected a perfect square >= 4 (the paper's √N × √N "
                         f"triangular array), got {n}; try {max(2, side) ** 2} or "
                         f"{(side + 1) ** 2}")
    if isinstance(sigma_a, bool) or not isinstance(sigma_a, (int, float)) or not (
            math.isfinite(sigma_a) and sigma_a >= 0):
        raise ValueError(f"sigma_a: expected a finite number >= 0, got {sigma_a!r}")
    rng = as_rng(seed)
    radius = 1.0 + sigma_a * rng.standard_normal(n)
    if np.any(radius <= 0):
        raise ValueError(f"sigma_a: {sigma_a} drew a radius <= 0; use a smaller sigma_a")
    L = box_size(n)
    nx, ny = np.meshgrid(np.arange(side), np.arange(side))
    nx, ny = nx.ravel(), ny.ravel()
    x = L * (nx + np.where(ny % 2 == 1, 0.05, 0.55)) / side
    y = L * (ny + 0.5) / side
    zeros = np.zeros(n)
    return State(pos=np.column_stack([x, y]), vel=np.zeros((n, 2)), theta=zeros,
                 omega=zeros, radius=radius, wall_y=np.array([0.0, L]),
                 wall_v=np.zeros(2), box_x=L)
