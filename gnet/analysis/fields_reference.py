"""Slow plain-numpy reference of :mod:`gnet.analysis.fields`, for the tests only.

Every item (particle or contact segment) is evaluated at every grid point and at its
every image in each periodic direction that a kernel reaches, vectorised over the grid,
with scipy's erf; the numba kernels of :mod:`gnet.analysis.fields` visit only the cells
within the cutoff.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.special import erf

from gnet.analysis.fields import Grid, Items, Kernel

__all__ = ["line_kernel", "point_kernel", "spread_reference"]


def point_kernel(kern: Kernel, r2: np.ndarray) -> np.ndarray:
    """φ at squared distances ``r2`` (any shape)."""
    c = kern.cutoff
    if kern.name == "gaussian":
        value = kern.point * np.exp(-r2 / (2 * kern.width ** 2))
    else:
        rho = np.sqrt(r2) / c
        value = kern.point * (1 + 3 * rho) * (1 - rho) ** 3
    return np.where(r2 <= c * c, value, 0.0)


def _lucy_primitive(u, t2):
    """∫ (1 − 6ρ² + 8ρ³ − 3ρ⁴) du, ρ² = u² + t2 (units of the cutoff), arcsinh part apart."""
    odd_powers = u * (1 - 6 * t2 - 3 * t2 ** 2) - u ** 3 * (2 + 2 * t2) - 0.6 * u ** 5
    return odd_powers + u * np.sqrt(u * u + t2) * (2 * u * u + 5 * t2)


def line_kernel(kern: Kernel, i_n, p_n, t2, length: float) -> np.ndarray:
    """ψ of a segment of ``length`` from offsets ``i_n`` (start) to ``p_n`` (end) along
    it, at squared transverse distances ``t2`` (arrays of one shape)."""
    c, w = kern.cutoff, kern.width
    inside = (i_n <= c) & (p_n >= -c) & (t2 <= c * c)
    if kern.name == "gaussian":
        s = np.sqrt(2) * w
        b, a = c + length, -c
        norm = (b * erf(b / s) + s / np.sqrt(np.pi) * np.exp(-(b / s) ** 2)
                - a * erf(a / s) - s / np.sqrt(np.pi) * np.exp(-(a / s) ** 2))
        value = kern.line * 0.5 / norm * (erf(p_n / s) - erf(i_n / s)) * np.exp(-t2 / (2 * w * w))
        return np.where(inside, value, 0.0)
    reach = np.sqrt(np.clip(c * c - t2, 0, None))
    lo, hi = np.maximum(i_n, -reach) / c, np.minimum(p_n, reach) / c
    t2n = t2 / c ** 2
    t = np.sqrt(t2n)
    with np.errstate(divide="ignore", invalid="ignore"):
        ash = np.where(t2n > 1e-24, np.arcsinh(hi / t) - np.arcsinh(lo / t), 0.0)
    value = _lucy_primitive(hi, t2n) - _lucy_primitive(lo, t2n) + 3 * t2n ** 2 * ash
    ok = inside & (hi > lo) & (t2 < c * c)
    return np.where(ok, kern.point * value * c / length, 0.0)


def spread_reference(items: Items, grid: Grid, kern: Kernel, *, segment: bool) -> np.ndarray:
    """What :func:`gnet.analysis.fields.spread` returns, ``(K, *grid.shape)``, the slow way."""
    mesh = np.stack(np.meshgrid(*grid.coords, indexing="ij"), axis=-1)
    reach = kern.cutoff + float(np.abs(items.end - items.start).max(initial=0.0))
    periods = [p * np.arange(-np.ceil(reach / p) - 1, np.ceil(reach / p) + 2)
               if np.isfinite(p) else (0.0,) for p in grid.period]
    out = np.zeros((items.weight.shape[1], *grid.shape))
    for e in range(items.start.shape[0]):
        for shift in itertools.product(*periods):
            a = items.start[e] + np.array(shift)
            b = items.end[e] + np.array(shift)
            pa, pb = a - mesh, b - mesh
            box = ((mesh > np.minimum(a, b) - kern.cutoff)
                   & (mesh <= np.maximum(a, b) + kern.cutoff)).all(axis=-1)
            if segment:
                length = float(np.linalg.norm(b - a))
                n = (b - a) / length
                p_n = pb @ n
                t2 = np.clip((pb * pb).sum(-1) - p_n ** 2, 0, None)
                val = line_kernel(kern, pa @ n, p_n, t2, length)
            else:
                val = point_kernel(kern, (pa * pa).sum(-1))
            out += items.weight[e].reshape(-1, *([1] * len(grid.shape))) * (val * box)[None]
    return out
