"""Bytes of a text file, plain or gzipped, read in chunks: the streams under
:mod:`gnet.io.snapshots`.

**gzip.** gzip has no random access, so reading at an uncompressed offset inflates the
stream from the nearest checkpoint before it: :func:`inflated` can yield a copy of the
inflater's state (about 40 kB each) every so many uncompressed bytes
(:data:`CHECKPOINT_BYTES`, 16 MiB by default), and :class:`ByteReader` restarts from the
last checkpoint before a request, so a read costs inflating at most that much plus the
request, never the whole file; memory stays at one chunk plus the request. Concatenated
gzip members (a ``.gz`` appended to) are read on.
"""

from __future__ import annotations

import logging
import zlib
from pathlib import Path

from gnet.io.text import FileFormatError

log = logging.getLogger(__name__)

#: Bytes read from the file (or inflated from gzip) at a time.
CHUNK_BYTES = 1 << 20
#: Uncompressed bytes between two inflater checkpoints of a gzipped file.
CHECKPOINT_BYTES = 16 << 20
GZIP_MAGIC = b"\x1f\x8b"


def is_gzip(path: Path) -> bool:
    with open(path, "rb") as fh:
        return fh.read(2) == GZIP_MAGIC


def inflated(fh, path, offset=0, inflater=None, chunk=CHUNK_BYTES, checkpoint_every=None):
    """Yield (uncompressed offset, bytes) pieces of a gzip file from compressed position
    ``fh.tell()``, ``offset`` uncompressed bytes in, with ``inflater`` (a fresh one by
    default). With ``checkpoint_every``, also yields (compressed offset, uncompressed
    offset, inflater copy) triples as (None, triple) roughly every so many bytes."""
    z = inflater.copy() if inflater is not None else zlib.decompressobj(wbits=31)
    fed = fh.tell()
    pending = b""
    started = False  # the current gzip member has been fed data
    next_mark = offset + checkpoint_every if checkpoint_every else None
    while True:
        if not pending:
            pending = fh.read(chunk)
            fed += len(pending)
            if not pending:
                if started:
                    # a .gz still being written (or cut short): its text ends here, and the
                    # snapshot it ends inside of is handled as the last, incomplete one
                    log.warning("%s: the gzip data ends before the end of its stream "
                                "(a truncated .gz)", path)
                return
        try:
            out = z.decompress(pending, chunk)
        except zlib.error as exc:
            raise FileFormatError(path, f"corrupt gzip data ({exc}); gzip -t reports it: "
                                  "re-copy or re-write the file") from None
        pending = z.unconsumed_tail
        started = True
        if z.eof:  # one gzip member ends; another may follow (an appended .gz)
            rest = z.unused_data
            z = zlib.decompressobj(wbits=31)
            pending = rest if rest.strip(b"\x00") else b""
            started = False
        if out:
            yield offset, out
            offset += len(out)
        if next_mark is not None and offset >= next_mark and not pending:
            yield None, (fed, offset, z.copy())
            next_mark = offset + checkpoint_every


def plain_chunks(fh, offset=0, chunk=CHUNK_BYTES):
    while piece := fh.read(chunk):
        yield offset, piece
        offset += len(piece)


class ByteReader:
    """Uncompressed bytes of an indexed file (an index with ``path``, ``gzip`` and
    ``checkpoints``, as :class:`gnet.io.snapshots.SnapshotIndex`), read forward: a plain
    file is read where asked; a gzip file is inflated from the checkpoint before the first
    request and then on, so requests in file order cost one pass (an earlier offset restarts it)."""

    def __init__(self, index, fh):
        self.index, self.fh = index, fh
        self.stream = None
        self.buf, self.buf_at = b"", 0

    def _restart(self, start: int) -> None:
        fed, offset, z = 0, 0, None
        for c_off, u_off, state in self.index.checkpoints:
            if u_off <= start:
                fed, offset, z = c_off, u_off, state
        self.fh.seek(fed)
        self.stream = inflated(self.fh, self.index.path, offset, z)
        self.buf, self.buf_at = b"", offset

    def take(self, start: int, length: int) -> bytes:
        """``length`` bytes from uncompressed offset ``start``."""
        if not self.index.gzip:
            self.fh.seek(start)
            data = self.fh.read(length)
        else:
            if self.stream is None or start < self.buf_at:
                self._restart(start)
            parts, end = [], start + length
            while True:
                lo, hi = max(start, self.buf_at), min(end, self.buf_at + len(self.buf))
                if lo < hi:
                    parts.append(self.buf[lo - self.buf_at:hi - self.buf_at])
                if self.buf_at + len(self.buf) >= end:
                    break
                piece = next((p for at, p in self.stream if at is not None), None)
                if piece is None:
                    break
                self.buf_at, self.buf = self.buf_at + len(self.buf), piece
            data = b"".join(parts)
        if len(data) != length:
            raise FileFormatError(self.index.path, "the file is shorter than when it was "
                                  f"indexed ({len(data)} of {length} bytes at offset {start}); "
                                  "index it again")
        return data
