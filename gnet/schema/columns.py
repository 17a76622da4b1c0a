"""Every column name gnet writes, with its usual meaning (:data:`COLUMNS`); a table may
say more (:mod:`gnet.schema.tables`)."""

from __future__ import annotations

from gnet.schema.types import Column, by_name
from gnet.schema.types import column as _c

#: Every column name gnet writes with its usual meaning; a table may say more (below).
COLUMNS: dict[str, Column] = by_name([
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
    _c("parameter", "str", "-", "name of the fitted parameter (A, B, norm, S, alpha, ...; ln_norm "
       "= ln c where the prefactor c exceeds float64)"),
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
    _c("F_mean", "float", "file force units", "F̄, the mean vertical force of the "
       "non-rattler discs in the file's force unit: F × F_mean is the force in the file's "
       "units"),
    _c("axis_flip", "str", "-", "how y (z in 3D) relates to the file's coordinate: "
       "'y = -y_file' when the file's axis points up and gnet negated it to point down, "
       "'none' when it is the file's, 'not from a file' otherwise"),
    # gnet paper: per-realization counts and moments for the claims' noise estimates
    _c("bin", "int", "1", "index of the histogram bin (the bins of the claims' L1 tests)"),
    _c("outside", "int", "1", "samples of the realization outside every bin"),
    _c("table", "str", "-", "result (what the paper claims and could have come out otherwise: "
       "counted in the headline), check (identities and theorems gnet's models must satisfy, "
       "with their tolerances) or input (used, reduced in this preset, fixed by calibration: "
       "never a verdict)"),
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
    _c("verdict", "str", "-", "results and checks: agrees, inconclusive, disagrees or not "
       "comparable; inputs: used, reduced in this preset or fixed by calibration"),
    _c("how", "str", "-", "how gnet measures it"),
    _c("notes", "str", "-", "the declared recipe and its rule, the other recipes with their "
       "verdicts, what was checked, where gnet disagrees"),
    _c("seed_sets", "int", "1", "independent seed sets the row was evaluated on (`tables/"
       "seedset<s>_<name>.csv` hold set s > 0, with the columns of `tables/<name>.csv`)"),
    _c("seed_spread", "float", "as claim", "standard deviation of gnet_value over the seed "
       "sets (NaN for one set or a row without a number)"),
    _c("verdicts_by_set", "str", "-", "the verdict on each seed set, set 0 first (a row "
       "whose sets differ is inconclusive in `verdict`)"),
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
