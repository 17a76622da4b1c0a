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
symbolic factorization) is done once and reused by all networks. The q-model (Y_{i,j}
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

What is compared with the q-model: the link forces of network n against those of the
q-model with the same target q and the same top-row forces as network n (the forces its
top row sends down), both at F̄ = 1: ``df_max`` = max |Δf|, ``df_rms`` = rms Δf over all
2·Lx·(Ly−1) links.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator

import numpy as np

from gnet import laplacian, lattice, qmodel
from gnet._validate import as_int
from gnet.analysis.forces import node_F_q
from gnet.network import ForceNetwork

#: Readings of how the top row's F enters the next network (see the module docstring).
TOP_READINGS = ("sent", "unit")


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
    """

    n: int
    net: ForceNetwork
    F: np.ndarray
    q: np.ndarray
    dS_N: float
    df_max: float
    df_rms: float


def iterate(lx: int, ly: int, *, n_iter: int = 100, q=None, seed=None, record=None,
            top: str = "sent", elastic_n: int = 0, method: str = "auto") -> Iterator[Iteration]:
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
        raise ValueError(f"elastic_n: the elastic network's label must be 0 or 1, got {elastic_n!r}")
    n_iter = as_int("n_iter", n_iter)
    if n_iter < elastic_n:
        raise ValueError(f"n_iter: expected an integer >= {elastic_n} (the elastic network's "
                         f"label), got {n_iter}")
    if top not in TOP_READINGS:
        raise ValueError(f"top: unknown reading {top!r}; choose one of {TOP_READINGS}")
    if q is None:
        q = qmodel.draw_q(lx, ly, "uniform", seed=seed)
    q = qmodel.check_q(q, lx, ly, open_interval=True)
    labels = range(elastic_n, n_iter + 1)
    wanted = _record_set(record, labels)
    net = lattice.geometry(lx, ly)
    solver = laplacian.LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(lx, ly),
                                       method=method)
    return _run(net, solver, q, labels, wanted, top)


def _record_set(record, labels: range) -> set[int]:
    if record is None:
        return set(labels)
    if isinstance(record, (str, bytes)) or not isinstance(record, Iterable):
        raise ValueError(f"record: expected an iterable of iteration labels, got {record!r}")
    wanted = {as_int("record", r) for r in record}
    outside = sorted(r for r in wanted if r not in labels)
    if outside:
        raise ValueError(f"record: label(s) {outside} outside the iterations "
                         f"{labels.start}..{labels.stop - 1}")
    return wanted


def _run(net, solver, q, labels, wanted, top) -> Iterator[Iteration]:
    ly, lx = q.shape[0] + 1, q.shape[1]
    F_prev = np.ones((ly, lx))
    for n in labels:
        if n > max(wanted):
            return
        kl, kr = qmodel.spring_constants(q, F_prev)
        k = np.stack([kl, kr], axis=-1).ravel()
        solved = lattice.solve_lattice(net.replace(stiffness=k, meta=dict(net.meta, n=n)),
                                       solver=solver)
        F, q_real, _ = node_F_q(solved)
        F = F.reshape(ly, lx)
        if n in wanted:
            yield _compare(n, solved, F, q_real.reshape(ly, lx)[:-1], q)
        F_prev = F.copy()
        if top == "unit":
            F_prev[0] = 1.0
        if not np.all(F_prev[:-1] > 0):
            bad = np.argwhere(F_prev[:-1] <= 0)[0]
            raise ValueError(f"iteration {n}: node (row {bad[0]}, column {bad[1]}) carries a "
                             "net tensile force, so the next spring constant would be <= 0")


def _compare(n, solved, F, q_real, q) -> Iteration:
    ref = qmodel.propagate_forces(q, F[0])
    d = solved.force - qmodel.link_forces(q, ref)
    return Iteration(n=n, net=solved, F=F, q=q_real, dS_N=lattice.strain_deviation(solved),
                     df_max=float(np.abs(d).max()), df_rms=float(np.sqrt(np.mean(d**2))))
