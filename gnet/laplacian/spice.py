"""The network as a SPICE netlist, so that any circuit simulator can check a solve."""

from __future__ import annotations

from gnet.laplacian.matrices import parse_fixed
from gnet.network import ForceNetwork


def to_spice(net: ForceNetwork, fixed, path) -> str:
    """Write a SPICE netlist of the network and return its text.

    One resistor R = 1/k per edge between nodes ``n<i>`` and ``n<j>``, one DC voltage
    source per fixed node from ground to it with the imposed displacement, and an
    ``.op`` analysis. Node voltages then equal gnet's displacements and the current
    through resistor ``R<e>`` from ``n<i>`` to ``n<j>`` equals the edge force. The file is
    written atomically.
    """
    from gnet._files import write_text

    idx, vals = parse_fixed(fixed, net.n_nodes)
    lines = [f"* gnet scalar spring network: {net.n_nodes} nodes, {net.n_edges} springs",
             "* resistor = 1/stiffness, node voltage = displacement, current = force"]
    for e, (a, b, k) in enumerate(zip(net.i.tolist(), net.j.tolist(), net.stiffness.tolist())):
        lines.append(f"R{e} n{a} n{b} {1.0 / k:.17g}")
    for s, (node, v) in enumerate(zip(idx.tolist(), vals.tolist())):
        lines.append(f"V{s} n{node} 0 DC {v:.17g}")
    lines += [".op", ".end", ""]
    text = "\n".join(lines)
    write_text(path, text)
    return text
