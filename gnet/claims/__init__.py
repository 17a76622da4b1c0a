"""The paper's quantitative statements, one per row, and how gnet measures each.

Every :class:`Claim` holds where the statement is (section or figure label), its text,
the paper's value, the kind of row and a ``measure`` function that reads the tables of
:func:`gnet.paper.run` and returns gnet's value. :func:`evaluate` applies the verdict
rule :data:`RULE` (:mod:`gnet.claims.core`) and returns the claims table of
``report.md``: results (agrees / inconclusive / disagrees / not comparable) and, in their
own table, the inputs and set-up the run used.

Modules: :mod:`~gnet.claims.core` (the claim type, the rule, the views of the tables),
:mod:`~gnet.claims.noise` (per-realization histograms, bootstrap noise and fit errors),
:mod:`~gnet.claims.lattice` (Secs. II, III.A, IV.A), :mod:`~gnet.claims.md` (Secs. III.B,
IV.B), :mod:`~gnet.claims.comparison` (Sec. V).
"""

from gnet.claims import comparison, lattice, md  # noqa: F401 (register the rows)
from gnet.claims.core import (
    CLAIMS,
    INPUT_KINDS,
    RESULT_KINDS,
    RULE,
    VERDICTS,
    Claim,
    Data,
    Measure,
    NotComparable,
    evaluate,
    state,
    verdict,
)

__all__ = ["CLAIMS", "INPUT_KINDS", "RESULT_KINDS", "RULE", "VERDICTS", "Claim", "Data",
           "Measure", "NotComparable", "evaluate", "state", "verdict"]
