"""The PeGS2 reader on PeGS2's own output (data/pegs_real/step09, see data/README.md): the
sample run of PeGS2 on its four Step09 test images, 29 photoelastic discs in a box, tracked
(particle_positions.txt: frame,id,x,y,r,edge) with the compiled Adjacency_list.txt
(frame,id1,id2,ft,fn; wall -1). Counts are redone here with pandas from the raw files."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.analysis.packing import contact_summary
from gnet.cli import main
from gnet.io import FileFormatError, detect_format, read_packing, read_pegs, write_pegs
from gnet.io.pegs import RECIPE

STEP09 = Path(__file__).resolve().parents[1] / "data" / "pegs_real" / "step09"
POS = STEP09 / "particle_positions.txt"
ADJ = STEP09 / "Adjacency_list.txt"


def raw(frame):
    """Expected counts of one frame, from the raw files (pandas only)."""
    pos = pd.read_csv(POS, header=None, names=["frame", "id", "x", "y", "r", "edge"])
    adj = pd.read_csv(ADJ, header=None, names=["frame", "id1", "id2", "ft", "fn"])
    pos, adj = pos[pos.frame == frame], adj[adj.frame == frame]
    edge = pos.set_index("id")["edge"]
    disc = adj[adj.id2 != -1].assign(a=lambda d: d[["id1", "id2"]].min(axis=1),
                                     b=lambda d: d[["id1", "id2"]].max(axis=1))
    pairs = disc.groupby(["a", "b"])["fn"].mean()  # both fits of a contact averaged
    wall = adj[adj.id2 == -1]
    flag = edge.loc[wall.id1].to_numpy()
    walls = wall[np.abs(flag) == 2]
    fn = np.concatenate([pairs.to_numpy(), walls.fn.to_numpy()])
    return {"N": len(pos), "pairs": pairs, "walls": walls, "side": int((np.abs(flag) == 1).sum()),
            "bottom": walls[flag[np.abs(flag) == 2] == 2], "fn": fn}


@pytest.mark.parametrize("frame", [1, 2, 3, 4])
def test_tracked_frames_counts(frame):
    r = raw(frame)
    net = read_pegs(POS, ADJ, frame=frame)
    s = contact_summary(net)
    assert s["N"] == r["N"] == 29
    assert s["N_C_discs"] == int((r["pairs"] > 0).sum())
    assert s["N_C_walls"] == int((r["walls"].fn > 0).sum())
    assert net.meta["side_wall_contacts_dropped"] == r["side"] > 0
    assert net.meta["frame"] == frame and net.meta["edge_flags"]
    neg = r["fn"] < 0
    nf = net.meta["negative_forces"]
    assert nf["count"] == int(neg.sum())
    assert nf["share"] == pytest.approx(np.abs(r["fn"][neg]).sum() / np.abs(r["fn"]).sum())
    assert (net.force >= 0).all()


def test_walls_follow_the_edge_flags():
    r = raw(1)
    net = read_pegs(POS, ADJ, frame=1)
    bottom, top = (np.flatnonzero(net.kind == k)[0] for k in (4, 3))
    on_bottom = (net.i == bottom) | (net.j == bottom)
    on_top = (net.i == top) | (net.j == top)
    assert on_bottom.sum() == len(r["bottom"]) == 2  # discs 7 and 18: edge 2, image bottom
    assert on_top.sum() == len(r["walls"]) - 2 == 3  # discs 12, 22, 28: edge -2
    assert net.force[on_bottom].sum() == pytest.approx(r["bottom"].fn.sum())
    disc = net.kind < 3
    assert net.pos[top, 1] < net.pos[disc, 1].min() < net.pos[disc, 1].max() < net.pos[bottom, 1]
    flipped = read_pegs(POS, ADJ, frame=1, down="-y")  # y up: edge 2 is then the top
    top2 = np.flatnonzero(flipped.kind == 3)[0]
    assert int(((flipped.i == top2) | (flipped.j == top2)).sum()) == 2


def test_ids_not_in_row_order_and_untracked_centres(tmp_path):
    rows = POS.read_text().splitlines()
    shuffled = [rows[k] for k in np.random.default_rng(5).permutation(len(rows))]
    (tmp_path / "pos.txt").write_text("\n".join(shuffled) + "\n")
    a = read_pegs(POS, ADJ, frame=3)
    b = read_pegs(tmp_path / "pos.txt", ADJ, frame=3)
    np.testing.assert_allclose(np.sort(a.force), np.sort(b.force))
    assert contact_summary(a) == contact_summary(b)
    # frame 1: the untracked 4-column centres (ids = line order) are the tracked ones
    c = read_pegs(STEP09 / "particles" / "Step09-0001_centers.txt", ADJ, frame=1)
    assert contact_summary(c) == contact_summary(read_pegs(POS, ADJ, frame=1))


def test_frame_is_required_and_checked():
    with pytest.raises(FileFormatError, match=r"several frames \(1, 2, 3, 4 in both\); choose "
                       r"one with frame= \(CLI --frame\)"):
        read_pegs(POS, ADJ)
    with pytest.raises(FileFormatError, match="no frame 9; frames in both files: 1, 2, 3, 4"):
        read_pegs(POS, ADJ, frame=9)


def test_centres_of_another_id_order_are_caught():
    # PeGS2 writes tracked ids into Step09-0002_Adjacency.txt; its centres file is in
    # detection order: pairing the two is the classic mistake
    with pytest.raises(FileFormatError, match=r"Step09-0002_Adjacency.txt: line 54: particle 12 "
                       r"has a wall contact .* edge flag 0 .*particle_positions.txt with frame="):
        read_pegs(STEP09 / "particles" / "Step09-0002_centers.txt",
                  STEP09 / "adjacency" / "Step09-0002_Adjacency.txt")


def test_gap_error_names_the_option_that_relaxes_it():
    with pytest.raises(FileFormatError, match=r"outlines are 7.469 px apart .*cdParams.dtol .*"
                       r"--gap-tolerance 0.0725") as err:
        read_pegs(POS, ADJ, frame=1, gap_tolerance=0)
    assert "same frame" not in str(err.value)  # a small gap: no talk of mixed-up files
    assert read_pegs(POS, ADJ, frame=1, gap_tolerance=0.0726).n_edges > 0


def test_pegs1_dense_matrix_is_refused_with_advice(tmp_path):
    m = np.zeros((29, 29))
    m[0, 1] = m[1, 0] = 0.02
    np.savetxt(tmp_path / "adj.txt", m, delimiter=",")
    with pytest.raises(FileFormatError, match=r"5 columns frame, id1, id2, ft, fn; .*29×29 .*PeGS "
                       r"1.0's dense force matrix, which gnet does not read"):
        read_pegs(POS, tmp_path / "adj.txt", frame=1)


def test_writer_follows_pegs2_layout(tmp_path):
    net = read_pegs(POS, ADJ, frame=2)
    write_pegs(net, tmp_path / "x_centers.txt", tmp_path / "x_Adjacency.txt", frame=2)
    cen = pd.read_csv(tmp_path / "x_centers.txt", header=None)
    adj = pd.read_csv(tmp_path / "x_Adjacency.txt", header=None)
    assert cen.shape[1] == 4 and adj.shape[1] == 5
    assert set(cen[3]) <= {-2, 0, 2}
    back = read_pegs(tmp_path / "x_centers.txt", tmp_path / "x_Adjacency.txt")
    np.testing.assert_allclose(np.sort(back.force), np.sort(net.force), rtol=1e-12)


def test_one_analyze_call(tmp_path):
    assert detect_format(STEP09) == "pegs"
    assert read_packing(STEP09, frame=4).meta["frame"] == 4
    # frictional discs: the 3-contact rattler rule would remove all
    assert main(["analyze", str(STEP09), "--frame", "1", "--min-contacts", "2",
                 "--out", str(tmp_path), "--no-figures"]) == 0
    pk = pd.read_csv(tmp_path / "packings.csv")
    assert pk["N"].tolist() == [29] and pk["N_C"].tolist() == [30]
    assert "--frame" in RECIPE and "--gap-tolerance" in RECIPE
