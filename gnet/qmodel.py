"""The q-model on the paper's diamond lattice (Sec. II.A, Eq. "division", Sec. IV.A.1).

Every node (i, j) of rows i = 0..Ly−2 passes a fraction q_{i,j} of the force F_{i,j} it
receives from above to its lower-left neighbour and 1 − q_{i,j} to its lower-right one:

    f^l_{i,j} = q_{i,j} F_{i,j},      f^r_{i,j} = (1 − q_{i,j}) F_{i,j},

and F_{i+1,·} is the sum of what arrives. The lattice, its numbering and its
neighbours are exactly those of :mod:`gnet.lattice` (rows top to bottom, node
``i*Lx + j``, even rows at x = j sending to columns j−1 and j, odd rows at x = j + ½
sending to j and j+1, periodic in x), so every analysis of a lattice applies unchanged.

The q-model is an elastic network with the same strain ΔY on every spring (the paper's
key observation, Eq. "q_Rvals"): with spring constants k^l = qF/ΔY, k^r = (1 − q)F/ΔY
and the displacements Y_{i,j} = (Ly − 1 − i)ΔY every node is in balance and every link
force is the q-model's. :func:`spring_constants` builds them, :func:`propagate` returns
the q-model as that (solved) spring network with ΔY = 1 after the F̄ = 1 normalization.

Units: forces in units of the mean node force (F̄ = 1, every row carries Lx);
displacements in units of ΔY.
"""

from __future__ import annotations

import numba
import numpy as np
import pandas as pd

from gnet._deprecated import renamed_keywords
from gnet._validate import as_array, as_int, as_positive, as_rng
from gnet.lattice import geometry
from gnet.network import ForceNetwork

#: Distributions of q that :func:`draw_q` knows.
Q_DISTRIBUTIONS = ("uniform", "gaussian")

#: Version of the lattices :func:`propagate` returns for a seed, part of the keys of the
#: saved q-model realizations (``gnet qmodel``, ``gnet paper``): bump it when they
#: change. 2: the exact truncated-gaussian sampler of :func:`draw_q` (other numbers for
#: q_width > 1/√(2π)).
VERSION = 2

#: Pre-truncation width of the gaussian q of the uncorrelated q-model (Fig.
#: "qm_no_correlation"): the σ of N(½, σ²) whose truncation to (0, 1) has standard
#: deviation 0.25, the paper's σ_q of that figure (and of uniform-k P̃(q), Sec. IV.A.2).
#: The paper means a q-model with the *same* P̃(q) width as the elastic networks, so the
#: realized width is matched, not the pre-truncation one (which gives 0.220).
GAUSSIAN_Q_WIDTH = 0.34447553


@renamed_keywords(q_dist="dist")
def draw_q(lx: int, ly: int, dist: str = "uniform", *, q_width: float = 0.25,
           seed=None) -> np.ndarray:
    """Draw q of shape (ly−1, lx), independently per node, from the distribution ``dist``
    (one of :data:`Q_DISTRIBUTIONS`; ``q_dist=`` is its deprecated name).

    ``uniform``: q uniform on the open interval (0, 1) (an exact 0 from the generator is
    redrawn, so no link carries zero force). ``gaussian``: normal with mean ½ and
    standard deviation ``q_width`` (the σ of the *untruncated* gaussian), truncated to
    (0, 1), as for the paper's figure on uncorrelated q ("qm_no_correlation",
    σ_q = 0.25, realized with :data:`GAUSSIAN_Q_WIDTH`); the realized standard deviation
    is smaller than ``q_width`` (0.220 for 0.25) and tends to that of the uniform
    distribution, 1/√12, as ``q_width`` → ∞.

    The truncated gaussian is sampled exactly by rejection from the better of two
    proposals, so that every value of ``q_width`` (finite, > 0) finishes quickly (the
    acceptance rate is at least 0.79): for ``q_width`` < 1/√(2π) ≈ 0.40 a normal
    N(½, q_width²), values outside (0, 1) redrawn; above it a uniform q on (0, 1)
    kept with probability exp(−(q − ½)²/(2 q_width²)).
    """
    lx = as_int("lx", lx, minimum=2)
    ly = as_int("ly", ly, minimum=2)
    if dist not in Q_DISTRIBUTIONS:
        raise ValueError(f"dist: unknown distribution {dist!r}; choose one of {Q_DISTRIBUTIONS}")
    q_width = as_positive("q_width", q_width)
    rng = as_rng(seed)
    shape = (ly - 1, lx)
    if dist == "uniform":
        q = rng.random(shape)
        bad = q <= 0
        while bad.any():
            q[bad] = rng.random(int(bad.sum()))
            bad = q <= 0
        return q
    normal_proposal = q_width * np.sqrt(2 * np.pi) < 1
    q = np.full(shape, np.nan)
    bad = np.ones(shape, dtype=bool)
    while bad.any():
        m = int(bad.sum())
        if normal_proposal:
            x = rng.normal(0.5, q_width, m)
            x[(x <= 0) | (x >= 1)] = np.nan
        else:
            x = rng.random(m)
            keep = rng.random(m) < np.exp(-0.5 * ((x - 0.5) / q_width) ** 2)
            x[~keep | (x <= 0)] = np.nan
        q[bad] = x
        bad = np.isnan(q)
    return q


@numba.njit(cache=True)
def _propagate_kernel(q, top, out):  # pragma: no cover - compiled; checked against the reference
    # gather form: each node of row i+1 sums what its two upper neighbours send it
    ly1, lx = q.shape
    for j in range(lx):
        out[0, j] = top[j]
    for i in range(ly1):
        cur = out[i]
        nxt = out[i + 1]
        qi = q[i]
        if i % 2 == 0:  # even row: node m receives q·F from m+1 and (1−q)·F from m
            for m in range(lx - 1):
                nxt[m] = qi[m + 1] * cur[m + 1] + (1.0 - qi[m]) * cur[m]
            nxt[lx - 1] = qi[0] * cur[0] + (1.0 - qi[lx - 1]) * cur[lx - 1]
        else:  # odd row: node m receives q·F from m and (1−q)·F from m−1
            nxt[0] = qi[0] * cur[0] + (1.0 - qi[lx - 1]) * cur[lx - 1]
            for m in range(1, lx):
                nxt[m] = qi[m] * cur[m] + (1.0 - qi[m - 1]) * cur[m - 1]
    return out


def propagate_forces(q: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Node forces F of shape (ly, lx) of the q-model with fractions ``q`` (ly−1, lx) and
    top-row forces ``top`` (lx,): the numba kernel, no normalization, no validation
    beyond dtype and layout (use :func:`propagate` for checked input)."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    top = np.ascontiguousarray(top, dtype=np.float64)
    out = np.empty((q.shape[0] + 1, q.shape[1]))
    return _propagate_kernel(q, top, out)


def propagate_forces_reference(q: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Plain-numpy reference of :func:`propagate_forces` (row by row with ``np.roll``),
    used by the tests only."""
    q = np.asarray(q, dtype=float)
    F = np.empty((q.shape[0] + 1, q.shape[1]))
    F[0] = top
    for i in range(q.shape[0]):
        left, right = q[i] * F[i], (1.0 - q[i]) * F[i]
        if i % 2 == 0:  # node j sends left to column j−1: column m receives from m+1
            F[i + 1] = np.roll(left, -1) + right
        else:  # node j sends right to column j+1: column m receives from m−1
            F[i + 1] = left + np.roll(right, 1)
    return F


def check_q(q, lx: int, ly: int, *, open_interval: bool = False) -> np.ndarray:
    """Validate fractions q of shape (ly−1, lx): finite, in [0, 1] (or (0, 1))."""
    q = as_array("q", q, shape=(ly - 1, lx))
    lo_bad = q <= 0 if open_interval else q < 0
    hi_bad = q >= 1 if open_interval else q > 1
    bad = lo_bad | hi_bad
    if bad.any():
        k = int(np.flatnonzero(bad.ravel())[0])
        rng_txt = "the open interval (0, 1)" if open_interval else "[0, 1]"
        raise ValueError(
            f"q: {int(bad.sum())} value(s) outside {rng_txt} (first {float(q.ravel()[k])!r} at row "
            f"{k // lx}, column {k % lx}); q is the fraction of a node's force sent down-left"
        )
    return q


def spring_constants(q, F, *, dY: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The paper's Eq. "q_Rvals": ``(k_left, k_right)`` = (qF/ΔY, (1 − q)F/ΔY).

    Parameters
    ----------
    q : (ly−1, lx) float
        Fractions sent down-left, strictly inside (0, 1) (a spring constant 0 would be a
        missing spring).
    F : (ly, lx) or (ly−1, lx) float
        Node forces (> 0); only rows 0..ly−2 are used (the bottom row has no springs).
    dY : float
        The strain ΔY on every spring (> 0).

    Returns
    -------
    k_left, k_right : (ly−1, lx) float
        Spring constants going down-left / down-right from node (i, j), in force units
        per unit displacement. With them the lattice solve (top row at (ly−1)ΔY, bottom
        at 0) has the strain ΔY on every link and the q-model's link forces.
    """
    Fa = np.asarray(F)
    if Fa.ndim != 2:
        raise ValueError(f"F: expected shape (ly, lx) or (ly-1, lx), got {Fa.shape}")
    lx = Fa.shape[1]
    q = np.asarray(q)
    if q.ndim != 2 or q.shape[1] != lx or Fa.shape[0] not in (q.shape[0], q.shape[0] + 1):
        raise ValueError(f"q, F: shapes {q.shape} and {Fa.shape} do not fit; expected q "
                         "(ly-1, lx) and F (ly, lx) or (ly-1, lx)")
    q = check_q(q, lx, q.shape[0] + 1, open_interval=True)
    F = as_array("F", Fa[: q.shape[0]], positive=True)
    dY = as_positive("dY", dY)
    return q * F / dY, (1.0 - q) * F / dY


@renamed_keywords(q_dist="dist")
def propagate(lx: int, ly: int, *, q=None, dist: str = "uniform", q_width: float = 0.25,
              top=None, seed=None) -> ForceNetwork:
    """The q-model on an lx × ly diamond lattice, as a solved :class:`ForceNetwork`.

    Parameters
    ----------
    lx, ly : int
        Columns (periodic width, ≥ 2) and rows (≥ 2).
    q : array (ly−1, lx), optional
        Fraction of each node's force sent down-left, in [0, 1]; [i, j] belongs to node
        (i, j). Drawn with :func:`draw_q` (``dist``, ``q_width``, ``seed``) if omitted.
    dist : {"uniform", "gaussian"}
        Distribution of q (:data:`Q_DISTRIBUTIONS`; ``q_dist=`` is its deprecated name).
    q_width : float
        σ of the gaussian before truncation (``dist="gaussian"`` only).
    top : array (lx,), optional
        Forces on the top-row nodes (≥ 0, not all 0); default all 1.
    seed : int, SeedSequence or Generator, optional

    Returns
    -------
    ForceNetwork
        The lattice of :func:`gnet.lattice.geometry` (same numbering, ``scalar=True``)
        with link forces f^l = qF, f^r = (1 − q)F normalized to F̄ = 1 (``top`` is
        rescaled to mean 1, every row carries lx), displacements Y_{i,j} = ly − 1 − i
        (ΔY = 1) and stiffness = the equivalent springs of :func:`spring_constants`, i.e.
        the spring network whose Laplacian solve is this q-model. A link that carries no
        force (q exactly 0 or 1, a zero top force) has no equivalent spring; it gets the
        smallest positive float as stiffness (a ForceNetwork needs k > 0), and
        ``meta["zero_links"]`` counts such links. ``meta`` also holds ``model="qmodel"``,
        ``q_dist`` (the ``dist`` q was drawn from, None when q was given) and ``top_mean``
        (the factor removed from ``top``).

    Examples
    --------
    >>> import gnet
    >>> net = propagate(4, 3, q=[[0.5] * 4, [0.25] * 4], top=[2, 2, 2, 2])
    >>> gnet.node_forces(net).F.tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    >>> net.force[:4].tolist(), net.force[-2:].tolist()
    ([0.5, 0.5, 0.5, 0.5], [0.25, 0.75])
    """
    net = geometry(lx, ly)
    lx, ly = net.meta["lx"], net.meta["ly"]
    if q is None:
        q = draw_q(lx, ly, dist, q_width=q_width, seed=seed)
    else:
        dist = None
    q = check_q(q, lx, ly)
    if top is None:
        top = np.ones(lx)
    top = as_array("top", top, shape=(lx,), nonnegative=True)
    top_mean = float(top.mean())
    if top_mean <= 0:
        raise ValueError("top: all top-row forces are 0; the q-model then carries no load")
    F = propagate_forces(q, top / top_mean)
    return as_network(q, F, net=net, meta={"q_dist": dist, "top_mean": top_mean})


def link_forces(q: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Link forces (E,) = 2·lx·(ly−1) in the lattice's edge order (left, right spring of
    node 0, of node 1, ...) of the q-model with fractions q (ly−1, lx) and node forces
    F (ly, lx): f^l = qF, f^r = (1 − q)F (of a solved network, as two (ly−1, lx) arrays:
    :func:`gnet.lattice.spring_forces`)."""
    return np.stack([q * F[:-1], (1.0 - q) * F[:-1]], axis=-1).ravel()


def as_network(q: np.ndarray, F: np.ndarray, *, net: ForceNetwork | None = None,
               meta: dict | None = None) -> ForceNetwork:
    """A solved lattice ForceNetwork from q (ly−1, lx) and q-model node forces F (ly, lx)
    (already propagated and normalized): link forces qF, (1 − q)F, displacements
    ly − 1 − i, stiffness the equivalent springs (see :func:`propagate`)."""
    ly, lx = F.shape
    if net is None:
        net = geometry(lx, ly)
    f = link_forces(q, F)
    zero = f <= 0
    k = np.where(zero, np.finfo(float).tiny, f)
    y = (ly - 1.0 - net.row).astype(float)
    m = dict(net.meta, model="qmodel", dY=1.0, zero_links=int(zero.sum()), **(meta or {}))
    return net.replace(stiffness=k, force=f, displacement=y, meta=m)


def record(ss, index: int = 0, *, lx: int, ly: int, dist: str, q_width: float = 0.25) -> dict:
    """One q-model lattice (:func:`propagate`, q drawn from ``ss``) as a
    :func:`gnet.analysis.tables.lattice_record`: the :func:`gnet.ensemble.run` task of
    ``gnet qmodel`` and ``gnet paper``."""
    from gnet.analysis.tables import lattice_record

    return lattice_record(propagate(lx, ly, dist=dist, q_width=q_width, seed=ss))


def density(F) -> np.ndarray:
    """P(F) = 4F e^{−2F} of the 2-D q-model with q uniform on (0, 1) at F̄ = 1 (paper
    Sec. IV.A.1, Coppersmith et al. 1996), zero for F < 0."""
    F = np.asarray(F, dtype=float)
    return np.where(F > 0, 4.0 * F * np.exp(-2.0 * F), 0.0)


def cdf(F) -> np.ndarray:
    """CDF 1 − (1 + 2F) e^{−2F} of :func:`density` (the lx → ∞ law of the q-model with q
    uniform on (0, 1) at F̄ = 1), zero for F < 0."""
    F = np.maximum(np.asarray(F, dtype=float), 0.0)
    return 1.0 - (1.0 + 2.0 * F) * np.exp(-2.0 * F)


def finite_cdf(F, lx: int) -> np.ndarray:
    """CDF of the node force of the stationary q-model (q uniform on (0, 1)) on a
    periodic lattice of finite width ``lx`` at F̄ = 1: F/lx ~ Beta(2, 2·lx − 2) exactly.

    Each row's total is lx; deep enough (depth ≫ lx²) the row is in its stationary
    state, whose one-node marginal is this Beta law. Its variance is
    :func:`finite_variance`; as lx → ∞ it tends to 4F e^{−2F} (:func:`density`).
    """
    from scipy import stats

    lx = as_int("lx", lx, minimum=2)
    return stats.beta(2, 2 * lx - 2, scale=lx).cdf(np.asarray(F, dtype=float))


def finite_variance(lx: int) -> float:
    """Var F = (lx − 1)/(2·lx + 1) of :func:`finite_cdf` (1/2 as lx → ∞)."""
    lx = as_int("lx", lx, minimum=2)
    return (lx - 1) / (2 * lx + 1)


def finite_correlation(lx: int) -> float:
    """C_0(j ≠ 0) = −1/(lx − 1) of the q-model on a width-lx row (paper, Appendix), for
    any distribution of q: the row total is fixed, so Σ_j C_0(j) = 0, and the closed
    second-moment recursion makes the covariance of two distinct nodes of a row the same
    for every lag."""
    lx = as_int("lx", lx, minimum=2)
    return -1.0 / (lx - 1)


def compare_density(hist_F) -> pd.DataFrame:
    """Compare a P(F) histogram (``gnet.analysis.histograms.histogram`` rows, any groups)
    with 4F e^{−2F}.

    Returns a copy of ``hist_F`` with ``P_qmodel`` (the exact bin average of 4F e^{−2F},
    ∫ over the bin / width) and ``z`` = (P − P_qmodel)/P_err (NaN where P_err = 0);
    ``attrs["chi2"]`` holds, per group, Σ z² over bins with P_err > 0, the number of such
    bins and the largest |P − P_qmodel|. P_err is the scatter over realizations, which
    accounts for the correlations between nodes of one realization.
    """
    need = {"group", "bin_left", "bin_right", "P", "P_err"}
    if not isinstance(hist_F, pd.DataFrame) or not need <= set(hist_F.columns):
        raise ValueError(f"hist_F: expected a histogram DataFrame with columns {sorted(need)}")
    out = hist_F.copy()
    width = out["bin_right"] - out["bin_left"]
    out["P_qmodel"] = (cdf(out["bin_right"]) - cdf(out["bin_left"])) / width
    with np.errstate(invalid="ignore", divide="ignore"):
        out["z"] = np.where(out["P_err"] > 0, (out["P"] - out["P_qmodel"]) / out["P_err"], np.nan)
    chi2 = {}
    for g, d in out.groupby("group", sort=False):
        z = d["z"].dropna()
        chi2[g] = {"chi2": float((z**2).sum()), "bins": int(z.size),
                   "max_abs_diff": float((d["P"] - d["P_qmodel"]).abs().max())}
    out.attrs["chi2"] = chi2
    return out
