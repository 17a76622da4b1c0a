"""One entry point for every packing format: :func:`read_packing`.

Format detection (``format="auto"``)
------------------------------------
* a folder with ``particles.csv``: gnet's format;
* a folder with the ``.data`` and ``.fstat`` files of one MercuryDPM run (``name.data``,
  or a series ``name.data.0000``, ``name.data.0001``, ... with ``name.fstat.<counter>``),
  or a file so named: MercuryDPM (a folder with a series reads its last file, or the one
  at ``time=``; :func:`gnet.io.mercury.mercury_frames` lists them);
* a folder with a LAMMPS ``dump custom`` (``ITEM: ATOMS``) and a ``dump local``
  (``ITEM: ENTRIES``), or a dump file given with ``contacts=``: LAMMPS;
* a folder with one file whose name contains ``cent`` (PeGS2 ``*_centers.txt``) or
  ``particle_positions`` and one containing ``adj`` (``*_Adjacency.txt``,
  ``Adjacency_list.txt``), or a centres file given with ``contacts=`` (the adjacency
  list): PeGS.
"""

from __future__ import annotations

import gzip
from pathlib import Path

from gnet.io._assemble import GAP_TOLERANCE, check_gap_tolerance, check_negative_forces
from gnet.io._text import FileFormatError
from gnet.io.gnet_csv import read_gnet
from gnet.io.lammps import read_lammps
from gnet.io.mercury import fstat_for, is_mercury_name, mercury_frames, read_mercury
from gnet.io.pegs import read_pegs
from gnet.network import ForceNetwork

FORMATS = ("auto", "gnet", "lammps", "mercury", "pegs")


def _head(path: Path, n: int = 4096) -> str:
    try:
        with open(path, "rb") as fh:
            raw = fh.read(n)
        if raw[:2] == b"\x1f\x8b":
            with gzip.open(path, "rb") as fh:
                raw = fh.read(n)
        return raw.decode("utf-8", errors="replace")
    except (OSError, EOFError):
        return ""


def _lammps_kind(path: Path) -> str | None:
    head = _head(path)
    if not head.lstrip().startswith("ITEM:"):
        return None
    if "ITEM: ENTRIES" in head or "NUMBER OF ENTRIES" in head:
        return "local"
    return "atoms"


def _only(path: Path, files, what: str) -> Path:
    if len(files) != 1:
        found = ", ".join(f.name for f in files) or "none"
        raise FileFormatError(path, f"expected exactly one {what} in the folder, found {found}")
    return files[0]


def _pegs_centres(f: Path) -> bool:
    name = f.name.lower()
    return "cent" in name or "particle_positions" in name


def _mercury_frame(folder: Path, time) -> Path:
    """The .data file of the run in ``folder``: the last of a series, or the one whose
    frame is at ``time`` (a one-file run: that file; read_mercury picks the frame)."""
    frames = mercury_frames(folder)
    if len(frames) == 1 or time is None:
        return frames[-1]
    times = []
    for f in frames:
        head = _head(f, 200).split("\n", 1)[0].split()
        t = float(head[1]) if len(head) == 6 else float("nan")
        if abs(t - time) <= 1e-9 * max(1.0, abs(time)):
            return f
        times.append(f"{t:g}")
    raise FileFormatError(folder, f"no file of the series is at time {time:g}; their times are "
                          f"{', '.join(times[:20])}")


def detect_format(path, contacts=None) -> str:
    """The format :func:`read_packing` would use for ``path`` (see the module docstring)."""
    p = Path(path)
    if p.is_dir():
        files = sorted(f for f in p.iterdir() if f.is_file())
        if (p / "particles.csv").is_file():
            return "gnet"
        if any(is_mercury_name(f, "fstat") for f in files) and any(is_mercury_name(f) for f in files):
            return "mercury"
        kinds = {_lammps_kind(f) for f in files}
        if "atoms" in kinds:
            return "lammps"
        if any(_pegs_centres(f) for f in files) and any("adj" in f.name.lower() for f in files):
            return "pegs"
        raise FileFormatError(p, "cannot tell the packing format of this folder (no "
                              "particles.csv, .data + .fstat, LAMMPS dumps or PeGS centres + "
                              "adjacency files); pass format=")
    if not p.exists():
        raise FileFormatError(p, "no such file or folder")
    if is_mercury_name(p):
        return "mercury"
    if _lammps_kind(p) == "atoms":
        return "lammps"
    if contacts is not None:
        return "pegs"
    raise FileFormatError(p, "cannot tell the packing format of this file; pass format= "
                          "(and contacts= for formats with a separate contact file)")


def read_packing(path, format="auto", *, contacts=None, down=None,
                 gap_tolerance=GAP_TOLERANCE, negative_forces="zero",
                 **options) -> ForceNetwork:
    """Read a packing from a file or folder in any supported format.

    Parameters
    ----------
    path : path-like
        A gnet packing folder, a LAMMPS particle dump, a MercuryDPM ``.data`` file, a
        PeGS centres file, or a folder holding one packing of any of these formats.
    format : {"auto", "gnet", "lammps", "mercury", "pegs"}
    contacts : path-like, optional
        The separate contact file: LAMMPS ``dump local``, MercuryDPM ``.fstat``, PeGS
        adjacency list. Found in the folder when ``path`` is a folder.
    down : {"+y", "-y"}, optional
        Direction of the compression axis in the file. Default: the format's usual
        convention ("+y" for gnet and PeGS images, "-y" for LAMMPS and MercuryDPM).
    gap_tolerance : float or None
        A contact whose particles' surfaces are further apart than this fraction of the
        radii sum is reported as an error (default 0.25; 0 refuses any gap); None skips
        the check. NaN, inf and negative values are a ValueError.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces, which LAMMPS and MercuryDPM write for separating damped
        contacts and PeGS2 for |α| > π/2: "zero" (default) keeps the contact as
        touching but not force-bearing, "drop" removes it, "error" refuses the file.
        Counted in ``meta["negative_forces"]`` (:func:`gnet.io._assemble.assemble`).
    **options
        Format-specific: LAMMPS ``timestep``, ``wall_types``, ``wall_columns``,
        ``columns``, ``dimension``; MercuryDPM ``time``, ``periodic_x``, ``periodic_y``
        (3D), ``fixed_as_wall``; PeGS
        ``frame``, ``scale``, ``id_base``, ``box_x``.

    Returns
    -------
    ForceNetwork
        Discs 0..N−1, bottom wall N, top wall N+1 (:func:`gnet.network.packing_network`);
        y points down; ``meta["format"]`` and ``meta["source"]`` say where it came from.
    """
    if format not in FORMATS:
        raise ValueError(f"format: unknown packing format {format!r}; choose one of {FORMATS}")
    gap_tolerance = check_gap_tolerance(gap_tolerance)
    check_negative_forces(negative_forces)
    p = Path(path)
    fmt = detect_format(p, contacts) if format == "auto" else format
    kw = dict(options, gap_tolerance=gap_tolerance, negative_forces=negative_forces)
    if down is not None:
        kw["down"] = down
    allowed = {"gnet": set(), "lammps": {"timestep", "wall_types", "wall_columns", "columns", "dimension"},
               "mercury": {"time", "periodic_x", "periodic_y", "fixed_as_wall"},
               "pegs": {"frame", "scale", "id_base", "box_x"}}[fmt]
    unknown = set(options) - allowed
    if unknown:
        given = ", ".join(f"{name}=" for name in sorted(unknown))
        takes = ", ".join(f"{name}=" for name in sorted(allowed)) or "none"
        raise ValueError(f"{given}: not an option of the {fmt} reader (it takes {takes})")
    if fmt == "gnet":
        return read_gnet(p, **kw)
    files = sorted(f for f in p.iterdir() if f.is_file()) if p.is_dir() else []
    if fmt == "lammps":
        if p.is_dir():
            kinds = {f: _lammps_kind(f) for f in files}
            particles = _only(p, [f for f, k in kinds.items() if k == "atoms"], "LAMMPS dump custom")
            if contacts is None:
                contacts = _only(p, [f for f, k in kinds.items() if k == "local"], "LAMMPS dump local")
            p = particles
        return read_lammps(p, contacts, **kw)
    if fmt == "mercury":
        if p.is_dir():
            p = _mercury_frame(p, options.get("time"))
            if contacts is None:
                contacts = fstat_for(p)
                if not contacts.is_file():
                    raise FileFormatError(p, f"no {contacts.name} beside it (MercuryDPM writes "
                                          "name.fstat next to name.data); pass contacts=")
        return read_mercury(p, contacts, **kw)
    if p.is_dir():
        cent = _only(p, [f for f in files if _pegs_centres(f)], "centres file")
        if contacts is None:
            contacts = _only(p, [f for f in files if "adj" in f.name.lower()], "adjacency file")
        p = cent
    if contacts is None:
        raise ValueError("contacts: the PeGS reader needs the adjacency list; pass contacts=")
    return read_pegs(p, contacts, **kw)
