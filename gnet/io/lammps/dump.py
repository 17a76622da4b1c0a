"""The snapshots of a LAMMPS text dump (``dump custom`` or ``dump local``): the ``ITEM:``
headers found and checked, one snapshot picked, its block parsed."""

from __future__ import annotations

import numpy as np

from gnet.io.text import FileFormatError, parse_block


def snapshots(path, lines: list[str], what: str) -> list[dict]:
    """The snapshots of a LAMMPS dump: a list of dicts with ``timestep``, ``n``,
    ``bounds`` (3×2 array), ``flags`` (3 str), ``columns`` (list of str), ``first`` (index
    of the first data line). ``what`` is ``"ATOMS"`` or ``"ENTRIES"``."""
    count_item = "NUMBER OF ATOMS" if what == "ATOMS" else "NUMBER OF ENTRIES"
    out = []
    k = 0
    cur: dict = {}
    while k < len(lines):
        s = lines[k].strip()
        if not s:
            k += 1
            continue
        if not s.startswith("ITEM:"):
            raise FileFormatError(path, f"expected an 'ITEM: ...' line, got {s[:40]!r}", k + 1)
        item = s[5:].strip()
        if item == "TIMESTEP":
            cur = _timestep_item(path, lines, k)
            k += 2
        elif item == count_item or item.startswith("NUMBER OF"):
            cur["n"] = _count_item(path, lines, k, item, what, count_item)
            k += 2
        elif item.startswith("BOX BOUNDS"):
            cur["bounds"], cur["flags"] = _box_item(path, lines, k, item)
            k += 4
        elif item.startswith(what):
            out.append(_data_item(path, lines, k, item, what, count_item, cur))
            k = out[-1]["first"] + cur["n"]
            cur = {}
        elif item.startswith("ATOMS") or item.startswith("ENTRIES"):
            other = "dump custom of atoms" if item.startswith("ATOMS") else "dump local"
            raise FileFormatError(path, f"'ITEM: {item.split()[0]}': this is a {other} file, "
                                  f"expected 'ITEM: {what}'", k + 1)
        else:  # ITEM: TIME, ITEM: UNITS, ... carry one value line
            k += 2
    if not out:
        raise FileFormatError(path, f"no 'ITEM: {what}' snapshot found; not a LAMMPS "
                              f"{'dump custom' if what == 'ATOMS' else 'dump local'} file")
    return out


def _need(path, lines, k, label):
    """An error unless line index ``k`` exists (the value lines of ``ITEM: label``)."""
    if k >= len(lines):
        raise FileFormatError(path, f"file ends after 'ITEM: {label}' (truncated file?)",
                              len(lines))


def _timestep_item(path, lines, k) -> dict:
    """A new snapshot from ``ITEM: TIMESTEP`` on line index ``k``: its integer timestep."""
    _need(path, lines, k + 1, "TIMESTEP")
    ts = lines[k + 1].split()
    if len(ts) != 1 or not ts[0].lstrip("-").isdigit():
        raise FileFormatError(path, f"timestep {lines[k + 1].strip()[:40]!r} is not an "
                              "integer", k + 2)
    return {"timestep": int(ts[0]), "line": k + 1}


def _count_item(path, lines, k, item, what, count_item) -> int:
    """The row count of ``ITEM: NUMBER OF ...`` on line index ``k`` (the other dump
    kind's count item is an error)."""
    if item != count_item:
        raise FileFormatError(path, f"found 'ITEM: {item}' where a {what.lower()} dump "
                              f"has 'ITEM: {count_item}' (is this the other dump file?)", k + 1)
    _need(path, lines, k + 1, item)
    nv = lines[k + 1].split()
    if len(nv) != 1 or not nv[0].isdigit():
        raise FileFormatError(path, f"count {lines[k + 1].strip()[:40]!r} is not a "
                              "non-negative integer", k + 2)
    return int(nv[0])


def _box_item(path, lines, k, item):
    """``ITEM: BOX BOUNDS [xy xz yz] f f f`` on line index ``k``: the (3, 2) bounds and
    the 3 boundary flags; a triclinic box must have zero tilt."""
    flags = item.split()[2:]
    tilt = len(flags) >= 3 and flags[:3] == ["xy", "xz", "yz"]
    if tilt:
        flags = flags[3:]
    if len(flags) != 3:
        flags = (flags + ["ff"] * 3)[:3]
    rows = []
    for m in range(3):
        _need(path, lines, k + 1 + m, item)
        try:
            vals = [float(v) for v in lines[k + 1 + m].split()]
        except ValueError:
            vals = []
        if len(vals) != (3 if tilt else 2) or not all(np.isfinite(vals)):
            raise FileFormatError(path, "box bounds line must hold "
                                  f"{3 if tilt else 2} finite numbers", k + 2 + m)
        if tilt and vals[2] != 0:
            raise FileFormatError(path, "triclinic box with a non-zero tilt: gnet "
                                  "handles orthogonal boxes only", k + 2 + m)
        rows.append(vals[:2])
    return np.array(rows), flags


def _data_item(path, lines, k, item, what, count_item, cur) -> dict:
    """The snapshot ``cur`` completed by its ``ITEM: ATOMS``/``ENTRIES`` header on line
    index ``k``: its ``columns``, ``first`` data line index and ``header_line``; the
    announced rows must all be there."""
    cols = item.split()[1:]
    if "n" not in cur or "timestep" not in cur:
        raise FileFormatError(path, f"'ITEM: {what}' before the snapshot's TIMESTEP and "
                              f"{count_item}", k + 1)
    if not cols:
        raise FileFormatError(path, f"'ITEM: {what}' names no columns", k + 1)
    first = k + 1
    last = first + cur["n"]
    if last > len(lines):
        raise FileFormatError(path, f"snapshot at timestep {cur['timestep']} announces "
                              f"{cur['n']} rows but the file ends after "
                              f"{len(lines) - first} (truncated file?)", len(lines))
    inner = next((m for m in range(first, last) if lines[m].startswith("ITEM:")), None)
    if inner is not None:
        raise FileFormatError(path, f"snapshot at timestep {cur['timestep']} announces "
                              f"{cur['n']} rows but has {inner - first}", inner + 1)
    snap = dict(cur, columns=cols, first=first, header_line=k + 1)
    snap.setdefault("bounds", None)
    snap.setdefault("flags", ["ff", "ff", "ff"])
    return snap


def pick_snapshot(path, snaps, timestep):
    if timestep is None:
        return snaps[-1]
    for s in snaps:
        if s["timestep"] == timestep:
            return s
    have = ", ".join(str(s["timestep"]) for s in snaps[:20])
    raise FileFormatError(path, f"no snapshot at timestep {timestep}; the file has {have}")


def block(path, lines, snap, what):
    if "data" in snap:  # a block parsed already (gnet.io.snapshots.read_block)
        return snap["data"]
    first = snap["first"]
    rows = lines[first:first + snap["n"]]
    return parse_block(path, rows, first + 1, len(snap["columns"]), what)
