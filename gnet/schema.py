"""The columns of every CSV table gnet writes: one schema, with dtypes, units and meanings.

:data:`TABLES` maps a table's key, ``"<command>/<file>"`` (the file as the command writes
it into ``--out``), to a :class:`Table`: its columns in order, each a :class:`Column`
with a dtype (``int``, ``float``, ``bool``, ``str``), a unit and a meaning. The tables of
``gnet paper`` (``paper/tables/<part>_<name>.csv``) are those of the commands with the
columns that say which run a row belongs to in front (:data:`PAPER_TABLES`), then its
n ↔ Π comparison tables and ``paper/claims.csv``. The documentation
page of table schemas is generated from this module (:func:`markdown`), and
``tests/test_schema.py`` runs every command at a tiny size and checks that each CSV it
writes has exactly these columns, so the schema and the writers cannot drift apart.

Units (reduced units of the paper, Sec. III.B: spring constant K = 1, disc mass m_D = 1,
mean disc radius a_D = 1):

* lattice and q-model forces are normalized, F̄ = 1 (unit ``F̄``); q and correlations are
  pure numbers (unit ``1``);
* MD pressures are in K (a force per length in 2D, K·a_D / a_D), forces in K·a_D, times
  in √(m_D/K), lengths in a_D;
* tables of packings read from files (``gnet analyze``) give positions and radii in the
  file's units and lag distances in units of the packing's own a_D;
* ``y`` points down (the compression axis), compressive forces are positive.

Examples
--------
>>> from gnet.schema import TABLES, check_columns
>>> [c.name for c in TABLES["analyze/K1.csv"].columns][:3]
['r_left', 'r_right', 'r']
>>> TABLES["md/stages.csv"].column("time").unit
'√(m_D/K)'
>>> check_columns("analyze/K1.csv", ["r", "K1"])
Traceback (most recent call last):
...
ValueError: analyze/K1.csv: columns differ from gnet.schema.TABLES: missing ['r_left', ...
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

__all__ = ["COLUMNS", "Column", "PAPER_TABLES", "TABLES", "TRAJECTORY_TABLES", "Table",
           "check_columns", "conform", "markdown"]

DTYPES = ("int", "float", "bool", "str")


@dataclasses.dataclass(frozen=True)
class Column:
    """One column: ``name``, ``dtype`` (one of ``int``, ``float``, ``bool``, ``str``),
    ``unit`` (``1`` for a pure number, ``-`` for labels) and ``meaning``."""

    name: str
    dtype: str
    unit: str
    meaning: str

    def __post_init__(self):
        if self.dtype not in DTYPES:
            raise ValueError(f"Column {self.name!r}: dtype {self.dtype!r} is not one of {DTYPES}")


@dataclasses.dataclass(frozen=True)
class Table:
    """One CSV table: ``key`` (``"<command>/<file>"``), what one row is (``row``), its
    ``columns`` in order, the ``optional`` columns that follow them when a flag asks
    (``row`` says which) and the ``placed`` columns: (after, column) pairs of columns
    written only when the data has them, each right after the column ``after`` names (or
    first when the table has no such column): ``Pi`` after ``packing`` with ``gnet analyze
    --pressure-from``, ``z`` after ``y`` for 3D packings."""

    key: str
    row: str
    columns: tuple[Column, ...]
    optional: tuple[Column, ...] = ()
    placed: tuple[tuple[str, Column], ...] = ()

    @property
    def names(self) -> list[str]:
        """The column names, in order."""
        return [c.name for c in self.columns]

    def names_with(self, present) -> list[str]:
        """:attr:`names` with the ``placed`` columns that are in ``present`` in place."""
        names = self.names
        for after, c in self.placed:
            if c.name in present:
                names.insert(names.index(after) + 1 if after in names else 0, c.name)
        return names

    def column(self, name: str) -> Column:
        """The column called ``name`` (``KeyError`` naming the table if absent)."""
        for c in self.columns + self.optional + tuple(c for _, c in self.placed):
            if c.name == name:
                return c
        raise KeyError(f"{self.key}: no column {name!r}; columns are {self.names}")


def _c(name, dtype, unit, meaning) -> Column:
    return Column(name, dtype, unit, meaning)


def _by_name(columns: list[Column]) -> dict[str, Column]:
    names = [c.name for c in columns]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"gnet.schema: columns defined twice: {twice}")
    return {c.name: c for c in columns}


#: Every column name gnet writes with its usual meaning; a table may say more (below).
COLUMNS: dict[str, Column] = _by_name([
    # labels of the run a row belongs to
    _c("dist", "str", "-", "spring-constant distribution: uniform-k, uniform-kinv, gaussian-k "
       "or gaussian-kinv (paper Sec. IV.A.2)"),
    _c("lx", "int", "1", "lattice width (columns, periodic in x)"),
    _c("q_dist", "str", "-", "distribution of q in the q-model: uniform or gaussian"),
    _c("law", "str", "-", "MD contact law: linear or hertz"),
    _c("Pi", "float", "Π₀", "pressure ratio Π/Π₀ of the MD stage"),
    _c("n", "int", "1", "iteration label of the crossover network (n = 0: elastic network "
       "unless --elastic-n 1)"),
    _c("realization", "int", "1", "index of the realization (0-based) in the ensemble"),
    _c("packing", "str", "-", "label of the packing (its path as given, or stage folder)"),
    _c("quantity", "str", "-", "the quantity: F (vertical force from above), q (fraction "
       "sent below-left) or q_c (share of the downward load on one lower contact)"),
    _c("group", "str", "-", "layer group: top, bulk, bottom (lattice rows 1-100, 201-300, "
       "401-500 of the paper, scaled to Ly) or all"),
    # histograms
    _c("bin_left", "float", "as quantity", "left edge of the bin (F in F̄, q pure)"),
    _c("bin_right", "float", "as quantity", "right edge of the bin"),
    _c("center", "float", "as quantity", "bin centre"),
    _c("P", "float", "1/quantity", "probability density P(F) or P̃(q) in the bin"),
    _c("P_err", "float", "1/quantity", "standard error of P over realizations (NaN for one)"),
    _c("count", "int", "1", "samples in the bin, all realizations together"),
    # correlations
    _c("k", "int", "layers", "vertical separation (rows on a lattice; mean layer spacings on "
       "a packing)"),
    _c("j", "int", "columns or 2a_D", "in-plane separation (columns on a lattice; units of "
       "2 a_D on a packing, ±0.10 a_D tolerance)"),
    _c("C", "float", "1", "correlation C_k(j) (F) or C̃_k(j) (q) of the paper's Eq. "
       "\"correlation\"; C_0(0) = 1"),
    _c("C_err", "float", "1", "standard error of C over realizations or packings"),
    _c("pairs", "int", "1", "pairs of nodes or discs behind the value"),
    _c("realizations", "int", "1", "packings (realizations) averaged"),
    # fits
    _c("model", "str", "-", "fitted model: gamma (P ∝ F^A e^{-BF}), gaussian "
       "(e^{-(F-1)²/S²}), power_law, ..."),
    _c("parameter", "str", "-", "name of the fitted parameter (A, B, norm, S, alpha, ...)"),
    _c("value", "float", "as parameter", "fitted value"),
    _c("error", "float", "as parameter", "one standard deviation, from the fit covariance"),
    _c("space", "str", "-", "fitting method's space: linear (weighted least squares on P) "
       "or log (on log P)"),
    _c("xmin", "float", "as x", "smallest x actually fitted"),
    _c("xmax", "float", "as x", "largest x actually fitted"),
    _c("n_points", "int", "1", "bins or points used by the fit"),
    _c("chi2_dof", "float", "1", "χ² per degree of freedom (against P_err, linear space)"),
    _c("method", "str", "-", "how the fit was made (scipy routine and weighting)"),
    _c("n_min", "int", "1", "first iteration of the δS_N ∝ n^α fit range"),
    _c("n_max", "int", "1", "last iteration of the fit range"),
    # network summaries (gnet.analysis.summary.network_summary)
    _c("n_nodes", "int", "1", "nodes of the network"),
    _c("n_edges", "int", "1", "edges (springs) of the network"),
    _c("mean_F", "float", "F̄", "mean per-node force from above F (top row: force sent down)"),
    _c("var_F", "float", "F̄²", "population variance of F"),
    _c("min_F", "float", "F̄", "smallest F"),
    _c("mean_q", "float", "1", "mean q over nodes that send force down"),
    _c("sigma_q", "float", "1", "standard deviation of q"),
    _c("sigma_q_iqr", "float", "1", "interquartile range of q / 1.349 (robust σ_q)"),
    _c("tensile_fraction", "float", "1", "fraction of edges with a tensile (negative) force"),
    _c("negative_F_nodes", "int", "1", "nodes with a tensile net force, F < 0"),
    _c("row_total_spread", "float", "F̄", "max |row total − mean row total| (force balance)"),
    _c("delta_S_N", "float", "1", "strain deviation δS_N of the paper's Eq. \"deviation\""),
    # q-model against 4F e^{-2F}
    _c("P_qmodel", "float", "1/F̄", "the q-model's limit density 4F e^{-2F} at the bin centre"),
    _c("z", "float", "1", "(P − P_qmodel) / P_err"),
    _c("chi2", "float", "1", "Σ z² over the bins"),
    _c("bins", "int", "1", "bins compared"),
    _c("max_abs_diff", "float", "1/F̄", "max |P − P_qmodel|"),
    # crossover
    _c("dS_N", "float", "1", "strain deviation δS_N of network n (mean over realizations)"),
    _c("dS_N_err", "float", "1", "its standard error"),
    _c("df_max", "float", "F̄", "max |f − f_qmodel| over all links (q-model with the same q "
       "and top forces)"),
    _c("df_rms", "float", "F̄", "rms of f − f_qmodel over all links"),
    _c("q_dev_max", "float", "1", "max |realized q − target q|"),
    _c("clipped", "int", "1", "node forces F(n−1) ≤ 0 floored at 1e-6 before network n"),
    _c("row_start", "int", "1", "first row of the row window (0-based, top = 0)"),
    _c("row_stop", "int", "1", "row after the last of the window"),
    _c("expected", "float", "1", "the value the q-model limit predicts"),
    # packings: per disc
    _c("node", "int", "1", "node index in the packing network (discs 0..N−1)"),
    _c("x", "float", "a_D or file units", "x of the disc centre"),
    _c("y", "float", "a_D or file units", "y of the disc centre (y points down)"),
    _c("radius", "float", "a_D or file units", "disc radius"),
    _c("F", "float", "F̄", "vertical force from the contacts above, normalized to F̄ = 1 over "
       "the non-rattler discs"),
    _c("q", "float", "1", "share of the downward force sent to neighbours below-left (NaN: "
       "sends nothing down)"),
    _c("Z", "float", "1", "mean contact number (2 N_C_discs + N_C_walls)/N over all discs"),
    _c("rattler", "bool", "-", "True for a rattler (fewer than --min-contacts force-bearing "
       "contacts, found iteratively)"),
    _c("F_wall", "float", "file force units", "force the disc exerts on the bottom wall "
       "(not normalized; 0 if it does not touch it)"),
    # packings: per packing
    _c("pressure", "float", "K or file units", "pressure on the walls (meta.json, or the "
       "pressure series value); NaN if unknown"),
    _c("N", "int", "1", "discs"),
    _c("N_C", "int", "1", "force-bearing contacts, disc–disc plus disc–wall"),
    _c("N_C_discs", "int", "1", "force-bearing disc–disc contacts"),
    _c("N_C_walls", "int", "1", "force-bearing disc–wall contacts"),
    _c("Z_nr", "float", "1", "Z over the non-rattlers and the contacts among them"),
    _c("rattlers", "int", "1", "rattler discs"),
    _c("rattler_fraction", "float", "1", "rattlers / N"),
    _c("dR", "float", "1", "δR: mean overlap |δr|/(a_i+a_j) of the force-bearing disc–disc "
       "contacts (paper Eq. \"md_deviation\")"),
    _c("dS_MD", "float", "1", "δS_MD: mean of the squared relative overlap"),
    _c("a_D", "float", "file units", "mean disc radius (the length unit of the statistics)"),
    _c("layer_spacing", "float", "a_D", "mean layer spacing h = A/(N·2a_D) (3D: "
       "V/(N·(2a_D)²))"),
    _c("overlap_source", "str", "-", "file (overlaps read) or geometry (a_i+a_j−|r_ij|)"),
    _c("min_contacts", "int", "1", "rattler rule: discs with fewer force-bearing contacts are "
       "removed iteratively"),
    _c("rattler_rule", "str", "-", "which rule and why (frictionless d+1, frictional 2, free "
       "surface d, or set by --min-contacts)"),
    _c("negative_contacts", "int", "1", "contact rows with a tensile normal force in the file "
       "(handled by --negative-forces)"),
    _c("negative_force_share", "float", "1", "Σ|fn| of the tensile rows / Σ|fn| of all rows"),
    _c("open_pairs_dropped", "int", "1", "listed pairs with zero force whose surfaces are "
       "apart, dropped (LAMMPS 'cutoff type')"),
    _c("wall_source", "str", "-", "where the reader took wall contacts from: particles, fix, "
       "particles+fix, none; empty when the reader does not say"),
    _c("friction", "str", "-", "whether the particles are frictional: yes, no (given by "
       "--friction, the metadata or the tangential forces) or unknown (a file without "
       "tangential forces: never assumed)"),
    _c("tangential", "bool", "-", "the packing carries tangential (friction) contact forces "
       "from its file (LAMMPS fx fy fz / p1 p2 p3 columns, MercuryDPM .fstat, PeGS2, gnet "
       "ft_x …): used by the stress, not by F and q"),
    # gnet paper: per-realization counts and moments for the claims' noise estimates
    _c("bin", "int", "1", "index of the histogram bin (the bins of the claims' L1 tests)"),
    _c("outside", "int", "1", "samples of the realization outside every bin"),
    _c("table", "str", "-", "results (counted in the headline) or inputs (used, reduced in "
       "this preset, fixed by calibration: never a verdict)"),
    # --mechanics (gnet.analysis.mechanics; compressive positive; with tangential forces
    # the symmetric part of the tensor, and its antisymmetric part's size s_skew)
    _c("s_xx", "float", "force/length^(d-1)", "Love–Weber stress of the particle, xx"),
    _c("s_xy", "float", "force/length^(d-1)", "Love–Weber stress of the particle, xy"),
    _c("s_xz", "float", "force/length^(d-1)", "(3D) Love–Weber stress of the particle, xz"),
    _c("s_yy", "float", "force/length^(d-1)", "Love–Weber stress of the particle, yy (y down)"),
    _c("s_yz", "float", "force/length^(d-1)", "(3D) Love–Weber stress of the particle, yz"),
    _c("s_zz", "float", "force/length^(d-1)", "(3D) Love–Weber stress of the particle, zz "
       "(z down)"),
    _c("s_pressure", "float", "force/length^(d-1)", "tr σ_i / d"),
    _c("s_shear", "float", "force/length^(d-1)", "(σ_1 − σ_d)/2 of the particle"),
    _c("s_1", "float", "force/length^(d-1)", "major principal stress of the particle"),
    _c("s_skew", "float", "force/length^(d-1)", "size of the antisymmetric part of the "
       "particle's stress, ‖(σ − σᵀ)/2‖_F/√2 = |contact torque|/(2V_i) (tangential forces "
       "only)"),
    _c("stress_skew", "float", "force/length^(d-1)", "size of the antisymmetric part of σ̄ "
       "(tangential forces only)"),
    _c("chain", "int", "1", "force chain of the particle (0 = longest), −1 for none"),
    _c("community", "int", "1", "force-chain community of the particle at the first γ of "
       "--communities (gnet.analysis.communities; 0 = largest), −1 for a particle without "
       "a force-bearing contact with another particle"),
    _c("stress_xx", "float", "force/length^(d-1)", "packing-average stress σ̄ = Σ_c d_c ⊗ F_c "
       "/ stress_volume over every contact, wall particles included, xx"),
    _c("stress_xy", "float", "force/length^(d-1)", "packing-average stress σ̄, xy = Σ_c d_x F_y "
       "/ V (LAMMPS's virial order)"),
    _c("stress_xz", "float", "force/length^(d-1)", "(3D) packing-average stress σ̄, xz"),
    _c("stress_yy", "float", "force/length^(d-1)", "packing-average stress σ̄, yy"),
    _c("stress_yz", "float", "force/length^(d-1)", "(3D) packing-average stress σ̄, yz"),
    _c("stress_zz", "float", "force/length^(d-1)", "(3D) packing-average stress σ̄, zz"),
    _c("stress_yx", "float", "force/length^(d-1)", "packing-average stress σ̄, yx = Σ_c d_y F_x "
       "/ V (tangential forces only)"),
    _c("stress_zx", "float", "force/length^(d-1)", "(3D) packing-average stress σ̄, zx "
       "(tangential forces only)"),
    _c("stress_zy", "float", "force/length^(d-1)", "(3D) packing-average stress σ̄, zy "
       "(tangential forces only)"),
    _c("stress_pressure", "float", "force/length^(d-1)", "tr σ̄ / d"),
    _c("stress_deviator", "float", "force/length^(d-1)", "σ̄_1 − σ̄_d of the symmetric part"),
    _c("stress_volume", "float", "length^d", "the volume (2D: area) V of the mean stress"),
    _c("stress_volume_from", "str", "-", "how V was found: walls (periodic area × wall gap), "
       "'walls, free surface' (the lid, without contacts, one radius above the highest "
       "particle), box (the box the file states), given"),
    _c("wall_area", "float", "length^(d-1)", "area of a wall (2D: its length): the periodic "
       "width, else the box's"),
    _c("wall_stress_floor", "float", "force/length^(d-1)", "force on the floor along the axis "
       "/ wall_area (NaN without contacts)"),
    _c("wall_stress_lid", "float", "force/length^(d-1)", "force on the lid along the axis / "
       "wall_area (NaN without contacts: a free surface)"),
    _c("wall_stress_sides", "float", "force/length^(d-1)", "normal force on the side walls "
       "(fix wall/gran xplane, yplane) / their area from the box (NaN without contacts)"),
    _c("wall_stress", "float", "force/length^(d-1)", "mean of wall_stress_floor and "
       "wall_stress_lid over the walls with contacts: what σ̄ along the axis equals in static "
       "equilibrium"),
    _c("fabric_xx", "float", "1", "fabric tensor R = ⟨n⊗n⟩ over disc–disc contacts, xx"),
    _c("fabric_xy", "float", "1", "fabric tensor, xy"),
    _c("fabric_xz", "float", "1", "(3D) fabric tensor, xz"),
    _c("fabric_yy", "float", "1", "fabric tensor, yy"),
    _c("fabric_yz", "float", "1", "(3D) fabric tensor, yz"),
    _c("fabric_zz", "float", "1", "(3D) fabric tensor, zz"),
    _c("fabric_anisotropy", "float", "1", "a = d(λ_max − λ_min): 0 isotropic"),
    _c("chains", "int", "1", "force chains (Peters et al. 2005: ≥ 3 particles)"),
    _c("chain_fraction", "float", "1", "share of the particles in a chain"),
    _c("chain_load_fraction", "float", "1", "share of Σ σ_1 V_i carried by chain particles"),
    _c("length", "int", "1", "particles in the chain"),
    _c("load", "float", "force·length", "Σ σ_1 V_i over the chain's particles"),
    _c("load_fraction", "float", "1", "load / Σ σ_1 V_i of all particles"),
    _c("scalar_tensile_edges", "int", "1", "edges of the scalar model on the contact graph "
       "that carry a tensile force"),
    # K1 (Mueth et al.)
    _c("r_left", "float", "a_D", "left edge of the distance bin"),
    _c("r_right", "float", "a_D", "right edge of the distance bin"),
    _c("r", "float", "a_D", "bin centre"),
    _c("K1", "float", "1", "K1(r): mean f_i f_j of bottom-wall discs at distance r, f "
       "normalized by its mean (NaN where the bin has no pair)"),
    _c("K1_err", "float", "1", "standard error of K1 over packings"),
    # gnet packing folder (gnet md, gnet.io.write_gnet)
    _c("theta", "float", "rad", "disc orientation"),
    _c("vx", "float", "a_D/√(m_D/K)", "velocity, x"),
    _c("vy", "float", "a_D/√(m_D/K)", "velocity, y (down)"),
    _c("omega", "float", "rad/√(m_D/K)", "angular velocity"),
    _c("i", "int", "1", "first particle of the contact"),
    _c("fn", "float", "K·a_D", "normal force, compressive positive"),
    _c("overlap", "float", "a_D", "overlap a_i + a_j − |r_ij| (> 0 in contact)"),
    _c("dx", "float", "a_D", "branch vector x_j − x_i, minimum image"),
    _c("dy", "float", "a_D", "branch vector y_j − y_i (y down)"),
    _c("stiffness", "float", "K", "contact stiffness dfn/d(overlap)"),
    _c("ft_x", "float", "as force", "tangential contact force on end i (the first particle), "
       "x; perpendicular to the branch vector"),
    _c("ft_y", "float", "as force", "tangential contact force on end i, y (down in 2D)"),
    _c("ft_z", "float", "as force", "tangential contact force on end i, z (3D)"),
    # gnet paper: the n <-> Pi comparison (gnet.analysis.compare)
    _c("metric", "str", "-", "distance between two P(F): L1 (default) or another metric"),
    _c("distance", "float", "1", "distance between the MD P(F) at Pi and the network P(F) "
       "at n"),
    _c("within", "bool", "-", "n is within range of the best match of Pi (distance above "
       "the best by at most z standard errors)"),
    _c("best", "bool", "-", "n is the best match of Pi"),
    _c("n_low", "int", "1", "smallest n within range"),
    _c("n_high", "int", "1", "largest n within range"),
    _c("n_within", "int", "1", "how many n are within range"),
    _c("n_lower", "float", "1", "lower grid-cell edge of n_low (the bracket of n)"),
    _c("n_upper", "float", "1", "upper grid-cell edge of n_high"),
    _c("at_grid_edge", "bool", "-", "the best n is the first or last iteration given"),
    _c("low", "float", "as parameter", "lower end of the one-σ interval"),
    _c("high", "float", "as parameter", "upper end of the one-σ interval"),
    _c("step", "str", "-", "the step of the comparison: match, mapping, scale, scale_paper, "
       "correlations or deviation"),
    _c("scope", "str", "-", "pair (one matched (Pi, n)) or all pairs (the fit over them)"),
    _c("dS_MD_err", "float", "1", "its standard error"),
    _c("s", "float", "1", "scale factor δS_MD / δS_N"),
    _c("s_err", "float", "1", "its standard error"),
    _c("system", "str", "-", "MD or network"),
    _c("Pi_err", "float", "Π₀", "error of the equivalent pressure (0 for MD)"),
    _c("dS", "float", "1", "δS_MD, or s·δS_N for the networks"),
    _c("dS_err", "float", "1", "its standard error"),
    # gnet paper: claims.csv (gnet.claims)
    _c("id", "str", "-", "claim id (section and number, e.g. IV.9)"),
    _c("where", "str", "-", "where the paper says it"),
    _c("statement", "str", "-", "what the paper states"),
    _c("paper", "str", "-", "the paper's value as printed"),
    _c("paper_value", "float", "as claim", "the paper's value as a number (empty: "
       "qualitative)"),
    _c("gnet", "str", "-", "gnet's value as shown in report.md"),
    _c("gnet_value", "float", "as claim", "gnet's value"),
    _c("gnet_err", "float", "as claim", "its standard error"),
    _c("verdict", "str", "-", "results: agrees, inconclusive, disagrees or not comparable; "
       "inputs: used, reduced in this preset or fixed by calibration"),
    _c("how", "str", "-", "how gnet measures it"),
    _c("notes", "str", "-", "what was checked, where gnet disagrees"),
    _c("gnet_set1", "str", "-", "gnet's value on the second seed set of the lattice parts "
       "(`--full`: its tables are `tables/seedset1_<name>.csv`, with the columns of "
       "`tables/<name>.csv`)"),
    _c("verdict_set1", "str", "-", "the verdict on that seed set (a result whose sets "
       "disagree is inconclusive in `verdict`)"),
    # ForceNetwork.write_csv
    _c("kind", "int", "-", "node kind (gnet.NodeKind): 0 bulk, 1 top row, 2 bottom row, "
       "3 top wall, 4 bottom wall, 5 wall particle, 6 contact point of a geometric wall (the "
       "mechanics view)"),
    _c("row", "int", "1", "lattice row i (0 = top)"),
    _c("col", "int", "1", "lattice column j"),
    _c("displacement", "float", "ΔY or a_D", "vertical displacement of the node once solved "
       "(the paper's Y)"),
    _c("fixed", "bool", "-", "True where the last solve imposed the displacement"),
    _c("edge", "int", "1", "edge index 0..E−1"),
    _c("force", "float", "F̄ or K·a_D", "force along the edge, compressive positive"),
    # MD stages (gnet.md.Packing.summary)
    _c("stage", "int", "1", "stage index in the protocol"),
    _c("pressure_ratio", "float", "Π₀", "Π/Π₀ of the stage"),
    _c("steps", "int", "1", "MD steps of the stage"),
    _c("time", "float", "√(m_D/K)", "MD time of the stage"),
    _c("quench_steps", "int", "1", "FIRE steps of the closing quench"),
    _c("delta_R", "float", "1", "δR of the packing (mean relative overlap)"),
    _c("contacts", "int", "1", "disc–disc contacts"),
    _c("wall_contacts", "int", "1", "disc–wall contacts"),
    _c("met", "str", "-", "rest criterion met (kinetic, kinetic+force, ...)"),
    _c("quench", "str", "-", "outcome of the closing quench"),
    _c("v_equiv", "float", "a_D/√(m_D/K)", "rms velocity at rest"),
    _c("force_residual", "float", "1", "largest net force on a disc / mean contact force"),
    _c("wall_residual", "float", "1", "|force on a wall − F_wall| / F_wall"),
    _c("normal_residual", "float", "1", "largest normal-force imbalance of a disc / mean "
       "contact force"),
])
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
             "negative_contacts negative_force_share open_pairs_dropped wall_source tangential")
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
#: Who writes the tables of each key prefix.
WRITERS = {"elastic": "gnet elastic", "qmodel": "gnet qmodel", "crossover": "gnet crossover",
           "md": "gnet md", "analyze": "gnet analyze",
           "network": "ForceNetwork.write_csv (gnet.network)", "paper": "gnet paper"}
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
    _table("paper/claims.csv", "one row per quantitative statement of the paper (with "
           "`--full`, two seed sets)",
           "id where statement paper paper_value kind table gnet gnet_value gnet_err verdict "
           "how notes", "gnet_set1 verdict_set1",
           kind={"dtype": "str", "meaning": "what the claim is: value (a number to "
                          "match), check (an inequality or trend), input, setup or external "
                          "(what gnet was given or does not compute)"}),
]
TABLES.update({t.key: t for t in
               [_paper_table(part, name) for part in PAPER_TABLES
                for name in _PAPER_NAMES[part]] + _COMPARE})


def check_columns(key: str, names: Iterable[str], *, ordered: bool = True) -> None:
    """Raise ``ValueError`` unless ``names`` are exactly the columns of ``TABLES[key]``,
    in order, followed by any of its optional columns in their order (``ordered=False``:
    the same columns in any order); the message lists what is missing, extra or out of
    order."""
    if key not in TABLES:
        raise ValueError(f"key: unknown table {key!r}; known tables are {sorted(TABLES)}")
    table, got = TABLES[key], list(names)
    want, optional = table.names_with(got), [c.name for c in table.optional]
    rest = got[len(want):]
    if got[:len(want)] == want and rest == [n for n in optional if n in rest]:
        return
    if not ordered and set(want) <= set(got) <= set(want + optional) and len(set(got)) == len(got):
        return
    missing = [n for n in want if n not in got]
    extra = [n for n in got if n not in want + optional]
    parts = ([f"missing {missing}"] if missing else []) + ([f"extra {extra}"] if extra else [])
    if not parts:
        parts = [f"order {got}, expected {want}"]
    raise ValueError(f"{key}: columns differ from gnet.schema.TABLES: " + "; ".join(parts))


def conform(key: str, frame):
    """``frame`` with its columns in the order of ``TABLES[key]`` (its optional columns
    after them, in theirs), for a writer to write; ``ValueError`` (from
    :func:`check_columns`) if a column is missing or unknown to the schema, so a writer
    cannot write a table the schema does not describe."""
    check_columns(key, frame.columns, ordered=False)
    table = TABLES[key]
    order = table.names_with(frame.columns) + [c.name for c in table.optional
                                               if c.name in frame.columns]
    return frame if list(frame.columns) == order else frame[order]


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")


def markdown() -> str:
    """The table-schema documentation page (MyST Markdown), one section per command."""
    lines = ["# Table schemas", "",
             "Every CSV table gnet writes, column by column. Generated from "
             "{mod}`gnet.schema`; `tests/test_schema.py` checks that the commands write "
             "exactly these columns.", "",
             "Units: reduced units of the paper (K = 1, m_D = 1, a_D = 1). Lattice forces "
             "are normalized (F̄ = 1); MD pressures are in K, forces in K·a_D, times in "
             "√(m_D/K), lengths in a_D; tables of packings read from files keep the file's "
             "length units for positions and measure lags in the packing's own a_D. y points "
             "down; compressive forces are positive. Empty cells are NaN (a quantity without "
             "samples, e.g. P_err of one realization or K1 of an empty bin; `count` or "
             "`pairs` is then 0 or 1).", ""]
    command = None
    for t in TABLES.values():
        cmd, file = t.key.split("/", 1)
        if cmd != command:
            command = cmd
            lines += [f"## `{WRITERS[cmd]}`", ""]
        if cmd == "paper" and file == "tables/elastic_histogram_F.csv":
            lines += ["`gnet paper` writes its tables into `tables/` (also as `.parquet` "
                      "when pyarrow is installed): those of the commands with the labels "
                      "of the run in front, the n ↔ Π comparison of Sec. V "
                      "({mod}`gnet.analysis.compare`) and `claims.csv` "
                      "({mod}`gnet.claims`).", ""]
        lines += [f"### `{file}`", "", f"{t.row[0].upper()}{t.row[1:]}.", "",
                  "| column | dtype | unit | meaning |", "|---|---|---|---|"]
        lines += [f"| `{c.name}` | {c.dtype} | {_cell(c.unit)} | {_cell(c.meaning)} |"
                  for c in t.columns]
        lines += [f"| `{c.name}` (when present) | {c.dtype} | {_cell(c.unit)} | "
                  f"{_cell(c.meaning)} |" for _, c in t.placed]
        lines += [f"| `{c.name}` (optional) | {c.dtype} | {_cell(c.unit)} | "
                  f"{_cell(c.meaning)} |" for c in t.optional]
        lines.append("")
    return "\n".join(lines) + "\n"
