"""Contacts with walls that are not flat wall nodes, for the readers of files that have
them: :func:`flat_wall_force` sees a contact with a wall particle (or a curved wall) as
one with gnet's flat wall, and :func:`with_wall_points` adds one
:attr:`~gnet.network.NodeKind.WALL_POINT` node per contact with a geometric wall (LAMMPS
``fix wall/gran``, MercuryDPM ``InfiniteWall``) for the mechanics."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from gnet.io.checks import lookup


def flat_wall_force(fn, u, ft, ax):
    """A contact with a wall particle (or a curved wall) seen as one with a flat wall.

    gnet's walls are planes normal to the compression axis ``ax``, so a wall contact is
    along the axis. Given the contact's normal force ``fn`` (C,), compressive positive,
    the unit normal ``u`` (C, d) from the wall (particle) to the grain and the tangential
    force ``ft`` (C, d) on the grain, all in the file's frame, the whole force on the
    grain is fn u + ft; its part along the axis, taken positive when it pushes the grain
    away from the wall, is the flat wall's normal force, and the rest (in the wall plane)
    its tangential force. Returns (fn_wall (C,), ft_wall (C, d))."""
    whole = fn[:, None] * u + ft
    fn_wall = whole[:, ax] * np.sign(u[:, ax])
    ft_wall = whole.copy()
    ft_wall[:, ax] = 0.0
    return fn_wall, ft_wall


@dataclass(frozen=True, kw_only=True)
class WallPoints:
    """Contacts with a geometric wall, one row each, in the file's frame: ``ids``,
    ``lines`` (K,) the particle of each contact (file id and line), ``centres`` (K, d)
    and ``radius`` (K,) that particle's centre and radius, ``points`` (K, d) the contact
    points on the wall and ``forces`` (K, d) the force on the particle from the wall."""

    ids: np.ndarray
    lines: np.ndarray
    centres: np.ndarray
    radius: np.ndarray
    points: np.ndarray
    forces: np.ndarray


def with_wall_points(net, walls: WallPoints, *, path, down: str):
    """``net`` with one :attr:`~gnet.network.NodeKind.WALL_POINT` node per contact of
    ``walls`` with a geometric wall (LAMMPS ``fix wall/gran``, MercuryDPM
    ``InfiniteWall``) at its contact point, joined to its particle by the wall's normal
    force and the rest of the force as tangential (side walls included; the nodes' ids
    −3, −4, … below every other id). ``path`` names the file in errors; ``down`` is the
    reader's (the axis component is negated with "-" into gnet's frame). The overlap is
    the radius minus the centre's distance to the contact point."""
    from gnet.network import NodeKind

    k = len(walls.ids)
    if not k:
        return net
    dim = net.dim
    ax = "xyz".index(down[1])
    flip = np.ones(dim)
    flip[ax] = 1.0 if down[0] == "+" else -1.0
    grain = lookup(path, net.id, np.asarray(walls.ids), np.asarray(walls.lines))
    c = np.asarray(walls.points, float) * flip
    u = net.pos[grain] - c  # from the contact point to the centre, gnet's frame
    u = u / np.hypot.reduce(u, axis=1)[:, None]
    fg = np.asarray(walls.forces, float) * flip
    fn = (fg * u).sum(axis=1)
    ft = fg - fn[:, None] * u
    n0 = net.n_nodes
    id_ = None if net.id is None else np.concatenate(
        [net.id, np.full(k, int(min(net.id.min(), 0)) - 1) - np.arange(k)])
    gap = np.hypot.reduce(np.asarray(walls.centres, float) - np.asarray(walls.points, float),
                          axis=1)
    return dataclasses.replace(
        net, pos=np.concatenate([net.pos, c]),
        radius=np.concatenate([net.radius, np.full(k, np.inf)]),
        kind=np.concatenate([net.kind, np.full(k, int(NodeKind.WALL_POINT), np.int8)]),
        id=id_, i=np.concatenate([net.i, grain]), j=np.concatenate([net.j, n0 + np.arange(k)]),
        force=np.concatenate([net.force, fn]),
        stiffness=np.concatenate([net.stiffness, np.ones(k)]),
        overlap=None if net.overlap is None else np.concatenate(
            [net.overlap, np.maximum(np.asarray(walls.radius, float) - gap, 0.0)]),
        ft=None if net.ft is None else np.concatenate([net.ft, ft]))
