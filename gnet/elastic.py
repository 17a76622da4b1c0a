"""Ensembles of elastic lattices: the orchestration behind ``gnet elastic``.

:func:`elastic_tables` draws an ensemble of elastic lattices per spring-constant
distribution (:func:`gnet.lattice.elastic`, Sec. IV.A.2 of the paper), runs it through
:func:`gnet.ensemble.run` (reproducible seeds, workers, resume) and turns it into the
paper's tables with :func:`gnet.analysis.tables.lattice_tables`. It lives beside
:mod:`gnet.crossover` and :mod:`gnet.qmodel`, above the analysis layer, which takes
networks and tables and never makes them.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from gnet import ensemble, lattice
from gnet.analysis.tables import VERSION as RECORD_VERSION
from gnet.analysis.tables import (
    concat_tables,
    lattice_record,
    lattice_tables,
)
from gnet.seeds import seed_for

__all__ = ["cache_key", "elastic_realizations", "elastic_record", "elastic_seed",
           "elastic_tables"]


def elastic_record(ss, index: int = 0, *, lx: int, ly: int, dist: str) -> dict:
    """One elastic lattice (:func:`gnet.lattice.elastic` with springs drawn from ``ss``)
    as a :func:`gnet.analysis.tables.lattice_record`: the task :func:`elastic_tables` hands to
    :func:`gnet.ensemble.run`."""
    return lattice_record(lattice.elastic(lx, ly, dist=dist, seed=ss))


def cache_key(lx: int, ly: int, dist: str) -> dict:
    """The parameters that identify a saved elastic ensemble (see :func:`gnet.ensemble.run`)."""
    return {"model": "gnet.lattice.elastic", "lx": lx, "ly": ly, "dist": dist,
            "record": RECORD_VERSION, "solve": lattice.VERSION}


def elastic_seed(seed: int, dist: str) -> np.random.SeedSequence:
    """The root seed of distribution ``dist``: the stream ``elastic`` of
    :func:`gnet.seeds.seed_for`, ``SeedSequence([seed, i])`` with i its index in
    :data:`gnet.lattice.DISTRIBUTIONS`, so that the four distributions draw independent
    springs and a one-distribution run reproduces its part of a ``--dist all`` run."""
    base = ensemble.seed_sequence(seed)
    if not isinstance(base.entropy, int):
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    return seed_for("elastic", base.entropy, lattice.DISTRIBUTIONS.index(dist))


def elastic_realizations(lx: int, ly: int, dist: str, realizations: int, *, seed: int = 0,
                         workers: int = 1, scheduler=None, out=None,
                         progress: bool = True) -> list[dict]:
    """The :func:`elastic_record` of every realization of distribution ``dist``, by
    :func:`gnet.ensemble.run` from :func:`elastic_seed` ``(seed, dist)``; saved under
    ``out`` (key :func:`cache_key`) when given, so that a rerun resumes."""
    task = functools.partial(elastic_record, lx=lx, ly=ly, dist=dist)
    return ensemble.run(task, realizations, seed=elastic_seed(seed, dist), workers=workers,
                        scheduler=scheduler, out=out,
                        key=None if out is None else cache_key(lx, ly, dist),
                        progress=progress, desc=f"elastic {dist} {lx}x{ly}")


def elastic_tables(lx: int, ly: int, dists, realizations: int, *, seed: int = 0,
                   workers: int = 1, scheduler=None, out=None, k_max: int | None = None,
                   groups=None, progress: bool = True) -> dict[str, pd.DataFrame]:
    """The tables of ``gnet elastic``: an ensemble of elastic lattices per distribution.

    Parameters
    ----------
    lx, ly : int
        Lattice size (the paper: lx = 16 and 128, ly = 500).
    dists : str or sequence of str
        Names from :data:`gnet.lattice.DISTRIBUTIONS`.
    realizations : int
        Realizations per distribution (the paper: 50 at lx = 16, 25 at lx = 128).
    seed : int
        Root seed; distribution ``d`` uses :func:`elastic_seed` ``(seed, d)``.
    workers, scheduler, progress
        Passed to :func:`gnet.ensemble.run`.
    out : path, optional
        Folder where finished realizations are saved, so that a rerun resumes.
    k_max, groups
        Passed to :func:`gnet.analysis.tables.lattice_tables`.

    Returns
    -------
    dict of DataFrame
        :data:`gnet.analysis.tables.TABLES`, each with a leading ``dist`` column
        (:func:`gnet.analysis.tables.concat_tables`).
    """
    if isinstance(dists, str):
        dists = [dists]
    for d in dists:
        if d not in lattice.DISTRIBUTIONS:
            raise ValueError(f"dist: unknown distribution {d!r}; choose from "
                             f"{lattice.DISTRIBUTIONS} or 'all'")
    by_dist = {}
    for d in dists:
        records = elastic_realizations(lx, ly, d, realizations, seed=seed, workers=workers,
                                       scheduler=scheduler, out=out, progress=progress)
        by_dist[d] = lattice_tables(records, k_max=k_max, groups=groups)
    return concat_tables(by_dist)
