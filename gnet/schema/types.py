"""The schema's types: :class:`Column` (name, dtype, unit, meaning) and :class:`Table`
(a table's columns in order), see :mod:`gnet.schema`."""

from __future__ import annotations

import dataclasses

DTYPES = ("int", "float", "bool", "str")


@dataclasses.dataclass(frozen=True)
class Column:
    """One column: ``name``, ``dtype`` (one of ``int``, ``float``, ``bool``, ``str``),
    ``unit`` (``1`` for a pure number, ``-`` for labels) and ``meaning``."""

    name: str
    dtype: str
    unit: str
    meaning: str

    def __post_init__(self):
        if self.dtype not in DTYPES:
            raise ValueError(f"Column {self.name!r}: dtype {self.dtype!r} is not one of {DTYPES}")


@dataclasses.dataclass(frozen=True)
class Table:
    """One CSV table: ``key`` (``"<command>/<file>"``), what one row is (``row``), its
    ``columns`` in order, the ``optional`` columns that follow them when a flag asks
    (``row`` says which) and the ``placed`` columns: (after, column) pairs of columns
    written only when the data has them, each right after the column ``after`` names (or
    first when the table has no such column): ``Pi`` after ``packing`` with ``gnet analyze
    --pressure-from``, ``z`` after ``y`` for 3D packings."""

    key: str
    row: str
    columns: tuple[Column, ...]
    optional: tuple[Column, ...] = ()
    placed: tuple[tuple[str, Column], ...] = ()

    @property
    def names(self) -> list[str]:
        """The column names, in order."""
        return [c.name for c in self.columns]

    def names_with(self, present) -> list[str]:
        """:attr:`names` with the ``placed`` columns that are in ``present`` in place."""
        names = self.names
        for after, c in self.placed:
            if c.name in present:
                names.insert(names.index(after) + 1 if after in names else 0, c.name)
        return names

    def column(self, name: str) -> Column:
        """The column called ``name`` (``KeyError`` naming the table if absent)."""
        for c in self.columns + self.optional + tuple(c for _, c in self.placed):
            if c.name == name:
                return c
        raise KeyError(f"{self.key}: no column {name!r}; columns are {self.names}")


def column(name, dtype, unit, meaning) -> Column:
    """A :class:`Column` (positional shorthand for the schema's lists)."""
    return Column(name, dtype, unit, meaning)


def by_name(columns: list[Column]) -> dict[str, Column]:
    """``{name: column}``; a ValueError names a column defined twice."""
    names = [c.name for c in columns]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"gnet.schema: columns defined twice: {twice}")
    return {c.name: c for c in columns}
