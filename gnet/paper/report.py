"""The report of ``gnet paper``: the claims table (``claims.csv``) and ``report.md``, and
the verdict counts that head both the report and the command's last line."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from gnet import __version__
from gnet._files import write_frame, write_text
from gnet.claims.recipes import RULES
from gnet.paper.presets import Preset
from gnet.schema import conform
from gnet.seeds import SEED_SET_STRIDE

__all__ = ["build_report", "counts_text", "verdict_counts"]


def _md_cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def verdict_counts(table: pd.DataFrame) -> dict:
    """Counts of the verdicts of the result rows, of the check rows and of the input rows
    of a claims table (:func:`gnet.claims.evaluate`): ``{"results": {verdict: n},
    "checks": {verdict: n}, "inputs": {verdict: n}}``."""
    from gnet.claims import VERDICTS

    def count(which):
        return table[table["table"] == which]["verdict"].value_counts()

    res, chk = count("result"), count("check")
    return {"results": {v: int(res.get(v, 0)) for v in VERDICTS},
            "checks": {v: int(chk.get(v, 0)) for v in VERDICTS if chk.get(v, 0)},
            "inputs": {k: int(v) for k, v in count("input").items()}}


def counts_text(counts: dict) -> str:
    """One line: the result verdicts (the headline), then the checks and the input rows."""
    r = counts["results"]
    n = sum(r.values())
    inputs = ", ".join(f"{v} {k}" for k, v in counts["inputs"].items())
    checks = counts.get("checks", {})
    chk = ", ".join(f"{v} {k}" for k, v in checks.items())
    return (f"{n} results: {r['agrees']} agree, {r['inconclusive']} inconclusive, "
            f"{r['disagrees']} disagree, {r['not comparable']} not comparable "
            f"(not counted: {sum(checks.values())} checks of gnet's models: {chk or 'none'}; "
            f"inputs and set-up: {inputs})")


def build_report(out, tables: dict, preset: Preset, info: dict) -> tuple[pd.DataFrame, Path]:
    """Evaluate every claim of :mod:`gnet.claims`, write ``claims.csv`` and ``report.md``
    into ``out``; returns the claims table and the report's path.

    ``report.md`` holds the headline (verdict counts of the results only), the rule and the
    recipe rules, the results table, the checks table (identities gnet must satisfy), the
    table of inputs and set-up (used / reduced in this preset / fixed
    by calibration), then the figures. Every row shows its notes, including what was
    checked."""
    from gnet import claims as claims_mod

    out = Path(out)
    table = claims_mod.evaluate(tables, preset)
    write_frame(conform("paper/claims.csv", table), out / "claims.csv")
    counts = verdict_counts(table)
    k = int(table["seed_sets"].max()) if len(table) else 1
    set_cols = ["verdicts_by_set"] if k > 1 else []
    seed = info.get("seed", 0)
    lines = [
        f"# gnet paper report: Nguyen & Coppersmith (2000), preset `{preset.name}`, "
        f"seed {seed}",
        "",
        f"gnet {info.get('gnet', __version__)}; computation time "
        f"{info.get('total_seconds', float('nan')):.0f} s "
        "(sum of the parts, as first computed; see run.json).",
        "",
        "Preset: " + ", ".join(f"{k} = {v}" for k, v in preset.to_dict().items()
                               if k != "name"),
        "",
        f"Verdicts: {counts_text(counts)}.",
        "",
        claims_mod.RULE,
        "",
        "Recipes: every computed row has one recipe (claims notes: 'recipe: ... (rule ...)'), "
        "the paper's words where it names the estimator, else one of these rules: "
        + "; ".join(f"'{k}': {v}" for k, v in RULES.items()) + ".",
        "",
    ]
    if set_cols:
        lines += [f"Every part was run for {k} independent seed sets (root seeds {seed} + s x "
                  f"{SEED_SET_STRIDE}, s = 0..{k - 1}); the values shown are set 0's. Every "
                  "row is evaluated on each set: a value's error is the larger of its "
                  "within-run sigma and the standard deviation of its values over the sets, "
                  "and a row whose verdict differs between the sets is inconclusive "
                  "(column 'verdicts_by_set').", ""]
    head = ["id", "where", "statement", "paper", "gnet", "verdict"] + set_cols + \
        ["how gnet measures it / notes"]
    cols = ["id", "where", "statement", "paper", "gnet", "verdict"] + set_cols + ["notes"]
    for title, which, h, cc in (
            ("## Results", "result", head, cols),
            ("## Checks (identities and theorems gnet's models must satisfy, with their "
             "tolerances; not results: the paper could not have found otherwise)", "check",
             head, cols),
            ("## Inputs and set-up (not results: used, reduced in this preset, or fixed by "
             "calibration)", "input", [x for x in head if x not in set_cols],
             [x for x in cols if x not in set_cols])):
        lines += [title, "", "| " + " | ".join(h) + " |", "|" + "---|" * len(h)]
        for _, r in table[table["table"] == which].iterrows():
            lines.append("| " + " | ".join(_md_cell(r[c]) for c in cc) + " |")
        lines.append("")
    figs = tables.get("figures")
    lines += ["## Figures", ""]
    if figs is not None and not figs.empty:
        for _, f in figs.iterrows():
            lines += [f"### {f['label']}: {f['title']}", "",
                      f"![{f['label']}](figures/{f['name']}.png) "
                      f"([PDF](figures/{f['name']}.pdf))", ""]
    lines += ["Fig. \"lattice\" (the diamond network) is a schematic without data; "
              "it is not drawn.", ""]
    path = write_text(out / "report.md", "\n".join(lines))
    return table, path
