"""gnet: force networks in granular and elastic media.

A toolkit around one data type, :class:`ForceNetwork` (a graph with edge forces), one
graph-Laplacian solver (:mod:`gnet.laplacian`) and one analysis layer
(:func:`node_forces` and :mod:`gnet.analysis`), reproducing and extending
M. L. Nguyen and S. N. Coppersmith, "A scalar model of inhomogeneous elastic and
granular media" (2000).

The names below are loaded on first use (PEP 562): ``import gnet`` itself imports
nothing heavy, so that the ``gnet`` command (:mod:`gnet.cli`) is inside its own
Ctrl-C handling before numpy, scipy and numba load. ``gnet.lattice``,
``gnet.ForceNetwork``, ``from gnet import node_forces`` (and any submodule as an
attribute, e.g. ``gnet.packings``) work as with eager imports.
"""

import importlib
import importlib.util

from gnet._numba_cache import install_on_import, numba_cache_fallback  # small modules only

numba_cache_fallback()  # before any gnet module imports numba
install_on_import()  # numba's cache saves and loads under a lock (gnet._numba_cache)

__all__ = ["ForceNetwork", "NodeKind", "analysis", "crossover", "ensemble", "io", "laplacian",
           "lattice", "md", "node_forces", "qmodel"]
__version__ = "0.1.0"

#: Attribute -> module that defines it (the subpackages are their own module).
_LAZY = {"ForceNetwork": "gnet.network", "NodeKind": "gnet.network",
         "node_forces": "gnet.analysis.forces",
         **{m: f"gnet.{m}" for m in ("analysis", "crossover", "ensemble", "io", "laplacian",
                                     "lattice", "md", "qmodel")}}


def __getattr__(name: str):
    target = _LAZY.get(name)
    if target is None:  # any other subpackage or module, e.g. gnet.packings
        if name.startswith("_") or importlib.util.find_spec(f"gnet.{name}") is None:
            raise AttributeError(f"module 'gnet' has no attribute {name!r}")
        target = f"gnet.{name}"
    module = importlib.import_module(target)
    value = module if module.__name__ == f"gnet.{name}" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
