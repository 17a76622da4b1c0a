"""The columns of every CSV table gnet writes: one schema, with dtypes, units and meanings.

:data:`TABLES` maps a table's key, ``"<command>/<file>"`` (the file as the command writes
it into ``--out``), to a :class:`Table`: its columns in order, each a :class:`Column`
with a dtype (``int``, ``float``, ``bool``, ``str``), a unit and a meaning. The tables of
``gnet paper`` (``paper/tables/<part>_<name>.csv``) are those of the commands with the
columns that say which run a row belongs to in front (:data:`PAPER_TABLES`), then its
n ↔ Π comparison tables and ``paper/claims.csv``. The documentation
page of table schemas is generated from this module (:func:`markdown`), and
``tests/test_schema.py`` runs every command at a tiny size and checks that each CSV it
writes has exactly these columns, so the schema and the writers cannot drift apart.

Units (reduced units of the paper, Sec. III.B: spring constant K = 1, disc mass m_D = 1,
mean disc radius a_D = 1):

* lattice and q-model forces are normalized, F̄ = 1 (unit ``F̄``); q and correlations are
  pure numbers (unit ``1``);
* MD pressures are in K (a force per length in 2D, K·a_D / a_D), forces in K·a_D, times
  in √(m_D/K), lengths in a_D;
* tables of packings read from files (``gnet analyze``) give positions and radii in the
  file's units and lag distances in units of the packing's own a_D;
* ``y`` points down (the compression axis), compressive forces are positive.

Examples
--------
>>> from gnet.schema import TABLES, check_columns
>>> [c.name for c in TABLES["analyze/K1.csv"].columns][:3]
['r_left', 'r_right', 'r']
>>> TABLES["md/stages.csv"].column("time").unit
'√(m_D/K)'
>>> check_columns("analyze/K1.csv", ["r", "K1"])
Traceback (most recent call last):
...
ValueError: analyze/K1.csv: columns differ from gnet.schema.TABLES: missing ['r_left', ...
"""

from __future__ import annotations

from collections.abc import Iterable

from gnet.schema.columns import COLUMNS
from gnet.schema.page import markdown
from gnet.schema.tables import PAPER_TABLES, TABLES, TRAJECTORY_TABLES
from gnet.schema.tables import WRITERS as WRITERS
from gnet.schema.types import DTYPES as DTYPES
from gnet.schema.types import Column, Table

__all__ = ["COLUMNS", "Column", "PAPER_TABLES", "TABLES", "TRAJECTORY_TABLES", "Table",
           "check_columns", "conform", "markdown"]


def check_columns(key: str, names: Iterable[str], *, ordered: bool = True) -> None:
    """Raise ``ValueError`` unless ``names`` are exactly the columns of ``TABLES[key]``,
    in order, followed by any of its optional columns in their order (``ordered=False``:
    the same columns in any order); the message lists what is missing, extra or out of
    order."""
    if key not in TABLES:
        raise ValueError(f"key: unknown table {key!r}; known tables are {sorted(TABLES)}")
    table, got = TABLES[key], list(names)
    want, optional = table.names_with(got), [c.name for c in table.optional]
    rest = got[len(want):]
    if got[:len(want)] == want and rest == [n for n in optional if n in rest]:
        return
    if not ordered and set(want) <= set(got) <= set(want + optional) and len(set(got)) == len(got):
        return
    missing = [n for n in want if n not in got]
    extra = [n for n in got if n not in want + optional]
    parts = ([f"missing {missing}"] if missing else []) + ([f"extra {extra}"] if extra else [])
    if not parts:
        parts = [f"order {got}, expected {want}"]
    raise ValueError(f"{key}: columns differ from gnet.schema.TABLES: " + "; ".join(parts))


def conform(key: str, frame):
    """``frame`` with its columns in the order of ``TABLES[key]`` (its optional columns
    after them, in theirs), for a writer to write; ``ValueError`` (from
    :func:`check_columns`) if a column is missing or unknown to the schema, so a writer
    cannot write a table the schema does not describe."""
    check_columns(key, frame.columns, ordered=False)
    table = TABLES[key]
    order = table.names_with(frame.columns) + [c.name for c in table.optional
                                               if c.name in frame.columns]
    return frame if list(frame.columns) == order else frame[order]
