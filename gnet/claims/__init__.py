"""The paper's quantitative statements, one per row, and how gnet measures each.

Every :class:`Claim` holds where the statement is (section or figure label), its text,
the paper's value, the kind of row and a ``measure`` function that reads the tables of
:func:`gnet.paper.run` and returns gnet's value. :func:`evaluate` applies the verdict
rule :data:`RULE` (:mod:`gnet.claims.core`) and returns the claims table of
``report.md``: results (agrees / inconclusive / disagrees / not comparable) and, in their
own table, the inputs and set-up the run used.

The registry is explicit: each claim is a module-level name after its row
(``gnet.claims.lattice.iv_13_sigma_q_uniform_k`` is row IV.13uniform-k), each module
lists its rows in a tuple ``CLAIMS``, and :data:`CLAIMS` here joins those tuples.
Importing a module registers nothing.

Modules: :mod:`~gnet.claims.core` (the claim type, the rule, the views of the tables),
:mod:`~gnet.claims.lattice` (Secs. II, III.A, IV.A; the rows of IV.A.3-4 live in
:mod:`~gnet.claims.iteration` and are listed and importable through it),
:mod:`~gnet.claims.md` (Secs. III.B, IV.B), :mod:`~gnet.claims.comparison` (Sec. V).
Their noise levels and fit errors come from :mod:`gnet.analysis.statistics`.
"""

from gnet.claims import comparison, core, lattice, md
from gnet.claims.core import (
    INPUT_KINDS,
    KINDS,
    RESULT_KINDS,
    RULE,
    VERDICTS,
    Claim,
    Data,
    Measure,
    NotComparable,
    state,
    verdict,
)

#: Every row of the report: the claims of Secs. II-IV.A, III.B and IV.B, and V.
CLAIMS: tuple[Claim, ...] = lattice.CLAIMS + md.CLAIMS + comparison.CLAIMS


def evaluate(tables: dict, preset, claims=CLAIMS):
    """The claims table of ``claims`` (default every row, :data:`CLAIMS`) on the tables
    of a run: :func:`gnet.claims.core.evaluate`."""
    return core.evaluate(tables, preset, claims)


__all__ = ["CLAIMS", "INPUT_KINDS", "KINDS", "RESULT_KINDS", "RULE", "VERDICTS", "Claim",
           "Data", "Measure", "NotComparable", "evaluate", "state", "verdict"]
