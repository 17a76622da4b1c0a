"""PeGS2's multi-frame files read one frame at a time (gnet.io.pegs_index): the same
networks as reading the whole files, one indexing pass per file, and the whole-file path
(with its messages) for files the index cannot serve."""

from pathlib import Path

import numpy as np
import pytest

from gnet.io import FileFormatError, pegs, pegs_index, read_pegs

STEP09 = Path(__file__).resolve().parents[1] / "data" / "pegs_real" / "step09"
CENTRES, ADJ = STEP09 / "particle_positions.txt", STEP09 / "Adjacency_list.txt"


def _same(a, b):
    for name in ("id", "pos", "radius", "i", "j", "force", "kind"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(a.ft, b.ft)
    assert a.meta == b.meta


def _whole(monkeypatch):
    monkeypatch.setattr(pegs, "frame_index", lambda path, fields: None)


def test_every_frame_equals_the_whole_file_read_and_reads_no_whole_file(monkeypatch):
    frames = [int(f) for f in np.unique(np.loadtxt(ADJ, delimiter=",", usecols=0))]
    assert len(frames) > 1
    by_index = {f: read_pegs(CENTRES, ADJ, frame=f) for f in frames}
    with monkeypatch.context() as m:
        _whole(m)
        for f in frames:
            _same(by_index[f], read_pegs(CENTRES, ADJ, frame=f))
    # the indexed path never reads a whole file
    monkeypatch.setattr(pegs, "read_lines", lambda path: pytest.fail(f"read {path} whole"))
    _same(read_pegs(CENTRES, ADJ, frame=frames[-1]), by_index[frames[-1]])


def test_one_pass_per_file(monkeypatch, tmp_path):
    adj = tmp_path / "Adjacency_list.txt"
    adj.write_bytes(ADJ.read_bytes())
    scans = []
    real = pegs_index._scan
    monkeypatch.setattr(pegs_index, "_scan", lambda p, k: scans.append(p.name) or real(p, k))
    for f in (1, 2, 3, 4):
        read_pegs(CENTRES, adj, frame=f)
    assert scans.count("Adjacency_list.txt") == 1
    index = pegs_index.frame_index(adj, 5)
    # the spans are exactly each frame's rows, by their first field
    lines = adj.read_bytes().splitlines(keepends=True)
    for f, span in index.spans.items():
        body = adj.read_bytes()[span.start:span.stop].splitlines()
        assert all(int(line.split(b",")[0]) == f for line in body)
        assert lines[span.line - 1].startswith(f"{f},".encode())
    assert sum(len(adj.read_bytes()[s.start:s.stop].splitlines())
               for s in index.spans.values()) == len(lines)


def test_a_file_the_index_cannot_serve_is_read_whole(tmp_path):
    rows = ADJ.read_text().splitlines(keepends=True)
    shuffled = tmp_path / "shuffled.txt"  # frame 1's rows split by the others
    shuffled.write_text("".join(rows[1:] + rows[:1]))
    assert pegs_index.frame_index(shuffled, 5) is None
    back = read_pegs(CENTRES, shuffled, frame=1)
    assert back.n_edges == read_pegs(CENTRES, ADJ, frame=1).n_edges
    cut = tmp_path / "cut.txt"  # no final newline: the whole-file reader's message
    cut.write_text(ADJ.read_text().rstrip("\n"))
    assert pegs_index.frame_index(cut, 5) is None
    with pytest.raises(FileFormatError, match="does not end with a newline"):
        read_pegs(CENTRES, cut, frame=1)


def test_a_frame_in_neither_index_gets_the_readers_message():
    with pytest.raises(FileFormatError, match="no frame 99"):
        read_pegs(CENTRES, ADJ, frame=99)
