"""Every table gnet writes, by key ``"<command>/<file>"``: :data:`TABLES`,
:data:`TRAJECTORY_TABLES`, :data:`PAPER_TABLES` and the commands that write them
(:data:`WRITERS`), built from :data:`gnet.schema.columns.COLUMNS`."""

from __future__ import annotations

import dataclasses

from gnet.schema.columns import COLUMNS
from gnet.schema.types import Column, Table

# ``j`` is also the second particle of a contact (contacts.csv); said there.


def _table(key: str, row: str, names: str, optional: str = "", **says) -> Table:
    """A table of the columns ``names`` (space-separated keys of COLUMNS), then the
    ``optional`` ones (written only with a flag the row text names); ``says`` gives a
    column a meaning of its own here (a string) or other fields (a dict for
    ``dataclasses.replace``)."""
    def col(name):
        c, say = COLUMNS[name], says.get(name)
        if isinstance(say, str):
            return dataclasses.replace(c, meaning=say)
        return c if say is None else dataclasses.replace(c, **say)

    return Table(key, row, tuple(map(col, names.split())), tuple(map(col, optional.split())))


_HIST = "quantity group bin_left bin_right center P P_err count"
_CORR = "quantity group k j C C_err pairs"
_FIT = "quantity model group parameter value error space"
_FIT_RANGE = "xmin xmax n_points chi2_dof"
_SUMMARY = ("n_nodes n_edges mean_F var_F min_F mean_q sigma_q sigma_q_iqr tensile_fraction "
            "negative_F_nodes row_total_spread delta_S_N")
_CROSS = "dS_N dS_N_err df_max df_rms q_dev_max clipped"
_PARTICLES = "node x y radius F q Z rattler F_wall"
_PACKINGS = ("N N_C N_C_discs N_C_walls Z Z_nr rattlers rattler_fraction dR dS_MD a_D "
             "layer_spacing overlap_source wall_contacts min_contacts rattler_rule friction "
             "negative_contacts negative_force_share open_pairs_dropped wall_source tangential "
             "F_mean axis_flip")
_K1 = "r_left r_right r K1 K1_err pairs realizations"
_STAGES = ("stage pressure pressure_ratio steps time quench_steps delta_R contacts "
           "wall_contacts Z met quench v_equiv force_residual wall_residual normal_residual")
_STAGE_SAYS = {"pressure": {"unit": "K", "meaning": "wall pressure Π of the stage"},
               "Z": "mean contact number (2·contacts + wall_contacts)/N"}

_H, _HB = "one row per bin (and per run label in front)", "one row per bin"
_TABLE_LIST = [
    # gnet elastic
    _table("elastic/histogram_F.csv", _H, f"dist {_HIST}"),
    _table("elastic/histogram_q.csv", _H, f"dist {_HIST}"),
    _table("elastic/correlation_F.csv", "one row per (k, j)", f"dist {_CORR}"),
    _table("elastic/correlation_q.csv", "one row per (k, j)", f"dist {_CORR}"),
    _table("elastic/fits.csv", "one row per fitted parameter", f"dist {_FIT} {_FIT_RANGE} method"),
    _table("elastic/summary.csv", "one row per realization", f"dist realization {_SUMMARY}"),
    # gnet qmodel
    _table("qmodel/histogram_F.csv", _HB, _HIST),
    _table("qmodel/histogram_q.csv", _HB, _HIST),
    _table("qmodel/correlation_F.csv", "one row per (k, j)", _CORR),
    _table("qmodel/correlation_q.csv", "one row per (k, j)", _CORR),
    _table("qmodel/fits.csv", "one row per fitted parameter", f"{_FIT} {_FIT_RANGE} method"),
    _table("qmodel/summary.csv", "one row per realization", f"realization {_SUMMARY}"),
    _table("qmodel/compare_qmodel.csv", "one row per bin of P(F)", f"{_HIST} P_qmodel z"),
    _table("qmodel/compare_qmodel_summary.csv", "one row per layer group",
           "group chi2 bins max_abs_diff"),
    # gnet crossover
    _table("crossover/crossover.csv", "one row per iteration n", f"n {_CROSS}"),
    _table("crossover/correlation_values.csv", "one row per iteration n, quantity, layer "
           "group (every group and all) and (k, j): the nearest-neighbour values C_0(1), "
           "C_2(0), C̃_0(1), C̃_2(0) along the iteration",
           "n quantity group k j C C_err",
           C="C_k(j) (F) or C̃_k(j) (q), mean over realizations (NaN where the group has "
             "too few rows for k)",
           C_err="standard error of C over realizations (NaN for one)"),
    _table("crossover/histogram_F.csv", "one row per kept iteration and bin", f"n {_HIST}"),
    _table("crossover/histogram_q.csv", "one row per kept iteration and bin", f"n {_HIST}"),
    _table("crossover/profile.csv", "one row per kept iteration and row window",
           "n quantity row_start row_stop C C_err expected",
           C="C_0(1) of the rows in the window", expected="C_0(1) of the q-model limit (0)"),
    _table("crossover/fits.csv", "one row per fitted parameter (δS_N ∝ n^α, P(F) fits)",
           f"quantity n_min n_max model group parameter value error space {_FIT_RANGE} method"),
    # gnet md
    _table("md/stages.csv", "one row per stage", _STAGES, **_STAGE_SAYS),
    _table("md/ensemble_stages.csv", "one row per realization and stage",
           f"realization {_STAGES}", **_STAGE_SAYS),
    _table("md/<stage>/particles.csv", "one row per disc (gnet packing format)",
           "id x y radius theta vx vy omega",
           id={"dtype": "int", "unit": "1", "meaning": "particle id, 0..N−1 in order"},
           x="x of the disc centre (a_D, periodic in x)", y="y of the disc centre (a_D, down)",
           radius="disc radius (a_D)"),
    _table("md/<stage>/contacts.csv", "one row per contact (gnet packing format)",
           "i j fn overlap dx dy stiffness",
           j={"unit": "1", "meaning": "second particle, or a wall: −1 bottom, −2 top"}),
    # gnet analyze
    _table("analyze/particles.csv", "one row per disc of every packing (3D packings: z, "
           "the sphere centre's z, after y)",
           "packing node id " + _PARTICLES.split(" ", 1)[1],
           Z={"dtype": "int", "meaning": "force-bearing contacts of the disc"},
           id={"dtype": "int", "unit": "-", "meaning": "the particle's id as the file names "
               "it (join gnet's results back to your data on it)"},
           optional="s_xx s_xy s_xz s_yy s_yz s_zz s_skew s_pressure s_shear s_1 chain "
           "community"),
    _table("analyze/packings.csv", "one row per packing (scalar_tensile_edges with "
           "--scalar-model, the stress, fabric and chain columns with --mechanics)",
           f"packing pressure {_PACKINGS}",
           optional="scalar_tensile_edges stress_xx stress_xy stress_xz stress_yy stress_yz "
           "stress_zz stress_yx stress_zx stress_zy stress_skew stress_pressure "
           "stress_deviator stress_volume stress_volume_from wall_area wall_stress_floor "
           "wall_stress_lid wall_stress_sides wall_stress fabric_xx "
           "fabric_xy fabric_xz fabric_yy fabric_yz fabric_zz fabric_anisotropy chains "
           "chain_fraction chain_load_fraction"),
    _table("analyze/chains.csv", "one row per force chain (with --mechanics)",
           "packing chain length load load_fraction"),
    _table("analyze/histogram_F.csv", _HB, _HIST),
    _table("analyze/histogram_q.csv", _HB, _HIST),
    _table("analyze/histogram_qc.csv", "one row per bin of P̃(q_c) (over the lower contacts "
           "of the included particles)", _HIST),
    _table("analyze/correlation_F.csv", "one row per (k, j)", f"{_CORR} realizations"),
    _table("analyze/correlation_q.csv", "one row per (k, j)", f"{_CORR} realizations"),
    _table("analyze/K1.csv", "one row per distance bin, every bin from 0 to r_max (a bin "
           "without a pair is a row with pairs 0, realizations 0 and K1, K1_err NaN)", _K1,
           K1="K1(r): mean f_i f_j of bottom-wall discs at distance r, f normalized by its "
              "mean, averaged over the packings with a pair in the bin (NaN: no packing has "
              "one, pairs = 0)",
           K1_err="standard error of K1 over those packings (NaN for fewer than two)",
           pairs="pairs of bottom-wall discs in the bin, all packings (0: an empty bin, "
                 "kept as a row)",
           realizations="packings with at least one pair in the bin"),
    _table("analyze/fits.csv", "one row per fitted parameter", f"{_FIT} {_FIT_RANGE} method"),
    *(_table(f"analyze/{name}_scalar.csv", f"{row}, of the scalar model solved on each "
             "contact graph (with --scalar-model)", cols)
      for name, row, cols in (("histogram_F", _HB, _HIST), ("histogram_q", _HB, _HIST),
                              ("histogram_qc", _HB, _HIST),
                              ("correlation_F", "one row per (k, j)", f"{_CORR} realizations"),
                              ("correlation_q", "one row per (k, j)", f"{_CORR} realizations"))),
    _table("network/nodes.csv", "one row per node (optional columns: those the network has)",
           "node x y kind", optional="radius row col displacement fixed id",
           id={"dtype": "int", "unit": "-", "meaning": "particle id as the file named it "
               "(walls −1 bottom, −2 top)"},
           x={"unit": "lattice units or a_D", "meaning": "x of the node"},
           y={"unit": "lattice units or a_D", "meaning": "y of the node (down)"}),
    _table("network/edges.csv", "one row per edge (overlap: packings only)",
           "edge i j stiffness force", optional="overlap ft_x ft_y ft_z",
           i="first node of the edge",
           j={"unit": "1", "meaning": "second node of the edge"},
           stiffness={"unit": "K", "meaning": "spring constant (conductance)"}),
]
#: ``gnet analyze --pressure-from`` labels the rows of every table but chains.csv by Pi;
#: particles.csv of 3D packings has z after y.
_PI_LABEL = dataclasses.replace(
    COLUMNS["Pi"], unit="as read", meaning="(with --pressure-from) the packing's pressure "
    "as --pressure-from reads it: meta.json's pressure_ratio (else pressure), or the last "
    "number in its name")
_Z = Column("z", "float", "file units", "(3D packings) z of the sphere's centre")
#: The frame of a run a row belongs to (``gnet analyze`` of a LAMMPS, MercuryDPM or PeGS2
#: run, one frame or many): placed after ``packing``, or first.
_FRAME = Column("frame", "int", "1", "(runs) the frame's position in the run, 0-based, over "
                "every frame either file has")
_TIMESTEP = Column("timestep", "int", "steps", "(LAMMPS runs) the frame's timestep, as the "
                   "dump counts them")
_TIME = Column("time", "float", "file time units", "(MercuryDPM, PeGS2 runs) the frame's output "
               "time (MercuryDPM) or frame number (PeGS2), as the file counts them")
_RUN_LABELS = (("packing", _TIME), ("packing", _TIMESTEP), ("packing", _FRAME))


def _shape_tables() -> list[Table]:
    """The tables of ``gnet analyze --topology --communities`` (issue 24)."""
    def cols(*specs):
        return tuple(Column(*spec) for spec in specs)

    packing = COLUMNS["packing"]
    complex_ = ("complex", "str", "-", "flag (triangles of three contacts filled, the clique "
                "complex) or graph (the contacts alone)")
    walls = ("walls", "str", "-", "exclude (contacts with walls left out) or nodes (each wall "
             "one node), --topology-walls")
    dim = ("dimension", "int", "1", "homology dimension: 0 components, 1 loops, 2 voids")
    force = "file force units"
    return [
        Table("analyze/persistence.csv", "one row per interval of a persistence diagram of "
              "the superlevel force filtration (with --topology; gnet.analysis.persistence)",
              (packing, *cols(complex_, walls, dim,
                              ("birth", "float", force, "the force threshold at which the "
                               "class appears (lowering the threshold)"),
                              ("death", "float", force, "the threshold at which it dies "
                               "(merges or is filled); 0 for an essential class"),
                              ("birth_fbar", "float", "f̄", "birth over f̄, the mean force of "
                               "the contacts in the filtration"),
                              ("death_fbar", "float", "f̄", "death over f̄"),
                              ("essential", "bool", "-", "the class never dies (death 0)")))),
        Table("analyze/betti.csv", "one row per distinct force threshold, decreasing: the "
              "Betti curves (with --topology)",
              (packing, *cols(complex_, walls,
                              ("threshold", "float", force, "force threshold f: the complex "
                               "holds the contacts with force >= f"),
                              ("threshold_fbar", "float", "f̄", "f over f̄"),
                              ("vertices", "int", "1", "particles (nodes) in the complex"),
                              ("edges", "int", "1", "contacts in the complex"),
                              ("triangles", "int", "1", "triangles in the complex (0 for the "
                               "graph complex)"),
                              ("beta0", "int", "1", "β0(f): connected components"),
                              ("beta1", "int", "1", "β1(f): independent loops"),
                              ("beta2", "int", "1", "β2(f): voids (closed shells of "
                               "triangles; 0 for the graph complex)")))),
        Table("analyze/topology.csv", "one row per packing, complex and homology dimension: "
              "the summary of its diagram (with --topology)",
              (packing, *cols(complex_, walls, dim,
                              ("fbar", "float", force, "f̄, the mean force of the contacts "
                               "in the filtration"),
                              ("betti", "int", "1", "Betti number at the lowest threshold "
                               "(essential classes; dimension 0: the components of the "
                               "force-bearing network)"),
                              ("pairs", "int", "1", "intervals of the diagram (zero-length "
                               "ones dropped)"),
                              ("total_persistence", "float", "f̄", "Σ (birth − death)"),
                              ("max_persistence", "float", "f̄", "largest birth − death, 0 "
                               "without an interval")))),
        Table("analyze/persistence_distances.csv", "one row per packing after the first (a "
              "run: per frame after the first), complex and dimension: distances from the "
              "previous packing's diagram (with --topology and two or more packings)",
              (packing, *cols(("previous", "str", "-", "label of the previous packing (the "
                               "order given; a run: the previous frame's number)"),
                              complex_, walls, dim,
                              ("bottleneck", "float", "f̄", "bottleneck distance of the "
                               "diagrams, each in units of its own f̄ (GUDHI's Hera)"),
                              ("wasserstein", "float", "f̄", "1-Wasserstein distance (L∞ "
                               "ground metric), each in units of its own f̄")))),
        Table("analyze/communities.csv", "one row per force-chain community at every γ of "
              "--communities (gnet.analysis.communities: Leiden, geographical null model)",
              (packing, *cols(("gamma", "float", "1", "resolution γ"),
                              ("community", "int", "1", "community label (0 = largest)"),
                              ("size", "int", "1", "particles in the community"),
                              ("contacts", "int", "1", "force-bearing contacts inside it"),
                              ("mean_force", "float", force, "mean normal force of those "
                               "contacts (a single particle: of its own contacts)"),
                              ("gyration_radius", "float", "file units", "R_g = √(tr G), G "
                               "the gyration tensor of its particle centres (unwrapped "
                               "across periodic boundaries along its contacts)"),
                              ("anisotropy", "float", "1", "1 − √(λ_min/λ_max) of G: 0 round "
                               "(and a single particle), 1 a straight line"),
                              ("modularity", "float", "1", "Q of the whole partition at this "
                               "γ (the same on every row of the packing and γ)"),
                              ("rho", "float", force, "ρ, the mean contact force of the null "
                               "model P_ij = ρ A_ij")))),
    ]


_TABLE_LIST[[t.key for t in _TABLE_LIST].index("analyze/histogram_F.csv"):0] = _shape_tables()
_TABLE_LIST = [dataclasses.replace(t, placed=(("packing", _PI_LABEL),)
                                   * (t.key != "analyze/chains.csv") + _RUN_LABELS
                                   + ((("y", _Z),) if t.key == "analyze/particles.csv" else ()))
               if t.key.startswith("analyze/") else t
               for t in _TABLE_LIST]
_FRAMES_SAYS = {
    "status": ("str", "-", "analysed, missing (one file of the run lacks the frame), no "
               "contacts (its contact snapshot has no rows) or refused (the reader or the "
               "analysis refused it: see reason)"),
    "reason": ("str", "-", "why the frame was not analysed (empty when it was)"),
    "wall_force_bottom": ("float", "file force units", "Σ of the normal forces on the bottom "
                          "wall (axis component, as read)"),
    "wall_force_top": ("float", "file force units", "Σ of the normal forces on the top wall"),
    "mean_fn": ("float", "file force units", "mean normal force of the contacts"),
    "var_fn": ("float", "file force units²", "variance of the contacts' normal force"),
    "var_F": ("float", "F̄²", "variance of F (normalized, F̄ = 1) over the non-rattler discs"),
    "tensile_fraction": ("float", "1", "share of the contact rows read with a tensile normal "
                         "force"),
}


def _frames_column(name: str) -> Column:
    say = _FRAMES_SAYS.get(name)
    if name == "frame":
        return _FRAME
    return Column(name, *say) if say else COLUMNS[name]


_TABLE_LIST.insert([t.key for t in _TABLE_LIST].index("network/nodes.csv"), Table(
    "analyze/frames.csv", "one row per selected frame of a run (the mechanics columns with "
    "--mechanics); the counts of a frame not analysed are empty",
    tuple(map(_frames_column, ("frame status reason N N_C Z rattlers wall_force_bottom "
                               "wall_force_top mean_fn var_fn var_F tensile_fraction").split())),
    tuple(map(_frames_column, (
        "stress_xx stress_xy stress_xz stress_yy stress_yz stress_zz stress_pressure chains "
        "chain_fraction chain_load_fraction").split())),
    (("frame", _TIME), ("frame", _TIMESTEP),
     ("tensile_fraction", Column("contact_pairs", "int", "1", "force-bearing contacts by "
                                 "particle-id pair (gnet.analysis.trajectory; several edges of "
                                 "one pair count once), with two or more frames analysed")),
     ("contact_pairs", Column("survival_next", "float", "1", "share of this frame's "
                              "contact_pairs still force-bearing in the next analysed frame "
                              "(NaN: the last frame, or no contact)")))))
def _fields_table() -> Table:
    """analyze/fields.csv: the columns of :meth:`gnet.analysis.fields.Fields.to_frame`
    (2D: x, y and the xx, xy, yx, yy components; 3D adds z and the rest, placed)."""
    says = {"s": "coarse-grained stress σ (contact + kinetic; compressive positive)",
            "sc": "coarse-grained contact stress σ^c"}
    def comp(prefix, pq):
        return Column(f"{prefix}_{pq}", "float", "force / length^(d−1)",
                      f"{says[prefix]}, component {pq} (axis down)")
    columns = (COLUMNS["packing"],
               Column("x", "float", "file length", "grid point (cell centre)"),
               Column("y", "float", "file length", "grid point (cell centre)"),
               Column("volume_fraction", "float", "1", "coarse-grained volume fraction"),
               Column("density", "float", "mass / length^d", "coarse-grained mass density "
                      "(masses: density 1 × particle volume)"))
    columns += tuple(comp(pre, pq) for pre in ("s", "sc") for pq in ("xx", "xy", "yx", "yy"))
    placed = [("y", Column("z", "float", "file length", "grid point (cell centre)"))]
    for pre in ("s", "sc"):
        placed += [(f"{pre}_xy", comp(pre, "xz")), (f"{pre}_yy", comp(pre, "yz")),
                   (f"{pre}_yz", comp(pre, "zx")), (f"{pre}_zx", comp(pre, "zy")),
                   (f"{pre}_zy", comp(pre, "zz"))]
    moving = tuple(Column(f"u_{x}", "float", "length / time", f"coarse-grained velocity "
                          f"j/ρ, component {x} (axis down; files with velocities; NaN where "
                          "ρ = 0)") for x in "xyz")
    moving += tuple(Column(f"sk_{p}{q}", "float", "force / length^(d−1)",
                           f"coarse-grained kinetic stress σ^k, component {p}{q} (files with "
                           "velocities)") for p in "xyz" for q in "xyz")
    return Table("analyze/fields.csv", "grid point of a packing's coarse-grained fields "
                 "(gnet analyze --fields: gnet.analysis.fields.coarse_grain; u_* and sk_* "
                 "when the file has velocities)", columns, optional=moving,
                 placed=tuple(placed))


_TABLE_LIST.insert([t.key for t in _TABLE_LIST].index("network/nodes.csv"), _fields_table())


def _study_tables() -> list[Table]:
    """The tables of ``gnet study``: npi's table of variants and each variant's best
    matches, the network side of the n ↔ Π matching both studies share, the matches of
    ``gnet study topology`` and its table."""
    stat = ("statistic", "str", "-", "the statistic (gnet.study.topology.STATISTICS): "
            "total_persistence_1 (Σ birth − death of β1, in f̄), beta0_at_fbar and "
            "beta1_at_fbar (β0, β1 at threshold f = f̄), bottleneck_0 and bottleneck_1 "
            "(bottleneck distance of the β0, β1 diagram from the q-model's of the same "
            "realization, in each network's f̄; MD packing k: from network realization k), "
            "communities (number at γ = 1), community_size (mean particles per community), "
            "nodes (particles of the force-bearing network)")
    npi = (Column("variant", "str", "-", "the variant's name (baseline, or the one factor it "
                  "changes, e.g. mu=0.5, law=hertz)"),
           COLUMNS["law"],
           Column("n_packings", "int", "1", "independent MD packings per pressure"),
           dataclasses.replace(COLUMNS["N"], meaning="discs per packing"),
           Column("mu", "float", "1", "kinetic friction coefficient μ of the MD"),
           Column("protocol", "str", "-", "rest protocol: quench (the kinetic criterion, then "
                  "the FIRE quench) or kinetic (the kinetic criterion alone)"),
           Column("c", "float", "1", "c of the fit Π_eq(n)/Π₀ = c/n over the best matches "
                  "(the paper: 100)"),
           Column("c_err", "float", "1", "standard error of c"),
           dataclasses.replace(COLUMNS["s"], meaning="scale factor s = δS_MD / δS_N at the "
                               "paper's pair n = 10 ↔ 10 Π₀ (the paper: 0.030)"),
           COLUMNS["s_err"],
           Column("best_n_at_Pi0", "int", "1", "best-matching n of the packings at Π = Π₀"),
           dataclasses.replace(COLUMNS["chi2"], meaning="χ²/dof of the c/n fit"),
           dataclasses.replace(COLUMNS["pairs"], meaning="(Π, n) pairs in the c/n fit"),
           Column("b", "float", "1", "exponent b of the free power law Π/Π₀ = c·n^b (>= 3 "
                  "pairs)"),
           Column("b_err", "float", "1", "standard error of b"),
           Column("s_matched", "float", "1", "scale factor δS_MD / δS_N over all best-match "
                  "pairs"),
           Column("s_matched_err", "float", "1", "its standard error"),
           Column("note", "str", "-", "why a step could not be made (its columns empty), "
                  "and the pressures left out; empty when every step was made"))
    return [
        Table("study/npi.csv", "one row per variant of the MD packings (gnet study npi)", npi),
        _table("study/variants/<variant>_best.csv", "one row per MD pressure of a variant: "
               "its best-matching n (gnet study npi)",
               "Pi metric n distance error n_low n_high n_within n_lower n_upper at_grid_edge",
               error="standard error of the distance (from P_err)"),
        _table("study/network/histogram_F.csv", "one row per kept iteration and bin: the "
               "bottom-layer P(F) the matching uses, padded to the packings' bins",
               "n bin_left bin_right P P_err"),
        _table("study/network/crossover.csv", "one row per iteration n", f"n {_CROSS}"),
        _table("study/md_matches.csv", "one row per MD pressure: its best-matching n (gnet "
               "study topology; the matching of gnet study npi)",
               "Pi metric n distance error n_low n_high n_within n_lower n_upper at_grid_edge",
               error="standard error of the distance (from P_err)"),
        Table("study/topology_study.csv", "one row per system and statistic (gnet study "
              "topology): mean over the realizations or packings, its standard error",
              (Column("model", "str", "-", "elastic (uniform-k lattices), iteration (the "
                      "crossover at n), qmodel or md (the MD packings at a pressure)"),
               dataclasses.replace(COLUMNS["n"], meaning="iteration n; md: the best-matching "
                                   "n of Pi; empty for elastic and qmodel"),
               dataclasses.replace(COLUMNS["n_lower"], meaning="md: lower edge of the "
                                   "match's bracket of n; iteration: n; empty otherwise"),
               dataclasses.replace(COLUMNS["n_upper"], meaning="md: upper edge of the "
                                   "match's bracket of n; iteration: n; empty otherwise"),
               dataclasses.replace(COLUMNS["Pi"], meaning="md: pressure ratio Π/Π₀ of the "
                                   "packings; empty for the networks"),
               Column(*stat),
               Column("value", "float", "as statistic", "mean over the samples"),
               Column("error", "float", "as statistic", "standard error of the mean (sample "
                      "sd / √samples; NaN for one sample)"),
               Column("samples", "int", "1", "network realizations or MD packings averaged"))),
    ]


_TABLE_LIST.extend(_study_tables())
#: Who writes the tables of each key prefix.
WRITERS = {"elastic": "gnet elastic", "qmodel": "gnet qmodel", "crossover": "gnet crossover",
           "md": "gnet md", "analyze": "gnet analyze",
           "network": "ForceNetwork.write_csv (gnet.network)", "paper": "gnet paper",
           "study": "gnet study"}
#: Every table a command writes, by ``"<command>/<file>"``.
TABLES: dict[str, Table] = {t.key: t for t in _TABLE_LIST}

# The tables of a run followed by the file's particle ids (gnet.analysis.trajectory): the
# frame's clock is timestep or time, as the file counts frames.
_FRAME = Column("frame", "int", "1", "index of the frame in the run (as gnet.io.frames "
                "numbers them)")
_CLOCK = {"timestep": ("int", "1", "timestep of {whose}, as the file counts them"),
          "time": ("float", "file time units", "time of {whose}, as the file gives it")}
_FILE_FORCE = "file force units"


def _clocked(prefix: str, whose: str, after: str) -> tuple[tuple[str, Column], ...]:
    """The placed columns ``<prefix>timestep`` and ``<prefix>time`` (a run has one of
    them), each after the column ``after`` names (``{clock}``: the clock's name)."""
    return tuple((after.format(clock=name),
                  Column(f"{prefix}{name}", dtype, unit, meaning.format(whose=whose)))
                 for name, (dtype, unit, meaning) in _CLOCK.items())


#: The tables of :func:`gnet.analysis.trajectory`, by the file ``gnet analyze --frames``
#: writes each into (``frames.csv``: the trajectory's columns of it, written there as
#: ``contact_pairs`` and ``survival_next``); the other two are in :data:`TABLES` too.
TRAJECTORY_TABLES: dict[str, Table] = {t.key: t for t in [
    Table("analyze/contacts_lifetime.csv", "one row per contact (unordered pair of particle "
          "ids) that bears a force in at least one frame", (
              Column("id_i", "int", "-", "smaller particle id of the pair (a wall: −1 "
                     "bottom, −2 top)"),
              Column("id_j", "int", "-", "larger particle id of the pair"),
              Column("first_frame", "int", "1", "first frame in which the pair bears a force"),
              Column("last_frame", "int", "1", "last frame in which the pair bears a force"),
              Column("frames_alive", "int", "1", "frames in which the pair bears a force"),
              Column("spells", "int", "1", "separate runs of consecutive frames (of the "
                     "sequence analysed) in which it does: 1 + the times it broke and re-formed"),
              Column("mean_force", "float", _FILE_FORCE, "mean normal force over the frames "
                     "alive (a pair of several edges: their sum)"),
              Column("max_force", "float", _FILE_FORCE, "largest normal force over them")),
          placed=_clocked("first_", "first_frame", "last_frame")
          + _clocked("last_", "last_frame", "first_{clock}")),
    Table("analyze/frames.csv", "one row per frame (the columns gnet.analysis.trajectory "
          "gives)", (
              _FRAME,
              Column("contacts", "int", "1", "force-bearing contacts, by id pair (a pair of "
                     "several edges counts once)"),
              Column("survival_next", "float", "1", "share of this frame's contacts still "
                     "force-bearing in the next frame (NaN: last frame, or no contact)")),
          placed=_clocked("", "the frame", "frame")),
    Table("analyze/chain_persistence.csv", "one row per force chain of every frame", (
              _FRAME,
              Column("chain", "int", "1", "the chain in this frame (force_chains' id: 0 = "
                     "longest)"),
              Column("size", "int", "1", "particles in the chain"),
              Column("best_match", "int", "1", "chain of the next frame sharing the most of "
                     "its particles by Jaccard overlap (−1: none shares any, or last frame)"),
              Column("jaccard", "float", "1", "|A ∩ B| / |A ∪ B| of the member ids with "
                     "best_match (0: none shares any; NaN: last frame)")),
          placed=_clocked("", "the frame", "frame")),
]}

# gnet analyze --frames writes the lifetimes and the chain persistence of a run: with the
# other tables of gnet analyze, before those of the network export.
_AT = list(TABLES).index("network/nodes.csv")
TABLES = dict(list(TABLES.items())[:_AT]
              + [(k, t) for k, t in TRAJECTORY_TABLES.items() if k != "analyze/frames.csv"]
              + list(TABLES.items())[_AT:])

#: ``gnet paper`` writes ``tables/<part>_<name>.csv``: the table of a command (``<command>``
#: of the key) with the label columns of the part in front.
PAPER_TABLES: dict[str, tuple[str, tuple[str, ...]]] = {
    "elastic": ("elastic", ("lx",)),
    "qmodel": ("qmodel", ("lx", "q_dist")),
    "crossover": ("crossover", ("lx",)),
    "md_linear": ("analyze", ("law", "Pi")),
    "md_hertz": ("analyze", ("law", "Pi")),
}
# Where a paper table is not "label columns + the command's table": its own base or order.
_PAPER_BASE = {"qmodel_compare": "qmodel/compare_qmodel.csv", "md_linear_stages":
               "md/stages.csv", "md_hertz_stages": "md/stages.csv"}
_PAPER_ORDER = {
    "elastic_fits": f"lx dist {_FIT} {_FIT_RANGE} method",
    "qmodel_fits": f"lx q_dist {_FIT} {_FIT_RANGE} method",
    **{f"md_{law}_{name}": f"law packing Pi {cols}" for law in ("linear", "hertz")
       for name, cols in (("particles", _PARTICLES), ("packings", f"pressure {_PACKINGS}"),
                          ("stages", _STAGES))},
}
_PAPER_NAMES = {
    "elastic": ("histogram_F", "histogram_q", "correlation_F", "correlation_q", "fits",
                "summary"),
    "qmodel": ("histogram_F", "histogram_q", "correlation_F", "correlation_q", "fits",
               "summary", "compare"),
    "crossover": ("crossover", "correlation_values", "histogram_F", "histogram_q", "profile",
                  "fits"),
    "md_linear": ("particles", "packings", "histogram_F", "histogram_q", "histogram_qc",
                  "correlation_F", "correlation_q", "K1", "fits", "stages"),
}
_PAPER_NAMES["md_hertz"] = _PAPER_NAMES["md_linear"]


def _paper_table(part: str, name: str) -> Table:
    cmd, front = PAPER_TABLES[part]
    stem = f"{part}_{name}"
    base = TABLES[_PAPER_BASE.get(stem, f"{cmd}/{name}.csv")]
    known = {c.name: c for c in base.columns}
    order = _PAPER_ORDER.get(stem, " ".join(front + tuple(base.names))).split()
    cols = tuple(known.get(n, COLUMNS[n]) for n in order)
    return Table(f"paper/tables/{stem}.csv", f"as `{base.key}`, {base.row}", cols,
                 base.optional)


_COMPARE = [
    _table("paper/tables/compare_distances.csv", "one row per (Pi, n): P(F) distance",
           "Pi n metric distance error within best",
           error="standard error of the distance (from P_err)"),
    _table("paper/tables/compare_best.csv", "one row per pressure: its best-matching n",
           "Pi metric n distance error n_low n_high n_within n_lower n_upper at_grid_edge",
           error="standard error of the distance (from P_err)"),
    _table("paper/tables/compare_mapping.csv", "one row per parameter of Π_eq/Π₀ = c/n",
           "model parameter value error low high pairs chi2_dof method",
           pairs="matched (Pi, n) pairs fitted"),
    *(_table(f"paper/tables/{name}.csv", f"one row per matched pair, then the fit ({what})",
             "scope Pi n dS_MD dS_MD_err dS_N dS_N_err s s_err pairs chi2_dof",
             pairs="pairs behind s", dS_MD="δS_MD of the packings at Pi")
      for name, what in (("compare_scale", "gnet's matches"),
                         ("compare_scale_paper", "the paper's matches"))),
    _table("paper/tables/compare_correlations.csv", "one row per system, pressure and "
           "correlation (C_0(1), C_2(0) of F and C̃_0(1), C̃_2(0) of q)",
           "system n Pi Pi_err pressure quantity k j C C_err",
           pressure={"unit": "-", "dtype": "str", "meaning": "actual (MD) or equivalent "
                     "(network, Π_eq = c/n)"}),
    _table("paper/tables/compare_deviation.csv", "one row per system and pressure",
           "system n Pi Pi_err pressure dS dS_err",
           pressure={"unit": "-", "dtype": "str", "meaning": "actual (MD) or equivalent "
                     "(network, Π_eq = c/n)"}),
    *(_table(f"paper/tables/{part}_realization_counts.csv", "one row per realization, layer "
             "group, quantity and bin: the counts the claims' bootstrap resamples",
             f"{front} group quantity realization bin count outside",
             count="samples of this realization in the bin")
      for part, front in (("elastic", "lx dist"), ("qmodel", "lx q_dist"), ("crossover", "lx n"))),
    _table("paper/tables/qmodel_moments.csv", "one row per realization and layer group: "
           "exact (unbinned) moments of F", "lx q_dist group realization mean_F var_F"),
    _table("paper/tables/qmodel_solved.csv", "one row per realization: the q-model solved "
           "as a spring network (claim II.2)", "lx q_dist realization dS_N df_max",
           dS_N="δS_N of the displacements of the solved network",
           df_max="max |solved − q-model| link force"),
    *(_table(f"paper/tables/compare_{step}_failed.csv", f"one row: why the {step} step of "
             "the comparison (Sec. V) could not be made, in place of its table", "step error",
             error={"dtype": "str", "unit": "-", "meaning": "the reason (the error message)"})
      for step in ("match", "mapping", "scale", "scale_paper", "correlations", "deviation")),
    _table("paper/claims.csv", "one row per quantitative statement of the paper, evaluated "
           "on every seed set of the preset",
           "id where statement paper paper_value kind table gnet gnet_value gnet_err verdict "
           "how notes seed_sets seed_spread verdicts_by_set",
           kind={"dtype": "str", "meaning": "what the claim is: value (a number to "
                          "match), check (an inequality or trend), identity (a theorem gnet "
                          "must satisfy: the checks table), input, setup or external (what "
                          "gnet was given or does not compute)"}),
]
TABLES.update({t.key: t for t in
               [_paper_table(part, name) for part in PAPER_TABLES
                for name in _PAPER_NAMES[part]] + _COMPARE})
