"""Byte-offset indexes of PeGS2's multi-frame files, so that one frame is read without the
others.

PeGS2's tracked files, ``particle_positions.txt`` (frame, id, x, y, r, edge) and
``Adjacency_list.txt`` (frame, id1, id2, ft, fn), hold every frame of an experiment, one
row per particle or contact with the frame number first, the rows of one frame next to
each other. :func:`frame_index` finds, in one pass that reads only each row's first field,
the byte span and the first line number of every frame; :func:`span_rows` reads one span.
An index is kept per process for each file (by path, size and modification time), so a
run's frames cost one pass per file and worker, and every frame then reads its own bytes.

A file this cannot index (gzip, a frame whose rows are not contiguous, a non-integral
frame field, text that is not UTF-8, a last line without a newline) gets ``None``; the
reader then reads the whole file, with its usual checks and messages.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from gnet.io.text import FileFormatError, clean_text

#: Whole-file indexes kept per process (the last few files: a run has two).
_KEPT = 8
_INDEXES: dict[tuple, FrameIndex | None] = {}


@dataclass(frozen=True)
class Span:
    """The rows of one frame: bytes ``[start, stop)`` of the file, starting at the
    1-based line ``line``."""

    start: int
    stop: int
    line: int


@dataclass(frozen=True)
class FrameIndex:
    """A file's frames: ``tracked`` when its rows carry ``fields`` columns, the frame
    first (``spans``: frame number → :class:`Span`, in file order); an untracked file
    (another column count, one image) has no spans."""

    tracked: bool
    spans: dict[int, Span]


def _fields(raw: bytes) -> list[bytes] | None:
    """The fields of a data row (commas as blanks); None for a blank or comment line."""
    t = raw.strip().lstrip(b"\xef\xbb\xbf")
    if not t or t[:1] in (b"#", b"%"):
        return None
    return t.replace(b",", b" ").split()


def _number(field: bytes) -> float | None:
    try:
        return float(field)
    except ValueError:
        return None


def _scan(path: Path, fields: int) -> FrameIndex | None:
    """One pass over ``path``'s lines: the :class:`FrameIndex`, or None (module
    docstring)."""
    spans: dict[int, Span] = {}
    current, start, first, offset, seen = None, 0, 0, 0, False
    with open(path, "rb") as fh:
        if fh.read(2) == b"\x1f\x8b":
            return None
        fh.seek(0)
        for number, raw in enumerate(fh, start=1):
            if not raw.endswith(b"\n"):
                return None  # a last line cut short: the whole-file reader says so
            here, offset = offset, offset + len(raw)
            parts = _fields(raw)
            if parts is None or (not seen and _number(parts[0]) is None):
                continue  # blank, comment, or the header line (the first data row)
            if not seen and len(parts) != fields:
                return FrameIndex(tracked=False, spans={})
            seen = True
            value = _number(parts[0])
            if value is None or not value.is_integer() or int(value) in spans:
                return None  # a bad frame field, or a frame's rows not contiguous
            if int(value) != current:
                if current is not None:
                    spans[current] = Span(start, here, first)
                current, start, first = int(value), here, number
        if current is not None:
            spans[current] = Span(start, offset, first)
    return FrameIndex(tracked=True, spans=spans)


def frame_index(path, fields: int) -> FrameIndex | None:
    """The frames of ``path``, a PeGS2 file whose tracked rows have ``fields`` columns
    (6 for centres, 5 for an adjacency list), from the per-process index (built on first
    use in one pass); None when the file cannot be indexed (module docstring)."""
    p = Path(path)
    try:
        st = os.stat(p)
    except OSError:
        return None
    key = (str(p.resolve()), st.st_size, st.st_mtime_ns, fields)
    if key not in _INDEXES:
        try:
            found = _scan(p, fields)
        except UnicodeDecodeError:
            found = None
        if len(_INDEXES) >= _KEPT:
            _INDEXES.pop(next(iter(_INDEXES)))
        _INDEXES[key] = found
    return _INDEXES[key]


def span_rows(path, span: Span) -> list[tuple[int, str]]:
    """(line number, text with commas as blanks) of the data rows of one frame's span,
    as ``gnet.io.pegs`` parses them (blank lines and ``#``/``%`` comments skipped)."""
    with open(path, "rb") as fh:
        fh.seek(span.start)
        data = fh.read(span.stop - span.start)
    try:
        text = clean_text(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise FileFormatError(path, f"is not UTF-8 text ({exc.reason} at byte "
                              f"{span.start + exc.start}); save it as UTF-8") from None
    rows = []
    for k, s in enumerate(text.splitlines()):
        t = s.strip()
        if t and t[0] not in "#%":
            rows.append((span.line + k, t.replace(",", " ")))
    return rows
