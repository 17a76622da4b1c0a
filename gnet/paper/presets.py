"""The presets of ``gnet paper`` (:data:`PRESETS`) and what the pipelines' presets share:
the JSON form a run folder records (:class:`RecordedPreset`), the paper's iteration grid
and pressures, and the settings of the iterated networks."""

from __future__ import annotations

import dataclasses
import json

__all__ = ["CROSSOVER_SETTINGS", "GRID", "PAPER_STAGES", "PRESETS", "Preset", "RecordedPreset"]

#: The iterations whose P(F), P̃(q) a full-size run keeps: the grid of the n ↔ Π matching.
GRID = (0, 1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100)
#: The paper's 14 MD pressures Π/Π₀.
PAPER_STAGES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 35, 50, 100)

#: The settings of :func:`gnet.crossover.realization` of every iterated network of
#: ``gnet paper`` and ``gnet study`` (the top row sends its force, no elastic start,
#: tensile springs floored, the solver backend chosen by the solver).
CROSSOVER_SETTINGS = {"top": "sent", "elastic_n": 0, "tensile": "floor", "method": "auto"}


class RecordedPreset:
    """A frozen dataclass preset that a run folder records (``run.json``,
    ``study.json``) and compares with on a rerun."""

    def to_dict(self) -> dict:
        """The preset's fields as JSON values (tuples become lists)."""
        return json.loads(json.dumps(dataclasses.asdict(self)))


@dataclasses.dataclass(frozen=True)
class Preset(RecordedPreset):
    """Sizes and counts of a run of the whole paper.

    Attributes
    ----------
    name : str
    ly : int
        Lattice rows (the paper: 500).
    elastic : tuple of (lx, realizations)
        Elastic ensembles per distribution (the paper: (16, 50), (128, 25)).
    qmodel : tuple of (lx, realizations)
        q-model ensembles (uniform and gaussian q).
    crossover : tuple of (lx, realizations)
        Iterated ensembles (the paper: (16, 50), (128, 10)); the first is the main one
        (figures, matching), the others keep only n = 0 and the last n.
    n_iter : int
        Last iteration (the paper: 100).
    hist_n : tuple of int
        Iterations whose P(F), P̃(q) are kept: the grid of the n ↔ Π matching.
    md_n : int
        Discs per packing (the paper: 1024; a perfect square).
    md_stages : tuple of float
        Pressures Π/Π₀.
    md_realizations : int
        Independent linear-law packings per pressure.
    hertz_realizations : int
        Hertz-law packings (0: not run).
    seed_sets : int
        Independent seed sets (>= 1) of every part: set s > 0 uses the root seed
        :func:`gnet.seeds.seed_set_root` ``(seed, s)`` = ``seed + s * SEED_SET_STRIDE`` and
        stores its tables as ``seedset<s>_<name>``; every claim is evaluated on every set
        (:func:`gnet.claims.evaluate`): a value's error is the larger of its within-run
        sigma and its spread over the sets, and a row whose verdict differs between sets is
        inconclusive. ``quick``: 4, ``full``: 2.
    """

    name: str
    ly: int
    elastic: tuple
    qmodel: tuple
    crossover: tuple
    n_iter: int
    hist_n: tuple
    md_n: int
    md_stages: tuple
    md_realizations: int
    hertz_realizations: int
    seed_sets: int = 1


#: The presets of ``gnet paper``: ``quick`` (default, minutes), ``full`` (the paper's
#: sizes and counts) and ``tiny`` (seconds; for tests, hidden from the CLI help).
PRESETS = {
    "tiny": Preset("tiny", ly=30, elastic=((8, 3),), qmodel=((8, 3),), crossover=((8, 3),),
                   n_iter=10, hist_n=(0, 1, 2, 5, 10), md_n=64, md_stages=(1, 10),
                   md_realizations=1, hertz_realizations=0),
    "quick": Preset("quick", ly=500, elastic=((16, 50),), qmodel=((16, 50),),
                    crossover=((16, 20),), n_iter=100, hist_n=GRID, md_n=256,
                    md_stages=PAPER_STAGES, md_realizations=6, hertz_realizations=2,
                    seed_sets=4),
    "full": Preset("full", ly=500, elastic=((16, 50), (128, 25)), qmodel=((16, 50), (128, 25)),
                   crossover=((16, 50), (128, 10)), n_iter=100, hist_n=GRID, md_n=1024,
                   md_stages=PAPER_STAGES, md_realizations=4, hertz_realizations=2,
                   seed_sets=2),
}
