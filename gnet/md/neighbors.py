"""Verlet pair list built with a cell list (numba), periodic in x, open in y.

A pair (i, j), i < j, is listed when the gap between the two discs is below the skin:
|r_i − r_j| < a_i + a_j + skin (x by minimum image). The list stays valid until some
disc has moved by more than skin/2 since it was built (:func:`max_displacement`), so
the force loop never misses a contact. Walls are not in the list: every disc is tested
against both walls at every step (O(N)).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def build_pairs(pos, radius, box_x, skin):
    """Pairs closer than ``a_i + a_j + skin``; returns ``(pi, pj)`` int64 arrays, pi < pj.

    Cells are at least 2·max(a) + skin wide, so only the 3×3 neighbouring cells are
    searched; with fewer than three cells across x, each cell is visited once.
    """
    n = pos.shape[0]
    amax = 0.0
    ymin = np.inf
    ymax = -np.inf
    for k in range(n):
        amax = max(amax, radius[k])
        ymin = min(ymin, pos[k, 1])
        ymax = max(ymax, pos[k, 1])
    cell = 2.0 * amax + skin
    ncx = max(1, int(box_x / cell))
    wx = box_x / ncx
    ncy = max(1, int((ymax - ymin) / cell) + 1)
    head = -np.ones(ncx * ncy, np.int64)
    nxt = -np.ones(n, np.int64)
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    for k in range(n):
        x = pos[k, 0] - box_x * np.floor(pos[k, 0] / box_x)
        c = min(int(x / wx), ncx - 1)
        r = min(int((pos[k, 1] - ymin) / cell), ncy - 1)
        cx[k] = c
        cy[k] = r
        nxt[k] = head[r * ncx + c]
        head[r * ncx + c] = k
    # distinct neighbouring columns (fewer than 3 when ncx < 3)
    cols = np.empty(3, np.int64)
    out_i = np.empty(8 * n + 16, np.int64)
    out_j = np.empty(8 * n + 16, np.int64)
    m = 0
    for i in range(n):
        ncol = 0
        for d in range(-1, 2):
            c = (cx[i] + d) % ncx
            dup = False
            for q in range(ncol):
                if cols[q] == c:
                    dup = True
            if not dup:
                cols[ncol] = c
                ncol += 1
        for dr in range(-1, 2):
            r = cy[i] + dr
            if r < 0 or r >= ncy:
                continue
            for q in range(ncol):
                j = head[r * ncx + cols[q]]
                while j >= 0:
                    if j > i:
                        dx = pos[j, 0] - pos[i, 0]
                        dx -= box_x * np.round(dx / box_x)
                        dy = pos[j, 1] - pos[i, 1]
                        cut = radius[i] + radius[j] + skin
                        if dx * dx + dy * dy < cut * cut:
                            if m == out_i.shape[0]:
                                out_i = np.concatenate((out_i, np.empty(m, np.int64)))
                                out_j = np.concatenate((out_j, np.empty(m, np.int64)))
                            out_i[m] = i
                            out_j[m] = j
                            m += 1
                    j = nxt[j]
    return out_i[:m].copy(), out_j[:m].copy()


@numba.njit(cache=True)
def max_displacement(pos, ref, box_x):
    """Largest distance any disc has moved from ``ref`` (x by minimum image)."""
    best = 0.0
    for k in range(pos.shape[0]):
        dx = pos[k, 0] - ref[k, 0]
        dx -= box_x * np.round(dx / box_x)
        dy = pos[k, 1] - ref[k, 1]
        best = max(best, dx * dx + dy * dy)
    return np.sqrt(best)


def pairs_reference(pos, radius, box_x, skin):
    """All pairs within ``a_i + a_j + skin`` by brute force (numpy; tests only)."""
    pos = np.asarray(pos, float)
    i, j = np.triu_indices(pos.shape[0], k=1)
    d = pos[j] - pos[i]
    d[:, 0] -= box_x * np.round(d[:, 0] / box_x)
    keep = np.hypot(d[:, 0], d[:, 1]) < radius[i] + radius[j] + skin
    return i[keep], j[keep]
