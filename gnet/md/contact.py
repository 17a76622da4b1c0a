"""Normal contact laws of the paper (Sec. III.B, Eqs. "linear_contact" and
"hertzian_contact") as pointwise kernels.

Each law is one ``@numba.njit`` function of a single contact, used by the pair loop,
by the wall loop (a wall is a disc of infinite radius: ``a_j = inf``) and by the
tests. Reduced units: lengths in a_D, forces in K a_D.

* linear: 𝓕 = K_ij |δr|, K_ij = (1/K_i + 1/K_j)⁻¹ (Eq. "linear_contact").
* hertz: 𝓕 = D⁻¹ (1/a_i + 1/a_j)^(-1/2) |δr|^(3/2) (Eq. "hertzian_contact").

The paper only says that D is "chosen to yield deformations of the same order of
magnitude as the linear contacts at Π₀". gnet fixes it exactly: two mean discs
(a_i = a_j = a_D, K_ij = K/2) carry the same force under both laws at the overlap
|δr*| = 2 a_D δR₀ with δR₀ = 6.25e-4, the paper's reference deformation, which gives
D = √2 |δr*|^(1/2) / K = 0.05 / K (:func:`hertz_D`). It also satisfies the paper's
estimate δR^HC ≈ (Π D / 2a_D)^(2/3) = Π/K at Π = δR₀ K.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from gnet._validate import as_positive

#: Law codes passed to the numba kernels.
LINEAR = 0
HERTZ = 1
LAWS = {"linear": LINEAR, "hertz": HERTZ}

#: The paper's reference relative deformation δR at Π₀.
DELTA_R0 = 6.25e-4


def law_code(law: str) -> int:
    """The kernel code of a law name (``"linear"`` or ``"hertz"``)."""
    if law not in LAWS:
        raise ValueError(f"law: expected one of {sorted(LAWS)}, got {law!r}")
    return LAWS[law]


def hertz_D(K: float = 1.0, delta_R0: float = DELTA_R0) -> float:
    """The Hertz constant D that matches the linear law for two mean discs at the
    overlap 2 a_D δR₀ (see the module docstring). Units a_D^(1/2) / K."""
    K = as_positive("K", K)
    delta_R0 = as_positive("delta_R0", delta_R0)
    return math.sqrt(2.0) * math.sqrt(2.0 * delta_R0) / K


@numba.njit(cache=True)
def linear(overlap, k_ij):
    """Linear law: force K_ij·|δr| and stiffness d𝓕/d|δr| = K_ij. ``overlap`` >= 0."""
    return k_ij * overlap, k_ij


@numba.njit(cache=True)
def hertz(overlap, a_i, a_j, D):
    """Hertz law: force D⁻¹ (1/a_i + 1/a_j)^(-1/2) |δr|^(3/2) and its stiffness
    (3/2) D⁻¹ (1/a_i + 1/a_j)^(-1/2) |δr|^(1/2). ``a_j = inf`` for a wall."""
    c = 1.0 / (D * math.sqrt(1.0 / a_i + 1.0 / a_j))
    s = math.sqrt(overlap)
    return c * overlap * s, 1.5 * c * s


@numba.njit(cache=True)
def normal_force(law, overlap, k_ij, a_i, a_j, D):
    """Force and stiffness of law code ``law`` (:data:`LINEAR` or :data:`HERTZ`)."""
    if law == HERTZ:
        return hertz(overlap, a_i, a_j, D)
    return linear(overlap, k_ij)


@numba.njit(cache=True)
def elastic_energy(law, overlap, k_ij, a_i, a_j, D):
    """Stored energy of one contact: ½ K_ij δ² (linear), (2/5) D⁻¹ (1/a_i+1/a_j)^(-1/2)
    δ^(5/2) (Hertz)."""
    if law == HERTZ:
        c = 1.0 / (D * math.sqrt(1.0 / a_i + 1.0 / a_j))
        return 0.4 * c * overlap * overlap * math.sqrt(overlap)
    return 0.5 * k_ij * overlap * overlap


def pair_stiffness(K_i, K_j):
    """K_ij = (1/K_i + 1/K_j)⁻¹, elementwise."""
    return 1.0 / (1.0 / np.asarray(K_i, float) + 1.0 / np.asarray(K_j, float))
