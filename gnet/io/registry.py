"""The registry of packing readers: format name → reader, its contact file, its files.

Each :class:`Reader` names its function, what its separate contact file is, the file
patterns it reads and how it finds its files in a folder. Its options are the
keyword-only parameters of its function (:func:`inspect.signature`), so
:func:`gnet.io.read_packing` and ``gnet analyze`` never keep a list of their own.
"""

from __future__ import annotations

import gzip
import inspect
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from gnet.io.gnet_csv import read_gnet
from gnet.io.lammps import read_lammps
from gnet.io.mercury import fstat_for, mercury_frames, read_mercury
from gnet.io.pegs import read_pegs
from gnet.io.text import FileFormatError, clean_text

#: The options every reader takes, which :func:`gnet.io.read_packing` passes itself.
SHARED_OPTIONS = ("down", "gap_tolerance", "negative_forces")


def head_text(path: Path, n: int = 4096) -> str:
    """The first ``n`` bytes of ``path`` as text (gzip transparent; a byte-order mark
    dropped and tabs as blanks, :func:`gnet.io.text.clean_text`), "" if unreadable."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(n)
        if raw[:2] == b"\x1f\x8b":
            with gzip.open(path, "rb") as fh:
                raw = fh.read(n)
        return clean_text(raw.decode("utf-8", errors="replace"))
    except (OSError, EOFError):
        return ""


def lammps_kind(path: Path) -> str | None:
    """"atoms" for a LAMMPS ``dump custom``, "local" for a ``dump local``, else None."""
    head = head_text(path)
    if not head.lstrip().startswith("ITEM:"):
        return None
    if "ITEM: ENTRIES" in head or "NUMBER OF ENTRIES" in head:
        return "local"
    return "atoms"


def is_pegs_centres(f: Path) -> bool:
    """Whether ``f`` is named like a PeGS2 centres file (``cent``, ``particle_positions``)."""
    name = f.name.lower()
    return "cent" in name or "particle_positions" in name


def _only(path: Path, files, what: str) -> Path:
    if len(files) != 1:
        found = ", ".join(f.name for f in files) or "none"
        raise FileFormatError(path, f"expected exactly one {what} in the folder, found {found}")
    return files[0]


def _files(folder: Path) -> list[Path]:
    return sorted(f for f in folder.iterdir() if f.is_file())


def _locate_gnet(path: Path, contacts, options):
    return path, contacts


def _locate_lammps(path: Path, contacts, options):
    """A folder's one ``dump custom`` and, unless given, its one ``dump local``."""
    if not path.is_dir():
        return path, contacts
    kinds = {f: lammps_kind(f) for f in _files(path)}
    particles = _only(path, [f for f, k in kinds.items() if k == "atoms"], "LAMMPS dump custom")
    if contacts is None:
        contacts = _only(path, [f for f, k in kinds.items() if k == "local"], "LAMMPS dump local")
    return particles, contacts


def _mercury_frame(folder: Path, time) -> Path:
    """The .data file of the run in ``folder``: the last of a series, or the one whose
    frame is at ``time`` (a one-file run: that file; read_mercury picks the frame)."""
    frames = mercury_frames(folder)
    if len(frames) == 1 or time is None:
        return frames[-1]
    times = []
    for f in frames:
        head = head_text(f, 200).split("\n", 1)[0].split()
        t = float(head[1]) if len(head) == 6 else float("nan")
        if abs(t - time) <= 1e-9 * max(1.0, abs(time)):
            return f
        times.append(f"{t:g}")
    raise FileFormatError(folder, f"no file of the series is at time {time:g}; their times are "
                          f"{', '.join(times[:20])}")


def _locate_mercury(path: Path, contacts, options):
    """A folder's run: its .data file at ``time`` (default the last) and the .fstat
    beside it."""
    if not path.is_dir():
        return path, contacts
    path = _mercury_frame(path, options.get("time"))
    if contacts is None:
        contacts = fstat_for(path)
        if not contacts.is_file():
            raise FileFormatError(path, f"no {contacts.name} beside it (MercuryDPM writes "
                                  "name.fstat next to name.data); pass contacts=")
    return path, contacts


def _locate_pegs(path: Path, contacts, options):
    """A folder's one centres file and, unless given, its one adjacency list."""
    if path.is_dir():
        files = _files(path)
        cent = _only(path, [f for f in files if is_pegs_centres(f)], "centres file")
        if contacts is None:
            contacts = _only(path, [f for f in files if "adj" in f.name.lower()], "adjacency file")
        path = cent
    if contacts is None:
        raise ValueError("contacts: the PeGS reader needs the adjacency list; pass contacts=")
    return path, contacts


@dataclass(frozen=True)
class Reader:
    """One packing format.

    Attributes
    ----------
    name : str
        The format's name (``format=``, ``--format``).
    read : callable
        ``read(path, [contacts,] **options)`` returning a packing ForceNetwork.
    contacts : str or None
        What the reader's ``contacts`` argument is (None: the format has no separate
        contact file).
    patterns : tuple of str
        The files it reads, as glob patterns (for help texts).
    locate : callable
        ``locate(path, contacts, options) -> (path, contacts)``: the reader's files
        when ``path`` is a folder.
    """

    name: str
    read: Callable
    contacts: str | None
    patterns: tuple
    locate: Callable

    @property
    def options(self) -> tuple[str, ...]:
        """The format's own options: the keyword-only parameters of :attr:`read` other
        than :data:`SHARED_OPTIONS`."""
        params = inspect.signature(self.read).parameters.values()
        return tuple(p.name for p in params
                     if p.kind is p.KEYWORD_ONLY and p.name not in SHARED_OPTIONS)

    def __call__(self, path: Path, contacts=None, **options):
        """Read the packing at ``path`` (a file or a folder) with ``options``."""
        if self.contacts is None and contacts is not None:
            raise ValueError(f"contacts: the {self.name} format has no separate contact file "
                             f"(it reads {', '.join(self.patterns)}), so {contacts!r} "
                             "would be ignored; drop contacts=")
        path, contacts = self.locate(path, contacts, options)
        if self.contacts is None:
            return self.read(path, **options)
        return self.read(path, contacts, **options)


#: Every format :func:`gnet.io.read_packing` reads, by name.
READERS = {r.name: r for r in (
    Reader("gnet", read_gnet, None, ("particles.csv", "contacts.csv", "meta.json"),
           _locate_gnet),
    Reader("lammps", read_lammps, "LAMMPS dump local (ITEM: ENTRIES)",
           ("*.dump", "*.local", "*.gz"), _locate_lammps),
    Reader("mercury", read_mercury, "MercuryDPM .fstat",
           ("*.data", "*.fstat", "*.data.*", "*.fstat.*"), _locate_mercury),
    Reader("pegs", read_pegs, "PeGS2 adjacency list (*_Adjacency.txt, Adjacency_list.txt)",
           ("*_centers.txt", "particle_positions.txt", "*_Adjacency.txt",
            "Adjacency_list.txt"), _locate_pegs),
)}

#: ``format=`` values of :func:`gnet.io.read_packing`: "auto" and every reader's name.
FORMATS = ("auto", *READERS)


def all_options() -> tuple[str, ...]:
    """Every reader's own options, in registry order, each once."""
    return tuple(dict.fromkeys(o for r in READERS.values() for o in r.options))
