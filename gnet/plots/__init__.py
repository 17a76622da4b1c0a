"""Figures of the paper's kinds, one module per family (matplotlib, no pyplot state).

* :mod:`gnet.plots.lattice`: P(F) against the q-model curve 4F e^{−2F}, C_0(j) with
  C_k(0) in an inset, P̃(q) (the elastic-regime figures of Sec. IV.A.2).
* :mod:`gnet.plots.crossover`: the elastic → q-model iteration.
* :mod:`gnet.plots.network`: contact networks, line width ∝ force.

This package stays import-light: it imports none of its submodules, so that importing
one family of figures never pulls in the others; ``import gnet.plots.lattice`` etc.
Every function builds on a ``matplotlib.figure.Figure`` (or an ``Axes`` it is given),
never on pyplot's global state, so that it works in scripts, tests and worker
processes without a display. :func:`save_figure` writes any of them, atomically.
"""

from __future__ import annotations

from pathlib import Path

from gnet._files import atomic_path, check_interrupt


def save_figure(fig, path, *, dpi: int = 120, close: bool = True, **savefig_kwargs) -> Path:
    """Write ``fig`` to ``path`` atomically (:func:`gnet._files.atomic_path`) and close it.

    The format follows the suffix (png, pdf, svg; png without one). ``close=False`` keeps
    the figure open, to save it again in another format. A figure made by pyplot is
    released from pyplot's registry; one built on ``matplotlib.figure.Figure`` needs no
    pyplot at all. Further keywords go to ``Figure.savefig`` (e.g. ``bbox_inches``).
    """
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    check_interrupt()  # a Ctrl-C that matplotlib's first import caught and ignored
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, **savefig_kwargs)
    if close and getattr(fig.canvas, "manager", None) is not None:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path
