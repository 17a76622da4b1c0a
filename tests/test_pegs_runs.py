"""A PeGS2 run of one adjacency file per frame (adjacencyMatrix's Step09-000K_Adjacency.txt,
K = 2, 3, 4, in data/pegs_real/step09/adjacency) with particleTrack's tracked centres of
frames 1-4 (particle_positions.txt): the same frames as the one adjacency list of the
run (Adjacency_list.txt, whose rows of frame K are the file of frame K byte for byte)."""

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.cli import main
from gnet.io import FileFormatError, frames_of

STEP09 = Path(__file__).resolve().parents[1] / "data" / "pegs_real" / "step09"
CENTRES = STEP09 / "particle_positions.txt"


def test_the_per_frame_files_are_the_frames_of_the_adjacency_list():
    rows = np.loadtxt(STEP09 / "Adjacency_list.txt", delimiter=",")
    for k in (2, 3, 4):
        mine = np.loadtxt(STEP09 / "adjacency" / f"Step09-000{k}_Adjacency.txt", delimiter=",")
        np.testing.assert_array_equal(mine, rows[rows[:, 0] == k])


@pytest.mark.parametrize("contacts", ["adjacency", "adjacency/Step09-*_Adjacency.txt"])
def test_one_adjacency_file_per_frame_is_a_run(contacts, caplog):
    caplog.set_level(logging.ERROR)
    run = frames_of(CENTRES, STEP09 / contacts)
    whole = frames_of(CENTRES, STEP09 / "Adjacency_list.txt")
    assert [f.value for f in run.frames] == [1, 2, 3, 4]
    assert run.frames[0].missing.startswith("no adjacency file of this frame")
    for a, b in zip(run.frames[1:], whole.frames[1:]):
        x, y = run.read(a), whole.read(b)
        assert x.meta["frame"] == y.meta["frame"] and x.meta["time"] == a.value
        for f in ("pos", "radius", "i", "j", "force", "ft", "id"):
            np.testing.assert_array_equal(getattr(x, f), getattr(y, f))


def test_the_cli_run_over_per_frame_files_agrees_with_the_list(tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    outs = {}
    for name, more in (("files", ["--contacts", str(STEP09 / "adjacency")]), ("list", [])):
        outs[name] = tmp_path / name
        assert main(["analyze", str(STEP09), *more, "--frames", "all", "--friction", "yes",
                     "--no-figures", "--no-progress", "--out", str(outs[name])]) == 0
    frames = pd.read_csv(outs["files"] / "frames.csv")
    assert frames["status"].tolist() == ["missing", "analysed", "analysed", "analysed"]
    adjacency = np.loadtxt(STEP09 / "Adjacency_list.txt", delimiter=",")
    for _, f in frames.iloc[1:].iterrows():  # every disc-disc contact is listed twice
        at = adjacency[adjacency[:, 0] == f["time"]]
        pairs = {tuple(sorted(r)) for r in at[:, 1:3].astype(int) if r[1] > 0}
        walls = int((at[:, 2] == -1).sum())
        assert f["N"] == 29 and f["N_C"] <= len(pairs) + walls
    for table in ("particles", "packings", "histogram_F"):
        a, b = (pd.read_csv(outs[n] / f"{table}.csv") for n in ("files", "list"))
        pd.testing.assert_frame_equal(a, b[b["frame"] >= 1].reset_index(drop=True))


def test_per_frame_files_need_tracked_centres():
    with pytest.raises(FileFormatError, match="needs the tracked centres of every frame"):
        frames_of(STEP09 / "particles" / "Step09-0002_centers.txt", STEP09 / "adjacency")


def test_graphml_of_a_run_is_its_last_analysed_frame(tmp_path, caplog):
    """--graphml over --frames all: the network of the last frame with that frame's F, q
    (main's gnet analyze failed here: it indexed every frame's particles by node)."""
    networkx = pytest.importorskip("networkx")
    caplog.set_level(logging.ERROR)
    out = tmp_path / "out"
    assert main(["analyze", str(STEP09), "--frames", "all", "--friction", "yes", "--graphml",
                 "--no-figures", "--no-progress", "--out", str(out)]) == 0
    g = networkx.read_graphml(out / "network_step09.graphml")
    run = frames_of(STEP09)
    net = run.read(run.frames[-1])
    assert g.number_of_nodes() == net.n_nodes and g.number_of_edges() == net.n_edges
    parts = pd.read_csv(out / "particles.csv")
    last = parts[parts["frame"] == 3].set_index("node")
    for node, data in g.nodes(data=True):
        if "F" in data:
            assert data["F"] == pytest.approx(last.loc[int(node), "F"], rel=1e-12)
