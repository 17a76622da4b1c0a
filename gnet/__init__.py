"""gnet: force networks in granular and elastic media.

A toolkit around one data type, :class:`ForceNetwork` (a graph with edge forces), one
graph-Laplacian solver (:mod:`gnet.laplacian`) and one analysis layer
(:func:`node_forces` and :mod:`gnet.analysis`), reproducing and extending
M. L. Nguyen and S. N. Coppersmith, "A scalar model of inhomogeneous elastic and
granular media" (2000).
"""

from gnet import analysis, crossover, ensemble, io, laplacian, lattice, md, qmodel
from gnet.analysis.forces import node_forces
from gnet.network import ForceNetwork, NodeKind

__all__ = ["ForceNetwork", "NodeKind", "analysis", "crossover", "ensemble", "io", "laplacian",
           "lattice", "md", "node_forces", "qmodel"]
__version__ = "0.1.0"
