"""The options of :func:`gnet.analysis.packing.packing_tables`, grouped by what they
govern: the rattler rule (:class:`RattlerOptions`), the ranges and bins of the statistics
(:class:`StatisticsOptions`), and the two optional analyses, the scalar model
(:class:`ScalarOptions`) and the mechanics (:class:`MechanicsOptions`), each given as
its options to ask for it (None: not computed).

The keywords ``packing_tables`` took before (``keep_rattlers``, ``friction``,
``min_contacts``, ``force_tol``, ``j_max``, ``k_max``, ``tol``, ``dr``, ``r_max``,
``bin_width_F``, ``bin_width_q``, ``scalar=True``, ``mechanics=True``,
``mechanics_nets``) still work for one release, each with a ``DeprecationWarning``
naming its new spelling (:data:`FLAT_OPTIONS`). :func:`table_options` turns such flat
options (the ``analysis`` record of ``gnet analyze``'s run.json) into the grouped
keywords without a warning.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gnet.analysis.packing.pairs import TOLERANCE

#: Default histogram bin widths of F and q (bins start at multiples of them).
DEFAULT_BIN_WIDTH = {"F": 0.1, "q": 0.05}


@dataclass(frozen=True, kw_only=True)
class RattlerOptions:
    """The rattler rule of every packing and whether the samples keep the rattlers.

    Attributes
    ----------
    friction : {"auto", "yes", "no"}
    min_contacts : int or None
        The rule, :func:`~gnet.analysis.packing.rattler_rule` (default: from each
        packing's metadata or tangential forces; a packing whose friction is unknown
        needs ``friction="yes"|"no"`` when the rule depends on it, a ValueError
        otherwise).
    force_tol : float
        See :func:`~gnet.analysis.packing.find_rattlers`.
    keep : bool
        Keep rattlers in the samples (they are always excluded from F̄).
    """

    friction: str = "auto"
    min_contacts: int | None = None
    force_tol: float = 0.0
    keep: bool = False


@dataclass(frozen=True, kw_only=True)
class StatisticsOptions:
    """The ranges and bins of the statistics.

    Attributes
    ----------
    j_max, k_max, tol : see :func:`~gnet.analysis.packing.pair_correlation`.
    dr, r_max : see :func:`~gnet.analysis.packing.bottom_K1`.
    bin_width_F, bin_width_q : float
        Histogram bin widths (bins start at multiples of them; > 0).
    """

    j_max: int = 10
    k_max: int = 10
    tol: float = TOLERANCE
    dr: float = 0.5
    r_max: float = 20.0
    bin_width_F: float = DEFAULT_BIN_WIDTH["F"]
    bin_width_q: float = DEFAULT_BIN_WIDTH["q"]


@dataclass(frozen=True, kw_only=True)
class ScalarOptions:
    """Ask for the scalar-model tables (:func:`~gnet.analysis.packing.scalar_model` on
    each packing, with the rattler rule of :class:`RattlerOptions`). It has no options
    of its own: ``scalar=ScalarOptions()`` adds the tables, None leaves them out."""


@dataclass(frozen=True, kw_only=True)
class MechanicsOptions:
    """Ask for the mechanics (:mod:`gnet.analysis.mechanics`) of every packing.

    Attributes
    ----------
    nets : sequence of ForceNetwork, optional
        The networks the mechanics are computed on, one per packing: the true geometry
        of a wall made of particles, ``gnet.io.read_packing(..., walls="particles")``
        (two views of a wall: F and q see it flat, the mechanics see its particles).
        Their particles are matched to those of the packings by file id. Default: the
        packings themselves.
    """

    nets: Sequence | None = None


#: Each flat keyword of :func:`~gnet.analysis.packing.packing_tables` before the option
#: groups: ``(group keyword, field)``; ``scalar`` and ``mechanics`` were flags.
FLAT_OPTIONS = {
    "keep_rattlers": ("rattlers", "keep"),
    "friction": ("rattlers", "friction"),
    "min_contacts": ("rattlers", "min_contacts"),
    "force_tol": ("rattlers", "force_tol"),
    **{name: ("statistics", name)
       for name in ("j_max", "k_max", "tol", "dr", "r_max", "bin_width_F", "bin_width_q")},
    "scalar": ("scalar", None),
    "mechanics": ("mechanics", None),
    "mechanics_nets": ("mechanics", "nets"),
}
GROUPS = {"rattlers": RattlerOptions, "statistics": StatisticsOptions,
          "scalar": ScalarOptions, "mechanics": MechanicsOptions}


def new_spelling(name: str) -> str:
    """How the flat keyword ``name`` is spelled now, for the warning."""
    group, field = FLAT_OPTIONS[name]
    cls = GROUPS[group].__name__
    if field is None:
        return f"{group}={cls}() (None for none)"
    return f"{group}={cls}({field}=...)"


def table_options(**flat) -> dict:
    """The keywords of :func:`~gnet.analysis.packing.packing_tables` for options given
    flat by their former keywords (:data:`FLAT_OPTIONS`), no warning: ``rattlers`` and
    ``statistics`` always, ``scalar`` when ``scalar`` is true, ``mechanics`` when
    ``mechanics`` is true (with ``mechanics_nets`` as its ``nets``). An unknown keyword
    is a TypeError."""
    unknown = sorted(set(flat) - set(FLAT_OPTIONS))
    if unknown:
        raise TypeError(f"packing_tables() got unexpected keyword argument(s) {unknown}; its "
                        "options are nets, pressures, labels, rattlers, statistics, scalar "
                        "and mechanics (gnet.analysis.packing.options)")
    out = {group: GROUPS[group](**{field: flat[name] for name, (g, field) in
                                   FLAT_OPTIONS.items() if g == group and name in flat})
           for group in ("rattlers", "statistics")}
    if flat.get("scalar"):
        out["scalar"] = ScalarOptions()
    if flat.get("mechanics"):
        out["mechanics"] = MechanicsOptions(nets=flat.get("mechanics_nets"))
    return out


def resolved_options(given: dict, old: dict) -> dict:
    """The four option groups of a call of ``packing_tables``: ``given`` its keywords
    ``rattlers``, ``statistics``, ``scalar``, ``mechanics`` (None, an options object, or
    for ``scalar``/``mechanics`` a deprecated bool), ``old`` its deprecated flat keywords.
    Every deprecated spelling warns, naming the new one; a flat keyword updates the group
    given beside it. Defaults: ``RattlerOptions()``, ``StatisticsOptions()``, None, None."""
    flat = dict(old)
    given = dict(given)
    for flag in ("scalar", "mechanics"):
        if isinstance(given[flag], bool | np.bool_):
            flat[flag] = bool(given.pop(flag))
    for name in flat:
        if name in FLAT_OPTIONS:
            value = f"{flat[name]!r}" if name in ("scalar", "mechanics") else "..."
            warnings.warn(f"packing_tables({name}={value}) is deprecated; pass "
                          f"{new_spelling(name)}", DeprecationWarning, stacklevel=3)
    grouped = table_options(**flat)
    out = {}
    for group, cls in GROUPS.items():
        mine = given.get(group)
        if mine is not None and not isinstance(mine, cls):
            raise TypeError(f"packing_tables({group}=...): expected a {cls.__name__} or None, "
                            f"got {type(mine).__name__}; e.g. {group}={cls.__name__}()")
        fields = {f: flat[n] for n, (g, f) in FLAT_OPTIONS.items()
                  if g == group and f is not None and n in flat}
        if mine is not None:
            out[group] = dataclasses.replace(mine, **fields)
        else:
            out[group] = grouped.get(group)
    return out
