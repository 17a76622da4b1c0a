"""Contacts and force chains followed across the frames of a run, by the file's particle ids.

:func:`trajectory` reads a sequence of :class:`~gnet.ForceNetwork` frames (those of
:func:`gnet.io.frames`, or any networks with ``meta["frame"]``) one at a time and returns
the tables that need more than one frame: how long every contact lives, how many of a
frame's contacts survive into the next frame, and how the force chains persist.

Conventions
-----------
* A **contact** is an unordered pair of particle ids (``net.id``, the ids the file gives;
  a wall by its wall id, :data:`~gnet.network.BOTTOM_WALL_ID` −1 and
  :data:`~gnet.network.TOP_WALL_ID` −2), never a pair of node indices: the nodes of a
  frame may come in any order. In the tables ``id_i < id_j``, so a wall is ``id_i``.
* A contact is **alive** in a frame when it bears a force there: the sum of the positive
  normal forces of its edges is > 0, as N_C counts contacts. Listed pairs that touch with
  zero force (a reader's ``negative_forces="zero"`` rows) and tensile edges are not
  alive. Several edges between the same two ids (a particle touching two wall particles
  that the reader merged into one wall node) are one contact, whose force is their sum.
* Forces are the networks' edge forces as the file gives them (file force units, or K·a_D
  for gnet's packings), not normalised by F̄ (which changes from frame to frame).
* "Next" and "consecutive" refer to the sequence given: when every tenth frame of a run is
  analysed, frame t + 1 is the next frame analysed, and a spell is a run of consecutive
  analysed frames.
* Streaming: the networks are read one at a time and none is kept. The state is one
  accumulator per distinct contact, the previous frame's contacts and chains, and one row
  per frame: memory O(distinct contacts + particles + frames), not O(frames × contacts).
"""

from __future__ import annotations

import numbers

import numpy as np
import pandas as pd

from gnet.analysis.mechanics import force_chains
from gnet.network import ForceNetwork
from gnet.schema import TRAJECTORY_TABLES

__all__ = ["Trajectory", "frame_contacts", "trajectory"]

#: Bits of a contact key that hold the larger id code (key = smaller code << _BITS |
#: larger code).
_BITS = 31
#: Meta keys of a frame's clock, in order of preference.
_CLOCKS = ("timestep", "time")


def trajectory(networks, *, chains: bool = True, angle: float = 45.0,
               min_length: int = 3) -> dict[str, pd.DataFrame]:
    """Contact lifetimes, contact survival and chain persistence over the frames of a run.

    Parameters
    ----------
    networks : iterable of ForceNetwork
        The frames, in increasing ``meta["frame"]`` (an int; :func:`gnet.io.frames` sets
        it), each with the file's particle ids (``net.id``, unique) and its clock,
        ``meta["timestep"]`` or ``meta["time"]`` (the first frame's choice, timestep if it
        has both, holds for every frame; a run with neither has no clock columns). Read
        lazily, one network at a time; a single ForceNetwork is a run of one frame.
    chains : bool
        Also follow the force chains (:func:`gnet.analysis.force_chains` on every frame,
        with ``angle`` and ``min_length``; the defaults are those of the ``chains`` table
        of :func:`gnet.analysis.packing.packing_tables`). The frames then need radii.
        False: ``chain_persistence`` is empty.
    angle, min_length : float, int
        The chain rule's parameters, see :func:`gnet.analysis.force_chains`.

    Returns
    -------
    dict of DataFrame
        Columns in the order of :data:`gnet.schema.TRAJECTORY_TABLES`, ``<clock>`` being
        ``timestep`` or ``time``:

        ``contacts_lifetime``: one row per contact alive in at least one frame, sorted by
        ``id_i``, ``id_j`` (``id_i < id_j``): ``first_frame``, ``last_frame``,
        ``first_<clock>``, ``last_<clock>``, ``frames_alive``, ``spells`` (separate runs
        of consecutive frames alive: 1 + the times it broke and re-formed), ``mean_force``
        and ``max_force`` over the frames alive (file force units).

        ``frames``: one row per frame: ``frame``, ``<clock>``, ``contacts`` (alive) and
        ``survival_next``, the share of them alive in the next frame too (1 for identical
        frames; NaN for the last frame or a frame without contacts).

        ``chain_persistence``: one row per force chain of every frame: ``frame``,
        ``<clock>``, ``chain`` (the chain id of :func:`~gnet.analysis.force_chains`, 0 =
        longest), ``size`` (particles), ``best_match`` (the chain of the next frame with
        the largest Jaccard overlap |A ∩ B| / |A ∪ B| of member ids, the smaller chain id
        on a tie; −1 when no chain shares a particle, or for the last frame) and
        ``jaccard`` (that overlap; 0 when none shares one, NaN for the last frame).

        Every table's ``attrs`` hold ``frames`` (the number of frames) and ``clock``.

    Raises
    ------
    ValueError
        No frame; a frame without ``meta["frame"]``, out of order or without the first
        frame's clock; a frame without particle ids, or with ids that are not unique.

    Examples
    --------
    Discs 7 and 9 on the bottom wall (id −1); their contact breaks in the second frame:

    >>> from gnet.network import packing_network
    >>> def frame(k, fn):
    ...     return packing_network([[1.0, 1.0], [3.0, 1.0]], [1.0, 1.0], [0, 0, 1],
    ...                            [1, -1, -1], fn, wall_y=(-2.0, 2.0), box_x=4.0,
    ...                            ids=[7, 9], meta={"frame": k, "timestep": 100 * k})
    >>> out = trajectory([frame(0, [1.0, 2.0, 2.0]), frame(1, [0.0, 3.0, 1.0])],
    ...                  chains=False)
    >>> out["frames"]["survival_next"].round(3).tolist()
    [0.667, nan]
    >>> out["contacts_lifetime"][["id_i", "id_j", "frames_alive", "mean_force"]]
       id_i  id_j  frames_alive  mean_force
    0    -1     7             2         2.5
    1    -1     9             2         1.5
    2     7     9             1         1.0
    """
    if isinstance(networks, ForceNetwork):
        networks = [networks]
    if not isinstance(chains, bool):
        raise TypeError(f"chains: expected True or False, got {chains!r}")
    run = Trajectory(chains=chains, angle=angle, min_length=min_length)
    for net in networks:
        run.add(net)
    if not run.stamps:
        raise ValueError("networks: no frame given; a trajectory needs at least one frame "
                         "(is the frame selection empty?)")
    return run.tables()


def frame_contacts(net: ForceNetwork, *, chains: bool = True, angle: float = 45.0,
                   min_length: int = 3) -> dict:
    """What :class:`Trajectory` takes of one frame, as plain arrays (a :mod:`gnet.records`
    tree), so that it can be computed where the frame is read (a worker process) and
    accumulated elsewhere (:meth:`Trajectory.add_frame`): ``meta`` (the frame's
    ``frame`` and clock), ``id`` (the file's particle ids, None without), ``i``, ``j``,
    ``force`` (the force-bearing edges, by node) and, with ``chains``, ``chains``
    (``label``, member ``nodes`` and ``size`` of the force chains) or ``chains_error``
    (why :func:`gnet.analysis.force_chains` refused the frame)."""
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    bearing = net.force > 0
    out = {"meta": {k: net.meta[k] for k in ("frame", *_CLOCKS) if k in net.meta},
           "id": None if net.id is None else np.asarray(net.id, dtype=np.int64),
           "i": net.i[bearing], "j": net.j[bearing], "force": net.force[bearing]}
    if chains:
        try:
            chain, table = force_chains(net, angle=angle, min_length=min_length)
        except ValueError as exc:
            out["chains_error"] = str(exc)
            return out
        label = chain.to_numpy()
        on = label >= 0
        out["chains"] = {"label": label[on], "nodes": chain.index.to_numpy()[on],
                         "size": np.bincount(label[on], minlength=len(table))}
    return out


class Trajectory:
    """The streaming state of :func:`trajectory`, what it keeps between frames: feed it
    the frames in order, as networks (:meth:`add`) or as :func:`frame_contacts` of them
    (:meth:`add_frame`), then ask for the :meth:`tables`. Parameters as
    :func:`trajectory`."""

    def __init__(self, *, chains: bool = True, angle: float = 45.0, min_length: int = 3):
        self.follow_chains, self.angle, self.min_length = chains, angle, min_length
        self.codes = _IdCodes()
        self.lifetimes = _Lifetimes()
        self.stamps: list[dict] = []
        self.clock: str | None = None
        self.previous_keys = np.empty(0, np.int64)
        self.previous_chains = None
        self.persistence: list[pd.DataFrame] = []

    @property
    def frames(self) -> int:
        """The number of frames taken so far."""
        return len(self.stamps)

    def add(self, net) -> None:
        """Take one frame (a ForceNetwork) into the accumulators."""
        if not isinstance(net, ForceNetwork):
            raise TypeError(f"networks: item {len(self.stamps)} is a {type(net).__name__}, "
                            "not a ForceNetwork")
        self.add_frame(frame_contacts(net, chains=self.follow_chains, angle=self.angle,
                                      min_length=self.min_length))

    def add_frame(self, part: dict) -> None:
        """Take one frame given as its :func:`frame_contacts` (computed with this
        trajectory's ``chains``, ``angle`` and ``min_length``)."""
        stamp = self._stamp(part["meta"])
        where = _label(stamp, self.clock)
        code = self.codes.of(_checked_ids(part["id"], where))
        keys, force = _contacts(part, code)
        k = len(self.stamps)
        self.lifetimes.add(k, keys, force)
        if k:
            self.stamps[-1]["survival_next"] = _survival(self.previous_keys, keys)
        self.stamps.append({**stamp, "contacts": int(keys.size), "survival_next": np.nan})
        self.previous_keys = keys
        if self.follow_chains:
            self._add_chains(part, code, stamp, where)

    def _stamp(self, meta: dict) -> dict:
        """The frame number and clock of a frame's ``meta``, checked against the frames
        before."""
        position = len(self.stamps)
        frame = meta.get("frame")
        if isinstance(frame, bool) or not isinstance(frame, numbers.Integral):
            raise ValueError(f"networks: item {position} has no integer meta['frame'] (got "
                             f"{frame!r}); gnet.io.frames numbers the frames of a run; for "
                             "networks of your own set meta={'frame': k, 'timestep': T}")
        if position == 0:
            self.clock = next((c for c in _CLOCKS if c in meta), None)
        elif frame <= self.stamps[-1]["frame"]:
            raise ValueError(f"networks: frame {frame} (item {position}) comes after frame "
                             f"{self.stamps[-1]['frame']}; frames must come in increasing "
                             "frame order, as gnet.io.frames yields them: sort them by "
                             "meta['frame']")
        stamp = {"frame": int(frame)}
        if self.clock is not None:
            if self.clock not in meta:
                raise ValueError(f"networks: frame {frame} has no meta['{self.clock}'], which "
                                 "the first frame has; the frames of one run share one clock")
            value = meta[self.clock]
            stamp[self.clock] = int(value) if self.clock == "timestep" else float(value)
        return stamp

    def _add_chains(self, part, code, stamp, where) -> None:
        """The chains of this frame; the persistence rows of the previous frame's."""
        if "chains_error" in part or "chains" not in part:
            exc = part.get("chains_error", "not in this frame's frame_contacts (computed "
                           "with chains=False)")
            raise ValueError(f"{where}: force chains: {exc} (chains=False follows the "
                             "contacts only)")
        c = part["chains"]
        current = (np.asarray(c["label"]), code[np.asarray(c["nodes"], dtype=np.int64)],
                   np.asarray(c["size"]))
        if self.previous_chains is not None:
            self.persistence.append(_persistence(*self.previous_chains, current))
        self.previous_chains = (stamp, current)

    def tables(self) -> dict[str, pd.DataFrame]:
        """The three tables, once every frame is in."""
        frames = pd.DataFrame(self.stamps)
        parts = list(self.persistence)
        if self.previous_chains is not None:
            parts.append(_persistence(*self.previous_chains, None))
        if not parts:
            first = {c: frames[c].to_numpy()[0] for c in frames.columns
                     if c not in ("contacts", "survival_next")}
            parts = [_persistence(first, _NO_CHAINS, None)]
        chains = pd.concat(parts, ignore_index=True)
        out = {"contacts_lifetime": self.lifetimes.table(self.codes.ids, frames, self.clock),
               "frames": frames, "chain_persistence": chains}
        for name, df in out.items():
            table = TRAJECTORY_TABLES[f"analyze/{name}.csv"]
            out[name] = df[table.names_with(df.columns)].reset_index(drop=True)
            out[name].attrs.update(frames=len(frames), clock=self.clock)
        out["chain_persistence"].attrs.update(chains=self.follow_chains, angle=self.angle,
                                              min_length=self.min_length)
        return out


def _label(stamp: dict, clock: str | None) -> str:
    """How messages name a frame: ``frame 3 (timestep 2500)``."""
    return f"frame {stamp['frame']}" + (f" ({clock} {stamp[clock]})" if clock else "")


def _checked_ids(ids, where: str) -> np.ndarray:
    """The particle ids of a frame, or a ValueError naming the frame and the fix."""
    if ids is None:
        raise ValueError(f"{where}: lifetimes need the file's particle ids: this network has "
                         "none (net.id is None). Read the run with gnet.io, whose readers keep "
                         "the file's ids, or build each frame with them "
                         "(gnet.network.packing_network(..., ids=...))")
    ids = np.asarray(ids, dtype=np.int64)
    values, counts = np.unique(ids, return_counts=True)
    if (counts > 1).any():
        bad = int(np.argmax(counts > 1))
        raise ValueError(f"{where}: lifetimes need the file's particle ids: id "
                         f"{int(values[bad])} names {int(counts[bad])} nodes. Ids must be "
                         "unique in a frame and name the same particle in every frame; a "
                         "file that renumbers its particles cannot be followed")
    return ids


class _IdCodes:
    """Dense codes 0, 1, ... of the particle ids seen so far, in order of first sight."""

    def __init__(self):
        self.ids = pd.Index(np.empty(0, np.int64))

    def of(self, ids: np.ndarray) -> np.ndarray:
        """The codes of ``ids`` (unique), new ids getting the next free codes."""
        code = self.ids.get_indexer(ids)
        new = code < 0
        if new.any():
            code[new] = len(self.ids) + np.arange(int(new.sum()))
            self.ids = self.ids.append(pd.Index(ids[new]))
        if len(self.ids) >= 1 << _BITS:
            raise ValueError(f"networks: more than 2^{_BITS} distinct particle ids")
        return code


def _contacts(part: dict, code: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The contacts alive in a frame (its :func:`frame_contacts`): their keys (sorted,
    unique; small code << _BITS | large code) and forces (the sum over each pair's
    force-bearing edges)."""
    force = np.asarray(part["force"], dtype=float)
    bearing = force > 0
    i, j = np.asarray(part["i"], dtype=np.int64), np.asarray(part["j"], dtype=np.int64)
    a, b = code[i[bearing]], code[j[bearing]]
    key = (np.minimum(a, b).astype(np.int64) << _BITS) | np.maximum(a, b)
    keys, inverse = np.unique(key, return_inverse=True)
    return keys, np.bincount(inverse.ravel(), weights=force[bearing], minlength=keys.size)


def _survival(before: np.ndarray, after: np.ndarray) -> float:
    """Share of the contact keys ``before`` that are in ``after`` (NaN for none)."""
    if before.size == 0:
        return float("nan")
    return float(np.isin(before, after, assume_unique=True).mean())


class _Lifetimes:
    """One accumulator per contact, in arrays sorted by contact key: the sequence
    positions of the first and last frame alive, frames alive, spells, Σ and max force."""

    def __init__(self):
        self.key = np.empty(0, np.int64)
        self.acc = {name: np.empty(0, dtype) for name, dtype in (
            ("first", np.int64), ("last", np.int64), ("alive", np.int64),
            ("spells", np.int64), ("total", float), ("peak", float))}

    def add(self, k: int, keys: np.ndarray, force: np.ndarray) -> None:
        """Frame ``k`` of the sequence, whose live contacts are ``keys`` (sorted) with
        ``force``."""
        pos = np.searchsorted(self.key, keys)
        known = pos < self.key.size
        known[known] = self.key[pos[known]] == keys[known]
        at, acc = pos[known], self.acc
        acc["spells"][at] += acc["last"][at] != k - 1
        acc["last"][at] = k
        acc["alive"][at] += 1
        acc["total"][at] += force[known]
        acc["peak"][at] = np.maximum(acc["peak"][at], force[known])
        new = ~known
        fresh = {"first": k, "last": k, "alive": 1, "spells": 1, "total": force[new],
                 "peak": force[new]}
        where = pos[new]
        self.key = np.insert(self.key, where, keys[new])
        for name, value in fresh.items():
            acc[name] = np.insert(acc[name], where, value)

    def table(self, ids: pd.Index, frames: pd.DataFrame, clock: str | None) -> pd.DataFrame:
        """``contacts_lifetime``: ids from the codes, frames from sequence positions."""
        small = ids.to_numpy()[self.key >> _BITS]
        large = ids.to_numpy()[self.key & ((1 << _BITS) - 1)]
        acc = self.acc
        df = pd.DataFrame({"id_i": np.minimum(small, large), "id_j": np.maximum(small, large)})
        for end in ("first", "last"):
            df[f"{end}_frame"] = frames["frame"].to_numpy()[acc[end]]
            if clock is not None:
                df[f"{end}_{clock}"] = frames[clock].to_numpy()[acc[end]]
        df["frames_alive"] = acc["alive"]
        df["spells"] = acc["spells"]
        df["mean_force"] = acc["total"] / acc["alive"]
        df["max_force"] = acc["peak"]
        return df.sort_values(["id_i", "id_j"], kind="stable")


#: The chains of a frame: (chain id of every member, member id codes, chain sizes).
_NO_CHAINS = (np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0, np.int64))


def _persistence(stamp: dict, chains: tuple, following: tuple | None) -> pd.DataFrame:
    """``chain_persistence`` rows of the frame ``stamp`` with ``chains``, matched to the
    chains ``following`` of the next frame (None: the last frame)."""
    size = chains[2]
    n = size.size
    best = np.full(n, -1, np.int64)
    jaccard = np.full(n, np.nan) if following is None else np.zeros(n)
    if following is not None and n and following[2].size:
        matched, overlap = _best_overlaps(chains, following)
        best[matched[0]], jaccard[matched[0]] = matched[1], overlap
    columns = {c: np.repeat(value, n) for c, value in stamp.items()}
    return pd.DataFrame({**columns, "chain": np.arange(n), "size": size, "best_match": best,
                         "jaccard": jaccard})


def _best_overlaps(chains: tuple, following: tuple):
    """For every chain of ``chains`` that shares a particle with a chain of ``following``
    (the next frame's): ((chains, best matches), their Jaccard overlaps); ties go to the
    smaller chain id."""
    label, members, size = chains
    label_next, members_next, size_next = following
    top = int(max(members.max(initial=-1), members_next.max(initial=-1))) + 1
    chain_next_of = np.full(top, -1, np.int64)
    chain_next_of[members_next] = label_next
    other = chain_next_of[members]
    shared = other >= 0
    pair, inter = np.unique(label[shared] * size_next.size + other[shared], return_counts=True)
    a, b = pair // size_next.size, pair % size_next.size
    overlap = inter / (size[a] + size_next[b] - inter)
    order = np.lexsort((b, -overlap, a))
    a, b, overlap = a[order], b[order], overlap[order]
    first = np.r_[True, a[1:] != a[:-1]]
    return (a[first], b[first]), overlap[first]
