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

from pathlib import Path

from gnet.io.mercury import is_mercury_name
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy
from gnet.io.registry import FORMATS, READERS, is_pegs_centres, lammps_kind
from gnet.io.text import FileFormatError
from gnet.network import ForceNetwork


def refuse_network_archive(folder: Path) -> None:
    """A FileFormatError, with the command that reads it, when ``folder`` is a network
    archive of :meth:`ForceNetwork.write_csv` (not a packing)."""
    if (folder / "network.json").is_file() and (folder / "edges.csv").is_file():
        raise FileFormatError(folder, "is a network archive (nodes.csv, edges.csv, "
                              "network.json written by ForceNetwork.write_csv), not a "
                              "packing: read it with python -c \"import gnet; "
                              f"print(gnet.ForceNetwork.read_csv({str(folder)!r}))\"")


def detect_format(path, contacts=None) -> str:
    """The format :func:`read_packing` would use for ``path`` (see the module docstring)."""
    p = Path(path)
    if p.is_dir():
        files = sorted(f for f in p.iterdir() if f.is_file())
        if (p / "particles.csv").is_file():
            return "gnet"
        refuse_network_archive(p)
        if (any(is_mercury_name(f, "fstat") for f in files)
                and any(is_mercury_name(f) for f in files)):
            return "mercury"
        kinds = {lammps_kind(f) for f in files}
        if "atoms" in kinds:
            return "lammps"
        if any(is_pegs_centres(f) for f in files) and any("adj" in f.name.lower() for f in files):
            return "pegs"
        raise FileFormatError(p, "cannot tell the packing format of this folder (no "
                              "particles.csv, .data + .fstat, LAMMPS dumps or PeGS centres + "
                              "adjacency files); pass format=")
    if not p.exists():
        raise FileFormatError(p, "no such file or folder")
    if is_mercury_name(p):
        return "mercury"
    if lammps_kind(p) == "atoms":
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
        Counted in ``meta["negative_forces"]`` (:func:`gnet.io.assemble.assemble`).
    **options
        Format-specific: the keyword-only options of the format's reader
        (:data:`gnet.io.registry.READERS`; LAMMPS ``timestep``, ``wall_types``,
        ``wall_columns``, ``columns``, ``dimension``; MercuryDPM ``time``,
        ``periodic_x``, ``periodic_y`` (3D), ``fixed_as_wall``; PeGS ``frame``,
        ``scale``, ``id_base``, ``box_x``).

    Returns
    -------
    ForceNetwork
        Discs 0..N−1, bottom wall N, top wall N+1 (:func:`gnet.network.packing_network`);
        y points down; ``meta["format"]`` and ``meta["source"]`` say where it came from.
    """
    if format not in FORMATS:
        raise ValueError(f"format: unknown packing format {format!r}; choose one of {FORMATS}")
    policy = ReadPolicy(gap_tolerance, negative_forces)
    p = Path(path)
    reader = READERS[detect_format(p, contacts) if format == "auto" else format]
    unknown = set(options) - set(reader.options)
    if unknown:
        given = ", ".join(f"{name}=" for name in sorted(unknown))
        takes = ", ".join(f"{name}=" for name in sorted(reader.options)) or "none"
        raise ValueError(f"{given}: not an option of the {reader.name} reader (it takes {takes})")
    kw = dict(options, gap_tolerance=policy.gap_tolerance, negative_forces=policy.negative_forces)
    if down is not None:
        kw["down"] = down
    return reader(p, contacts, **kw)
