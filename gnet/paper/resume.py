"""Resume of ``gnet paper``: code versions, part records and markers, the run's folder.

A finished part is two files: ``parts/<part>.npz``, its tables as a :mod:`gnet.records`
record made for the key :func:`part_key` (the part and :func:`part_versions`), and
``parts/<part>.done``, a JSON marker written after the record and holding the same
versions. :func:`load_part` reads a part only when both agree with this code.
``run.json`` holds the preset and the seed the folder was made for
(:func:`check_run`).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from gnet import __version__, records
from gnet._files import read_run_json

log = logging.getLogger(__name__)

__all__ = ["VERSION", "check_run", "code_versions", "done_path", "is_done", "load_part",
           "md_folder", "part_key", "part_versions", "read_marker", "save_part"]

#: Version of the tables the parts of :func:`gnet.paper.run` produce (part of the
#: ``.done`` markers and part records): bump it when a part's tables change, so that
#: finished parts are recomputed (from their realization caches, which stay valid).
VERSION = 3


def code_versions(*names: str) -> dict:
    """``{name: version}`` of the code whose results a pipeline keeps, in the order of
    ``names``: ``record`` (:data:`gnet.analysis.tables.VERSION`), ``lattice``
    (:data:`gnet.lattice.VERSION`), ``qmodel`` (:data:`gnet.qmodel.VERSION`),
    ``crossover`` (:data:`gnet.crossover.VERSION`), ``md_protocol``
    (:data:`gnet.md.protocol.VERSION`)."""
    from gnet import crossover, lattice, qmodel
    from gnet.analysis import tables
    from gnet.md import protocol

    known = {"record": tables.VERSION, "lattice": lattice.VERSION,
             "qmodel": qmodel.VERSION, "crossover": crossover.VERSION,
             "md_protocol": protocol.VERSION}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"names: unknown code {unknown}; choose from {list(known)}")
    return {n: known[n] for n in names}


def part_versions(part: str | None = None) -> dict:
    """The code versions a finished part depends on, written into its ``.done`` marker; a
    marker with other versions is not a finished part (it is recomputed, from the caches
    that are still valid). The ``figures`` part also depends on the figures' drawing
    (:data:`gnet.plots.paper.VERSION`, key ``plots``)."""
    versions = {**code_versions("record", "lattice", "qmodel", "crossover", "md_protocol"),
                "paper_tables": VERSION}
    if part == "figures":
        from gnet.plots import paper as paper_plots

        versions["plots"] = paper_plots.VERSION
    return versions


def md_folder(cache, law: str, seed: int = 0) -> Path:
    """The folder under ``cache`` holding the MD stages of ``law`` for the root ``seed``
    (realizationKKK/): two seeds never share stages, nor two protocol versions."""
    from gnet.md import protocol

    return Path(cache) / f"md_{law}_v{protocol.VERSION}_seed{seed}"


def done_path(out, part: str) -> Path:
    """The ``.done`` marker of ``part`` in the run folder ``out``."""
    return Path(out) / "parts" / f"{part}.done"


def read_marker(path):
    """The JSON a resume marker at ``path`` holds, or None when there is no file or it is
    not JSON (then what it marks is computed again: a damaged marker, text that is not
    UTF-8 or not JSON, is reported as a warning naming the file)."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (ValueError, RecursionError) as exc:  # JSONDecodeError, UnicodeDecodeError
        log.warning("%s: damaged resume marker (%s); what it marks is computed again", path,
                    type(exc).__name__ if isinstance(exc, RecursionError) else exc)
        return None


def is_done(out, part: str) -> bool:
    """Whether ``part`` has a ``.done`` marker with the current :func:`part_versions`."""
    marker = read_marker(done_path(out, part))
    return marker is not None and marker.get("versions") == part_versions(part)


def _part_path(out, part: str) -> Path:
    return Path(out) / "parts" / f"{part}{records.SUFFIX}"


def part_key(part: str) -> dict:
    """The key of the record of ``part``: the part and :func:`part_versions`."""
    return {"part": part, "versions": part_versions(part)}


def load_part(out, part: str) -> dict | None:
    """The tables of a finished ``part`` (done marker with the current versions and a
    record that passes :func:`gnet.records.read_record`), or None (then it is computed)."""
    if not is_done(out, part):
        return None
    ok, tables = records.read_checked(_part_path(out, part), part_key(part), what="gnet paper")
    return tables if ok else None


def save_part(out, part: str, tables: dict) -> None:
    """Write the record of ``part`` (its tables); the caller writes the marker after it."""
    records.write_record(_part_path(out, part), tables, part_key(part))


def check_run(out: Path, preset, seed: int) -> dict:
    """The ``run.json`` of ``out`` (a new one when there is none); a folder holding a run
    of another preset or seed is refused (ValueError)."""
    info = read_run_json(out / "run.json")
    if info is not None:
        if info.get("preset") != preset.to_dict():
            raise ValueError(f"out: {str(out)!r} holds a run of the preset "
                             f"{info.get('preset', {}).get('name')!r} with other settings; "
                             f"use another --out folder for --{preset.name}")
        if info.get("seed", 0) != seed:
            raise ValueError(f"out: {str(out)!r} holds a run with --seed {info.get('seed', 0)}; "
                             f"use another --out folder for --seed {seed} (two seeds never "
                             "share a folder or its caches)")
        return info
    return {"command": "paper", "preset": preset.to_dict(), "seed": seed, "gnet": __version__,
            "parts": {}}
