"""The SPICE netlist: an independent nodal analysis of its text gives gnet's solution."""

import re

import numpy as np

from gnet import laplacian


def test_spice_netlist_reproduces_solution(tmp_path, random_network):
    net = random_network(7, n=15, extra=15)
    fixed = {0: 1.0, 5: 0.0}
    text = laplacian.to_spice(net, fixed, tmp_path / "net.cir")
    assert (tmp_path / "net.cir").read_text() == text
    # an independent nodal analysis of the netlist text alone
    res = re.findall(r"^R\d+ n(\d+) n(\d+) (\S+)$", text, flags=re.M)
    src = re.findall(r"^V\d+ n(\d+) 0 DC (\S+)$", text, flags=re.M)
    assert len(res) == net.n_edges and len(src) == 2 and text.rstrip().endswith(".end")
    g = np.zeros((15, 15))
    for a, b, r in res:
        a, b, c = int(a), int(b), 1 / float(r)
        g[a, a] += c
        g[b, b] += c
        g[a, b] -= c
        g[b, a] -= c
    fixed_idx = np.array([int(n) for n, _ in src])
    fixed_v = np.array([float(v) for _, v in src])
    free = np.setdiff1d(np.arange(15), fixed_idx)
    v = np.linalg.solve(g[np.ix_(free, free)], -g[np.ix_(free, fixed_idx)] @ fixed_v)
    sol = laplacian.solve(net, fixed)
    np.testing.assert_allclose(sol.displacement[free], v, rtol=1e-12)

