"""The analysis layer: per-node F and q, statistics, fits, comparisons.

Nothing here knows where a network came from: it reads positions, contacts and forces.
"""

from gnet.analysis.forces import node_F_q, node_forces

__all__ = ["node_F_q", "node_forces"]
