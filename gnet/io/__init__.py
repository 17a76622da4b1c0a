"""Reading packings from files and writing tables and networks.

``read_packing(path, format="auto", ...)`` reads gnet's own packing folders, LAMMPS
``dump custom`` + ``dump local`` files, MercuryDPM ``.data`` + ``.fstat`` and PeGS-style
centres + adjacency lists into a packing :class:`~gnet.ForceNetwork` (discs, then the
bottom and the top wall node; y pointing down). Malformed input raises
:class:`FileFormatError` (a ``ValueError``) naming the file and the line.

Every format has a pair ``read_<format>(path, [contacts,] ...)`` /
``write_<format>(net, path, [contacts,] ...)``, ``contacts`` being the separate contact
file; :data:`READERS` lists the formats. The old names ``write_packing`` (now
:func:`write_gnet`) and the keywords ``fstat=``, ``adjacency=``, ``centres=``,
``particles=``, ``data=`` (now ``path``/``contacts``) still work for one release, with a
``DeprecationWarning``.

A run of many frames (a LAMMPS dump of many snapshots or one file per snapshot, a
MercuryDPM run of many output times, a PeGS2 experiment) is read one frame at a time by
:func:`frames`; :func:`frames_of` lists its frames without reading them
(:mod:`gnet.io.runs`).
"""

from gnet.io.gnet_csv import read_gnet, write_gnet, write_packing
from gnet.io.lammps import read_lammps, write_lammps
from gnet.io.mercury import read_mercury, write_mercury
from gnet.io.pegs import read_pegs, write_pegs
from gnet.io.policies import ReadPolicy
from gnet.io.reader import detect_format, read_packing
from gnet.io.registry import FORMATS, READERS
from gnet.io.runs import Frame, FrameSource, NoContacts, frames, frames_of
from gnet.io.tables import write_graphml, write_table
from gnet.io.text import FileFormatError

__all__ = [
    "FORMATS", "Frame", "FrameSource", "NoContacts", "READERS", "FileFormatError", "ReadPolicy",
    "detect_format", "frames", "frames_of", "read_gnet",
    "read_lammps", "read_mercury", "read_packing", "read_pegs", "write_gnet", "write_graphml",
    "write_lammps", "write_mercury", "write_packing", "write_pegs", "write_table",
]
