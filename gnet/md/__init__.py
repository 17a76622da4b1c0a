"""Molecular dynamics of polydisperse discs between two walls (paper Sec. III.B).

>>> from gnet.md import compress
>>> packings = compress(1024, law="linear", seed=0, out="md_run")   # doctest: +SKIP
>>> net = packings[0].to_network()                                   # doctest: +SKIP

Modules: :mod:`~gnet.md.system` (parameters, state, initial configuration),
:mod:`~gnet.md.contact` (force laws), :mod:`~gnet.md.forces` (pair and wall loops),
:mod:`~gnet.md.neighbors` (cell / Verlet list), :mod:`~gnet.md.integrate` (velocity
Verlet, time step), :mod:`~gnet.md.quench` (FIRE to the equilibrium of the normal
forces, the end of every stage), :mod:`~gnet.md.protocol` (Π₀, stages, rest, checkpoints; its
:data:`~gnet.md.protocol.VERSION`, :func:`~gnet.md.protocol.cache_key` and the ensemble
task :func:`~gnet.md.protocol.realization` of the pipelines),
:mod:`~gnet.md.packing` (:class:`Packing` and its folder format).
"""

from gnet.md.contact import DELTA_R0, hertz_D
from gnet.md.integrate import BlowUpError, Simulation, stability_limit, time_step
from gnet.md.packing import Packing
from gnet.md.protocol import (
                              DEFAULT_STAGES,
                              RestCriterion,
                              compress,
                              memory_estimate,
                              reference_pressure,
                              relax,
                              stage_plan,
                              stages_frame,
)
from gnet.md.system import MDParams, State, box_size, initial_state

__all__ = ["DEFAULT_STAGES", "DELTA_R0", "BlowUpError", "MDParams", "Packing", "RestCriterion",
           "Simulation", "State", "box_size", "compress", "hertz_D", "initial_state",
           "memory_estimate", "reference_pressure", "relax", "stability_limit", "stage_plan",
           "stages_frame", "time_step"]
