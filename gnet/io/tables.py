"""Writers for result tables (CSV, Parquet) and for contact networks (GraphML).

All writes are atomic (:mod:`gnet._files`): a file appears whole or not at all.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import atomic_path, replace_path, temporary_beside
from gnet.network import ForceNetwork

TABLE_FORMATS = (".csv", ".parquet")


def write_table(frame: pd.DataFrame, path) -> Path:
    """Write a DataFrame as CSV or Parquet, chosen by the suffix of ``path``.

    CSV floats keep 17 significant digits (exact round trip); Parquet needs pyarrow
    (``pip install gnet[parquet]``). ``frame.attrs`` are not written.
    """
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"write_table: expected a pandas DataFrame, got {type(frame).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in TABLE_FORMATS:
        raise ValueError(f"path: unknown table format {suffix!r}; use one of {TABLE_FORMATS}")
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise ValueError("Parquet output needs pyarrow (pip install 'gnet[parquet]'); "
                             "or write .csv") from None
        with atomic_path(path) as tmp:
            frame.to_parquet(tmp, index=False)
    else:
        with atomic_path(path) as tmp, open(tmp, "w") as f:
            f.writelines(csv_chunks(frame))
    return path


#: Rows per piece of CSV text :func:`csv_chunks` formats at a time: the text of a large
#: table is never held whole (its Python strings cost ~100 bytes a cell).
CSV_CHUNK_ROWS = 50_000


def csv_chunks(frame: pd.DataFrame, rows: int = CSV_CHUNK_ROWS):
    """The CSV text of a DataFrame (header + rows, no index) as pieces of at most ``rows``
    rows each, whose concatenation is the whole text: written one after the other, a
    large table costs the memory of one piece. Floats are written with ``repr`` (the
    shortest string that reads back to the same float, so the round trip is exact; NaN
    as empty), ints as ints, bools as True/False, other values quoted when they need it;
    about 3× faster than ``DataFrame.to_csv`` on large tables."""
    import csv
    import io

    def column(v: pd.Series) -> list[str]:
        kind = v.dtype.kind
        if kind == "f":
            return ["" if x != x else repr(x) for x in v.to_numpy().tolist()]
        if kind in "iub":
            return list(map(str, v.to_numpy().tolist()))
        out = ["" if x is None or (isinstance(x, float) and x != x) else str(x)
               for x in v.tolist()]
        if any(("," in t) or ('"' in t) or ("\n" in t) for t in out):
            buf = io.StringIO()
            writer = csv.writer(buf, lineterminator="\n")
            writer.writerows([t] for t in out)
            return buf.getvalue().splitlines()
        return out

    head = io.StringIO()
    csv.writer(head, lineterminator="\n").writerow([str(c) for c in frame.columns])
    yield head.getvalue()
    for start in range(0, len(frame), rows):
        part = frame.iloc[start:start + rows]
        cols = [column(part[c]) for c in part.columns]
        yield "\n".join(map(",".join, zip(*cols))) + "\n"


def write_graphml(net: ForceNetwork, path, node_data: pd.DataFrame | None = None) -> Path:
    """Write the contact network as GraphML for networkx, Gephi, igraph, ...

    Nodes carry ``x``, ``y``, ``kind``, ``radius`` (walls: no radius), ``id`` (the
    particle id as the file names it, walls −1 bottom / −2 top; when the network has
    ids) and, when
    ``node_data`` (one row per node, e.g. F, q, Z, rattler) is given, its columns;
    edges carry ``force``, ``stiffness`` and ``overlap``. Parallel edges (a disc
    touching a wall twice) are kept (multigraph). Read it back with
    ``networkx.read_graphml(path)``.
    """
    import networkx as nx

    if not isinstance(net, ForceNetwork):
        raise TypeError(f"write_graphml: expected a ForceNetwork, got {type(net).__name__}")
    n = net.n_nodes
    cols = {"x": net.pos[:, 0], "y": net.pos[:, 1], "kind": net.kind.astype(int)}
    if net.radius is not None:
        cols["radius"] = net.radius
    if net.id is not None:
        cols["id"] = net.id
    if node_data is not None:
        if len(node_data) != n:
            raise ValueError(f"node_data: expected {n} rows (one per node), got {len(node_data)}")
        for c in node_data.columns:
            if c not in cols and c != "node":
                cols[c] = node_data[c].to_numpy()
    g = nx.MultiGraph()
    names = list(cols)
    values = [np.asarray(cols[c]) for c in names]
    for k in range(n):
        attrs = {}
        for c, v in zip(names, values):
            item = v[k].item() if hasattr(v[k], "item") else v[k]
            if isinstance(item, float) and not np.isfinite(item):
                continue  # GraphML has no NaN/inf: absent attribute
            attrs[c] = bool(item) if isinstance(item, (bool, np.bool_)) else item
        g.add_node(k, **attrs)
    ov = net.overlap
    for e in range(net.n_edges):
        attrs = {"force": float(net.force[e]), "stiffness": float(net.stiffness[e])}
        if ov is not None:
            attrs["overlap"] = float(ov[e])
        g.add_edge(int(net.i[e]), int(net.j[e]), key=e, **attrs)
    path = Path(path)
    with atomic_path(path) as tmp:
        nx.write_graphml(g, tmp)
    return path



class TableStream:
    """One table of many parts (the frames of a run) written as the parts come, so that
    no more than one part is in memory: CSV text appended to a temporary file, or, for
    a ``.parquet`` path with ``partition``, one Parquet file per part in a folder of
    ``<partition>=<value>/`` partitions (a pyarrow dataset: ``pandas.read_parquet(path)``
    reads it back, the partition column as a category); :meth:`close` renames the
    result onto ``path``, :meth:`abort` removes it. A ``.parquet`` path without
    ``partition`` is one file, its parts held until :meth:`close`.

    The CSV file is byte for byte :func:`write_table` of the parts concatenated
    (``pandas.concat``) as long as every part has the first part's columns and dtypes:
    :attr:`uniform` tells whether they had (if not, write the table whole instead).
    """

    def __init__(self, path, *, partition: str | None = None):
        self.path = Path(path)
        self.suffix = self.path.suffix.lower()
        if self.suffix not in TABLE_FORMATS:
            raise ValueError(f"path: unknown table format {self.suffix!r}; use one of "
                             f"{TABLE_FORMATS}")
        if self.suffix == ".parquet":
            _parquet_needed()
        self.partition = partition if self.suffix == ".parquet" else None
        self.uniform = True
        self.parts = 0
        self._shape = None
        self._tmp: Path | None = None
        self._fh = None
        self._held: list[pd.DataFrame] = []

    def add(self, frame: pd.DataFrame) -> None:
        """Append one part (with ``partition``: its rows share one value of that column)."""
        if not isinstance(frame, pd.DataFrame):
            raise TypeError(f"TableStream.add: expected a DataFrame, got {type(frame).__name__}")
        shape = (list(frame.columns), list(frame.dtypes))
        if self._shape is None:
            self._shape = shape
            self._tmp = temporary_beside(self.path, folder=self.partition is not None)
            if self.suffix == ".csv":
                self._fh = open(self._tmp, "w")
        elif shape != self._shape:
            self.uniform = False
        if self._fh is not None:
            chunks = csv_chunks(frame)
            head = next(chunks)
            if self.parts == 0:
                self._fh.write(head)
            self._fh.writelines(chunks)
        elif self.partition is not None:
            self._add_partition(frame)
        else:
            self._held.append(frame)
        self.parts += 1

    def _add_partition(self, frame: pd.DataFrame) -> None:
        values = frame[self.partition].unique()
        if len(values) > 1:
            raise ValueError(f"TableStream.add: a part of {self.path.name} holds "
                             f"{len(values)} values of {self.partition}; add one at a time")
        if not len(values):
            return  # an empty part: no partition (the dataset's schema is the others')
        folder = self._tmp / f"{self.partition}={values[0]}"
        folder.mkdir(exist_ok=True)
        n = sum(1 for _ in folder.glob("*.parquet"))
        frame.drop(columns=[self.partition]).to_parquet(folder / f"part-{n}.parquet",
                                                         index=False)

    def close(self) -> Path | None:
        """Rename the written table onto ``path``; None if no part was added."""
        if self._tmp is None:
            return None
        try:
            if self._fh is not None:
                self._fh.close()
            elif self.partition is None:
                pd.concat(self._held, ignore_index=True).to_parquet(self._tmp, index=False)
                self._held = []
            replace_path(self._tmp, self.path)
        except BaseException:
            self.abort()
            raise
        self._tmp = self._fh = None
        return self.path

    def abort(self) -> None:
        """Remove what was written; ``path`` is left as it was."""
        if self._fh is not None:
            self._fh.close()
        if self._tmp is not None:
            if self._tmp.is_dir():
                shutil.rmtree(self._tmp, ignore_errors=True)
            else:
                self._tmp.unlink(missing_ok=True)
        self._tmp = self._fh = None
        self._held = []


def _parquet_needed() -> None:
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise ValueError("Parquet output needs pyarrow (pip install 'gnet[parquet]'); "
                         "or write .csv") from None
