"""What every packing statistic checks first: the network is a packing (radii, walls)."""

from __future__ import annotations

import numpy as np

from gnet.network import ForceNetwork, NodeKind

#: Node kinds of the walls: never particles, never rattlers.
WALLS = (int(NodeKind.TOP_WALL), int(NodeKind.BOTTOM_WALL))


def check_packing(net) -> np.ndarray:
    """Validate a packing network; return the bool mask of disc nodes."""
    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a packing ForceNetwork, got {type(net).__name__}")
    if net.radius is None:
        raise ValueError("net: the network has no radii; build packings with "
                         "gnet.network.packing_network or read them with gnet.io.read_packing")
    if net.scalar:
        raise ValueError("net: this is a scalar network; packing statistics need the vector "
                         "contact network (scalar=False)")
    disc = ~np.isin(net.kind, WALLS)
    if not disc.any():
        raise ValueError("net: the packing has no discs")
    return disc
