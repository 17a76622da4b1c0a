"""Comparing iterated scalar networks with MD packings: the n ↔ Π mapping (paper Sec. V).

The paper puts the two crossovers on one axis by matching the form of P(F): each MD
packing at pressure Π is paired with the iteration n of the scalar network whose P(F)
looks the same (Fig. "hist_match"(a): Π/Π₀ = 100 ↔ n = 0, 10 ↔ 10, 1 ↔ 100), and the
pairs are summarized by Eq. "scale", Π_eq(n)/Π₀ = 100/n. It then checks the mapping by
scaling δS_N (Eq. "deviation") onto δS_MD = ⟨|δr|²/(a_i+a_j)²⟩ (a factor 0.030 at
n = 10 ↔ 10 Π₀, Fig. "hist_match"(b)), and compares the nearest-neighbour correlations
C_0(1), C_2(0), C̃_0(1), C̃_2(0) of both systems against the actual (MD) or equivalent
(networks) pressure (Fig. "correlation_comp"). The paper does not say how the matches
were judged ("matches in form"); this module makes every step a stated computation.

One module per step, every public name importable from here (and from
:mod:`gnet.analysis`):

* :mod:`gnet.analysis.compare.matching`: P(F) histogram distances (L1, KS) and their
  errors, the best iteration n of every pressure with its range and grid bracket
  (:func:`histogram_distance`, :func:`match_iterations`, :func:`pad_histograms`);
* :mod:`gnet.analysis.compare.mapping`: the fit of Eq. "scale", Π_eq = c/n
  (:func:`fit_pressure_mapping`, :func:`equivalent_pressure`);
* :mod:`gnet.analysis.compare.deviation`: the factor s of δS_MD ≈ s·δS_N and both
  against pressure (:func:`scale_deviation`, :func:`deviation_comparison`);
* :mod:`gnet.analysis.compare.correlation_values`: C_0(1), C_2(0), C̃_0(1), C̃_2(0) of
  both systems against pressure (:func:`correlation_comparison`).

Conventions of the tables
-------------------------
* ``Pi`` is always the pressure in units of the reference pressure Π₀ (the paper's
  Π/Π₀), for MD the applied one and for networks the equivalent one, c/n.
* Missing integers (``n`` of an MD row) are pandas ``<NA>`` (dtype ``Int64``).
"""

from gnet.analysis.compare.correlation_values import CORRELATION_VALUES as CORRELATION_VALUES
from gnet.analysis.compare.correlation_values import correlation_comparison
from gnet.analysis.compare.deviation import deviation_comparison, scale_deviation
from gnet.analysis.compare.mapping import equivalent_pressure, fit_pressure_mapping
from gnet.analysis.compare.matching import HIST_COLUMNS as HIST_COLUMNS
from gnet.analysis.compare.matching import METRICS as METRICS
from gnet.analysis.compare.matching import (
    Match,
    histogram_distance,
    match_iterations,
    pad_histograms,
)

__all__ = ["Match", "correlation_comparison", "deviation_comparison", "equivalent_pressure",
           "fit_pressure_mapping", "histogram_distance", "match_iterations", "pad_histograms",
           "scale_deviation"]
