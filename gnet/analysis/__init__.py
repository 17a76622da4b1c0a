"""The analysis layer: per-node F and q, statistics, fits, comparisons.

Nothing here knows where a network came from: it reads positions, contacts and forces.
"""

from gnet.analysis.compare import *  # noqa: F403 (COMPARE: n <-> Pi matching; see compare.__all__)
from gnet.analysis.forces import lower_shares, node_F_q, node_forces
from gnet.analysis.mechanics import fabric, force_chains, packing_stress, stress
from gnet.analysis.summary import strain_deviation
from gnet.analysis.tables import *  # noqa: F403 (STATS: histogram, lattice_correlation, fit_*, lattice_tables, ...; see tables.__all__)
from gnet.analysis.trajectory import trajectory

__all__ = ["fabric", "force_chains", "lower_shares", "node_F_q", "node_forces",
           "packing_stress", "strain_deviation", "stress", "trajectory"]
