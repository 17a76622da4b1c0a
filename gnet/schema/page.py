"""The table-schema documentation page, generated from :data:`gnet.schema.TABLES`
(``docs/schemas.md``)."""

from __future__ import annotations

from gnet.schema.tables import TABLES, WRITERS


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")


def markdown() -> str:
    """The table-schema documentation page (MyST Markdown), one section per command."""
    lines = ["# Table schemas", "",
             "Every CSV table gnet writes, column by column. Generated from "
             "{mod}`gnet.schema`; `tests/test_schema.py` checks that the commands write "
             "exactly these columns.", "",
             "Units: reduced units of the paper (K = 1, m_D = 1, a_D = 1). Lattice forces "
             "are normalized (F̄ = 1); MD pressures are in K, forces in K·a_D, times in "
             "√(m_D/K), lengths in a_D; tables of packings read from files keep the file's "
             "length units for positions and measure lags in the packing's own a_D. y points "
             "down; compressive forces are positive. Empty cells are NaN (a quantity without "
             "samples, e.g. P_err of one realization or K1 of an empty bin; `count` or "
             "`pairs` is then 0 or 1).", ""]
    command = None
    for t in TABLES.values():
        cmd, file = t.key.split("/", 1)
        if cmd != command:
            command = cmd
            lines += [f"## `{WRITERS[cmd]}`", ""]
        if cmd == "paper" and file == "tables/elastic_histogram_F.csv":
            lines += ["`gnet paper` writes its tables into `tables/` (also as `.parquet` "
                      "when pyarrow is installed): those of the commands with the labels "
                      "of the run in front, the n ↔ Π comparison of Sec. V "
                      "({mod}`gnet.analysis.compare`) and `claims.csv` "
                      "({mod}`gnet.claims`).", ""]
        lines += [f"### `{file}`", "", f"{t.row[0].upper()}{t.row[1:]}.", "",
                  "| column | dtype | unit | meaning |", "|---|---|---|---|"]
        lines += [f"| `{c.name}` | {c.dtype} | {_cell(c.unit)} | {_cell(c.meaning)} |"
                  for c in t.columns]
        lines += [f"| `{c.name}` (when present) | {c.dtype} | {_cell(c.unit)} | "
                  f"{_cell(c.meaning)} |" for _, c in t.placed]
        lines += [f"| `{c.name}` (optional) | {c.dtype} | {_cell(c.unit)} | "
                  f"{_cell(c.meaning)} |" for c in t.optional]
        lines.append("")
    return "\n".join(lines) + "\n"
