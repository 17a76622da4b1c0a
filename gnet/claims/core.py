"""The claim type, the verdict rule and the views of a run's tables the measures read.

A claim is one row of the report: :func:`claim` turns a measure function into a
:class:`Claim` named after its row (``iv_13_sigma_q_uniform_k``); every module of claims
lists its rows in a tuple ``CLAIMS``, and :func:`evaluate` evaluates the claims it is
given (:data:`gnet.claims.CLAIMS` joins the modules' tuples).

Kinds of rows
-------------
Results (the headline count covers these only):

* ``value``: a number. With d = |gnet − paper|, σ the standard error over realizations
  (or a bootstrap over realizations; 0 when gnet has none) and tol the row's stated
  tolerance: **agrees** when d <= 2σ + tol, **disagrees** when d > 4σ + tol,
  **inconclusive** in between.
* ``check``: an inequality or a qualitative trend made quantitative. The measure states
  the test and, where it has an error, applies the same three-way rule to the amount by
  which the inequality is violated (see :func:`state`); a claim that something exists
  ("≠ 0", "peaked") must be shown: it agrees beyond 4σ, disagrees within 2σ of the null.
* ``external``: a statement about experiments or other work: not comparable.

Checks (their own table, not counted): ``identity``, an identity or theorem gnet's models
must satisfy whatever the paper says (the q-model solved as a network has zero strain
deviation, the exact finite-width law, bounds no ensemble noise reaches), judged by the
same rule with its tolerance.

Inputs and set-up (their own table, never "agrees"):

* ``input``: a parameter of the paper gnet uses: "used" when gnet's default (or what
  the run realized) equals it, "not used" otherwise.
* ``setup``: a size or count of the paper's runs: "used" or "reduced in this preset".
* ``calibrated``: a quantity that a calibration makes equal to the paper's (δR at Π₀):
  "fixed by calibration", with gnet's value shown.

Every computed row has one declared recipe (:mod:`gnet.claims.recipes`), the paper's
words or a written rule; a sign test (:func:`sign_test`) gives yes/no statements without
errors their verdict, and :func:`enough` refuses a standard error of too few samples.

A measure that cannot be made with the preset's data (a part not run, too few
pressures, a size not used) gives "not comparable" with the reason.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable

import numpy as np
import pandas as pd

from gnet.analysis.statistics import dense
from gnet.claims.recipes import RECIPES, rule_text

RULE = ("Verdict rule (results and checks): with d = |gnet - paper|, sigma the standard error "
        "over realizations (or a bootstrap over realizations; 0 if none) and tol the row's "
        "stated tolerance (by default half a unit of the paper's last printed digit; any other "
        "tolerance is a physical bound derived in the row's notes): agrees when d <= 2 sigma + "
        "tol, disagrees when d > 4 sigma + tol, inconclusive in between. A 'check' applies the "
        "same rule to the amount by which its stated inequality is violated; a claimed effect "
        "(non-zero, peaked, different, a trend) must be resolved: it agrees beyond 4 sigma "
        "and disagrees within 2 sigma of its absence. A statement about m values without "
        "errors is a sign test: its one-sided binomial p-value as a normal deviate z, read as "
        "a resolved effect. Distributions are compared by an L1 distance whose noise level is "
        "the distance that bootstrap resamples of the realizations give; its sigma is the "
        "larger of that null distance's sd and the observed distance's own bootstrap sd. A "
        "standard error of "
        "fewer than 4 samples is 'not enough' (not comparable). 'not comparable': not "
        "computed in this preset, or a statement about experiments. The headline counts the "
        "results only; the checks (identities and theorems gnet's models must satisfy) and the "
        "inputs and set-up ('used', 'reduced in this preset', 'fixed by calibration') are "
        "listed in their own tables.")

#: Kinds whose rows are results (counted); the others are checks, inputs and set-up.
RESULT_KINDS = ("value", "check", "external")
#: Kinds of the checks table: identities and theorems gnet's models must satisfy.
CHECK_KINDS = ("identity",)
#: Kinds of the inputs and set-up table.
INPUT_KINDS = ("input", "setup", "calibrated")
#: The table of each kind: ``result``, ``check`` or ``input``.
TABLE_OF = {**dict.fromkeys(RESULT_KINDS, "result"), **dict.fromkeys(CHECK_KINDS, "check"),
            **dict.fromkeys(INPUT_KINDS, "input")}
#: Fewest samples (realizations, packings) whose standard error the 2 sigma / 4 sigma rule
#: uses: with R samples the mean is Student-t distributed with R - 1 degrees of freedom,
#: whose 97.7 % quantile (the coverage of 2 sigma) is 13.97, 4.53, 3.31 for R = 2, 3, 4:
#: from R = 4 on, a deviation beyond 4 se lies outside the 2 sigma coverage.
MIN_SAMPLES = 4
#: The verdicts of result rows, in the order of the headline.
VERDICTS = ("agrees", "inconclusive", "disagrees", "not comparable")


class NotComparable(Exception):
    """Raised by a measure that cannot be made with the data at hand."""


@dataclasses.dataclass(frozen=True)
class Measure:
    """gnet's side of a claim: ``value`` ± ``err``; ``holds`` (True/False/None) or
    ``verdict`` (one of :data:`VERDICTS`, from :func:`state`) for checks and inputs;
    ``shown`` overrides the text of the value; ``note`` says what was measured.
    ``judge``, for a check whose verdict is a rule on ``value`` at the sigma ``err``:
    ``judge(value, sigma)`` gives the verdict at another sigma, so that the seed sets
    re-judge it at the larger of ``err`` and the spread of ``value`` over the sets, as
    a value row (:func:`evaluate`)."""

    value: float = math.nan
    err: float = math.nan
    holds: bool | None = None
    shown: str | None = None
    note: str = ""
    verdict: str | None = None
    judge: Callable | None = None


#: Every kind of row: :data:`RESULT_KINDS`, :data:`CHECK_KINDS`, :data:`INPUT_KINDS`.
KINDS = RESULT_KINDS + CHECK_KINDS + INPUT_KINDS


@dataclasses.dataclass(frozen=True)
class Claim:
    """One row of the report: where the statement is (``where``), its text, the paper's
    value as printed (``paper``) and as a number (``value``, for ``value`` rows), the kind
    of row (one of :data:`KINDS`), how gnet measures it (``how``), the tolerance ``tol``,
    what was checked (``checked``) and ``measure``, which reads a :class:`Data` and returns
    a :class:`Measure` (or raises :class:`NotComparable`). ``exact``, for a ``value`` row
    whose paper value is an exact law at the run's size, reads a :class:`Data` and returns
    that value (used when ``value`` is None)."""

    id: str
    where: str
    statement: str
    paper: str
    kind: str
    how: str
    measure: Callable
    value: float | None = None
    tol: float = 0.0
    checked: str = ""
    exact: Callable | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind: unknown kind {self.kind!r}; choose one of {KINDS}")


def claim(id, where, statement, paper, kind, how, *, value=None, tol=0.0, checked="",
          exact=None):
    """Decorator: the measure function it decorates becomes the :class:`Claim` of this row
    (the name of the function then holds the claim; nothing is registered)."""
    def deco(fn) -> Claim:
        return Claim(id, where, statement, paper, kind, how, fn, value, tol, checked, exact)
    return deco


def order_key(claim_id: str):
    """Sort key of a claim id (II.1 < III.2 < III.10 < IV.5uA < V.1-100)."""
    m = re.match(r"(I{1,3}V?|V)\.(\d+)(.*)", claim_id)
    sec = {"II": 2, "III": 3, "IV": 4, "V": 5}[m.group(1)]
    return sec, int(m.group(2)), m.group(3)


# ---------------------------------------------------------------------- verdict rule
_RANK = {"agrees": 0, "inconclusive": 1, "disagrees": 2}


def state(violation: float, sigma: float = 0.0, tol: float = 0.0) -> str:
    """Three-way verdict of a deviation: ``violation`` <= 2σ + tol: agrees; > 4σ + tol:
    disagrees; in between: inconclusive (σ NaN counts as 0). For a value, ``violation``
    is |gnet − paper|; for an inequality a < b it is a − b (negative when it holds)."""
    s = sigma if np.isfinite(sigma) else 0.0
    if not np.isfinite(violation):
        raise NotComparable("no finite value to test")
    if violation <= 2 * s + tol:
        return "agrees"
    return "disagrees" if violation > 4 * s + tol else "inconclusive"


def effect(value: float, sigma: float, sign: int = 0) -> str:
    """Verdict of a claimed effect (a non-zero value; with ``sign`` ±1 of that sign):
    agrees beyond 4σ, disagrees within 2σ of 0 or of the wrong sign, inconclusive in
    between. Without a finite σ > 0 the effect cannot be resolved: NotComparable."""
    if not (np.isfinite(sigma) and sigma > 0):
        raise NotComparable("no error to resolve the effect with")
    v = value * sign if sign else abs(value)
    if v > 4 * sigma:
        return "agrees"
    return "disagrees" if v <= 2 * sigma else "inconclusive"


def worst(*verdicts: str) -> str:
    """The least favourable of several verdicts (disagrees > inconclusive > agrees)."""
    return max(verdicts, key=_RANK.__getitem__)


def rank(v: str) -> int:
    """0 for agrees, 1 inconclusive, 2 disagrees (the order of :func:`worst`)."""
    return _RANK[v]


def sign_test(k: int, m: int) -> str:
    """Verdict of "every one of m values has the claimed sign", without their errors: the
    one-sided binomial p-value of k or more of m under the null of random signs (p = 1/2),
    turned into the normal deviate z with the same tail, and read as :func:`effect` reads
    a resolved effect: z > 4 agrees, z <= 2 disagrees, in between inconclusive (14 of 14:
    p = 6.1e-5, z = 3.8: inconclusive; 17 of 17 agrees)."""
    from scipy import stats

    if m < 1:
        raise NotComparable("no values to test the sign of")
    p = float(stats.binom.sf(k - 1, m, 0.5))
    z = float(stats.norm.isf(p))
    if z > 4:
        return "agrees"
    return "disagrees" if z <= 2 else "inconclusive"


def sign_p(k: int, m: int) -> float:
    """The one-sided binomial p-value of :func:`sign_test`."""
    from scipy import stats

    return float(stats.binom.sf(k - 1, m, 0.5))


def enough(n: int, what: str) -> None:
    """Raise :class:`NotComparable` ("not enough ...") when ``n`` < :data:`MIN_SAMPLES`."""
    if n < MIN_SAMPLES:
        raise NotComparable(f"not enough {what}: {n}, the 2 sigma / 4 sigma rule needs "
                            f">= {MIN_SAMPLES} for a standard error")


def same(z: float) -> str:
    """Verdict of "no difference", given the difference in combined σ: agrees <= 2,
    disagrees > 4, inconclusive in between."""
    return state(abs(z), 1.0)


def greater(a: float, ea: float, b: float, eb: float) -> str:
    """Verdict of the claim a > b with errors (the violation b − a against their
    combined σ)."""
    return state(b - a, float(np.hypot(np.nan_to_num(ea), np.nan_to_num(eb))))


def falls(table, column: str) -> str:
    """Verdict of the claim that ``column`` of ``table`` (indexed by pressure, with the
    error column ``<column>_err``) is larger at the lowest pressure than at the highest."""
    lo, hi = table.index.min(), table.index.max()
    err = f"{column}_err"
    return greater(table.loc[lo, column], table.loc[lo, err], table.loc[hi, column],
                   table.loc[hi, err])


def _input_verdict(c: Claim, m: Measure) -> tuple[str, str]:
    """The verdict of an input, setup or calibrated row (:func:`verdict`)."""
    if c.kind == "setup":
        if m.holds is None:
            return "not comparable", m.note
        return ("used" if m.holds else "reduced in this preset"), ""
    if c.kind == "input":
        if m.holds is None and m.verdict is None:
            return "not comparable", m.note
        ok = m.holds if m.verdict is None else m.verdict == "agrees"
        return ("used" if ok else "not used"), ""
    if not np.isfinite(m.value):
        return "not comparable", m.note or "no value"
    return "fixed by calibration", ""


def verdict(c: Claim, m: Measure, paper_value) -> tuple[str, str]:
    """The verdict of claim ``c`` given gnet's measure ``m`` (see the module docstring),
    and a reason when it is "not comparable"."""
    if c.kind == "external":
        return "not comparable", ""
    if c.kind in INPUT_KINDS:
        return _input_verdict(c, m)
    if c.kind == "check" or (c.kind in CHECK_KINDS
                             and (m.verdict is not None or m.holds is not None)):
        if m.verdict is not None:
            return m.verdict, ""
        if m.holds is None:
            return "not comparable", m.note
        return ("agrees" if m.holds else "disagrees"), ""
    if paper_value is None or not np.isfinite(m.value):
        return "not comparable", "no value"
    if m.verdict is not None:  # a value whose sigma includes the paper's stated error
        return m.verdict, ""
    return state(abs(m.value - paper_value), m.err, c.tol), ""


# ---------------------------------------------------------------------- data access
class Data:
    """Convenient views of the tables of :func:`gnet.paper.run`. ``seed_set`` s > 0 reads
    the tables of the s-th independent seed set (``seedset<s>_<name>``)."""

    def __init__(self, tables: dict, preset, seed_set: int = 0):
        self.t = tables
        self.preset = preset
        self.seed_set = seed_set
        self._memo = {}

    def memo(self, key, compute):
        """``compute()``, once per key for this Data (rows sharing a bootstrap)."""
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    def name(self, name: str) -> str:
        if self.seed_set:
            return f"seedset{self.seed_set}_{name}"
        return name

    def table(self, name) -> pd.DataFrame:
        key = self.name(name)
        if key not in self.t or self.t[key].empty:
            raise NotComparable(f"table {key} not computed in this preset")
        return self.t[key]

    @property
    def lx_el(self):
        return max(lx for lx, _ in self.preset.elastic)

    @property
    def lx_qm(self):
        return min(x for x, _ in self.preset.qmodel)

    @property
    def lx_cx(self):
        return self.preset.crossover[0][0]

    def el(self, name, lx=None):
        d = self.table(f"elastic_{name}")
        return d[d["lx"] == (self.lx_el if lx is None else lx)]

    def qm(self, name, q_dist, lx=None):
        d = self.table(f"qmodel_{name}")
        lx = self.lx_qm if lx is None else lx
        return d[(d["lx"] == lx) & (d["q_dist"] == q_dist)]

    def cx(self, name, lx=None):
        d = self.table(f"crossover_{name}")
        return d[d["lx"] == (self.lx_cx if lx is None else lx)]

    def cx_at(self, n=None, lx=None) -> pd.Series:
        d = self.cx("crossover", lx)
        n = int(d["n"].max()) if n is None else n
        row = d[d["n"] == n]
        if row.empty:
            raise NotComparable(f"iteration n = {n} not in the run")
        return row.iloc[0]

    def cx_corr(self, quantity: str, k: int, j: int, lx=None) -> pd.DataFrame:
        """C_k(j) (``quantity`` F) or C̃_k(j) (q) of all rows along the iteration: the
        rows of ``crossover_correlation_values`` (group ``all``), sorted by n."""
        d = self.cx("correlation_values", lx)
        d = d[(d["group"] == "all") & (d["quantity"] == quantity) & (d["k"] == k)
              & (d["j"] == j)]
        if d.empty:
            raise NotComparable(f"no crossover correlation {quantity} k={k} j={j}")
        return d.sort_values("n")

    def cx_corr_at(self, quantity: str, k: int, j: int, n=None, lx=None) -> pd.Series:
        """The row of :meth:`cx_corr` at iteration ``n`` (None: the last), with ``n``,
        ``C`` and ``C_err``."""
        d = self.cx_corr(quantity, k, j, lx)
        n = int(d["n"].max()) if n is None else n
        row = d[d["n"] == n]
        if row.empty:
            raise NotComparable(f"iteration n = {n} not in the run")
        return row.iloc[0]

    def counts(self, part: str, quantity: str, group: str, **eq):
        """(R, nbins) per-realization counts and edges of ``<part>_realization_counts``
        (see :func:`gnet.analysis.statistics.dense`) for one ensemble."""
        c = self.table(f"{part}_realization_counts")
        sel = (c["quantity"] == quantity) & (c["group"] == group)
        for k, v in eq.items():
            sel &= c[k] == v
        if not sel.any():
            raise NotComparable(f"no per-realization histogram of {quantity} ({group}, {eq}) "
                                f"in {part}")
        return dense(c[sel])

    def md(self, name, law="linear"):
        return self.table(f"md_{law}_{name}")

    def pis(self, law="linear"):
        return sorted(set(self.md("packings", law)["Pi"]))


# ---------------------------------------------------------------------- helpers
def fmt(v, e=math.nan) -> str:
    """A value ± error as the report prints it."""
    if v is None or not np.isfinite(v):
        return "no value"
    mag = abs(v)
    digits = 3 if mag == 0 or 1e-3 <= mag < 1e4 else None
    s = f"{v:.3g}" if digits else f"{v:.3e}"
    if np.isfinite(e) and e > 0:
        s += f" ± {e:.2g}"
    return s


def l1_shown(r: dict) -> str:
    """The text of an :func:`gnet.analysis.statistics.l1_test` result."""
    return (f"L1 = {r['distance']:.3f} ± {l1_sigma(r):.3f}; noise {r['noise']:.3f} ± "
            f"{r['noise_sd']:.3f} (bootstrap over realizations)")


def l1_sigma(r: dict) -> float:
    """The sigma of an L1 distance's excess over noise: the larger of the null distance's
    sd (``noise_sd``) and the observed distance's own bootstrap sd (``distance_sd``). Two
    ensembles that differ have a distance whose sampling error is every bin's noise with
    its sign, not folded by |.|: on the quick preset's q-model P(F) against 4F e^{-2F}
    (IV.1inf) noise_sd is 0.004, distance_sd 0.005-0.009 and the sd of the distance over
    8 independent seed sets 0.008."""
    return float(max(r["noise_sd"], r.get("distance_sd", 0.0)))


def l1_verdict(r: dict, *, differ: bool = False) -> str:
    """"Same distribution": the excess over noise against :func:`l1_sigma`
    (:func:`state`); ``differ=True``: a claimed difference (:func:`effect` of the
    excess)."""
    return l1_judge(r["distance"], l1_sigma(r), noise=r["noise"], differ=differ)


def l1_judge(distance: float, sigma: float, *, noise: float, differ: bool = False) -> str:
    """The verdict of an L1 ``distance`` whose null level is ``noise``, at ``sigma``."""
    if differ:
        return effect(distance - noise, sigma, sign=1)
    return state(distance - noise, sigma)


def l1_measure(r: dict, *, differ: bool = False, **kw) -> Measure:
    """The :class:`Measure` of an L1 row: the distance, its sigma (:func:`l1_sigma`), the
    verdict and its ``judge`` (re-judged over the seed sets); ``kw`` (``shown``,
    ``note``) as :class:`Measure`'s."""
    import functools

    return Measure(r["distance"], l1_sigma(r), verdict=l1_verdict(r, differ=differ),
                   judge=functools.partial(l1_judge, noise=r["noise"], differ=differ),
                   **{"shown": l1_shown(r), **kw})


# ---------------------------------------------------------------------- evaluation
def _paper_value(c: Claim, d: Data):
    if c.value is not None:
        return c.value
    return c.exact(d) if c.exact is not None else None


def _evaluate_one(c: Claim, d: Data):
    try:
        m = c.measure(d)
    except NotComparable as exc:
        m = Measure(holds=None, shown="not computed", note=str(exc))
    except (KeyError, IndexError, ValueError, ZeroDivisionError) as exc:
        m = Measure(holds=None, note=f"not computed: {type(exc).__name__}: {exc}")
    pv = _paper_value(c, d)
    v, why = verdict(c, m, pv)
    return m, pv, v, why


def _numeric(c: Claim, m: Measure, pv) -> bool:
    """Whether the verdict of ``c`` is the value rule on ``m.value`` (so that a larger
    sigma can be put in)."""
    return (c.kind == "value" or (c.kind in CHECK_KINDS and m.verdict is None
                                  and m.holds is None)) \
        and m.verdict is None and pv is not None and np.isfinite(m.value)


def _rejudged(c: Claim, runs: list):
    """The common sigma, the spread and the per-set verdicts of a row that can be
    re-judged over the seed sets (a value row, or a check with a ``judge``), else None.

    sigma is the larger of the within-run sigma and the spread (sd) of the values over
    the sets that have one (at least 2; a set without a value keeps its verdict). The
    within-run sigma is the median of the sets' own: a set whose sigma one outlier
    realization inflated (IV.13gaussian-k of the quick preset, seed 4: one realization
    with sd(q) = 0.53 made its se 0.0072 against 0.0002-0.0009 in the 11 other sets)
    must not set the sigma of every set."""
    vals = np.array([r[0].value for r in runs], float)
    ok = np.isfinite(vals)
    if ok.sum() < 2:
        return None
    spread = float(np.std(vals[ok], ddof=1))
    errs = np.array([r[0].err for r in runs], float)
    within = float(np.median(errs[ok & np.isfinite(errs)])) if (ok & np.isfinite(errs)).any() \
        else 0.0
    sigma = max(within, spread)
    if all(_numeric(c, r[0], r[1]) for r, f in zip(runs, ok) if f):
        def again(r):
            return state(abs(r[0].value - r[1]), sigma, c.tol)
    elif all(r[0].judge is not None for r, f in zip(runs, ok) if f):
        def again(r):
            return r[0].judge(r[0].value, sigma)
    else:
        return None
    return sigma, spread, [again(r) if f else r[2] for r, f in zip(runs, ok)]


def _over_sets(c: Claim, runs: list) -> tuple[str, float, float, list]:
    """The verdict of ``c`` over the seed sets' ``runs`` [(m, pv, v, why)]: a value row
    (or a check with a ``judge``) takes sigma = max(its within-run sigma, the sd of its
    values over the sets) and is re-judged on every set with it (:func:`_rejudged`); the
    row's verdict is the sets' common verdict, or inconclusive when they differ. Returns
    (verdict, sigma, seed spread, per-set verdicts)."""
    m0 = runs[0][0]
    vals = np.array([r[0].value for r in runs], float)
    vals = vals[np.isfinite(vals)]
    spread = float(np.std(vals, ddof=1)) if vals.size > 1 else math.nan
    if c.kind in INPUT_KINDS or len(runs) == 1:
        return runs[0][2], m0.err, spread, [r[2] for r in runs]
    again = _rejudged(c, runs)
    sigma, spread, per = again if again is not None else (m0.err, spread,
                                                         [r[2] for r in runs])
    return (per[0] if len(set(per)) == 1 else "inconclusive"), sigma, spread, per


def evaluate(tables: dict, preset, claims) -> pd.DataFrame:
    """The claims table of ``claims`` (a sequence of :class:`Claim`, e.g.
    :data:`gnet.claims.CLAIMS`): one row per claim (in section order) with columns
    ``id``, ``where``, ``statement``, ``paper``, ``paper_value``, ``kind``, ``table``
    (``result``, ``check`` or ``input``), ``gnet`` (text), ``gnet_value``, ``gnet_err``,
    ``verdict`` (results and checks: agrees | inconclusive | disagrees | not comparable;
    inputs: used | not used | reduced in this preset | fixed by calibration | not
    comparable), ``how``, ``notes`` (the recipe, what gnet found and what was checked),
    ``seed_sets``, ``seed_spread`` and ``verdicts_by_set``.

    The value and the text are those of seed set 0. When the tables hold further seed sets
    (``seedset<s>_*``), every row is evaluated on each of them (:func:`_over_sets`): a
    value row's ``gnet_err`` is the larger of its within-run sigma and the sd of its values
    over the sets (``seed_spread``), and a row whose verdicts differ between the sets is
    "inconclusive" (the per-set verdicts in ``verdicts_by_set`` and the notes).
    """
    sets = sorted({int(m.group(1)) for k in tables
                   if (m := re.match(r"seedset(\d+)_", k))})
    rows = []
    data = {s: Data(tables, preset, s) for s in [0, *sets]}
    for c in sorted(claims, key=lambda c: order_key(c.id)):
        runs = [_evaluate_one(c, data[s]) for s in [0, *sets]]
        m, pv, _, why = runs[0]
        v, sigma, spread, per = _over_sets(c, runs)
        shown = m.shown if m.shown is not None else fmt(m.value, sigma)
        differ = ("seed sets disagree: " + ", ".join(f"set {i}: {x}" for i, x in enumerate(per))
                  if c.kind not in INPUT_KINDS and len(set(per)) > 1 else "")
        recipe = rule_text(c.id) if c.id in RECIPES else ""
        notes = "; ".join(x for x in (c.how, recipe, m.note, why if why != m.note else "",
                                      c.checked, differ) if x)
        paper = c.paper if pv is None or c.value is not None else f"{c.paper} = {pv:.4f}"
        rows.append({"id": c.id, "where": c.where, "statement": c.statement, "paper": paper,
                     "paper_value": pv, "kind": c.kind, "table": TABLE_OF[c.kind],
                     "gnet": shown, "gnet_value": m.value, "gnet_err": sigma, "verdict": v,
                     "how": c.how, "notes": notes, "seed_sets": len(runs),
                     "seed_spread": spread, "verdicts_by_set": ", ".join(per)})
    return pd.DataFrame(rows)
