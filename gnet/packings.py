"""Reference packings built in closed form, for tests, benchmarks and examples: exact cases
of the packing statistics of :mod:`gnet.analysis.packing`."""

from __future__ import annotations

import numpy as np

from gnet._validate import as_int, as_positive
from gnet.network import ForceNetwork, packing_network

__all__ = ["triangular_packing"]


def triangular_packing(nx: int, ny: int, *, load: float = 1.0, radius: float = 1.0,
                       overlap: float = 1e-3, horizontal: float = 0.5) -> ForceNetwork:
    """A perfect triangular packing between two walls under a uniform vertical load:
    the exact reference case of the packing statistics.

    ``ny`` rows of ``nx`` equal discs (radius ``radius``), periodic in x with pitch
    d = 2·radius − ``overlap``, rows ``d·√3/2`` apart (even rows at x = c·d, odd rows at
    c·d + d/2; row 0 on top). Every disc carries the vertical load ``load``: the
    diagonal contacts carry load/√3 (vertical component load/2 each), the horizontal
    ones ``horizontal`` × load/√3, and each top-row (bottom-row) disc presses on the top
    (bottom) wall with ``load``. Every disc is in force balance, F = load everywhere, q =
    ½ everywhere, Z = 6 in the bulk and 5 on the boundary rows, no rattlers.
    """
    nx = as_int("nx", nx, minimum=3)
    ny = as_int("ny", ny, minimum=2)
    load = as_positive("load", load)
    radius = as_positive("radius", radius)
    d = 2 * radius - as_positive("overlap", overlap)
    if d <= 0:
        raise ValueError("overlap: must be smaller than the diameter")
    if not (np.isfinite(horizontal) and horizontal > 0):
        raise ValueError(f"horizontal: expected a number > 0, got {horizontal!r}")
    rows, cols = np.divmod(np.arange(nx * ny), nx)
    x = cols * d + 0.5 * d * (rows % 2)
    y = rows * d * np.sqrt(3) / 2
    idx = rows * nx + cols
    fd = load / np.sqrt(3)
    ii, jj, ff = [], [], []
    up = idx[rows < ny - 1]
    ur, uc = np.divmod(up, nx)
    odd = ur % 2
    for shift in (0, 1):  # down-left, down-right
        ii.append(up)
        jj.append((ur + 1) * nx + (uc - 1 + odd + shift) % nx)
        ff.append(np.full(up.size, fd))
    ii.append(idx)
    jj.append(rows * nx + (cols + 1) % nx)
    ff.append(np.full(idx.size, horizontal * fd))
    top_row, bottom_row = idx[rows == 0], idx[rows == ny - 1]
    ii += [top_row, bottom_row]
    jj += [np.full(nx, -2), np.full(nx, -1)]
    ff += [np.full(nx, load), np.full(nx, load)]
    gap = radius - overlap / 2
    return packing_network(
        np.column_stack([x, y]), np.full(nx * ny, radius), np.concatenate(ii),
        np.concatenate(jj), np.concatenate(ff), box_x=nx * d,
        wall_y=(float(y.min() - gap), float(y.max() + gap)),
        meta={"generator": "triangular_packing", "load": load},
    )
