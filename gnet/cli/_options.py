"""Option parsing shared by the commands (a ``_`` module: not a command itself).

Every option is checked by its argparse ``type`` while the command line is parsed, so a
bad value stops the command before anything is computed or written (argparse prints
``gnet <cmd>: error: argument --ly: expected an integer >= 10, got 4`` and exits
with status 2). :func:`add_lattice_arguments` gives the lattice commands (``gnet
elastic``, ``gnet qmodel``, ``gnet crossover``) one set of common options.
"""

from __future__ import annotations

import argparse
import math
import os
import warnings

#: Fewest lattice rows of the lattice commands: the paper's layer groups (rows 1-100,
#: 201-300, 401-500 of 500, scaled by ly/500) then keep at least two rows each.
LY_MIN = 10

#: Fewest lattice columns of the lattice commands. Every row carries the same total force
#: (F̄ = 1 means Σ_j δF(i, j) = 0), so Σ_j C_0(j) = 0 over the lx periodic lags: at lx = 2
#: this fixes C_0(1) = −1 and at lx = 3 C_0(1) = −1/2 whatever the springs (and at lx = 2
#: F(i, 1) = 2 − F(i, 0) makes P(F) symmetric about 1 by construction, which is what the
#: fits then describe). From lx = 4 the lags j = 0..lx/2 are not fixed by force balance
#: alone.
LX_MIN = 4

#: Layer groups of the lattice statistics (:func:`gnet.analysis.histograms.layer_groups`).
LAYER_GROUPS = ("top", "bulk", "bottom")


def default_workers() -> int:
    """Default ``--workers``: the cores this process may use (``os.sched_getaffinity``),
    or ``GNET_WORKERS`` when set (a positive integer; the test suite sets 1). Results
    never depend on the number of workers (gnet.ensemble)."""
    env = os.environ.get("GNET_WORKERS")
    if env is not None:
        try:
            value = int(env)
        except ValueError:
            value = 0
        if value < 1:
            raise ValueError(f"GNET_WORKERS: expected a positive integer, got {env!r}")
        return value
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _integer(text: str) -> int:
    """An integer from ``text``; integral floats such as ``2e6`` are accepted."""
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not math.isfinite(value) or not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    return int(value)


def int_at_least(minimum: int):
    """argparse ``type``: an integer >= ``minimum`` (``2e6`` reads as 2000000)."""
    def parse(text: str) -> int:
        value = _integer(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {value}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


def lattice_width(text: str) -> int:
    """argparse ``type`` of ``--lx``: an integer >= :data:`LX_MIN`, with the reason."""
    value = _integer(text)
    if value < LX_MIN:
        raise argparse.ArgumentTypeError(
            f"expected an integer >= {LX_MIN}, got {value}: every row carries the same total "
            f"force, so at lx < {LX_MIN} force balance alone fixes C_0(1) (-1 at lx = 2, "
            f"-1/2 at lx = 3) and the P(F) fits; the paper uses 16 and 128")
    return value


lattice_width.__name__ = f"integer >= {LX_MIN}"


def check_memory(what: str, peak: int, *, concurrent: int = 1, kept: int = 0,
                 realizations: int = 1, fix: str) -> int:
    """Refuse (ValueError) a run whose estimated memory exceeds this machine's physical
    memory, before anything is allocated or written; return the estimate in bytes.

    The estimate is ``peak`` bytes per realization for the ``concurrent`` ones running
    at once plus ``kept`` bytes per realization for the results the run holds until its
    tables are written. ``what`` names the options, ``fix`` says what to change."""
    need = peak * concurrent + kept * realizations
    have = physical_memory()
    if have is not None and need > have:
        parts = [f"{_gib(peak)} at the peak of a realization"
                 + ("" if concurrent == 1 else f", {concurrent} running at once")]
        if kept:
            parts.append(f"{_gib(kept)} of results kept per realization, {realizations} of them")
        raise ValueError(
            f"{what}: the run needs about {_gib(need)} of memory ({'; '.join(parts)}), but "
            f"this machine has {_gib(have)}; {fix}")
    return need


def physical_memory() -> int | None:
    """This machine's physical memory in bytes (``os.sysconf``), None where unknown."""
    import os

    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - non-POSIX
        return None


def _gib(nbytes: float) -> str:
    return f"{nbytes / 2**30:.3g} GiB"


def positive_float(text: str) -> float:
    """argparse ``type``: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def int_list(text: str) -> tuple[int, ...]:
    """argparse ``type``: comma-separated integers >= 0 (e.g. iteration labels 0,1,10)."""
    try:
        values = tuple(_integer(v.strip()) for v in text.split(",") if v.strip())
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated integers, got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}")
    if any(v < 0 for v in values):
        raise argparse.ArgumentTypeError(f"expected integers >= 0, got {text!r}")
    return values


def address(text: str) -> str:
    """argparse ``type``: a non-empty Dask scheduler address."""
    if not text.strip():
        raise argparse.ArgumentTypeError("empty address; give e.g. tcp://127.0.0.1:8786")
    return text


def add_lattice_arguments(p: argparse.ArgumentParser, *,
                          realizations_help: str = "independent random lattices averaged "
                          "over (default 50)",
                          progress_help: str = "hide the progress bars") -> None:
    """The options every lattice command has: ``--lx --ly --realizations --seed --workers
    --scheduler --out --no-figures --no-progress``."""
    p.add_argument("--lx", type=lattice_width, default=16,
                   help=f"columns, periodic, >= {LX_MIN} (narrower rows make C_0(j) a "
                        "consequence of force balance; default 16; the paper uses 16 and 128)")
    p.add_argument("--ly", type=int_at_least(LY_MIN), default=500,
                   help=f"rows, >= {LY_MIN} so that each layer group has two rows "
                        "(default 500)")
    p.add_argument("--realizations", type=int_at_least(1), default=50,
                   help=realizations_help)
    p.add_argument("--seed", type=int_at_least(0), default=0,
                   help="root seed, a non-negative integer (default 0)")
    p.add_argument("--workers", type=int_at_least(1), default=default_workers(),
                   help="local worker processes (default: the cores available; 1 runs in "
                   "this process)")
    p.add_argument("--scheduler", type=address, default=None, metavar="ADDRESS",
                   help="run on a Dask cluster at this address, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (created; also holds the saved realizations)")
    p.add_argument("--no-figures", action="store_true", help="write the tables only")
    p.add_argument("--no-progress", action="store_true", help=progress_help)


def add_run_options(p: argparse.ArgumentParser, *, workers_help: str, seed_help: str) -> None:
    """The options every long, resumable run takes: ``--workers`` (default: the cores),
    ``--seed``, ``--out`` and ``--no-progress``."""
    p.add_argument("--workers", type=int_at_least(1), default=default_workers(),
                   help=f"local worker processes for {workers_help} (default: the cores "
                   "available)")
    p.add_argument("--seed", type=int_at_least(0), default=0, help=seed_help)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (created; rerunning resumes from it)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")


def preset_option(preset: str) -> str:
    """The option that chose ``preset``, as a user types it: ``--quick``, ``--full``, or
    ``--preset NAME`` for the hidden test presets (there is no ``--tiny``)."""
    return f"--{preset}" if preset in ("quick", "full") else f"--preset {preset}"


def add_deprecated_alias(p: argparse.ArgumentParser, old: str, new: str, **kwargs) -> None:
    """Accept the option ``old`` as a deprecated name of ``new`` for one release: the same
    destination and ``kwargs`` (choices, type), and a DeprecationWarning naming ``new``."""
    class Alias(argparse.Action):
        def __call__(self, parser, namespace, values, option_string=None):
            warnings.warn(f"{old} is deprecated; use {new}", DeprecationWarning, stacklevel=2)
            setattr(namespace, self.dest, values)

    p.add_argument(old, dest=new.lstrip("-").replace("-", "_"), action=Alias,
                   default=argparse.SUPPRESS, help=f"deprecated name of {new}", **kwargs)


def plain(text: str | None) -> str | None:
    """Docstring text for ``--help``: reST roles and literals made plain
    (``:func:`gnet.io.read_packing``` → gnet.io.read_packing, ````x```` → x)."""
    import re

    if text is None:
        return None
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", text)
    return text.replace("``", "")
