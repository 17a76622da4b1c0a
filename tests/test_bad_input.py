"""Bad input answered by a gnet message or a documented policy ."""

import json
import re
import time

import numpy as np
import pytest

import gnet
from gnet import crossover, laplacian, lattice
from gnet.cli import main
from gnet.network import packing_network


# ---------------------------------------------------------------- extreme stiffness
def test_lattice_forces_do_not_depend_on_a_common_factor_of_k():
    rng = np.random.default_rng(0)
    kl, kr = rng.uniform(0.1, 1, (9, 4)), rng.uniform(0.1, 1, (9, 4))
    ref = lattice.elastic(4, 10, k_left=kl, k_right=kr)
    for c in (1e308, 1e-300, 3.0):
        net = lattice.elastic(4, 10, k_left=kl * c, k_right=kr * c)
        np.testing.assert_allclose(net.force, ref.force, rtol=1e-13, atol=1e-13)
        assert net.meta["dY"] * c == pytest.approx(ref.meta["dY"], rel=1e-13)
        np.testing.assert_array_equal(net.stiffness, np.column_stack(
            [(kl * c).ravel(), (kr * c).ravel()]).ravel())
    # scaling by powers of two is exact: bit for bit the same forces
    two = lattice.elastic(4, 10, k_left=kl * 2.0**40, k_right=kr * 2.0**40)
    np.testing.assert_array_equal(two.force, ref.force)


def test_unrepresentable_results_are_errors_not_zeros_or_infs():
    with pytest.raises(ValueError, match="need displacements beyond the float range"):
        lattice.elastic(4, 10, k_left=np.full((9, 4), 1e-308), k_right=np.full((9, 4), 1e-308))
    chain = gnet.ForceNetwork(pos=[[0, 0], [0, 1], [0, 2], [0, 3]], i=[0, 1, 2], j=[1, 2, 3],
                              stiffness=[1e308] * 3)
    with pytest.raises(ValueError, match="edge forces: k·\\(y_i − y_j\\) exceeds the float "
                                         "range on 3 edge\\(s\\) \\(first: edge 0"):
        laplacian.solve(chain, {0: 1e10, 3: 0.0})


# ---------------------------------------------------------------- ForceNetwork.meta
@pytest.mark.parametrize("meta, match", [
    ({"f": object()}, "meta: the value of key 'f' is not JSON-serializable"),
    ({"ok": 1, "nested": {"g": {1, 2}}}, "meta: the value of key 'nested'"),
    ({3: "x"}, "meta: key 3 is a int; keys must be strings"),
    ([("a", 1)], "meta: expected a dict"),
])
def test_meta_must_be_json(meta, match):
    with pytest.raises(ValueError, match=match):
        gnet.ForceNetwork(pos=[[0, 0], [0, 1]], i=[0], j=[1], meta=meta)


def test_meta_with_numpy_values_round_trips(tmp_path):
    net = gnet.ForceNetwork(pos=[[0, 0], [0, 1]], i=[0], j=[1],
                            meta={"n": np.int64(3), "a": np.arange(2), "x": float("nan")})
    back = gnet.ForceNetwork.read_csv(net.write_csv(tmp_path / "net"))
    assert back.meta["n"] == 3 and back.meta["a"] == [0, 1] and np.isnan(back.meta["x"])


# ---------------------------------------------------------------- node_forces
def test_node_forces_refuses_an_unsolved_lattice():
    net = lattice.geometry(4, 5)
    with pytest.raises(ValueError, match="node_forces: the network was never solved.*"
                                         "gnet.laplacian.solve"):
        gnet.node_forces(net)
    solved = lattice.solve_lattice(net)
    assert gnet.node_forces(solved).F.mean() == pytest.approx(1.0, rel=1e-12)


def test_node_forces_accepts_a_solved_network_with_zero_forces():
    """Both ends held at the same height: solved, and every force is genuinely 0."""
    net = gnet.ForceNetwork(pos=[[0, 0], [0, 1], [0, 2]], i=[0, 1], j=[1, 2], scalar=True)
    sol = laplacian.solve(net, {0: 0.0, 2: 0.0})
    assert not np.any(sol.force)
    np.testing.assert_array_equal(gnet.node_forces(sol).F, 0.0)


def test_node_forces_accepts_an_unloaded_packing_read_from_a_file(tmp_path):
    net = packing_network([[1.0, 1.0], [3.0, 1.0]], [1.0, 1.0], [0, 0, 1], [1, -1, -1],
                          [0.0, 0.0, 0.0], box_x=8.0, wall_y=(-1.0, 2.0))
    back = gnet.ForceNetwork.read_csv(net.write_csv(tmp_path / "packing"))
    assert back.displacement is None and not back.scalar
    np.testing.assert_array_equal(gnet.node_forces(back).F, 0.0)


# ---------------------------------------------------------------- CLI
def _fails(argv, capsys, out):
    """Run ``gnet argv --out out``; return stderr after asserting exit code 2 and no --out."""
    try:
        code = main(argv + ["--out", str(out)])
    except SystemExit as exc:  # argparse refusals
        code = exc.code
    assert code == 2
    assert not out.exists(), "a refused run must not leave its --out folder behind"
    return capsys.readouterr().err


@pytest.mark.parametrize("lx, c01", [("2", "-1 at lx = 2"), ("3", "-1/2 at lx = 3")])
def test_elastic_refuses_widths_that_force_balance_alone_decides(tmp_path, capsys, lx, c01):
    err = _fails(["elastic", "--lx", lx], capsys, tmp_path / "o")
    assert f"argument --lx: expected an integer >= 4, got {lx}" in err and c01 in err


def test_row_sum_constraint_fixes_C01_below_the_minimum_width():
    """Why the minimum is 4: at lx = 2 and 3 C_0(1) is -1 and -1/2 whatever the springs."""
    from gnet.analysis.correlations import correlation, fluctuations

    for lx, expected in ((2, -1.0), (3, -0.5)):
        F = np.stack([gnet.node_forces(lattice.elastic(lx, 12, dist="uniform-k", seed=s))
                      .F.to_numpy().reshape(12, lx) for s in range(3)])
        c = correlation(fluctuations(F)[:, 1:-1], k_max=0)
        assert c.loc[(c.k == 0) & (c.j == 1), "C"].item() == pytest.approx(expected, abs=1e-9)


def test_elastic_refuses_a_lattice_larger_than_memory(tmp_path, capsys):
    err = _fails(["elastic", "--lx", "100000000000", "--no-progress"], capsys, tmp_path / "o")
    assert "--lx 100000000000 --ly 500: the run needs about" in err
    assert "GiB of memory" in err and "but this machine has" in err and "Traceback" not in err


def test_memory_check_compares_the_estimate_with_the_machine(tmp_path, capsys, monkeypatch):
    from gnet.cli import _options

    assert lattice.memory_estimate(100, 1000) == lattice.BYTES_PER_NODE * 100_000
    monkeypatch.setattr(_options, "physical_memory", lambda: 2**27)  # a 128 MiB machine
    err = _fails(["elastic", "--lx", "100", "--ly", "1000", "--workers", "2"], capsys,
                 tmp_path / "o")
    peak = lattice.BYTES_PER_NODE * 100_000 / 2**30
    assert f"{peak:.3g} GiB at the peak of a realization, 2 running at once" in err
    assert "this machine has 0.125 GiB" in err and "fewer --workers" in err
    monkeypatch.setattr(_options, "physical_memory", lambda: 2**40)
    assert _options.check_memory("x", 2**30, concurrent=2, kept=10, realizations=3,
                                 fix="") == 2**31 + 30


def test_md_blow_up_is_a_message(tmp_path, capsys):
    out = tmp_path / "o"
    code = main(["md", "--n", "16", "--stages", "1", "--pi0", "1e6", "--no-figures",
                 "--no-progress", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "gnet md: error: the MD run blew up (blow-up at step 1" in err
    assert "lower --pi0 (or use --pi0 auto)" in err and "fresh --out" in err


@pytest.mark.parametrize("argv, match", [
    (["--n", "99"], "n: expected a perfect square >= 4"),
    (["--n", "16", "--mu", "-1"], "mu: expected a finite number >= 0"),
    (["--n", "16", "--stages", "1,-2"], "stages: pressure ratios must be finite and > 0"),
    (["--n", "16", "--pi0", "-3"], "--pi0: expected a finite number > 0"),
])
def test_md_validates_before_creating_the_folder(tmp_path, capsys, argv, match):
    assert match in _fails(["md", *argv], capsys, tmp_path / "o")


@pytest.mark.parametrize("text, why", [
    ("{not json", "not valid JSON"),
    ("[1, 2]", "expected a JSON object with the entries 'pi0' and 'iterations'"),
    ('{"pi0": -1.0, "iterations": []}', "'pi0' is not a number > 0"),
    ('{"iterations": []}', "expected a JSON object with the entries"),
])
def test_md_names_a_broken_reference_json(tmp_path, capsys, text, why):
    out = tmp_path / "o"
    out.mkdir()
    (out / "reference.json").write_text(text)
    code = main(["md", "--n", "16", "--stages", "1", "--no-figures", "--no-progress",
                 "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert f"{str(out / 'reference.json')!r} is broken ({why}" in err
    assert "remove the file to recompute Π₀, or use a fresh --out" in err
    # nothing written (the lock file of the refused run's --out stays, by design)
    assert sorted(p.name for p in out.iterdir()) == [".gnet.lock", "reference.json"]


def test_md_accepts_a_reference_json_as_compress_writes_it(tmp_path):
    from gnet.md.protocol import check_reference

    path = tmp_path / "reference.json"
    path.write_text(json.dumps({"pi0": 3.1e-4, "target_delta_R": 6.25e-4, "iterations": [
        {"iteration": 0, "pressure": 6.25e-4, "delta_R": 1.2e-3, "steps": 19000,
         "met": "kinetic+force"}]}))
    check_reference(path)
    check_reference(tmp_path / "absent.json")


def test_compress_called_from_the_library_refuses_a_broken_reference_json(tmp_path):
    from gnet.md import compress

    (tmp_path / "reference.json").write_text('{"pi0": "high", "iterations": []}')
    with pytest.raises(ValueError, match=r"reference.json' is broken \('pi0' is not a number"):
        compress(16, law="linear", seed=0, out=tmp_path)


def test_crossover_refuses_iterations_beyond_memory(tmp_path, capsys):
    err = _fails(["crossover", "--iterations", "100000000", "--no-progress"], capsys,
                 tmp_path / "o")
    assert "--iterations 100000000: the run needs about" in err and "fewer --iterations" in err


def test_crossover_states_its_cost_before_starting(tmp_path, capsys):
    argv = ["crossover", "--lx", "4", "--ly", "10", "--iterations", "3", "--realizations", "2",
            "--no-figures", "--no-progress", "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert re.search(r"gnet crossover: 2 of 2 realization\(s\) to run, 4 networks of 4 x 10 "
                     r"each \(8 solves at [0-9.]+ ms\): about [0-9.]+ s with 1 process", err)
    assert main(argv) == 0  # everything saved: nothing to estimate
    assert "to run" not in capsys.readouterr().err


def test_crossover_cost_model():
    c = crossover.cost(16, 500, 100)
    assert c["networks"] == 101
    rows = 101 * 4  # three layer groups and "all"
    fields = 5 * 2 * 16 * 500 * 8  # F and q at n = 0, 1, 10, 20, 100
    assert c["peak_bytes"] == lattice.memory_estimate(16, 500) + rows * 3000 + fields
    assert c["kept_bytes"] == rows * 100 + fields
    assert crossover.cost(16, 500, 100, elastic_n=1, hist_n=(0, 1))["networks"] == 100


def test_iterate_starts_at_once_whatever_n_iter():
    """n_iter = 1e8 used to build a set of 1e8 labels before the first network."""
    t0 = time.perf_counter()
    first = next(crossover.iterate(4, 10, n_iter=10**8, seed=0))
    assert first.n == 0 and time.perf_counter() - t0 < 5


def test_workers_default_to_the_cores_available(monkeypatch):
    import os

    from gnet.cli._options import default_workers

    monkeypatch.delenv("GNET_WORKERS", raising=False)
    assert default_workers() == len(os.sched_getaffinity(0))
    monkeypatch.setenv("GNET_WORKERS", "3")
    assert default_workers() == 3
    monkeypatch.setenv("GNET_WORKERS", "0")
    with pytest.raises(ValueError, match="GNET_WORKERS: expected a positive integer, got '0'"):
        default_workers()


def test_version_and_help_examples(capsys):
    from gnet import __version__
    from gnet.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out.strip() == f"gnet {__version__}"
    for command in ("elastic", "qmodel", "crossover", "md", "analyze", "paper"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = capsys.readouterr().out
        assert "examples:\n  gnet " + command in text, command
        assert "(default: " in text, command


def test_library_errors_reach_the_cli_in_flag_names(tmp_path, capsys):
    """A reader error names its parameter as ``contacts=``; under ``gnet analyze`` the user
    sees the flag ``--contacts`` instead, and no folder is left behind."""
    out = tmp_path / "out"
    particles = gnet.io.__file__.replace("gnet/io/__init__.py",
                                         "data/lammps_real/fix_walls/particles.dump")
    assert main(["analyze", particles, "--format", "lammps", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "pass --contacts" in err and "contacts=" not in err
    assert main(["analyze", particles.replace("lammps_real/fix_walls/particles.dump",
                                              "gnet/P1"), "--scale", "2", "--out", str(out)]) == 2
    assert "--scale: not an option of the gnet reader (it takes none)" in capsys.readouterr().err


def test_flag_names_translates_only_the_commands_own_options():
    from gnet.cli import build_parser, flag_names

    analyze = build_parser().parse_args(["analyze", "x", "--out", "y"]).command_parser
    assert flag_names("contacts: needs a file; pass contacts=", analyze) == (
        "--contacts: needs a file; pass --contacts")
    assert flag_names("scale=0.05 gives r < 0; min_contacts=3", analyze) == (
        "--scale 0.05 gives r < 0; --min-contacts 3")
    # a library-only parameter, a longer word and a dotted name stay as they are
    assert flag_names("key: pass key=, not rescale= or net.scale=", analyze) == (
        "key: pass key=, not rescale= or net.scale=")


def test_crossover_refuses_zero_iterations_before_it_runs(tmp_path, capsys):
    err = _fails(["crossover", "--iterations", "0"], capsys, tmp_path / "cx")
    assert "--iterations: expected an integer >= 1" in err
