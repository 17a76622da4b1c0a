"""One declared recipe per computed row, fixed by the paper's words or by a written rule.

Every computed row of the report (kinds ``value``, ``check`` and ``identity``) has
exactly one recipe in :data:`RECIPES`: ``id -> (rule, recipe)``, where ``rule`` is a key
of :data:`RULES` (``"text"``: the paper names the estimator, and the recipe quotes its
words) and ``recipe`` says what gnet computes. A row whose paper leaves the estimator
open has its other recipes in :data:`ALTERNATIVES`; the report shows them in the notes
with the verdict each would give, but never chooses among them: the measure takes the
recipe named here (:func:`declared`). Changing a row's recipe therefore means changing
this table (``tests/test_claims.py`` lists it).
"""

from __future__ import annotations

__all__ = ["ALTERNATIVES", "RECIPES", "RULES", "declared", "rule_text"]

#: The rules that choose a recipe where the paper does not name it (``text``: it does).
RULES = {
    "text": "the paper names the estimator; the recipe follows its words (quoted)",
    "fit-space": "a fit of a form the paper states without its weighting is an unweighted "
                 "least-squares fit in the space where the form is linear in its parameters "
                 "(ln P = c + A ln F - B F; ln P = c - (F - 1)^2/S^2; ln dS_N = c + alpha ln "
                 "n), made to what the figure shows (the pooled histogram of the layer group "
                 "it names, the ensemble mean)",
    "every-distribution": "a statement about elastic networks that names no spring-constant "
                          "distribution is tested on each of the paper's four, and the row "
                          "takes the least favourable verdict",
    "resolved": "a claimed trend, sign or difference is a difference of two measured values "
                "(or of a value and its null) against their combined standard error; an "
                "'every item' statement over m items with errors is the worst of its items, "
                "without errors a sign test (one-sided p-value mapped onto 2 and 4 sigma)",
    "first-n": "'after about n iterations' is the first iteration on the run's grid where "
               "the stated property holds at 2 sigma, compared with the paper's n with the "
               "tolerance of its last printed digit (half a unit: 20 -> ± 5) and the grid's "
               "quantization (gap to the previous grid point / sqrt(12)) as sigma; never "
               "reached by the last n of the run: disagrees when that n is itself beyond "
               "the paper's by more than 4 sigma + tol, else inconclusive",
    "distance": "'same distribution' is the L1 distance of two histograms against the "
                "distance that bootstrap resamples of the realizations give",
    "identity": "an identity or theorem gnet's models must satisfy (checks table), with its "
                "tolerance: round-off, or the noise of the ensemble",
}

#: id -> (rule, recipe): the one recipe of every computed row.
RECIPES = {
    "II.1": ("every-distribution", "mean dS_N over the elastic networks of each distribution"),
    "II.2": ("identity", "dS_N of the uniform-q q-model solved as a spring network"),
    "IV.1": ("identity", "L1 of the q-model P(F) to the exact law Beta(2, 2Lx-2)"),
    "IV.1inf": ("distance", "L1 of the q-model P(F) to 4F e^{-2F}"),
    "IV.1var": ("identity", "var F of the q-model against (Lx-1)/(2Lx+1)"),
    "IV.2": ("identity", "C_0(1) of the uniform-q q-model against -1/(Lx-1)"),
    "IV.3": ("identity", "C_0(1) of the gaussian-q q-model against -1/(Lx-1)"),
    "IV.4": ("identity", "largest var F of the elastic networks against the bound 1/2"),
    **{f"IV.5{d}{p}": ("fit-space", "log-space gamma fit")
       for d in ("u", "g") for p in ("A", "B")},
    "IV.6u": ("fit-space", "log-space gaussian fit"),
    "IV.6g": ("fit-space", "log-space gaussian fit"),
    "IV.7": ("resolved", "chi^2/dof of the gaussian minus that of the gamma fit, bootstrap"),
    "IV.8": ("resolved", "var F uniform minus gaussian, k and k^-1"),
    "IV.9": ("text", "mean C_0(1) over distributions ('of magnitude ~0.30')"),
    "IV.10": ("text", "largest |C_0(j)|, 8 <= j <= Lx/2 ('decays within j <= 8'), "
                      "against the sum-rule offset 1/(Lx-1)"),
    "IV.11": ("resolved", "spread of C_0(1) over distributions"),
    "IV.12": ("resolved", "peak of P~(q) at 0.5 ± 0.05 (half a unit of the printed 0.5); "
                          "density in that band above the rest of (0, 1)"),
    **{f"IV.13{d}": ("text", "plain sd of q ('standard deviation sigma_q')")
       for d in ("gaussian-k", "gaussian-kinv", "uniform-k", "uniform-kinv")},
    "IV.14": ("resolved", "C~_0(1) of every distribution against 0"),
    "IV.16": ("distance", "L1 of P~(q), uniform-k elastic vs gaussian-q q-model"),
    "IV.17": ("distance", "L1 of P(F), uniform-k elastic vs gaussian-q q-model, resolved"),
    "IV.18": ("resolved", "C_0(1) edge minus bulk"),
    "IV.19": ("resolved", "C_0(1) Lx = 128 minus Lx = 16"),
    "IV.20": ("text", "largest tensile link fraction ('< 1 %')"),
    "IV.21": ("text", "count of nodes with F < 0 ('no node')"),
    "IV.22": ("text", "largest |f - f_qmodel| at the last iteration ('within 1e-4')"),
    "IV.23": ("resolved", "band C_0(1) against -1/(Lx-1): rows 200-300 vs the edges"),
    "IV.24": ("resolved", "band C_0(1) against -1/(Lx-1), rows 200-300"),
    "IV.25": ("distance", "L1 of P(F), n = 0 vs uniform-k elastic"),
    "IV.26": ("resolved", "signs of C~_0(1) and C~_2(0) at n = 0"),
    "IV.27": ("first-n", "first n with P(F < 0.5) at the exact q-model law"),
    "IV.28": ("first-n", "first n with P~(q) at the uniform density"),
    "IV.29": ("first-n", "first n with C~_0(1) and C~_2(0) within 2 sigma of 0"),
    "IV.30": ("resolved", "C_0(1) last n below 0 and below |C_0(1)(0)|/2"),
    "IV.31": ("resolved", "C_2(0) last n minus n = 0"),
    "IV.32": ("fit-space", "unweighted fit of ln mean dS_N on ln n, n = 1..100"),
    "III.14": ("text", "mean dR at 100 Pi0"),
    "III.15": ("text", "mean dR at 0.01 Pi0"),
    "III.18": ("resolved", "N_C and var F, highest minus lowest Pi"),
    "IV.33": ("resolved", "var F lowest minus highest Pi"),
    "IV.34": ("resolved", "L1 of P(F) to 4F e^{-2F}: highest Pi minus Pi0"),
    "IV.36": ("resolved", "C_0(1) of every Pi against 0"),
    "IV.37": ("resolved", "staged vs direct compression (not run)"),
    "IV.38": ("resolved", "IQR width of q, lowest minus highest Pi"),
    "IV.39": ("resolved", "P~(q < 0.05), lowest minus highest Pi"),
    "IV.40": ("text", "N0/N of the fit N_C = N0 + a Pi^b between the isostatic 1.5 and 2"),
    "IV.41": ("identity", "Z at the lowest Pi against 4, rattlers present"),
    "IV.42": ("resolved", "var F Hertz minus linear, Pi < 35 Pi0"),
    "IV.43": ("resolved", "var F Hertz minus linear, Pi >= 35 Pi0"),
    "V.1-100": ("resolved", "L1(n_paper) minus L1(best n)"),
    "V.1-10": ("resolved", "L1(n_paper) minus L1(best n)"),
    "V.1-1": ("resolved", "L1(n_paper) minus L1(best n)"),
    "V.2": ("text", "c of Pi_eq = c/n, in log space with its asymmetric interval"),
    "V.3": ("text", "dS_MD(10 Pi0)/dS_N(10)"),
    "V.4": ("resolved", "|ln(s dS_N / dS_MD)| at every MD pressure in range"),
    "V.5": ("resolved", "MD C_0(1) at the lowest Pi below 0; network |C_0(1)| falls"),
    "V.6": ("resolved", "network C_2(0) at the last n minus the largest MD |C_2(0)|"),
    "V.7": ("resolved", "sign test of C~_2(0) over the MD pressures"),
    "V.8": ("resolved", "C~_2(0) at n = 0 below 0, within 2 sigma of 0 at the last n"),
}

#: id -> the other recipes a row could have used (reported in the notes, never chosen).
ALTERNATIVES = {
    **{f"IV.5{d}{p}": ("log-space gamma fit", "weighted linear-space gamma fit")
       for d in ("u", "g") for p in ("A", "B")},
    "IV.6u": ("log-space gaussian fit", "weighted linear-space gaussian fit"),
    "IV.6g": ("log-space gaussian fit", "weighted linear-space gaussian fit"),
    **{f"IV.13{d}": ("plain sd of q ('standard deviation sigma_q')", "IQR/1.349 of q",
                     "gaussian fit centred at 0.5 (the caption)")
       for d in ("gaussian-k", "gaussian-kinv", "uniform-k", "uniform-kinv")},
    "IV.32": ("unweighted fit of ln mean dS_N on ln n, n = 1..100",
              "weighted fit of the mean, n = 1..100",
              "mean of per-realization fits, n = 1..100",
              "unweighted fit of the mean, n = 10..100"),
    "II.1": ("mean dS_N over the elastic networks of each distribution",
             "n = 0 network of the iteration"),
}


def declared(claim_id: str) -> str:
    """The recipe of row ``claim_id`` (the second entry of :data:`RECIPES`)."""
    return RECIPES[claim_id][1]


def rule_text(claim_id: str) -> str:
    """'recipe: ... (rule '...')' of row ``claim_id``, as the notes print it (the rules'
    texts head the report)."""
    rule, recipe = RECIPES[claim_id]
    return f"recipe: {recipe} (rule '{rule}')"
