"""The q-model on the diamond lattice: P(F) against 4F e^{-2F}, and its spring network.

Run: python examples/qmodel.py
"""

import numpy as np

import gnet
from gnet import lattice, qmodel
from gnet.analysis import strain_deviation

net = qmodel.propagate(128, 500, seed=0)  # q uniform on (0, 1), top row F = 1
F = gnet.node_forces(net).F.to_numpy().reshape(500, 128)
deep = F[400:].ravel()
print(f"rows carry {F.sum(axis=1).min():.12f} .. {F.sum(axis=1).max():.12f} (= lx)")
print(f"deep rows: mean F = {deep.mean():.3f}, var F = {deep.var():.3f} (4F e^-2F: 1, 0.5)")

# the q-model is the spring network k = qF/dY with the same strain on every spring
q = gnet.node_forces(net).q.to_numpy().reshape(500, 128)[:-1]
kl, kr = qmodel.spring_constants(q, F)
solved = lattice.elastic(128, 500, k_left=kl, k_right=kr)
print(f"spring network: max |f - f_qmodel| = {np.abs(solved.force - net.force).max():.1e}, "
      f"dS_N = {strain_deviation(solved):.1e}")
