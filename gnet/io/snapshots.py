"""Snapshots of a LAMMPS text dump, one at a time: a byte-offset index and block reads.

A run of hundreds of frames is one dump file of many snapshots (``dump custom`` of the
particles, ``dump local`` of the contacts) or one file per snapshot (LAMMPS's ``*`` in
the file name, ``dump.*.gz``). This module is the plumbing under ``gnet.io.frames``:

* :func:`index_lammps_dump` makes one pass over a dump, plain or gzipped, in binary
  chunks, and records where each snapshot and its data block are, its timestep, time,
  box, item kind (``ATOMS`` or ``ENTRIES``), columns and row count, without converting
  a single number of the data rows;
* :func:`read_block` parses the data block of one snapshot, so that at most one
  snapshot is in memory; :func:`iter_blocks` does it for a sequence of snapshots, in one
  pass over a gzipped file when they come in file order;
* per-snapshot files, ``--frames`` selection and pairing by timestep are in
  :mod:`gnet.io.selection`, the plain and gzip byte streams in :mod:`gnet.io.gzipped`.

Snapshots are what LAMMPS writes (``dump_modify time yes`` adds ``ITEM: TIME`` before
``ITEM: TIMESTEP``; ``units yes`` an ``ITEM: UNITS``)::

    ITEM: TIMESTEP
    2500
    ITEM: NUMBER OF ATOMS          (NUMBER OF ENTRIES for dump local)
    195
    ITEM: BOX BOUNDS pp ff pp
    0 15
    -1 30
    -0.5 0.5
    ITEM: ATOMS id type x y z radius    (ENTRIES c_pl[1] c_pl[2] ... for dump local)
    1 2 0.5 0 0 0.5
    ...

**gzip.** Offsets in the index are offsets in the *uncompressed* text. gzip has no
random access, so reading snapshot k inflates the stream from the nearest checkpoint
before it: the index keeps a copy of the inflater's state (about 40 kB each) every
``checkpoint_bytes`` of uncompressed text (16 MiB by default), so a read costs
inflating at most that much plus the block, never the whole file; memory stays at one
chunk plus the block. Concatenated gzip members (a ``.gz`` appended to) are read on.

**A file still being written.** A last snapshot that the file ends inside of (fewer rows
than announced, a header without its block, a last line without its newline) is left out
of the index with a logging warning, and described in ``SnapshotIndex.dropped``
(``incomplete="raise"`` refuses it instead). A snapshot in the middle of the file whose
row count disagrees with its ``NUMBER OF`` line is always an error.

Every malformed input raises :class:`gnet.io.FileFormatError` (a ``ValueError``) whose
message names the file, the line, the snapshot's timestep and what to do.
"""

from __future__ import annotations

import logging
import re
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gnet.io.gzipped import (
    CHECKPOINT_BYTES,
    CHUNK_BYTES,
    ByteReader,
    inflated,
    is_gzip,
    plain_chunks,
)
from gnet.io.numeric import parse_numbers
from gnet.io.text import FileFormatError, parse_block

log = logging.getLogger(__name__)

#: The UTF-8 byte-order mark, dropped at the start of a dump.
BOM = b"\xef\xbb\xbf"
#: The longest run of header lines (between two ITEM lines) accepted before a data block.
MAX_HEADER_BYTES = 1 << 16
KINDS = ("ATOMS", "ENTRIES")
_ROW = {"ATOMS": "atom", "ENTRIES": "entry"}
_INT_FIELDS = ("timestep", "rows", "start", "data_start", "data_length", "data_line")
_COUNT_ITEM = {"NUMBER OF ATOMS": "ATOMS", "NUMBER OF ENTRIES": "ENTRIES"}


@dataclass(frozen=True, eq=False)
class SnapshotIndex:
    """Where every complete snapshot of one LAMMPS dump file lies (K snapshots, in file
    order: the per-snapshot arrays have length K).

    Attributes
    ----------
    path : Path
        The file.
    kind : str
        ``"ATOMS"`` (``dump custom``/``atom``) or ``"ENTRIES"`` (``dump local``).
    gzip : bool
        Whether the file is gzip-compressed (offsets are then in the uncompressed text).
    timestep : (K,) int64
        The ``ITEM: TIMESTEP`` of each snapshot, as LAMMPS counts steps.
    time : (K,) float
        ``ITEM: TIME`` (simulation time units, ``dump_modify time yes``), NaN without it.
    rows : (K,) int64
        The announced and counted number of data rows.
    start : (K,) int64
        Byte offset of the snapshot's first ``ITEM:`` line.
    data_start, data_length : (K,) int64
        Byte offset and length of the data rows (newlines included).
    data_line : (K,) int64
        1-based line number of the first data row (of the line after the header when
        there are no rows).
    bounds : (K, 3, 2) float
        ``ITEM: BOX BOUNDS`` lo and hi of x, y, z in LAMMPS's length units (for a
        triclinic box LAMMPS's bounding box; the tilt factors are not kept), NaN without
        the item.
    flags : list of tuple of str
        The boundary flags of each snapshot (``("pp", "ff", "pp")``).
    columns : list of tuple of str
        The column names of each snapshot's ``ITEM: ATOMS``/``ENTRIES`` line.
    dropped : str or None
        What was left out at the end of the file (an incomplete last snapshot), or None.
    checkpoints : tuple
        gzip only: (compressed offset, uncompressed offset, inflater) triples. zlib's
        inflaters do not pickle: a worker process indexes a gzipped file itself.
    """

    path: Path
    kind: str
    gzip: bool
    timestep: np.ndarray
    time: np.ndarray
    rows: np.ndarray
    start: np.ndarray
    data_start: np.ndarray
    data_length: np.ndarray
    data_line: np.ndarray
    bounds: np.ndarray
    flags: list
    columns: list
    dropped: str | None = None
    checkpoints: tuple = field(default=(), repr=False)

    def __len__(self) -> int:
        return int(self.timestep.size)

    def __repr__(self) -> str:
        ts = self.timestep
        span = f"timesteps {ts[0]}..{ts[-1]}" if ts.size else "no snapshots"
        return (f"SnapshotIndex({str(self.path)!r}, {self.kind}, {len(self)} snapshots, {span}"
                + (", gzip" if self.gzip else "") + ")")


# ------------------------------------------------------------------ the index
class _Builder:
    """The state of one indexing pass: the open snapshot and the finished ones."""

    def __init__(self, path, incomplete):
        self.path = path
        self.incomplete = incomplete
        self.kind = None
        # flat typed arrays, 8 bytes a number: the index of a long run stays small
        self.done: dict = {k: array("q") for k in _INT_FIELDS}
        self.done.update(time=array("d"), bounds=array("d"), flags=[], columns=[])
        self.snap: dict | None = None
        self.dropped = None

    def last_timestep(self):
        ts = self.done["timestep"]
        return f"after the snapshot at timestep {ts[-1]}" if ts else "the first snapshot"

    def where(self):
        s = self.snap or {}
        return (f"snapshot at timestep {s['timestep']}" if "timestep" in s
                else f"snapshot {len(self.done['timestep']) + 1} ({self.last_timestep()})")

    def fail(self, message, line=None):
        raise FileFormatError(self.path, f"{self.where()}: {message}", line)

    def header_item(self, item: str, values: list[str], offset: int, line: int):
        """One ``ITEM:`` line of a snapshot's header with the value lines after it."""
        if self.snap is None:
            self.snap = {"start": offset, "time": np.nan, "bounds": np.full((3, 2), np.nan),
                         "flags": ("ff", "ff", "ff")}
        s = self.snap
        if item == "TIMESTEP":
            if "timestep" in s:
                self.fail("a second 'ITEM: TIMESTEP' before its data block (a damaged file: "
                          "two writers, or a cut snapshot); cut the file before this line", line)
            text = values[0].strip() if values else ""
            if len(values) != 1 or not re.fullmatch(r"[+-]?\d+", text):
                self.fail(f"the timestep {text[:40]!r} is not an integer (LAMMPS writes "
                          "one integer after 'ITEM: TIMESTEP'); repair or cut the file here",
                          line + 1)
            s["timestep"] = int(text)
        elif item == "TIME":
            try:
                s["time"] = float(values[0]) if len(values) == 1 else None
            except ValueError:
                s["time"] = None
            if s["time"] is None:
                self.fail(f"'ITEM: TIME' is not followed by one number ({values[:1]!r})", line + 1)
        elif item in _COUNT_ITEM:
            text = values[0].strip() if values else ""
            if len(values) != 1 or not text.isdigit():
                self.fail(f"the count {text[:40]!r} after 'ITEM: {item}' is not a "
                          "non-negative integer; repair or cut the file here", line + 1)
            s["count_item"], s["n"], s["count_line"] = item, int(text), line + 1
        elif item.startswith("BOX BOUNDS"):
            flags = item.split()[2:]
            triclinic = flags[:3] == ["xy", "xz", "yz"]
            flags = flags[3:] if triclinic else flags
            try:
                box = np.array([[float(v) for v in row.split()] for row in values])
            except ValueError:
                box = np.zeros((0, 0))
            if box.shape != (3, 3 if triclinic else 2) or not np.isfinite(box).all():
                self.fail("'ITEM: BOX BOUNDS' must be followed by 3 lines of "
                          f"{3 if triclinic else 2} finite numbers", line + 1)
            s["bounds"] = box[:, :2]
            s["flags"] = tuple((flags + ["ff"] * 3)[:3])
        # other items (UNITS, ...) carry values gnet does not need

    def open_block(self, kind: str, columns: list[str], data_start: int, line: int):
        """The ``ITEM: ATOMS``/``ENTRIES`` line: the data rows start at ``data_start``."""
        s = self.snap or {}
        if "timestep" not in s or "n" not in s:
            self.fail(f"'ITEM: {kind}' before the snapshot's 'ITEM: TIMESTEP' and "
                      f"'ITEM: NUMBER OF {kind}': not a complete LAMMPS snapshot header", line)
        if _COUNT_ITEM[s["count_item"]] != kind:
            self.fail(f"'ITEM: {s['count_item']}' announces {_COUNT_ITEM[s['count_item']]} "
                      f"but the block is 'ITEM: {kind}'", line)
        if self.kind is None:
            self.kind = kind
        elif kind != self.kind:
            self.fail(f"an '{kind}' block in a file of '{self.kind}' snapshots (a dump custom "
                      "and a dump local written into one file?); give each dump its own file",
                      line)
        if not columns:
            self.fail(f"'ITEM: {kind}' names no columns", line)
        columns = tuple(columns)
        if self.done["columns"] and self.done["columns"][-1] == columns:
            columns = self.done["columns"][-1]  # one tuple shared by the snapshots
        s.update(columns=columns, data_start=data_start, data_line=line + 1)

    def close_block(self, end: int, rows: int, at_eof: bool = False, partial: bool = False):
        """The data block ends at byte ``end`` after ``rows`` complete rows (and, at the
        end of the file, a ``partial`` row without its newline)."""
        s = self.snap
        if at_eof and rows < s["n"]:
            self.drop(f"the file ends after {rows} of {s['n']} rows of the "
                      f"{s['count_item'][10:].lower()} block"
                      + (", inside the next row" if partial else ""))
            return
        if rows + partial != s["n"]:
            self.fail(f"'ITEM: {s['count_item']}' announces {s['n']} rows but the block "
                      f"has {rows + partial} (a damaged file, or two runs writing into one); "
                      "cut the file at this snapshot or re-write it", s["count_line"])
        d = self.done
        for key in ("timestep", "start", "data_start", "data_line"):
            d[key].append(s[key])
        d["rows"].append(rows)
        d["data_length"].append(end - s["data_start"])
        d["time"].append(s["time"])
        d["bounds"].extend(s["bounds"].ravel().tolist())
        for key in ("flags", "columns"):
            if d[key] and d[key][-1] == s[key]:
                d[key].append(d[key][-1])  # one tuple shared by equal snapshots
            else:
                d[key].append(s[key])
        self.snap = None

    def drop(self, why: str):
        """An incomplete last snapshot: left out with a warning, or refused."""
        message = f"{self.where()}: {why} (a file still being written, or cut short)"
        if self.incomplete == "raise":
            raise FileFormatError(self.path, message + "; incomplete='drop' leaves it out")
        log.warning("%s: %s; left out", self.path, message)
        self.dropped = message
        self.snap = None

    def index(self, is_gzip, checkpoints) -> SnapshotIndex:
        d = self.done
        if not d["timestep"]:
            extra = f" ({self.dropped})" if self.dropped else ""
            raise FileFormatError(self.path, "no complete LAMMPS snapshot (ITEM: TIMESTEP ... "
                                  f"ITEM: ATOMS or ENTRIES) in this file{extra}")
        ints = {k: np.frombuffer(d[k], dtype=np.int64).copy() for k in _INT_FIELDS}
        return SnapshotIndex(path=self.path, kind=self.kind, gzip=is_gzip,
                             time=np.frombuffer(d["time"], dtype=float).copy(),
                             bounds=np.frombuffer(d["bounds"], dtype=float)
                             .reshape(-1, 3, 2).copy(),
                             flags=d["flags"], columns=d["columns"], dropped=self.dropped,
                             checkpoints=tuple(checkpoints), **ints)


def index_lammps_dump(path, *, incomplete: str = "drop", chunk_bytes: int = CHUNK_BYTES,
                      checkpoint_bytes: int = CHECKPOINT_BYTES) -> SnapshotIndex:
    """Index the snapshots of a LAMMPS text dump (``dump custom``/``atom``/``local``).

    One pass over the file in binary chunks of ``chunk_bytes``: the ``ITEM:`` lines are
    found and the header values parsed (timestep, time, counts, box), the data rows are
    only counted (newlines), never converted. Memory: one chunk, plus the index
    (about 150 bytes a snapshot) and, for gzip, a 40 kB inflater copy every
    ``checkpoint_bytes`` of uncompressed text.

    Parameters
    ----------
    path : path-like
        A LAMMPS text dump, plain or gzip-compressed (told by its first bytes, not by
        its suffix). One kind of snapshot per file: ATOMS or ENTRIES.
    incomplete : {"drop", "raise"}
        What to do with a last snapshot the file ends inside of: leave it out with a
        logging warning (recorded in ``.dropped``), or raise.
    chunk_bytes, checkpoint_bytes : int
        Read size, and spacing of the gzip checkpoints (see the module docstring).

    Returns
    -------
    SnapshotIndex
        One entry per complete snapshot, in file order (timesteps as written: a file
        appended to by a restarted run may repeat one).

    Raises
    ------
    FileFormatError
        No such file; not a LAMMPS text dump (its first line is not an ``ITEM:`` line,
        NUL bytes, no line break); a non-integer timestep, a bad count or box; a count
        that disagrees with the rows of a snapshot followed by another; ATOMS and
        ENTRIES snapshots in one file; corrupt gzip data; no complete snapshot at all.
    """
    if incomplete not in ("drop", "raise"):
        raise ValueError(f"incomplete must be 'drop' or 'raise', got {incomplete!r}")
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(path, "no such file")
    gz = is_gzip(path)
    build = _Builder(path, incomplete)
    checkpoints = []
    with open(path, "rb") as fh:
        pieces = (inflated(fh, path, chunk=chunk_bytes, checkpoint_every=checkpoint_bytes)
                  if gz else plain_chunks(fh, chunk=chunk_bytes))
        _scan(build, pieces, checkpoints)
    return build.index(gz, checkpoints)


def _scan(build: _Builder, pieces, checkpoints) -> None:
    """Walk the uncompressed text: ITEM lines and their values, data blocks counted."""
    carry = b""          # the unfinished last line of the previous piece
    carry_at = 0         # its offset
    line = 1             # line number of the first line of ``carry + piece``
    header: list | None = None   # [item, offset, line, value lines] of the open ITEM
    block: list | None = None    # [rows counted] while inside a data block
    first = True
    for at, piece in pieces:
        if at is None:
            checkpoints.append(piece)
            continue
        text, base = _without_bom(carry + piece, carry_at, first)
        cut = text.rfind(b"\n") + 1
        if cut == 0:
            if len(text) > MAX_HEADER_BYTES and (block is None or first):
                raise FileFormatError(build.path, f"no line break in the first {len(text)} "
                                      "bytes: not a LAMMPS text dump")
            carry, carry_at = text, base
            continue
        if first:
            _check_text_start(build.path, text[:cut])
            first = False
        header, block, line = _scan_lines(build, text, cut, base, line, header, block)
        carry, carry_at = text[cut:], base + cut
    if first and carry:
        _check_text_start(build.path, carry)
    end = carry_at + len(carry)
    rest = carry.strip()
    if block is not None and rest.startswith(b"ITEM:"):  # the next header, cut short
        build.close_block(carry_at, block[0])
        block = header = None
        build.snap = {}
        build.drop("the file ends inside the snapshot's header")
    elif block is not None:
        build.close_block(end, block[0], at_eof=True, partial=bool(rest))
    elif header is not None or rest or build.snap is not None:
        if header is not None:
            try:  # the last complete header item, so that the warning can name the timestep
                build.header_item(header[0], header[3], header[1], header[2])
            except FileFormatError:
                pass
        build.snap = build.snap or {}
        build.drop("the file ends inside the snapshot's header" if header is not None
                   or build.snap else "the file ends inside a line after the last snapshot")


def _without_bom(text: bytes, base: int, first: bool):
    """``text`` (at file offset ``base``) without the UTF-8 byte-order mark a first piece
    may start with (dropped, as :func:`gnet.io.text.clean_text` does), and its offset."""
    if first and text.startswith(BOM):
        return text[len(BOM):], base + len(BOM)
    return text, base


def _check_text_start(path, text: bytes) -> None:
    if b"\x00" in text[:4096]:
        raise FileFormatError(path, "contains NUL bytes: not a LAMMPS text dump (a binary "
                              "dump? write dumps as text, or gzip them)")
    head = text.lstrip()[:60]
    if head and not head.startswith(b"ITEM:"):
        shown = head.split(b"\n")[0].decode("utf-8", "replace")
        raise FileFormatError(path, f"not a LAMMPS text dump: it starts with {shown!r}, "
                              "a LAMMPS dump starts with 'ITEM: TIMESTEP' (or 'ITEM: TIME')", 1)


def _scan_lines(build, text: bytes, cut: int, base: int, line: int, header, block):
    """Process the complete lines ``text[:cut]`` (at file offset ``base``, first line
    number ``line``); returns the open header item, the open block and the next line."""
    pos = 0
    while pos < cut:
        hit = text.find(b"ITEM:", pos, cut)
        while hit > 0 and text[hit - 1] != 10:  # ITEM: inside a line is no item
            hit = text.find(b"ITEM:", hit + 5, cut)
        stop = cut if hit < 0 else hit
        newlines = text.count(b"\n", pos, stop)
        if block is not None:
            block[0] += newlines
        elif header is not None:
            header[3].extend(text[pos:stop].decode("utf-8", "replace").splitlines())
            if sum(len(v) for v in header[3]) > MAX_HEADER_BYTES:
                build.fail(f"'ITEM: {header[0]}' is followed by more than "
                           f"{MAX_HEADER_BYTES} bytes that are no data block", header[2])
        elif text[pos:stop].strip():
            build.fail("text that belongs to no ITEM: not a LAMMPS dump", line)
        line += newlines
        if hit < 0:
            break
        if block is not None:  # the next ITEM line ends the data block
            build.close_block(base + hit, block[0])
            block = None
        elif header is not None:
            build.header_item(header[0], header[3], header[1], header[2])
        eol = text.find(b"\n", hit, cut)
        words = text[hit + 5:eol].decode("utf-8", "replace").split()
        item = " ".join(words)  # tabs and runs of blanks are one blank, as in LAMMPS
        if words and words[0] in KINDS:
            if build.snap is not None or header is not None:
                build.open_block(words[0], words[1:], base + eol + 1, line)
            else:
                build.fail(f"'ITEM: {words[0]}' without a snapshot header before it", line)
            header, block = None, [0]
        else:
            header = [item, base + hit, line, []]
        line += 1
        pos = eol + 1
    return header, block, line


# ------------------------------------------------------------------ one block
def read_block(index: SnapshotIndex, k: int) -> tuple[list[str], dict, np.ndarray]:
    """Parse the data block of snapshot ``k`` of an indexed dump.

    Only that block's bytes are read (for gzip: inflated from the checkpoint before it),
    so peak memory is about one block's text and its array.

    Parameters
    ----------
    index : SnapshotIndex
        From :func:`index_lammps_dump`.
    k : int
        Position of the snapshot in the index (0-based; negative counts from the end).

    Returns
    -------
    columns : list of str
        The names of the ``ITEM: ATOMS``/``ENTRIES`` line, in file order.
    header : dict
        ``timestep`` (int), ``time`` (float, NaN if the dump has no ``ITEM: TIME``),
        ``bounds`` ((3, 2) float: lo, hi of x, y, z; LAMMPS's length units), ``flags``
        (3 str), ``kind``, ``rows``, ``path``, ``line`` (1-based line of the first row).
    data : (rows, len(columns)) float64 array
        The numbers as written (ids and types too, as floats), every one finite.

    Raises
    ------
    IndexError
        ``k`` outside the index.
    FileFormatError
        A row with the wrong number of fields or a field that is not a finite number
        (message with the line and the timestep), or a file that changed since indexing.
    """
    n = len(index)
    if not -n <= k < n:
        raise IndexError(f"snapshot {k} of a file of {n} snapshots ({index.path})")
    with open(index.path, "rb") as fh:
        return _block(index, k % n, ByteReader(index, fh))


def iter_blocks(index: SnapshotIndex, positions=None):
    """:func:`read_block` for each of ``positions`` (default: every snapshot), lazily.

    In file order, a gzipped dump is inflated once for the whole sequence (from the
    checkpoint before the first block), instead of from a checkpoint for every block.
    Yields the ``(columns, header, data)`` triples of :func:`read_block`; raises as it
    does.
    """
    n = len(index)
    ks = range(n) if positions is None else [int(k) for k in np.asarray(positions).ravel()]
    bad = [k for k in ks if not -n <= k < n]
    if bad:
        raise IndexError(f"snapshot {bad[0]} of a file of {n} snapshots ({index.path})")
    with open(index.path, "rb") as fh:
        reader = ByteReader(index, fh)
        for k in ks:
            yield _block(index, k % n, reader)


def _block(index: SnapshotIndex, k: int, reader: ByteReader):
    columns = list(index.columns[k])
    rows, ncols = int(index.rows[k]), len(columns)
    header = {"timestep": int(index.timestep[k]), "time": float(index.time[k]),
              "bounds": index.bounds[k].copy(), "flags": index.flags[k], "kind": index.kind,
              "rows": rows, "path": index.path, "line": int(index.data_line[k])}
    if rows == 0:
        return columns, header, np.zeros((0, ncols))
    raw = reader.take(int(index.data_start[k]), int(index.data_length[k]))
    data = parse_numbers(raw, rows, ncols)
    if data is None:
        data = _parse_located(index, k, raw, ncols)
    return columns, header, data


def _parse_located(index: SnapshotIndex, k: int, raw: bytes, ncols: int) -> np.ndarray:
    """The slow, exact parse of a block that the fast one refused: the error names the
    line (gnet.io's row parser) and the snapshot."""
    lines = raw.decode("utf-8", "replace").splitlines()
    what = f"snapshot at timestep {index.timestep[k]}: {_ROW[index.kind]}"
    try:
        return parse_block(index.path, lines, int(index.data_line[k]), ncols, what)
    except FileFormatError as exc:
        where = exc.path if exc.line is None else f"{exc.path}: line {exc.line}"
        raise FileFormatError(index.path, str(exc)[len(where) + 2:] + "; repair the row or "
                              "cut the file before this snapshot", exc.line) from None
