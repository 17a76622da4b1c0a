"""Reading policies: every option that decides how a packing file is read, defined and
validated here once.

A reader's entry point turns its options into a :class:`ReadPolicy` (the checks run in
its constructor); the stages of :mod:`gnet.io.assemble` take the checked policy and do
not look at the raw values again. The CLI takes its choices and its ``--gap-tolerance``
parser from this module too, so a user sees the same rule and the same message wherever
a value enters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Accepted values of every reader's ``down`` option for 2D packings.
DOWNS = ("+y", "-y")
#: ... and for 3D packings: the sign and the axis (z by default, y possible).
DOWNS_3D = ("+z", "-z", "+y", "-y")
#: Accepted values of every reader's ``negative_forces`` option (:class:`ReadPolicy`).
NEGATIVE_FORCES = ("zero", "drop", "error")
#: Accepted values of :func:`gnet.io.assemble.assemble`'s ``duplicates``.
DUPLICATES = ("error", "average")
#: Default relative gap tolerance: a contact whose surfaces are further apart than this
#: fraction of a_i + a_j is reported as an error.
GAP_TOLERANCE = 0.25


def check_gap_tolerance(gap_tolerance):
    """``gap_tolerance`` as a float, or None (no gap check); anything else but a finite
    number >= 0 is a ValueError. 0 refuses any gap between listed contacts."""
    if gap_tolerance is None:
        return None
    ok = isinstance(gap_tolerance, (int, float, np.integer, np.floating)) and not isinstance(
        gap_tolerance, (bool, np.bool_))
    if not ok or not (np.isfinite(gap_tolerance) and gap_tolerance >= 0):
        raise ValueError(f"gap_tolerance: expected None (no gap check) or a finite number >= 0 "
                         f"(the largest surface gap of a listed contact, as a fraction of "
                         f"a_i + a_j), got {gap_tolerance!r}")
    return float(gap_tolerance)


def parse_gap_tolerance(text: str):
    """The CLI's ``--gap-tolerance``: 'off' (or 'none') is None, otherwise the rule of
    :func:`check_gap_tolerance` (a finite number >= 0)."""
    if str(text).strip().lower() in ("off", "none"):
        return None
    try:
        return check_gap_tolerance(float(text))
    except ValueError:
        raise ValueError(f"--gap-tolerance: expected a finite number >= 0 or 'off', got "
                         f"{text!r}") from None


def check_negative_forces(policy):
    """``policy`` if it is one of :data:`NEGATIVE_FORCES`, else a ValueError."""
    if policy not in NEGATIVE_FORCES:
        raise ValueError(f"negative_forces: expected one of {NEGATIVE_FORCES} ('zero': a "
                         f"tensile normal force becomes 0, the contact is kept as touching but "
                         f"not force-bearing; 'drop': the contact is removed; 'error': the "
                         f"file is refused), got {policy!r}")
    return policy


def check_duplicates(duplicates):
    """``duplicates`` if it is one of :data:`DUPLICATES`, else a ValueError."""
    if duplicates not in DUPLICATES:
        raise ValueError(f"duplicates: expected 'error' or 'average', got {duplicates!r}")
    return duplicates


def check_down(down: str, dim: int = 2) -> str:
    """``down`` if it is valid for a ``dim``-dimensional packing: "+y"/"-y" in 2D (the
    compression axis is y), "+z"/"-z" (or "+y"/"-y") in 3D, the letter naming the
    compression axis and the sign saying whether the file's coordinate along it points
    down (+) or up (−, gravity along −axis)."""
    if dim == 3:
        if down not in DOWNS_3D:
            raise ValueError(f"down: expected '+z' (z points down, gnet's 3D convention) or "
                             f"'-z' (z points up, gravity along -z) for a 3D packing (or "
                             f"'+y'/'-y' for y as its axis), got {down!r}")
        return down
    if down not in DOWNS:
        hint = ("; '+z'/'-z' name the axis of a 3D packing, and this one is 2D"
                if down in DOWNS_3D else "")
        raise ValueError(f"down: expected '+y' (y points down, gnet's convention) or '-y' "
                         f"(y points up, gravity along -y), got {down!r}{hint}")
    return down


def check_down_option(down, dim_hint: int | None = None):
    """A reader's ``down`` option before the file tells its dimension: None (the format's
    default) or a value valid in 2D or in 3D. ``dim_hint`` is the dimension the option
    is checked for (default: 3 when ``down`` names z, else 2)."""
    if down is None:
        return None
    return check_down(down, dim_hint or (3 if down in ("+z", "-z") else 2))


def check_wall_types(wall_types) -> tuple[int, ...]:
    """The LAMMPS reader's ``wall_types`` as a tuple of atom types: None or empty (no wall
    particles), one integer, or a list of integers (LAMMPS atom types are integers >= 1).
    A string (``"abc"``, ``"2,3"``) is a ValueError that shows the form to use."""
    if wall_types is None:
        return ()
    items = [wall_types] if isinstance(wall_types, (int, np.integer)) else wall_types
    try:
        if isinstance(items, (str, bytes)):
            raise TypeError
        items = list(items)
        bad = [t for t in items if isinstance(t, (bool, np.bool_))
               or not isinstance(t, (int, np.integer, float, np.floating))
               or t != int(t) or t < 1]
    except (TypeError, ValueError, OverflowError):
        bad = [wall_types]
    if bad:
        raise ValueError(f"wall_types: expected LAMMPS atom types, integers >= 1, as a list "
                         f"(wall_types=[2] or [2, 3]; CLI --wall-types 2,3), got "
                         f"{wall_types!r}")
    return tuple(int(t) for t in items)


@dataclass(frozen=True)
class ReadPolicy:
    """The checked reading policies shared by every reader.

    Attributes
    ----------
    gap_tolerance : float or None
        Largest surface gap of a listed contact, as a fraction of a_i + a_j (finite,
        >= 0); None skips the check (:func:`check_gap_tolerance`).
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces: "zero" keeps the contact as touching but not
        force-bearing, "drop" removes it, "error" refuses the file
        (:func:`check_negative_forces`).
    """

    gap_tolerance: float | None = GAP_TOLERANCE
    negative_forces: str = "zero"

    def __post_init__(self):
        object.__setattr__(self, "gap_tolerance", check_gap_tolerance(self.gap_tolerance))
        check_negative_forces(self.negative_forces)
