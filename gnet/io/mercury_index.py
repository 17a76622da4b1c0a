"""MercuryDPM runs of many output times in one ``.data``/``.fstat`` pair, one frame at a
time: byte-offset indexes of both files.

:func:`index_data` makes one pass over a ``.data`` file and records, for each frame, its
header (particle count, time, box) and where its particle rows lie (byte offset, length,
first line), converting no particle row; :func:`index_fstat` does the same for the
``.fstat`` file's output times (a run of ``#`` lines opens each: ``# time 1``, the
domain, the radii) and their contact rows. :func:`read_frame` then reads frame k from
the two files' bytes of that frame only, into the network :func:`gnet.io.read_mercury`
gives for ``time=`` that frame's time (the same rows, line numbers and messages).

**gzip.** A gzipped ``.data`` or ``.fstat`` (MercuryDPM writes neither; users gzip
their runs) is indexed in one pass over its inflated text, keeping a copy of the
inflater every :data:`gnet.io.gzipped.CHECKPOINT_BYTES` of text; its frames are then read
through one :class:`gnet.io.gzipped.ByteReader` per index, so frames read in file order
inflate the file once more in all (one forward pass, memory of one chunk plus the
frame), and a frame out of order restarts from the checkpoint before it. The offsets of
a gzipped file's index are offsets in its uncompressed text.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gnet.io.gzipped import CHECKPOINT_BYTES, ByteReader, inflated, is_gzip
from gnet.io.mercury import contact_rows, frame_header, frame_network, warn_if_cut
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy, check_down_option
from gnet.io.text import FileFormatError
from gnet.network import ForceNetwork

#: Relative tolerance of a time against the ``.fstat`` times (as the reader's).
TIME_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class DataIndex:
    """The K frames of one ``.data`` file, in file order.

    Attributes
    ----------
    path : Path
    dim : int
        2 or 3 (every frame's).
    time : (K,) float
        The output time of each frame header.
    n : (K,) int64
        Particles of each frame.
    box : (K, 2·dim) float
        The header's domain, min then max per direction.
    first : (K,) int64
        0-based line of each frame's first particle row (the header is the line before).
    start, length : (K,) int64
        Byte offset and length of each frame's particle rows.
    size : int
        Bytes of the file's text (uncompressed for gzip).
    gzip : bool
        Whether the file is gzipped; ``checkpoints`` are then its inflater copies
        (module docstring).
    """

    path: Path
    dim: int
    time: np.ndarray
    n: np.ndarray
    box: np.ndarray
    first: np.ndarray
    start: np.ndarray
    length: np.ndarray
    size: int = 0
    gzip: bool = False
    checkpoints: tuple = field(default=(), repr=False)
    readers: dict = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return int(self.time.size)


@dataclass(frozen=True, eq=False)
class FstatIndex:
    """The output times of one ``.fstat`` file (M blocks, in file order).

    Attributes
    ----------
    path : Path
    time : (M,) float
        The time of each block's ``# time 1`` line.
    rows : (M,) int64
        Contact rows of each block.
    line : (M,) int64
        1-based line of each block's first row (of its last ``#`` line + 1 without rows).
    start, length : (M,) int64
        Byte offset and length of each block's rows.
    first_row : tuple or None
        (field count, line) of the file's first contact row.
    size, gzip, checkpoints
        As :class:`DataIndex`'s.
    """

    path: Path
    time: np.ndarray
    rows: np.ndarray
    line: np.ndarray
    start: np.ndarray
    length: np.ndarray
    first_row: tuple | None
    size: int = 0
    gzip: bool = False
    checkpoints: tuple = field(default=(), repr=False)
    readers: dict = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return int(self.time.size)


def indexable(path) -> bool:
    """Whether ``path`` is a file the index can serve (plain text or gzip)."""
    return Path(path).is_file()


def _lines(path: Path, checkpoints: list):
    """(0-based line, byte offset, raw line) of every line of the file's text (a gzipped
    file's inflated, its inflater copies appended to ``checkpoints``); a last line
    without its newline is refused as :func:`gnet.io.text.read_lines` refuses it."""
    offset = 0
    with open(path, "rb") as fh:
        lines = _gzip_lines(fh, path, checkpoints) if is_gzip(path) else fh
        for k, raw in enumerate(lines):
            if not raw.endswith(b"\n"):
                raise FileFormatError(path, "the file does not end with a newline, so its "
                                      "last line may be cut short (truncated write?); if the "
                                      "file is complete, add a newline at its end", k + 1)
            yield k, offset, raw
            offset += len(raw)


def _gzip_lines(fh, path, checkpoints: list):
    """The raw lines of a gzipped file's text, inflated chunk by chunk."""
    carry = b""
    for at, piece in inflated(fh, path, checkpoint_every=CHECKPOINT_BYTES):
        if at is None:
            checkpoints.append(piece)
            continue
        lines = (carry + piece).split(b"\n")
        carry = lines.pop()
        for line in lines:
            yield line + b"\n"
    if carry:
        yield carry


def _text(path, raw: bytes, line: int) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise FileFormatError(path, "not UTF-8 text (a binary file?)", line) from None


def index_data(path) -> DataIndex:
    """Index the frames of a MercuryDPM ``.data`` file (module docstring): one pass, the
    frame headers parsed and checked as :func:`gnet.io.read_mercury` checks them, the
    particle rows only counted.

    Raises
    ------
    FileFormatError
        No such file; a bad frame header; a frame with fewer rows than it announces; a
        file without frames or without a final newline.
    """
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(path, "no such file")
    found: dict[str, list] = {k: [] for k in ("time", "n", "box", "first", "start", "length")}
    dim, skip, last = None, 0, (0, 0)
    checkpoints: list = []
    for k, offset, raw in _lines(path, checkpoints):
        last = (k, offset + len(raw))
        if skip:
            skip -= 1
            if not skip:
                found["length"].append(offset + len(raw) - found["start"][-1])
            continue
        text = _text(path, raw, k + 1)
        if not text.strip():
            continue
        fr = frame_header(path, text, k + 1, dim)
        dim = fr["dim"]
        for key in ("time", "n", "box"):
            found[key].append(fr[key])
        found["first"].append(k + 1)
        found["start"].append(offset + len(raw))
        skip = fr["n"]
        if not skip:
            found["length"].append(0)
    if skip:
        lines = last[0] + 1
        have = lines - found["first"][-1]
        raise FileFormatError(path, f"frame at time {found['time'][-1]:g} announces "
                              f"{found['n'][-1]} particles but the file ends after {have} "
                              "(truncated file?)", lines)
    if not found["time"]:
        raise FileFormatError(path, "empty .data file")
    ints = {k: np.array(found[k], dtype=np.int64) for k in ("n", "first", "start", "length")}
    return DataIndex(path=path, dim=dim, time=np.array(found["time"], dtype=float),
                     box=np.array(found["box"], dtype=float), size=last[1],
                     gzip=is_gzip(path), checkpoints=tuple(checkpoints), **ints)


def index_fstat(path) -> FstatIndex:
    """Index the output times of a MercuryDPM ``.fstat`` file (module docstring): one
    pass, the first field of each block's first ``#`` line read as its time, the rows
    only counted.

    Raises
    ------
    FileFormatError
        No such file; contact rows before the first ``#`` line, or a ``#`` line that does
        not start with a time; no final newline.
    """
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(path, "no such file")
    blocks: list[list] = []  # [time, rows, line, start, end]
    first_row, in_header, size = None, False, 0
    checkpoints: list = []
    for k, offset, raw in _lines(path, checkpoints):
        size = offset + len(raw)
        stripped = raw.strip()
        if not stripped:
            continue
        if stripped.startswith(b"#"):
            if not in_header:
                blocks.append([_block_time(path, raw, k + 1), 0, k + 2, offset + len(raw),
                               offset + len(raw)])
                in_header = True
            else:
                blocks[-1][2:] = [k + 2, offset + len(raw), offset + len(raw)]
            continue
        in_header = False
        if not blocks:
            raise FileFormatError(path, "a contact row before the first '# time' line: not "
                                  "a .fstat file as MercuryDPM writes it", k + 1)
        if first_row is None:
            first_row = (len(_text(path, raw, k + 1).split()), k + 1)
        block = blocks[-1]
        if block[1] == 0:
            block[2], block[3] = k + 1, offset
        block[1] += 1
        block[4] = offset + len(raw)
    table = np.array([b[1:] for b in blocks], dtype=np.int64).reshape(-1, 4)
    return FstatIndex(path=path, time=np.array([b[0] for b in blocks], dtype=float),
                      rows=table[:, 0], line=table[:, 1], start=table[:, 2],
                      length=table[:, 3] - table[:, 2], first_row=first_row, size=size,
                      gzip=is_gzip(path), checkpoints=tuple(checkpoints))


def _block_time(path, raw: bytes, line: int) -> float:
    words = _text(path, raw, line).lstrip()[1:].split()
    try:
        return float(words[0])
    except (IndexError, ValueError):
        raise FileFormatError(path, "a '#' header line that does not start with the output "
                              f"time ({raw.strip()[:60]!r}): MercuryDPM opens every time of "
                              "a .fstat with '# time 1'", line) from None


def _read(index, start: int, length: int) -> bytes:
    """``length`` bytes of the indexed file's text from ``start``: read where they are
    (plain), or through the index's one forward reader (gzip, module docstring)."""
    if index.gzip:
        reader = index.readers.get("bytes")
        if reader is None:
            fh = open(index.path, "rb")  # noqa: SIM115 - open while the index lives
            weakref.finalize(index, fh.close)
            reader = index.readers["bytes"] = ByteReader(index, fh)
        return reader.take(start, length)
    with open(index.path, "rb") as fh:
        fh.seek(start)
        data = fh.read(length)
    if len(data) != length:
        raise FileFormatError(index.path, "the file is shorter than when it was indexed; "
                              "index it again")
    return data


def contacts_at(index: FstatIndex, time: float):
    """The rows of the indexed ``.fstat`` at ``time``, read from its blocks at that time
    only: (values (C, 16), line numbers), as :func:`gnet.io.read_mercury` finds them."""
    near = np.abs(index.time - time) <= TIME_TOLERANCE * max(1.0, abs(time))
    body: list[tuple[int, str]] = []
    for m in np.flatnonzero(near & (index.rows > 0)):
        text = _read(index, int(index.start[m]), int(index.length[m])).decode("utf-8")
        numbered = enumerate(text.splitlines(), start=int(index.line[m]))
        body += [(k, s) for k, s in numbered if s.strip() and not s.lstrip().startswith("#")]
    _check_last_time(index, time)
    return contact_rows(index.path, body, time, index.first_row,
                        index.time[index.rows > 0])


def _check_last_time(index: FstatIndex, time: float) -> None:
    """The whole-file reader's truncation check (:func:`gnet.io.mercury.warn_if_cut`)
    from the index's row counts: when ``time`` is the file's last output time with rows,
    its rows against those of the time before."""
    full = index.rows > 0
    times, rows = index.time[full], index.rows[full]
    if times.size == 0 or abs(times[-1] - time) > TIME_TOLERANCE * max(1.0, abs(time)):
        return
    last = times == times[-1]
    if last.all():
        return
    before_time = times[~last][-1]
    warn_if_cut(index.path, time, int(rows[last].sum()), float(before_time),
                int(rows[times == before_time].sum()))


#: The options of :func:`read_frame` (those of :func:`gnet.io.read_mercury` but ``time``)
#: and their defaults.
OPTIONS = {"down": None, "periodic_x": False, "periodic_y": False, "fixed_as_wall": False,
           "gap_tolerance": GAP_TOLERANCE, "negative_forces": "zero", "walls": "flat"}


def read_frame(data: DataIndex, k: int, fstat: FstatIndex, **options) -> ForceNetwork:
    """Frame ``k`` of an indexed ``.data`` file with its contacts from the indexed
    ``.fstat``: :func:`gnet.io.read_mercury` ``(data.path, fstat.path, time=...)`` of that
    frame, reading only its bytes. ``options``: those of :func:`gnet.io.read_mercury`
    but ``time`` (:data:`OPTIONS`)."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise TypeError(f"read_frame: unknown option(s) {', '.join(unknown)}; it takes "
                        f"{', '.join(OPTIONS)}")
    o = {**OPTIONS, **options}
    check_down_option(o["down"])
    n = len(data)
    if not -n <= k < n:
        raise IndexError(f"frame {k} of a file of {n} frames ({data.path})")
    k %= n
    text = _read(data, int(data.start[k]), int(data.length[k])).decode("utf-8", "replace")
    frame = {"n": int(data.n[k]), "time": float(data.time[k]), "box": data.box[k].tolist(),
             "dim": data.dim, "first": int(data.first[k]), "offset": int(data.first[k])}
    policy = ReadPolicy(o.pop("gap_tolerance"), o.pop("negative_forces"))
    return frame_network(data.path, fstat.path, (text.splitlines(), frame),
                         lambda t: contacts_at(fstat, t), dict(o, policy=policy))
