"""The exports of a :class:`~gnet.network.ForceNetwork`: its node and edge tables, the
networkx graph and the CSV network archive (``nodes.csv``, ``edges.csv``,
``network.json``), written and read back bit for bit.

:class:`~gnet.network.ForceNetwork`'s methods ``nodes_frame``, ``edges_frame``,
``to_networkx``, ``from_networkx``, ``write_csv`` and ``read_csv`` call these functions.
This module sits below :mod:`gnet.network` (tests/test_layers.py): it reads the fields
of the network it is given and returns the keywords of the constructor it reads, so it
never imports the class.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import atomic_path, ensure_out_dir, json_default, write_text

#: Geometry fields beyond ``box_x`` written by the exports when they are not the 2D default.
_GEOMETRY_KEYS = ("box_y", "box_z", "axis")
#: Columns of the tangential force in ``edges.csv`` (and gnet's ``contacts.csv``).
_FT_COLUMNS = ("ft_x", "ft_y", "ft_z")
_NODE_OPTIONAL = ("radius", "row", "col", "displacement", "fixed", "id")
_EDGE_OPTIONAL = ("overlap",)


def nodes_frame(net) -> pd.DataFrame:
    """The table of :meth:`gnet.network.ForceNetwork.nodes_frame`."""
    cols = {"node": np.arange(net.n_nodes)}
    cols.update({c: net.pos[:, k] for k, c in enumerate("xyz"[: net.dim])})
    cols["kind"] = net.kind.astype(int)
    df = pd.DataFrame(cols)
    for name in _NODE_OPTIONAL:
        v = getattr(net, name)
        if v is not None:
            df[name] = v
    return df


def edges_frame(net) -> pd.DataFrame:
    """The table of :meth:`gnet.network.ForceNetwork.edges_frame`."""
    df = pd.DataFrame(
        {"edge": np.arange(net.n_edges), "i": net.i, "j": net.j,
         "stiffness": net.stiffness, "force": net.force}
    )
    if net.overlap is not None:
        df["overlap"] = net.overlap
    if net.ft is not None:
        for k, c in enumerate(_FT_COLUMNS[: net.dim]):
            df[c] = net.ft[:, k]
    return df


def geometry_info(net) -> dict:
    """The 3D geometry fields for the exports (empty for a 2D network with its default
    axis and no other periodic direction, so that 2D exports stay as they were)."""
    info = {k: getattr(net, k) for k in _GEOMETRY_KEYS if k != "axis"
            and getattr(net, k) is not None}
    if net.dim != 2 or net.axis != 1:
        info["axis"] = net.axis
    return info


def to_networkx(net):
    """The graph of :meth:`gnet.network.ForceNetwork.to_networkx`."""
    import networkx as nx

    g = nx.MultiGraph(box_x=net.box_x, scalar=net.scalar, meta=dict(net.meta),
                      **geometry_info(net))
    for n in range(net.n_nodes):
        attrs = {"pos": tuple(float(v) for v in net.pos[n]), "kind": int(net.kind[n])}
        for name in _NODE_OPTIONAL:
            v = getattr(net, name)
            if v is not None:
                attrs[name] = v[n].item()
        g.add_node(n, **attrs)
    for e in range(net.n_edges):
        attrs = {"stiffness": float(net.stiffness[e]), "force": float(net.force[e]),
                 "i": int(net.i[e])}
        if net.overlap is not None:
            attrs["overlap"] = float(net.overlap[e])
        if net.ft is not None:
            attrs["ft"] = tuple(float(v) for v in net.ft[e])
        g.add_edge(int(net.i[e]), int(net.j[e]), key=e, **attrs)
    return g


def networkx_fields(g) -> dict:
    """The constructor's keywords of the network of a networkx graph
    (:meth:`gnet.network.ForceNetwork.from_networkx`)."""
    n = _graph_size(g)
    data = dict(g.nodes(data=True))
    missing = [k for k in range(n) if "pos" not in data[k]]
    if missing:
        raise ValueError(f"from_networkx: node {missing[0]} has no 'pos' attribute")
    try:
        kw = {"pos": np.array([data[k]["pos"] for k in range(n)], dtype=float)}
    except ValueError:
        raise ValueError("from_networkx: every node's 'pos' must have the same length "
                         "(2 or 3 coordinates)") from None
    if n == 0:
        kw["pos"] = np.zeros((0, 2))
    for name in ("kind",) + _NODE_OPTIONAL:
        have = [name in data[k] for k in range(n)]
        if any(have) and not all(have):
            raise ValueError(f"from_networkx: attribute {name!r} is on some nodes only")
        if n and all(have):
            kw[name] = np.array([data[k][name] for k in range(n)])
    if g.is_multigraph():
        edges = list(g.edges(keys=True, data=True))
        keyed = all(isinstance(k, int) for _, _, k, _ in edges)
        if keyed:
            edges.sort(key=lambda t: t[2])
        rows = [(d.get("i", u), v if d.get("i", u) == u else u, d) for u, v, _, d in edges]
    else:
        rows = [(u, v, d) for u, v, d in g.edges(data=True)]
    kw["i"] = np.array([r[0] for r in rows], dtype=np.int64)
    kw["j"] = np.array([r[1] for r in rows], dtype=np.int64)
    kw["stiffness"] = np.array([r[2].get("stiffness", 1.0) for r in rows], dtype=float)
    kw["force"] = np.array([r[2].get("force", 0.0) for r in rows], dtype=float)
    if rows and all("overlap" in r[2] for r in rows):
        kw["overlap"] = np.array([r[2]["overlap"] for r in rows], dtype=float)
    have_ft = [("ft" in r[2]) for r in rows]
    if any(have_ft) and not all(have_ft):
        raise ValueError("from_networkx: edge attribute 'ft' is on some edges only; give "
                         "every edge its tangential force (zeros where there is none)")
    if rows and all(have_ft):
        try:
            kw["ft"] = np.array([r[2]["ft"] for r in rows], dtype=float)
        except ValueError:
            raise ValueError("from_networkx: every edge's 'ft' must have d components "
                             "(the length of 'pos')") from None
    geom = {k: g.graph.get(k) for k in _GEOMETRY_KEYS}
    return dict(box_x=g.graph.get("box_x"), scalar=g.graph.get("scalar", False),
                meta=dict(g.graph.get("meta", {})), **geom, **kw)


def _graph_size(g) -> int:
    """The number of nodes of the networkx graph ``g`` (:meth:`ForceNetwork.from_networkx`),
    whose nodes must be 0..N−1; anything but a graph is a TypeError saying what to pass."""
    import networkx as nx

    if not isinstance(g, nx.Graph):
        raise TypeError(f"from_networkx: expected a networkx graph (nx.Graph, nx.MultiGraph, "
                        f"e.g. from ForceNetwork.to_networkx()), got {type(g).__name__}")
    nodes = sorted(g.nodes)
    n = len(nodes)
    if nodes != list(range(n)):
        raise ValueError("from_networkx: nodes must be the integers 0..N-1; relabel with "
                         "networkx.convert_node_labels_to_integers first")
    return n


def write_csv(net, directory) -> Path:
    """The archive of :meth:`gnet.network.ForceNetwork.write_csv`."""
    out = ensure_out_dir(directory)
    for name, frame in (("nodes.csv", nodes_frame(net)), ("edges.csv", edges_frame(net))):
        with atomic_path(out / name) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.17g")
    info = {"format": "gnet-network", "version": 1, "box_x": net.box_x,
            **geometry_info(net), "scalar": net.scalar, "meta": net.meta}
    write_text(out / "network.json", json.dumps(info, indent=2, default=json_default))
    return out


def read_csv_fields(directory) -> dict:
    """The constructor's keywords of the network archived in ``directory``
    (:meth:`gnet.network.ForceNetwork.read_csv`)."""
    d = Path(directory)
    for name in ("nodes.csv", "edges.csv", "network.json"):
        if not (d / name).is_file():
            raise ValueError(f"read_csv: {str(d / name)!r} is missing; expected the files "
                             "written by ForceNetwork.write_csv")
    try:
        info = json.loads((d / "network.json").read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"read_csv: network.json is not valid JSON ({exc})") from None
    nodes = _read_table(d / "nodes.csv", ("node", "x", "y", "kind"))
    edges = _read_table(d / "edges.csv", ("edge", "i", "j", "stiffness", "force"))
    if not np.array_equal(nodes["node"].to_numpy(), np.arange(len(nodes))):
        raise ValueError("read_csv: nodes.csv column 'node' must be 0..N-1 in order")
    coords = ["x", "y", "z"] if "z" in nodes else ["x", "y"]
    kw = {"pos": nodes[coords].to_numpy(float), "kind": nodes["kind"].to_numpy()}
    for name in _NODE_OPTIONAL:
        if name in nodes:
            kw[name] = nodes[name].to_numpy()
    for name in ("i", "j", "stiffness", "force") + _EDGE_OPTIONAL:
        if name in edges:
            kw[name] = edges[name].to_numpy()
    ft_cols = _FT_COLUMNS[: kw["pos"].shape[1]]
    if any(c in edges for c in ft_cols):
        missing = [c for c in ft_cols if c not in edges]
        if missing:
            raise ValueError(f"read_csv: edges.csv has tangential force columns but lacks "
                             f"{missing}; a {len(ft_cols)}D network needs {list(ft_cols)}")
        kw["ft"] = edges[list(ft_cols)].to_numpy(float)
    geom = {k: info.get(k) for k in _GEOMETRY_KEYS}
    return dict(box_x=info.get("box_x"), scalar=info.get("scalar", False),
                meta=info.get("meta", {}), **geom, **kw)


def _read_table(path: Path, required: tuple) -> pd.DataFrame:
    try:
        df = pd.read_csv(path)
    except Exception as exc:
        raise ValueError(f"read_csv: could not parse {str(path)!r} ({exc})") from None
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise ValueError(f"read_csv: {path.name} lacks column(s) {missing}; has {list(df.columns)}")
    return df
