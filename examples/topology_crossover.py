"""Is the q-model's force network topologically different from the elastic one, and how
does that change along the crossover iteration? (issue 24, the paper tie-in in small)

    python examples/topology_crossover.py [--lx 32] [--ly 100] [--realizations 4]

For every realization: a target q (uniform), the iteration elastic (n = 0) -> q-model
(gnet.crossover.iterate, n = 0, 1, 3, 10, 30, 100) and the q-model network of the same q
with a uniform top row (gnet.qmodel); of each network the total persistence of β0 and β1
(units of F̄ = 1, gnet.analysis.persistence; the lattice has no triangles, so the flag
complex is the graph), the bottleneck distance of its β0 and β1 diagrams from the
q-model's, the number of communities per node and the modularity at γ = 1
(gnet.analysis.communities). Printed: mean and standard error over the realizations.
"""

import argparse

import numpy as np
import pandas as pd

from gnet import crossover, qmodel
from gnet.analysis.communities import communities
from gnet.analysis.persistence import diagram_distance, persistence

LABELS = (0, 1, 3, 10, 30, 100)


def statistics(net, reference):
    p, c = persistence(net), communities(net, gamma=1.0)
    return {"total_p0": p.total(0), "total_p1": p.total(1),
            "bottleneck_0": diagram_distance(p, reference, 0),
            "bottleneck_1": diagram_distance(p, reference, 1),
            "communities_per_node": len(c.table) / net.n_nodes, "Q": c.modularity}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lx", type=int, default=32)
    ap.add_argument("--ly", type=int, default=100)
    ap.add_argument("--realizations", type=int, default=4)
    a = ap.parse_args()
    rows = []
    for seed in range(a.realizations):
        q = qmodel.draw_q(a.lx, a.ly, "uniform", seed=seed)
        F = qmodel.propagate_forces(q, np.ones(a.lx))
        qnet = qmodel.as_network(q, F / F.mean())
        reference = persistence(qnet)
        for it in crossover.iterate(a.lx, a.ly, n_iter=LABELS[-1], q=q, record=LABELS):
            rows.append({"network": f"n = {it.n}", **statistics(it.net, reference)})
        rows.append({"network": "q-model", **statistics(qnet, reference)})
    table = pd.DataFrame(rows).groupby("network", sort=False).agg(["mean", "sem"])
    with pd.option_context("display.width", 160):
        print(table.round(3).to_string())


if __name__ == "__main__":
    main()
