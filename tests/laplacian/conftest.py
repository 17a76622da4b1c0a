"""Shared networks of the Laplacian tests."""

import numpy as np
import pytest

import gnet


def _random_network(seed, n=60, extra=90):
    """A connected random graph: a random spanning tree plus random extra edges."""
    rng = np.random.default_rng(seed)
    parent = [int(rng.integers(0, v)) for v in range(1, n)]
    i = np.r_[np.arange(1, n), rng.integers(0, n, extra)]
    j = np.r_[parent, rng.integers(0, n, extra)]
    keep = i != j
    return gnet.ForceNetwork(pos=rng.random((n, 2)), i=i[keep], j=j[keep],
                             stiffness=rng.uniform(0.1, 3.0, keep.sum()))


@pytest.fixture
def random_network():
    """``random_network(seed, n=60, extra=90)``: a connected random graph (a random
    spanning tree plus random extra edges) with random positions and stiffnesses."""
    return _random_network
