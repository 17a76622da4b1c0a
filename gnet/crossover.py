"""The iterated crossover from elastic networks to the q-model (paper Sec. II.A, IV.A.3-4).

The paper's iteration (Eq. "q_Rvals_iterative"): the target fractions q_{i,j} are fixed
at the outset; network n has the spring constants

    k^l_{i,j}(n) = F_{i,j}(n−1) q_{i,j} / ΔY,     k^r_{i,j}(n) = F_{i,j}(n−1) (1 − q_{i,j}) / ΔY,

with F(n−1) the node forces of the previous network, and the iteration starts from
F ≡ 1, so that the first network is the elastic network with k^l = q/ΔY,
k^r = (1 − q)/ΔY (uniform q gives the "uniform k" elastic network). Every network is
solved like any lattice (:func:`gnet.lattice.solve_lattice`: top row at (Ly−1)ΔY,
bottom row at 0, normalized to F̄ = 1; ΔY cancels out of the iteration) with one
:class:`gnet.laplacian.LaplacianSolver`, whose sparsity analysis (and CHOLMOD's
symbolic factorization) is done once and reused by all networks; the solver eliminates
the odd rows exactly before factoring (:func:`gnet.lattice.eliminate_for`), which changes the
displacements only at round-off (~1e-13 relative). The q-model (Y_{i,j}
= (Ly − 1 − i)ΔY, every strain equal) is a fixed point of the map F(n−1) → F(n).

Choices the paper leaves open (both readings are options)
---------------------------------------------------------
* **Iteration numbering** (``elastic_n``). Sec. IV.A.4 calls the elastic network "the
  zeroth iteration", so by default it is n = 0 and network n has seen n updates of the
  spring constants (``elastic_n=0``; ``n_iter=100`` solves 101 networks, n = 0..100).
  Eq. "q_Rvals_iterative" read literally ("started with F(0) = 1", k(n) from F(n−1))
  makes the elastic network n = 1; ``elastic_n=1`` labels it so (``n_iter=100`` then
  solves 100 networks, n = 1..100). The label matters for the fit δS_N ∝ n^α.
* **The top row's F** (``top``). A top-row node receives nothing from above; gnet's
  :func:`gnet.node_forces` gives it the force it sends down. ``top="sent"`` (default)
  feeds that force into the next network like every other F(n−1), so the top-row
  springs are rescaled too and the load entering the top row is free to evolve; the
  fixed point is the q-model driven by the final top-row forces. ``top="unit"`` keeps the
  top row's F at its starting value 1 in every network (only rows 1..Ly−2 are updated);
  the fixed point is then the q-model with a uniform top load.

* **Nodes with a tensile net force** (``tensile``). The paper reports none in its
  elastic networks; gnet finds them, rarely (one node with F = −0.003 in 50 realizations
  of 16 × 500 with q uniform, i.e. uniform k), and F(n−1) ≤ 0 would make the next
  spring constants ≤ 0. ``tensile="floor"`` (default) raises such F(n−1) to
  :data:`F_FLOOR` (10⁻⁶ F̄) before building network n and counts them
  (``Iteration.clipped``); ``tensile="raise"`` stops with a ValueError instead.

What is compared with the q-model: the link forces of network n against those of the
q-model with the same target q and the same top-row forces as network n (the forces its
top row sends down), both at F̄ = 1: ``df_max`` = max |Δf|, ``df_rms`` = rms Δf over all
2·Lx·(Ly−1) links.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator

import numba
import numpy as np
import pandas as pd

from gnet import laplacian, lattice, qmodel
from gnet._validate import as_int
from gnet.analysis.forces import lattice_F_q
from gnet.analysis.summary import strain_deviation
from gnet.laplacian.backends import auto_method
from gnet.network import ForceNetwork

#: Readings of how the top row's F enters the next network (see the module docstring).
TOP_READINGS = ("sent", "unit")
#: Policies for a node force F(n−1) <= 0 (see the module docstring).
TENSILE_POLICIES = ("floor", "raise")
#: The floor of F(n−1) under ``tensile="floor"``, in units of F̄.
F_FLOOR = 1e-6


@dataclasses.dataclass(frozen=True, eq=False)
class Iteration:
    """One solved network of the iteration.

    Attributes
    ----------
    n : int
        Iteration label (0 = the elastic network unless ``elastic_n=1``).
    net : ForceNetwork
        The solved lattice network (F̄ = 1, ``meta["dY"]`` the strain ΔY giving it).
    F : (ly, lx) float
        Node forces (top row: the force it sends down).
    q : (ly−1, lx) float
        Realized fractions f^l / (f^l + f^r) (not the target q).
    dS_N : float
        Strain deviation δS_N (paper Eq. "deviation").
    df_max, df_rms : float
        Largest and rms difference of the link forces from the q-model's with the same
        target q and the same top-row forces.
    clipped : int
        Nodes whose F(n−1) <= 0 was raised to :data:`F_FLOOR` to build this network.
    """

    n: int
    net: ForceNetwork
    F: np.ndarray
    q: np.ndarray
    dS_N: float
    df_max: float
    df_rms: float
    clipped: int = 0


def iterate(lx: int, ly: int, *, n_iter: int = 100, q=None, seed=None, record=None,
            top: str = "sent", elastic_n: int = 0, tensile: str = "floor",
            method: str = "auto") -> Iterator[Iteration]:
    """Run the paper's iteration from the elastic network towards the q-model.

    Parameters
    ----------
    lx, ly : int
        Lattice columns (periodic, ≥ 2) and rows (≥ 3: the iteration needs free nodes).
    n_iter : int
        The last iteration label (≥ ``elastic_n``); networks ``elastic_n..n_iter`` are
        solved.
    q : array (ly−1, lx), optional
        Target fractions, strictly inside (0, 1). Default: uniform on (0, 1), drawn as
        ``gnet.qmodel.draw_q(lx, ly, "uniform", seed=seed)``.
    seed : int, SeedSequence or Generator, optional
    record : iterable of int, optional
        Labels to yield (default: all). Networks in between are solved but not yielded.
    top : {"sent", "unit"}
        How the top row's F enters the next network (module docstring).
    elastic_n : {0, 1}
        Label of the elastic network (module docstring).
    tensile : {"floor", "raise"}
        What to do with a node force F(n−1) <= 0 (module docstring).
    method : str
        Linear solver backend of :class:`gnet.laplacian.LaplacianSolver`.

    Yields
    ------
    Iteration
        For every recorded label, in increasing order.

    Examples
    --------
    >>> from gnet import crossover
    >>> its = list(crossover.iterate(8, 20, n_iter=30, seed=1, record=[0, 30]))
    >>> its[1].dS_N < its[0].dS_N / 10
    True
    """
    lx = as_int("lx", lx, minimum=2)
    ly = as_int("ly", ly, minimum=3)
    if elastic_n not in (0, 1):
        raise ValueError(f"elastic_n: the elastic network's label must be 0 or 1, "
                         f"got {elastic_n!r}")
    n_iter = as_int("n_iter", n_iter)
    if n_iter < elastic_n:
        raise ValueError(f"n_iter: expected an integer >= {elastic_n} (the elastic network's "
                         f"label), got {n_iter}")
    if top not in TOP_READINGS:
        raise ValueError(f"top: unknown reading {top!r}; choose one of {TOP_READINGS}")
    if tensile not in TENSILE_POLICIES:
        raise ValueError(f"tensile: unknown policy {tensile!r}; choose one of {TENSILE_POLICIES}")
    if q is None:
        q = qmodel.draw_q(lx, ly, "uniform", seed=seed)
    q = qmodel.check_q(q, lx, ly, open_interval=True)
    labels = range(elastic_n, n_iter + 1)
    wanted = _record_set(record, labels)
    net = lattice.geometry(lx, ly)
    solver = laplacian.LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(lx, ly),
                                       method=method, pos=net.pos,  # as laplacian.solve does
                                       eliminate=lattice.eliminate_for(
                                           method, net.n_nodes, reused=True))
    return _run(net, solver, q, labels, wanted, top, tensile)


def _record_set(record, labels: range) -> range | set[int]:
    if record is None:
        return labels  # a range: membership in O(1), whatever n_iter
    if isinstance(record, (str, bytes)) or not isinstance(record, Iterable):
        raise ValueError(f"record: expected an iterable of iteration labels, got {record!r}")
    wanted = {as_int("record", r) for r in record}
    outside = sorted(r for r in wanted if r not in labels)
    if outside:
        raise ValueError(f"record: label(s) {outside} outside the iterations "
                         f"{labels.start}..{labels.stop - 1}")
    return wanted


def _run(net, solver, q, labels, wanted, top, tensile) -> Iterator[Iteration]:
    ly, lx = q.shape[0] + 1, q.shape[1]
    values = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])  # ΔY = 1 first
    fixed = np.zeros(net.n_nodes, bool)
    fixed[solver.fixed_nodes] = True
    fixed.flags.writeable = False
    F_prev = np.ones((ly, lx))
    clipped = 0
    last = wanted[-1] if isinstance(wanted, range) else max(wanted)  # max() walks a range
    for n in labels:
        if n > last:
            return
        k = _spring_constants(q, F_prev)
        force, y, meta = _solve(net, solver, k, values, n)
        F, q_real, _ = lattice_F_q(net.i, net.j, force, net.n_nodes, lx)
        F = F.reshape(ly, lx)
        if n in wanted:  # the network is built only for the labels yielded
            for a in (k, force, y):
                a.flags.writeable = False
            solved = net.replace(stiffness=k, force=force, displacement=y, fixed=fixed,
                                 meta=meta)
            yield _compare(n, solved, F, q_real.reshape(ly, lx)[:-1], q, clipped)
        F_prev = F.copy()
        if top == "unit":
            F_prev[0] = 1.0
        bad = F_prev[:-1] <= 0
        clipped = int(bad.sum())
        if clipped and tensile == "raise":
            r, c = np.argwhere(bad)[0]
            raise ValueError(f"iteration {n}: node (row {r}, column {c}) carries a net tensile "
                             f"force F = {F_prev[r, c]:.3g}, so the next spring constants would "
                             "be <= 0; pass tensile='floor' to raise it to F_FLOOR")
        F_prev[:-1][bad] = F_FLOOR


@numba.njit(cache=True)
def _spring_constants(q, F) -> np.ndarray:
    """The lattice's spring constants (E,) in edge order for targets q (ly−1, lx) and
    forces F (ly, lx), F > 0: k^l = qF, k^r = (1 − q)F (ΔY = 1), the values of
    :func:`gnet.qmodel.spring_constants` bit for bit, without its validation (``q`` was
    checked once by :func:`iterate`, F is floored by the loop), in one pass."""
    rows, lx = q.shape
    k = np.empty(2 * q.size)
    for r in range(rows):
        for c in range(lx):
            t = r * lx + c
            k[2 * t] = q[r, c] * F[r, c]
            k[2 * t + 1] = (1.0 - q[r, c]) * F[r, c]
    return k


def _solve(net, solver, k, values, n) -> tuple[np.ndarray, np.ndarray, dict]:
    """:func:`gnet.lattice.solve_lattice` of network n with ``solver``, bit for bit, on
    arrays: the same scaling, solve and F̄ = 1 normalization without the network
    copies and the re-validation of arrays the loop made itself. Returns the edge forces
    (E,) and displacements (N,) at F̄ = 1 and the network's ``meta``."""
    lx = net.meta["lx"]
    shift = laplacian.scale_exponent(k.max())
    ks = np.ldexp(k, -shift)
    if not np.all(ks > 0):  # the checks of solver.solve, which resolve_forces skips
        raise ValueError(f"network {n}: its spring constants span too many decades (from "
                         f"{float(k.min())!r} to {float(k.max())!r}): their ratio underflows "
                         "double precision; bring the target q further from 0 and 1")
    y, force = solver.resolve_forces(ks, values)  # no floating node on a lattice
    force, y, dY = lattice.unit_load(force, y, lx, shift, f"network {n}")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"network {n}: its displacements at F̄ = 1 exceed the float range "
                         "(spring constants too small)")
    meta = dict(net.meta, n=n, solver=solver.method, residual=solver.residual, dY=dY)
    return force, y, meta


def _compare(n, solved, F, q_real, q, clipped=0) -> Iteration:
    ref = qmodel.propagate_forces(q, F[0])
    d = solved.force - qmodel.link_forces(q, ref)
    return Iteration(n=n, net=solved, F=F, q=q_real, dS_N=strain_deviation(solved),
                     df_max=float(np.abs(d).max()), df_rms=float(np.sqrt(np.mean(d**2))),
                     clipped=clipped)


# ---------------------------------------------------------------------- ensembles
#: Iterations whose full F and q fields are kept for histograms and profiles (paper Fig.
#: "iter_pFq_16c" shows n = 0, 1, 10, 20, 100).
DEFAULT_HIST_N = (0, 1, 10, 20, 100)
#: Nearest-neighbour correlation values of the paper's Fig. "iter_cFq_16c": (name, k, j).
CORRELATION_VALUES = (("C0_1", 0, 1), ("C2_0", 2, 0))


def realization(ss, index: int = 0, *, lx: int, ly: int, n_iter: int = 100, top: str = "sent",
                elastic_n: int = 0, tensile: str = "floor", hist_n=DEFAULT_HIST_N,
                groups=None, method: str = "auto", progress: bool = False) -> dict:
    """One realization of the iteration, reduced to what the ensemble tables need.

    A top-level function of ``(seed_sequence, index)`` and keywords (wrap it with
    :func:`functools.partial` for :func:`gnet.ensemble.run`). The target q are drawn
    uniform on (0, 1) from ``ss``.

    Returns
    -------
    dict
        ``"scalars"``: DataFrame, one row per iteration label n, with ``n``, ``dS_N``,
        ``df_max``, ``df_rms``, ``q_dev_max`` (max |realized q − target q|), ``clipped``
        (see :func:`iterate`) and, for
        every layer group g of :func:`gnet.analysis.histograms.layer_groups` (``groups``)
        plus ``"all"``, the columns ``C0_1``, ``C2_0``, ``Cq0_1``, ``Cq2_0`` of this
        realization (C_k(j) of the paper's Eq. "correlation", via
        :func:`gnet.analysis.correlations.correlation_at`) with a ``group`` column (long
        format); ``"fields"``: {n: {"F": (ly, lx), "q": (ly, lx)}} for n in ``hist_n``
        (labels outside the run are ignored).
    """
    from gnet.analysis.correlations import correlation_at, fluctuations
    from gnet.analysis.histograms import layer_groups

    rows = {"all": (0, ly), **layer_groups(ly, groups)}
    lags = [(k, j) for _, k, j in CORRELATION_VALUES]
    q = qmodel.draw_q(lx, ly, "uniform", seed=ss)
    keep = {int(n) for n in hist_n}
    records, fields = [], {}
    its = iterate(lx, ly, n_iter=n_iter, q=q, top=top, elastic_n=elastic_n, tensile=tensile,
                  method=method)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_iter - elastic_n + 1, desc=f"realization {index}", unit="it",
                   leave=False)
    for it in its:
        F = it.F
        qf = np.vstack([it.q, np.full((1, lx), np.nan)])
        dF, dq = fluctuations(F[None]), fluctuations(qf[None])
        for name, (a, b) in rows.items():
            row = {"n": it.n, "group": name, "dS_N": it.dS_N, "df_max": it.df_max,
                   "df_rms": it.df_rms, "q_dev_max": float(np.abs(it.q - q).max()),
                   "clipped": it.clipped}
            for prefix, d in (("C", dF), ("Cq", dq)):
                c = correlation_at(d[:, a:b], lags)
                for (label, _, _), value in zip(CORRELATION_VALUES, c):
                    row[prefix + label[1:]] = float(value)
            records.append(row)
        if it.n in keep:
            fields[it.n] = {"F": F.copy(), "q": qf}
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return {"scalars": pd.DataFrame(records), "fields": fields}


#: Peak bytes per row of a realization's scalar table while :func:`realization` builds it
#: (a dict of Python floats per iteration and layer group, then a DataFrame), measured with
#: tracemalloc over 8004 rows: 2.9 KB.
SCALAR_ROW_BYTES = 3000
#: Bytes per row of the finished scalar table that the ensemble keeps (measured: 92).
SCALAR_ROW_BYTES_KEPT = 100


def cost(lx: int, ly: int, n_iter: int, *, elastic_n: int = 0, groups=None,
         hist_n=DEFAULT_HIST_N) -> dict:
    """What one :func:`realization` costs, from a size model, before running it.

    Returns a dict: ``networks`` (solves, n_iter − elastic_n + 1), ``peak_bytes`` (the
    lattice solve, :func:`gnet.lattice.memory_estimate`, plus the scalar rows being
    built, :data:`SCALAR_ROW_BYTES` per iteration and layer group, plus the kept F and q
    fields) and ``kept_bytes`` (what the ensemble holds of it afterwards). Time is not
    modelled here (it depends on the machine): :func:`time_per_network` measures it.
    """
    from gnet.analysis.histograms import layer_groups

    networks = as_int("n_iter", n_iter) - elastic_n + 1
    rows = networks * (len(layer_groups(ly, groups)) + 1)
    fields = sum(1 for n in hist_n if elastic_n <= n <= n_iter) * 2 * lx * ly * 8
    return {"networks": networks,
            "peak_bytes": lattice.memory_estimate(lx, ly) + rows * SCALAR_ROW_BYTES + fields,
            "kept_bytes": rows * SCALAR_ROW_BYTES_KEPT + fields}


def time_per_network(lx: int, ly: int, *, method: str = "auto", top: str = "sent",
                     elastic_n: int = 0) -> float:
    """Seconds per network of :func:`realization` on this machine, from a short timing
    with fixed target q (seed 0): a one-network realization warms up (imports, compiled
    kernels), then a three-network one is timed and divided by three (its set-up, one
    symbolic analysis, makes this a slight overestimate)."""
    import time

    def timed(networks):
        t0 = time.perf_counter()
        realization(np.random.SeedSequence(0), lx=lx, ly=ly, n_iter=elastic_n + networks - 1,
                    top=top, elastic_n=elastic_n, hist_n=(), method=method)
        return time.perf_counter() - t0

    timed(1)
    return timed(3) / 3


#: The paper's stated error of its exponent, α = −1.68 ± 0.02 (Sec. IV.A.4): row IV.32 and
#: Fig. iter_dS combine it with the per-realization error (:func:`exponent_sigma`).
PAPER_ALPHA_ERROR = 0.02


def exponent_sigma(per_realization_se: float) -> float:
    """The σ of an exponent of δS_N ∝ n^α as row IV.32 quotes it: the standard error of
    the per-realization exponents (successive iterations of one realization are
    correlated, so a fit's own error understates it) combined in quadrature with the
    paper's ± :data:`PAPER_ALPHA_ERROR`."""
    return float(np.hypot(per_realization_se, PAPER_ALPHA_ERROR))


#: Default fit ranges [n_min, n_max] of δS_N ∝ n^α (None = the last label).
DEFAULT_FIT_RANGES = ((1, None), (10, None))


def ensemble_tables(results, *, fit_ranges=DEFAULT_FIT_RANGES,
                    band: int = 20) -> dict[str, pd.DataFrame]:
    """The tables of ``gnet crossover`` from :func:`realization` results.

    Parameters
    ----------
    results : sequence of dict
        :func:`realization` outputs, one per realization (all of one size and run).
    fit_ranges : sequence of (n_min, n_max)
        Ranges of the fits δS_N ∝ n^α (``n_max=None``: the last label).
    band : int
        Rows per band of the ``profile`` table.

    Returns
    -------
    dict of DataFrame
        ``crossover``: one row per iteration n: ``n``, ``dS_N``, ``dS_N_err`` (mean and
        standard error over realizations), ``df_max`` (largest over realizations),
        ``df_rms`` (rms over all links of all realizations), ``q_dev_max`` (largest),
        ``clipped`` (nodes floored to build network n, summed over realizations);
        ``correlation_values``: the nearest-neighbour values C_0(1), C_2(0) (``quantity``
        F) and C̃_0(1), C̃_2(0) (``quantity`` q) of :data:`CORRELATION_VALUES`, one row
        per (``n``, ``quantity``, ``group``, ``k``, ``j``) for every layer group of the
        run and ``"all"``, with ``C`` and ``C_err`` (mean and standard error over
        realizations; NaN where the group has too few rows for the separation);
        ``histogram_F``, ``histogram_q``: :func:`gnet.analysis.histograms.lattice_histogram`
        per kept iteration (shared bins), with an ``n`` column; ``profile``: C_0(1) and
        C̃_0(1) per band of ``band`` rows per kept iteration, with ``expected`` =
        −1/(Lx − 1), the q-model's finite-size value for F (Appendix);
        ``fits``: :func:`gnet.analysis.fits.fit_power_law` of the mean δS_N(n) per fit
        range (``n_min``, ``n_max`` columns), weighted by ``dS_N_err`` and (R > 1)
        unweighted, and (R > 1) a row ``b`` whose value and error are the mean and standard
        error of the exponents fitted to each realization separately: successive iterations of one
        realization are strongly correlated, so the weighted fit's own error (which
        treats the points as independent) understates the uncertainty.
    """
    from gnet.analysis.correlations import lattice_correlation
    from gnet.analysis.fits import fit_power_law
    from gnet.analysis.histograms import lattice_bins, lattice_histogram

    if not results:
        raise ValueError("results: no realization to tabulate")
    R = len(results)
    scal = pd.concat([r["scalars"].assign(realization=i) for i, r in enumerate(results)],
                     ignore_index=True)
    main, values = _aggregate(scal, R)
    # the scalars of an iteration are the same in every layer group's row: take "all"
    scal = scal[scal["group"] == "all"]

    kept = sorted(set.intersection(*(set(r["fields"]) for r in results)))
    hists = {"F": [], "q": []}
    profile = []
    if kept:
        ly, lx = results[0]["fields"][kept[0]]["F"].shape
        bands = {f"rows {a}-{min(a + band, ly)}": (a, min(a + band, ly))
                 for a in range(0, ly, band) if min(a + band, ly) - a >= 1}
        for quantity in ("F", "q"):
            pooled = np.concatenate([r["fields"][n][quantity].ravel()
                                     for r in results for n in kept])
            bins = lattice_bins(pooled, quantity)
            for n in kept:
                recs = [r["fields"][n] for r in results]
                h = lattice_histogram(recs, quantity, bins=bins)
                h.insert(0, "n", n)
                hists[quantity].append(h)
        for n in kept:
            recs = [r["fields"][n] for r in results]
            for quantity in ("F", "q"):
                c = lattice_correlation(recs, quantity, k_max=0, groups=bands)
                c = c[c["j"] == 1]
                for _, row in c.iterrows():
                    a, b = bands[row["group"]]
                    profile.append({"n": n, "quantity": quantity, "row_start": a,
                                    "row_stop": b, "C": row["C"],
                                    "C_err": row["C_err"]})
    prof = pd.DataFrame(profile)
    if not prof.empty:
        prof = prof[["n", "quantity", "row_start", "row_stop", "C", "C_err"]]
        prof["expected"] = np.where(prof["quantity"] == "F", -1.0 / (lx - 1), 0.0)
    fits = []
    n_last = int(main["n"].max())
    for lo, hi in fit_ranges:
        hi = n_last if hi is None else int(hi)
        sel = main[(main["n"] >= lo) & (main["n"] <= hi) & (main["n"] > 0)]
        if len(sel) < 3:
            fits.append(_label_fit(pd.DataFrame({
                "model": ["power_law"], "group": ["all"], "parameter": ["failed"],
                "value": [np.nan], "error": [np.nan], "space": ["linear"], "xmin": [np.nan],
                "xmax": [np.nan], "n_points": [len(sel)], "chi2_dof": [np.nan],
                "method": [f"failed: {len(sel)} iteration(s) n > 0 in {lo}..{hi}, need 3"]}),
                lo, hi))
            continue
        yerr = sel["dS_N_err"].to_numpy() if R > 1 else None
        f = fit_power_law(sel["n"].to_numpy(float), sel["dS_N"].to_numpy(), yerr)
        fits.append(_label_fit(f, lo, hi))
        if R > 1:  # the plain fit of the mean, without weights
            fits.append(_label_fit(fit_power_law(sel["n"].to_numpy(float),
                                                 sel["dS_N"].to_numpy()), lo, hi))
        if R > 1:  # the points of one realization are correlated: spread of per-run fits
            per = scal[(scal["n"] >= lo) & (scal["n"] <= hi) & (scal["n"] > 0)]
            b = [_exponent(d["n"].to_numpy(float), d["dS_N"].to_numpy())
                 for _, d in per.groupby("realization")]
            fits.append(_label_fit(pd.DataFrame({
                "model": ["power_law"], "group": ["all"], "parameter": ["b"],
                "value": [np.mean(b)], "error": [np.std(b, ddof=1) / np.sqrt(len(b))],
                "method": [f"mean and standard error of {len(b)} per-realization "
                           "unweighted fits of ln dS_N on ln n"]}), lo, hi))
    out = {
        "crossover": main, "correlation_values": values,
        "histogram_F": pd.concat(hists["F"], ignore_index=True) if hists["F"] else pd.DataFrame(),
        "histogram_q": pd.concat(hists["q"], ignore_index=True) if hists["q"] else pd.DataFrame(),
        "profile": prof, "fits": pd.concat(fits, ignore_index=True),
    }
    for df in out.values():
        df.attrs["realizations"] = R
    return out


#: Columns of a realization's scalar table holding a correlation value, by prefix: the
#: quantity ("C": F, "Cq": q) and :data:`CORRELATION_VALUES` (label ``C<k>_<j>``).
_VALUE_COLUMNS = {pre + label[1:]: (quantity, k, j) for pre, quantity in (("C", "F"), ("Cq", "q"))
                  for label, k, j in CORRELATION_VALUES}


def _aggregate(scal: pd.DataFrame, R: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The ``crossover`` and ``correlation_values`` tables (see :func:`ensemble_tables`)
    from the stacked scalar tables of ``R`` realizations."""
    cols = ["dS_N", *_VALUE_COLUMNS]
    g = scal.groupby(["group", "n"], sort=False)
    agg = g[cols].mean()
    err = g[cols].std(ddof=1) / np.sqrt(R) if R > 1 else agg * np.nan
    table = pd.DataFrame(index=agg.index)
    table["dS_N"] = agg["dS_N"]
    table["dS_N_err"] = err["dS_N"]
    table["df_max"] = g["df_max"].max()
    table["df_rms"] = np.sqrt(g["df_rms"].apply(lambda s: np.mean(s**2)))
    table["q_dev_max"] = g["q_dev_max"].max()
    table["clipped"] = g["clipped"].sum()
    main = table.xs("all", level="group").reset_index().sort_values("n")
    values = pd.concat([pd.DataFrame({"quantity": quantity, "k": k, "j": j, "C": agg[col],
                                      "C_err": err[col]}).reset_index()
                        for col, (quantity, k, j) in _VALUE_COLUMNS.items()],
                       ignore_index=True)
    values = values[["n", "quantity", "group", "k", "j", "C", "C_err"]]
    order = {name: i for i, name in enumerate(dict.fromkeys(scal["group"]))}
    values = values.sort_values(["n", "quantity", "group", "k", "j"],
                                key=lambda c: c.map(order) if c.name == "group" else c,
                                kind="stable")
    return main.reset_index(drop=True), values.reset_index(drop=True)


def _exponent(n, ds) -> float:
    from gnet.analysis.fits import fit_power_law

    f = fit_power_law(n, ds)
    return float(f.loc[f["parameter"] == "b", "value"].iloc[0])


def _label_fit(f: pd.DataFrame, lo: int, hi: int) -> pd.DataFrame:
    f = f.copy()
    f.insert(0, "n_max", hi)
    f.insert(0, "n_min", lo)
    f.insert(0, "quantity", "dS_N")
    return f


#: Version of the results of :func:`realization` (the iteration and its record), part of
#: :func:`cache_key`, the key of the saved realizations of ``gnet crossover``, ``gnet
#: paper`` and ``gnet study``: bump it when the iteration or its record changes.
VERSION = 4


def cache_key(lx: int, ly: int, n_iter: int, *, top: str, elastic_n: int, tensile: str,
              hist_n, method: str) -> dict:
    """The key of saved crossover realizations (:func:`gnet.ensemble.run`). ``method`` is
    recorded as the backend it resolves to (``"auto"``: :func:`gnet.laplacian.backends.
    auto_method` of the lattice's lx·(ly − 2) free nodes), so that realizations solved by
    different backends, which differ at round-off, are never mixed in one ensemble."""
    if method == "auto":
        method = auto_method(lx * (ly - 2))
    return {"command": "crossover", "lx": lx, "ly": ly, "n_iter": n_iter, "top": top,
            "elastic_n": elastic_n, "tensile": tensile, "hist_n": [int(n) for n in hist_n],
            "method": method, "record": VERSION}
