"""All the statistics of a lattice ensemble in one call: the tables ``gnet elastic`` writes.

:func:`lattice_tables` turns an ensemble of lattice realizations (elastic, q-model or
crossover networks, or their compact records) into the paper's tables: P(F), P̃(q),
C_k(j), C̃_k(j), the fits of P(F) and P̃(q), and the per-realization summaries. The
``gnet elastic`` and ``gnet qmodel`` commands both write exactly these.

:func:`lattice_record` compacts one solved network into what the tables need (the F and
q fields and the summary), so that an ensemble can be saved realization by realization
and shipped between processes at a fraction of the size of the networks.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from gnet.analysis.correlations import correlation, lattice_correlation
from gnet.analysis.fits import fit_gamma, fit_gaussian, fit_power_law
from gnet.analysis.forces import node_F_q
from gnet.analysis.histograms import (
    histogram,
    lattice_field,
    lattice_histogram,
    layer_groups,
    to_grid,
)
from gnet.analysis.summary import network_summary, summarize
from gnet.network import ForceNetwork

#: The public statistics of gnet.analysis, gathered here so that ``gnet.analysis``
#: re-exports them in one line.
__all__ = ["TABLES", "correlation", "fit_gamma", "fit_gaussian", "fit_power_law", "histogram",
           "lattice_correlation", "lattice_field", "lattice_fits", "lattice_histogram",
           "lattice_record", "lattice_tables", "layer_groups", "network_summary", "summarize",
           "concat_tables"]

log = logging.getLogger(__name__)

#: The names of the tables :func:`lattice_tables` returns (each written as ``<name>.csv``).
TABLES = ("histogram_F", "histogram_q", "correlation_F", "correlation_q", "fits", "summary")


#: Version of the :func:`lattice_record` layout (bumped when its content changes, so that
#: realizations saved by an older gnet are computed again rather than mixed in); records
#: of another version are never read.
VERSION = 3


def lattice_record(net: ForceNetwork) -> dict:
    """The compact record of one lattice realization.

    Returns
    -------
    dict
        ``"F"``, ``"q"``: float arrays of shape (ly, lx) (row 0 = top; q NaN on the
        bottom row), ``"summary"``: :func:`gnet.analysis.summary.network_summary`.
    """
    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a lattice ForceNetwork, got {type(net).__name__}")
    F, q, _ = node_F_q(net)
    return {"F": to_grid(net, F), "q": to_grid(net, q), "summary": network_summary(net, F, q)}


def _safe_fit(fit, hist, label, **kwargs) -> pd.DataFrame:
    """Run a fit; a fit that cannot be made becomes one explicit row saying why, with the
    columns of a fitted row (no range: ``xmin``, ``xmax``, ``chi2_dof`` NaN, ``n_points``
    0), so a fits table has the same columns whether its fits succeed or not."""
    try:
        return fit(hist, **kwargs)
    except ValueError as exc:
        log.info("%s: %s (recorded as a failed row in the fits table)", label, exc)
        return pd.DataFrame({"quantity": [hist["quantity"].iloc[0]], "model": [label],
                             "group": ["all"], "parameter": ["failed"], "value": [np.nan],
                             "error": [np.nan], "space": [kwargs.get("space", "linear")],
                             "xmin": [np.nan], "xmax": [np.nan], "n_points": [0],
                             "chi2_dof": [np.nan], "method": [f"failed: {exc}"]})


def lattice_fits(hist_F: pd.DataFrame, hist_q: pd.DataFrame) -> pd.DataFrame:
    """The paper's fits, for every group: P(F) ∝ F^A e^{−BF} (:func:`fit_gamma`) and
    P(F) ∝ e^{−(F−1)²/S²} (:func:`fit_gaussian`, centre 1) to every distribution (the
    paper shows the first for random k^{-1}, the second for random k), and a gaussian
    centred at q = ½ to P̃(q), whose ``sigma`` row is the fitted σ_q. Each is made both
    ways (column ``space``: ``linear``, weighted by the errors, and ``log``, unweighted
    on ln P; see :func:`fit_gamma`), because the paper does not say how it fitted."""
    frames = []
    for space in ("linear", "log"):
        frames += [
            _safe_fit(fit_gamma, hist_F, "gamma", space=space),
            _safe_fit(fit_gaussian, hist_F, "gaussian", center=1.0, space=space),
            _safe_fit(fit_gaussian, hist_q, "gaussian", center=0.5, space=space),
        ]
    return pd.concat(frames, ignore_index=True)


def lattice_tables(nets, *, groups=None, bins_F=None, bins_q=None,
                   k_max: int | None = None) -> dict[str, pd.DataFrame]:
    """Every table of a lattice ensemble.

    Parameters
    ----------
    nets : sequence of realizations
        Lattice ForceNetworks or :func:`lattice_record` records, all of one size.
    groups : see :func:`gnet.analysis.histograms.layer_groups` (default: the paper's
        top/bulk/bottom layers).
    bins_F, bins_q : bins of :func:`gnet.analysis.histograms.lattice_histogram`
        (default widths 0.05 and 0.02).
    k_max : int, optional
        Largest vertical separation of the correlations (default 20, or less for small
        groups).

    Returns
    -------
    dict of DataFrame
        ``histogram_F``, ``histogram_q`` (:func:`lattice_histogram`), ``correlation_F``,
        ``correlation_q`` (:func:`lattice_correlation`), ``fits`` (:func:`lattice_fits`),
        ``summary`` (:func:`gnet.analysis.summary.summarize`, one row per realization).
        Each has ``attrs`` ``realizations``, ``lx``, ``ly``.
    """
    if isinstance(nets, ForceNetwork):
        nets = [nets]
    records = [lattice_record(n) if isinstance(n, ForceNetwork) else n for n in nets]
    hist_F = lattice_histogram(records, "F", bins=bins_F, groups=groups)
    hist_q = lattice_histogram(records, "q", bins=bins_q, groups=groups)
    out = {
        "histogram_F": hist_F,
        "histogram_q": hist_q,
        "correlation_F": lattice_correlation(records, "F", k_max=k_max, groups=groups),
        "correlation_q": lattice_correlation(records, "q", k_max=k_max, groups=groups),
        "fits": lattice_fits(hist_F, hist_q),
        "summary": summarize(records),
    }
    meta = {"realizations": hist_F.attrs["realizations"], "lx": hist_F.attrs["lx"],
            "ly": hist_F.attrs["ly"], "groups": layer_groups(hist_F.attrs["ly"], groups)}
    for df in out.values():
        df.attrs.update(meta)
    return out


def concat_tables(by_dist: dict[str, dict[str, pd.DataFrame]]) -> dict[str, pd.DataFrame]:
    """Stack the :func:`lattice_tables` of several distributions into one table per name,
    with a leading ``dist`` column."""
    out = {}
    for name in TABLES:
        frames = [t[name].assign(dist=d) for d, t in by_dist.items()]
        df = pd.concat(frames, ignore_index=True)
        df = df[["dist"] + [c for c in df.columns if c != "dist"]]
        first = next(iter(by_dist.values()))[name]
        df.attrs.update({k: v for k, v in first.attrs.items() if k != "realizations"})
        df.attrs["realizations"] = {d: t[name].attrs["realizations"] for d, t in by_dist.items()}
        out[name] = df
    return out
