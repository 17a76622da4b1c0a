"""Contact-network statistics of disc and sphere packings (paper Secs. III.B, IV.B and V).

Everything here takes a packing :class:`~gnet.ForceNetwork` as built by
:func:`gnet.network.packing_network` (discs 0..N−1, bottom wall N, top wall N+1;
``scalar=False``), whether it came from ``gnet.md`` or from a file (:mod:`gnet.io`),
in 2D (discs) or 3D (spheres): the dimension d, the compression axis ẑ (y in 2D, z in
3D, pointing down) and the periodic lengths are the network's; "disc" below means a
particle of either kind, "vertical" along the axis and "in-plane" normal to it.
Lengths are reported in units of the packing's mean disc radius a_D (its own mean
radius, whatever the file's units), so that packings from different sources compare.

One module per concept, every public name importable from here:

* :mod:`gnet.analysis.packing.contacts`: force-bearing contacts, rattlers and their rule,
  the per-particle table (F, q, Z, F_wall) and the contact summary (N_C, Z, δR, δS_MD);
* :mod:`gnet.analysis.packing.pairs`: the pair-binned correlations C_k(j), Mueth's
  K1(r) and the mean layer spacing;
* :mod:`gnet.analysis.packing.scalar_model`: the scalar model solved on the contact graph;
* :mod:`gnet.analysis.packing.tabulate`: the tables of ``gnet analyze``
  (:func:`packing_tables`) and the means over packings (:func:`combine`,
  :func:`fit_contacts`);
* :mod:`gnet.analysis.packing.options`: the option groups of :func:`packing_tables`
  (:class:`RattlerOptions`, :class:`StatisticsOptions`, :class:`ScalarOptions`,
  :class:`MechanicsOptions`).

The exact reference packing of these statistics, :func:`gnet.packings.triangular_packing`,
is a builder and lives outside the analysis layer.
"""

from gnet.analysis.packing.contacts import FRICTION as FRICTION
from gnet.analysis.packing.contacts import FRICTION_FT_RATIO as FRICTION_FT_RATIO
from gnet.analysis.packing.contacts import (
    contact_overlap,
    contact_summary,
    find_rattlers,
    force_bearing,
    friction_ratio,
    friction_state,
    mean_radius,
    packing_particles,
    rattler_rule,
    side_wall_contacts,
)
from gnet.analysis.packing.options import DEFAULT_BIN_WIDTH as DEFAULT_BIN_WIDTH
from gnet.analysis.packing.options import (
    MechanicsOptions,
    RattlerOptions,
    ScalarOptions,
    StatisticsOptions,
    table_options,
)
from gnet.analysis.packing.pairs import TOLERANCE as TOLERANCE
from gnet.analysis.packing.pairs import bottom_K1, layer_spacing, pair_correlation
from gnet.analysis.packing.scalar_model import scalar_model
from gnet.analysis.packing.tabulate import combine, fit_contacts, packing_tables

__all__ = ["FRICTION", "FRICTION_FT_RATIO", "MechanicsOptions", "RattlerOptions", "ScalarOptions",
           "StatisticsOptions", "bottom_K1", "combine", "contact_overlap",
           "contact_summary", "find_rattlers", "fit_contacts", "force_bearing",
           "friction_ratio", "friction_state", "layer_spacing", "mean_radius",
           "packing_particles", "packing_tables", "pair_correlation", "rattler_rule",
           "scalar_model", "side_wall_contacts", "table_options"]
