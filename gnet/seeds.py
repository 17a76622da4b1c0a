"""The seeds of the pipelines: one table of spawn keys, one function.

A pipeline (``gnet elastic``, ``gnet paper``, ``gnet study``) has one root seed, a
non-negative integer. Each of its random streams is the ``numpy.random.SeedSequence``
whose entropy is ``[seed, *words, *index]`` (:func:`seed_for`, words from :data:`STREAMS`);
:func:`gnet.ensemble.run` then spawns child i of it for realization i. The table:

==================  ===================  ============================================
stream              entropy              index
==================  ===================  ============================================
``elastic``         ``[seed, d]``        d: the distribution's position in
                                         :data:`gnet.lattice.DISTRIBUTIONS`
``qmodel``          ``[seed, 101, i]``   i: the position of ``q_dist`` in
                                         :data:`gnet.qmodel.Q_DISTRIBUTIONS`
``md``              ``[seed, 102, i]``   i: the position of the law in :data:`MD_LAWS`
``crossover``       ``[seed, 103]``      none
``study_networks``  ``[seed, 0]``        none
``study_packings``  ``[seed, 1]``        none
==================  ===================  ============================================

Collisions. A SeedSequence ignores trailing zero words of its entropy:
``SeedSequence([s, 0])`` draws the numbers of ``SeedSequence(s)``. Hence ``elastic``
d = 0 (``uniform-k``) and ``study_networks`` draw the numbers of the plain root ``s``
(those of ``gnet crossover --seed s``; the saved realizations still differ, their keys
holding the entropy), which is why the streams of ``gnet paper`` other than ``elastic``
start with a word >= 101:
within one run of ``gnet paper`` no two streams share an entropy, and none is
``[seed]`` padded with zeros. The study's two streams never meet ``gnet paper``'s in
one folder.

Seed sets. ``gnet paper --full`` runs its lattice parts for further independent roots:
seed set s uses the root :func:`seed_set_root` ``(seed, s)`` = ``seed + s *``
:data:`SEED_SET_STRIDE` in place of ``seed`` (set 0 is the run's root).

These seeds are results: every saved realization's key holds its entropy, and every
table depends on them. The table is fixed; a new stream takes a new first word.
"""

from __future__ import annotations

import numpy as np

from gnet._validate import as_int

__all__ = ["MD_LAWS", "SEED_SET_STRIDE", "STREAMS", "seed_for", "seed_set_root"]

#: stream -> (the words between the root seed and the index, the names of the index
#: words) of the stream's entropy (see the module docstring).
STREAMS = {
    "elastic": ((), ("distribution",)),
    "qmodel": ((101,), ("q_dist",)),
    "md": ((102,), ("law",)),
    "crossover": ((103,), ()),
    "study_networks": ((0,), ()),
    "study_packings": ((1,), ()),
}

#: The MD force laws in the order of the ``md`` stream's index.
MD_LAWS = ("linear", "hertz")

#: Offset between the root seeds of the seed sets of ``gnet paper``.
SEED_SET_STRIDE = 1_000_003


def seed_for(stream: str, seed: int, *index: int) -> np.random.SeedSequence:
    """The SeedSequence of ``stream`` (a key of :data:`STREAMS`) for the root ``seed``:
    entropy ``[seed, *words, *index]`` with ``words, names = STREAMS[stream]`` and one
    index word per name.

    >>> seed_for("qmodel", 0, 1).entropy
    [0, 101, 1]
    """
    if stream not in STREAMS:
        raise ValueError(f"stream: unknown stream {stream!r}; choose from {list(STREAMS)}")
    seed = as_int("seed", seed, minimum=0)
    words, names = STREAMS[stream]
    if len(index) != len(names):
        raise ValueError(f"index: the stream {stream!r} takes the index {names}, got {index!r}")
    words = [seed, *words, *(as_int(n, i, minimum=0) for n, i in zip(names, index))]
    return np.random.SeedSequence(words)


def seed_set_root(seed: int, seed_set: int) -> int:
    """The root seed of seed set ``seed_set`` of a run with root ``seed``:
    ``seed + seed_set * SEED_SET_STRIDE``."""
    return as_int("seed", seed, minimum=0) + \
        as_int("seed_set", seed_set, minimum=0) * SEED_SET_STRIDE
