"""gnet.analysis.trajectory: contacts and force chains followed by particle ids over the
frames of a run: lifetimes, spells and survival of a hand-made three-frame run counted by
hand, identical frames, invariance under renumbering the nodes, refusals, streaming, and
a real LAMMPS run (data/lammps_real/run_2d) against counts from its networks and a
set-based reference of the chain overlaps."""

import gc
import logging
import weakref
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import ForceNetwork
from gnet.analysis import force_chains, trajectory
from gnet.io import read_lammps
from gnet.network import packing_network
from gnet.schema import TRAJECTORY_TABLES

RUN = Path(__file__).resolve().parents[1] / "data" / "lammps_real" / "run_2d"
IDS = [10, 20, 30, 40]
#: Hand-made frames: (timestep, contacts as (id, id, force)); −1 bottom wall, −2 top.
HAND = [
    (0, [(10, 20, 1.0), (20, 30, 2.0), (30, -1, 3.0), (10, 40, 0.0)]),
    (100, [(20, 10, 3.0), (30, -1, 1.0), (40, -2, 2.0), (20, 30, 0.0)]),
    (200, [(10, 20, 2.0), (30, 20, 4.0), (30, -1, 2.0), (30, -1, 3.0)]),
]


def _frame(frame, timestep, contacts, ids=IDS):
    """A packing of four discs (ids ``ids``) between walls with the given id contacts."""
    index = {pid: k for k, pid in enumerate(ids)}
    index.update({-1: -1, -2: -2})
    pos = [[1.0, 2.0], [3.0, 2.0], [3.0, 4.0], [1.0, 4.0]]
    i, j, fn = [], [], []
    for a, b, f in contacts:
        a, b = (b, a) if a < 0 else (a, b)          # packing_network: walls in j
        i.append(index[a])
        j.append(index[b])
        fn.append(f)
    return packing_network(pos, np.ones(4), i, j, fn, wall_y=(0.0, 6.0), box_x=8.0,
                           ids=ids, meta={"frame": frame, "timestep": timestep})


def _hand():
    return [_frame(k, ts, c) for k, (ts, c) in enumerate(HAND)]


def _renumbered(net: ForceNetwork, seed: int) -> ForceNetwork:
    """``net`` with its nodes permuted, its edges shuffled and half of them reversed (the
    tangential force, on end i, changes sign with them): the same packing."""
    rng = np.random.default_rng(seed)
    perm = rng.permutation(net.n_nodes)            # new node k is old node perm[k]
    new_of = np.argsort(perm)
    order = rng.permutation(net.n_edges)
    flip = rng.random(net.n_edges) < 0.5
    i, j = net.i[order], net.j[order]
    i, j = np.where(flip, j, i), np.where(flip, i, j)
    ft = None if net.ft is None else net.ft[order] * np.where(flip, -1.0, 1.0)[:, None]
    return ForceNetwork(pos=net.pos[perm], i=new_of[i], j=new_of[j],
                        stiffness=net.stiffness[order], force=net.force[order],
                        kind=net.kind[perm], radius=net.radius[perm], id=net.id[perm],
                        overlap=None if net.overlap is None else net.overlap[order], ft=ft,
                        box_x=net.box_x, axis=net.axis, meta=net.meta)


def _lifetimes(out) -> dict:
    life = out["contacts_lifetime"]
    return {(r.id_i, r.id_j): (r.first_frame, r.last_frame, r.frames_alive, r.spells,
                               r.mean_force, r.max_force) for r in life.itertuples()}


def test_hand_made_run_lifetimes_spells_and_survival():
    out = trajectory(_hand(), chains=False)
    # (first, last, frames alive, spells, mean force, max force), counted by hand: 20-30
    # breaks in frame 1 (its row there has zero force) and re-forms; 10-40 only touches;
    # 30 touches the bottom wall twice in frame 2 (two wall discs merged): one contact, 5
    assert _lifetimes(out) == {
        (-2, 40): (1, 1, 1, 1, 2.0, 2.0),
        (-1, 30): (0, 2, 3, 1, 3.0, 5.0),
        (10, 20): (0, 2, 3, 1, 2.0, 3.0),
        (20, 30): (0, 2, 2, 2, 3.0, 4.0),
    }
    life = out["contacts_lifetime"]
    assert life[["first_timestep", "last_timestep"]].values.tolist() == [
        [100, 100], [0, 200], [0, 200], [0, 200]]
    frames = out["frames"]
    assert frames["contacts"].tolist() == [3, 3, 3]
    np.testing.assert_allclose(frames["survival_next"], [2 / 3, 2 / 3, np.nan])
    assert frames["timestep"].tolist() == [0, 100, 200]
    assert life["frames_alive"].sum() == frames["contacts"].sum()
    assert out["chain_persistence"].empty and out["chain_persistence"].attrs["chains"] is False


def test_tables_have_the_schema_columns():
    out = trajectory(_hand())
    for name, df in out.items():
        table = TRAJECTORY_TABLES[f"analyze/{name}.csv"]
        assert list(df.columns) == table.names_with(df.columns), name
        assert df.attrs["frames"] == 3 and df.attrs["clock"] == "timestep"
    timed = [net.replace(meta={"frame": k, "time": 0.5 * k}) for k, net in enumerate(_hand())]
    out = trajectory(timed, chains=False)
    assert list(out["frames"].columns) == ["frame", "time", "contacts", "survival_next"]
    assert {"first_time", "last_time"} <= set(out["contacts_lifetime"].columns)
    assert out["contacts_lifetime"]["last_time"].max() == 1.0
    bare = [net.replace(meta={"frame": 10 * k}) for k, net in enumerate(_hand())]
    out = trajectory(bare)
    assert list(out["frames"].columns) == ["frame", "contacts", "survival_next"]
    assert list(out["chain_persistence"].columns) == ["frame", "chain", "size", "best_match",
                                                      "jaccard"]
    assert out["contacts_lifetime"]["last_frame"].max() == 20
    assert out["frames"].attrs["clock"] is None


def test_identical_frames_survive_whole():
    net = _real([60000])[0]
    same = [net.replace(meta={**net.meta, "frame": k, "timestep": 100 * k}) for k in range(3)]
    out = trajectory(same)
    np.testing.assert_array_equal(out["frames"]["survival_next"], [1.0, 1.0, np.nan])
    life = out["contacts_lifetime"]
    assert (life["frames_alive"] == 3).all() and (life["spells"] == 1).all()
    np.testing.assert_allclose(life["mean_force"], life["max_force"], rtol=1e-14)
    chains = out["chain_persistence"]
    n = len(force_chains(net)[1])
    assert n > 0 and len(chains) == 3 * n
    head = chains[chains["frame"] < 2]
    assert (head["best_match"] == head["chain"]).all() and (head["jaccard"] == 1.0).all()
    last = chains[chains["frame"] == 2]
    assert (last["best_match"] == -1).all() and last["jaccard"].isna().all()


def test_ids_not_node_indices_are_followed():
    nets = _real([2500, 5000, 7500])
    out = trajectory(nets)
    renumbered = [_renumbered(net, seed) for seed, net in enumerate(nets)]
    moved = trajectory(renumbered)
    for name in ("contacts_lifetime", "frames"):
        pd.testing.assert_frame_equal(moved[name], out[name], check_exact=False, rtol=1e-12)
    # force_chains numbers chains of equal length by node order: compare them by members
    assert _chains_by_members(moved["chain_persistence"], renumbered) == _chains_by_members(
        out["chain_persistence"], nets)
    # the hand-made run with the discs listed in another order
    order = [2, 0, 3, 1]
    shuffled = [_frame(k, ts, c, ids=[IDS[o] for o in order]) for k, (ts, c) in enumerate(HAND)]
    assert _lifetimes(trajectory(shuffled, chains=False)) == _lifetimes(
        trajectory(_hand(), chains=False))


def test_refusals_name_the_frame_and_the_fix():
    hand = _hand()
    bare = hand[1].replace(id=None)
    with pytest.raises(ValueError, match=r"frame 1 \(timestep 100\): lifetimes need the "
                                         r"file's particle ids: this network has none"):
        trajectory([hand[0], bare])
    twice = hand[1].replace()
    object.__setattr__(twice, "id", np.array([10, 20, 20, 40, -1, -2]))  # behind its back
    with pytest.raises(ValueError, match=r"frame 1 .*particle ids: id 20 names 2 nodes"):
        trajectory([hand[0], twice])
    with pytest.raises(ValueError, match=r"frame 0 \(item 2\) comes after frame 2; frames "
                                         "must come in increasing frame order"):
        trajectory([hand[1], hand[2], hand[0]])
    with pytest.raises(ValueError, match="frame 1 .* comes after frame 1"):
        trajectory([hand[0], hand[1], hand[1]])
    with pytest.raises(ValueError, match=r"no frame given"):
        trajectory([])
    with pytest.raises(ValueError, match=r"no frame given"):
        trajectory(iter(()))
    with pytest.raises(ValueError, match=r"item 1 has no integer meta\['frame'\]"):
        trajectory([hand[0], hand[1].replace(meta={"timestep": 100})])
    with pytest.raises(ValueError, match=r"frame 1 has no meta\['timestep'\]"):
        trajectory([hand[0], hand[1].replace(meta={"frame": 1})])
    with pytest.raises(TypeError, match="item 1 is a str, not a ForceNetwork"):
        trajectory([hand[0], "frame"])
    with pytest.raises(ValueError, match=r"frame 0 \(timestep 0\): force chains: .*no radii.*"
                                         r"chains=False follows the contacts only"):
        trajectory([hand[0].replace(radius=None)])
    one = trajectory(hand[0], chains=False)
    assert one["frames"]["contacts"].tolist() == [3]
    assert np.isnan(one["frames"]["survival_next"].iloc[0])


def test_streams_without_keeping_the_networks():
    alive = []

    def frames():
        for k, step in enumerate([2500, 5000, 7500, 10000, 60000]):
            net = _read(step)
            gc.collect()
            # the frame before the last one handed out is no longer held
            assert all(ref() is None for ref in alive[:-1]), f"frame {k}: networks kept"
            alive.append(weakref.ref(net))
            yield net

    out = trajectory(frames())
    assert len(out["frames"]) == 5


def _read(timestep: int) -> ForceNetwork:
    """The snapshot ``timestep`` of the LAMMPS run, numbered as a frame of the whole run
    (one every 2500 steps)."""
    logging.disable(logging.WARNING)   # step 0 has no wall contacts; tensile rows zeroed
    try:
        net = read_lammps(RUN / "particles.dump", RUN / "contacts.local", timestep=timestep,
                          wall_types=[2], columns="i,j,fn,dx,dy,dist,tx,ty")
    finally:
        logging.disable(logging.NOTSET)
    return net.replace(meta={**net.meta, "frame": timestep // 2500})


def _real(timesteps) -> list[ForceNetwork]:
    return [_read(ts) for ts in timesteps]


def _pair_forces(net) -> dict:
    """{(smaller id, larger id): Σ force} over the force-bearing edges of ``net``."""
    bearing = net.force > 0
    a, b = net.id[net.i[bearing]], net.id[net.j[bearing]]
    df = pd.DataFrame({"a": np.minimum(a, b), "b": np.maximum(a, b), "f": net.force[bearing]})
    return df.groupby(["a", "b"])["f"].sum().to_dict()


def _reference_lifetimes(forces: list[dict], frames: list[int]) -> dict:
    """The lifetimes of :func:`_lifetimes`, pair by pair from the per-frame dicts."""
    out = {}
    for pair in set().union(*forces):
        alive = [k for k, f in enumerate(forces) if pair in f]
        values = [forces[k][pair] for k in alive]
        spells = 1 + sum(b != a + 1 for a, b in zip(alive, alive[1:]))
        out[pair] = (frames[alive[0]], frames[alive[-1]], len(alive), spells,
                     float(np.mean(values)), float(max(values)))
    return out


def _chain_sets(net) -> list[set]:
    chain, table = force_chains(net)
    ids = net.id[chain.index.to_numpy()]
    return [set(ids[chain.to_numpy() == c].tolist()) for c in table["chain"]]


def _chains_by_members(persistence: pd.DataFrame, nets) -> set:
    """The rows of ``chain_persistence`` with each chain and its best match named by its
    member ids: (frame, members, size, members of the best match, jaccard)."""
    sets = {net.meta["frame"]: _chain_sets(net) for net in nets}
    frames = sorted(sets)
    out = set()
    for r in persistence.itertuples():
        nxt = frames.index(r.frame) + 1
        match = sets[frames[nxt]][r.best_match] if r.best_match >= 0 else None
        out.add((r.frame, frozenset(sets[r.frame][r.chain]), r.size,
                 None if match is None else frozenset(match),
                 None if np.isnan(r.jaccard) else round(r.jaccard, 12)))
    return out


def test_real_run_against_its_networks():
    steps = [0, 2500, 5000, 7500, 10000, 60000]
    nets = _real(steps)
    out = trajectory(nets)
    frames, life = out["frames"], out["contacts_lifetime"]
    forces = [_pair_forces(net) for net in nets]
    assert frames["timestep"].tolist() == steps
    assert frames["frame"].tolist() == [s // 2500 for s in steps]
    assert frames["contacts"].tolist() == [len(f) for f in forces]
    # the run has listed pairs of zero force and discs on two floor discs (one contact)
    assert any((net.force == 0).any() for net in nets[1:])
    assert sum(int((net.force > 0).sum()) for net in nets) > frames["contacts"].sum()
    assert life["frames_alive"].sum() == frames["contacts"].sum()
    got = _lifetimes(out)
    ref = _reference_lifetimes(forces, frames["frame"].tolist())
    assert got.keys() == ref.keys()
    for pair, row in ref.items():
        assert got[pair][:4] == row[:4], pair
        np.testing.assert_allclose(got[pair][4:], row[4:], rtol=1e-12)
    assert (life["spells"] > 1).any()
    pairs = [set(f) for f in forces]
    expected = [len(a & b) / len(a) if a else np.nan for a, b in zip(pairs, pairs[1:])]
    np.testing.assert_allclose(frames["survival_next"], expected + [np.nan])


def test_real_run_chain_persistence_matches_a_set_reference():
    nets = _real([2500, 5000, 7500, 10000])
    chains = trajectory(nets)["chain_persistence"]
    sets = [_chain_sets(net) for net in nets]
    rows = []
    for k, (now, nxt) in enumerate(zip(sets, sets[1:] + [None])):
        for c, members in enumerate(now):
            if nxt is None:
                rows.append((k + 1, c, len(members), -1, np.nan))
                continue
            overlaps = [len(members & m) / len(members | m) for m in nxt]
            best = int(np.argmax(overlaps)) if overlaps and max(overlaps) > 0 else -1
            rows.append((k + 1, c, len(members), best, overlaps[best] if best >= 0 else 0.0))
    got = chains[["frame", "chain", "size", "best_match", "jaccard"]]
    ref = pd.DataFrame(rows, columns=got.columns)
    pd.testing.assert_frame_equal(got, ref, check_dtype=False)
