"""Figures of the paper's kinds, one module per family (matplotlib, no pyplot state).

* :mod:`gnet.plots.lattice`: P(F) against the q-model curve 4F e^{−2F}, C_0(j) with
  C_k(0) in an inset, P̃(q) (the elastic-regime figures of Sec. IV.A.2).
* :mod:`gnet.plots.crossover`: the elastic → q-model iteration.
* :mod:`gnet.plots.network`: contact networks, line width ∝ force.

This package stays import-light: it imports none of its submodules, so that importing
one family of figures never pulls in the others; ``import gnet.plots.lattice`` etc.
Every function builds on a ``matplotlib.figure.Figure`` (or an ``Axes`` it is given),
never on pyplot's global state, so that it works in scripts, tests and worker
processes without a display.
"""
