"""The crossover's loop on arrays against the public composition, and the direct-sum
correlation against the FFT table.

* the crossover loop on arrays (``crossover._solve``, ``crossover._spring_constants``)
  against the public composition ``qmodel.spring_constants`` + ``lattice.solve_lattice``
  + ``node_F_q``: bit for bit with the plain solver, to 1e-10 with the elimination.
* ``correlations.correlation_at`` (direct sum) against ``correlations.correlation`` (FFT).
"""

import numpy as np
import pytest

from gnet import crossover, lattice, qmodel
from gnet.analysis.correlations import correlation, correlation_at, fluctuations
from gnet.analysis.forces import node_F_q
from gnet.analysis.summary import strain_deviation


def test_spring_constants_kernel_is_the_library_function():
    q = qmodel.draw_q(16, 30, seed=1)
    F = np.random.default_rng(1).uniform(0.1, 3, (30, 16))
    kl, kr = qmodel.spring_constants(q, F)
    np.testing.assert_array_equal(crossover._spring_constants(q, F),
                                  np.column_stack([kl.ravel(), kr.ravel()]).ravel())


@pytest.mark.parametrize("eliminate", ["none", "independent"])
def test_loop_on_arrays_matches_solve_lattice(eliminate, monkeypatch):
    monkeypatch.setattr(lattice, "eliminate_for", lambda *a, **k: eliminate)
    lx, ly = 16, 40
    q = qmodel.draw_q(lx, ly, seed=7)
    its = list(crossover.iterate(lx, ly, n_iter=12, q=q, record=[0, 1, 5, 12]))
    geo = lattice.geometry(lx, ly)
    F_prev = np.ones((ly, lx))
    exact = eliminate == "none"
    for it in its:
        if it.n > 0:  # network n from the F of the recorded network n - 1 (n = 1 only)
            if it.n != 1:
                continue
            F_prev = its[0].F
        kl, kr = qmodel.spring_constants(q, F_prev)
        ref = lattice.solve_lattice(geo.replace(stiffness=np.column_stack(
            [kl.ravel(), kr.ravel()]).ravel()))
        F, _, _ = node_F_q(ref)
        check = np.testing.assert_array_equal if exact else (
            lambda a, b: np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12))
        check(it.net.force, ref.force)
        check(it.net.displacement, ref.displacement)
        check(it.F, F.reshape(ly, lx))
        assert it.net.meta["dY"] == pytest.approx(ref.meta["dY"], rel=0 if exact else 1e-10)
        assert it.dS_N == pytest.approx(strain_deviation(ref), rel=0 if exact else 1e-8)
        assert it.net.fixed.sum() == 2 * lx and it.net.meta["n"] == it.n
    # the two solvers agree along the whole run
    other_way = "none" if eliminate != "none" else "independent"
    monkeypatch.setattr(lattice, "eliminate_for", lambda *a, **k: other_way)
    other = list(crossover.iterate(lx, ly, n_iter=12, q=q, record=[12]))[0]
    np.testing.assert_allclose(other.net.force, its[-1].net.force, rtol=1e-10, atol=1e-12)
    assert other.dS_N == pytest.approx(its[-1].dS_N, rel=1e-8)


def test_correlation_at_matches_the_fft_table():
    rng = np.random.default_rng(5)
    F = rng.gamma(3.0, 1 / 3, (2, 40, 16))
    F[:, 0] = 1.0  # a constant row: left out
    q = rng.uniform(0, 1, (2, 40, 16))
    q[:, -1] = np.nan  # an undefined row: left out
    for fields in (F, q):
        d = fluctuations(fields)
        table = correlation(d, 3).set_index(["k", "j"])["C"]
        lags = [(0, 1), (2, 0), (3, 15), (1, 17)]
        got = correlation_at(d, lags)
        want = [table[(k, j % 16)] for k, j in lags]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    assert correlation_at(fluctuations(F), [(0, 0)])[0] == pytest.approx(1.0)


def test_correlation_at_is_nan_where_correlation_refuses():
    d = np.random.default_rng(0).normal(size=(1, 6, 8))
    d[0, 1::2] = np.nan  # no pair of usable rows at odd separations
    got = correlation_at(d, [(0, 1), (1, 0), (2, 0), (6, 0)])
    assert np.isfinite(got[0]) and np.isnan(got[1:]).all()  # k = 2 > 1, which has no pair
    with pytest.raises(ValueError, match="no row pair at k = 1"):
        correlation(d, 2)


def test_crossover_refuses_spring_constants_that_underflow():
    q = qmodel.draw_q(4, 6, seed=1)
    q[2, 1] = 5e-324  # k = qF underflows to 0 once scaled by 2^-2
    with pytest.raises(ValueError, match="network 0: its spring constants span too many"):
        list(crossover.iterate(4, 6, n_iter=3, q=q))
