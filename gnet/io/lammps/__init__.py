"""LAMMPS text dumps: particles from ``dump custom``, contacts from ``dump local``.

Particles: a ``dump custom`` file (optionally gzipped, possibly many snapshots)::

    ITEM: TIMESTEP
    1000
    ITEM: NUMBER OF ATOMS
    2
    ITEM: BOX BOUNDS pp ff pp
    0.0 20.0
    -1.0 30.0
    -0.5 0.5
    ITEM: ATOMS id type x y z radius
    1 1 2.5 3.0 0.0 1.0
    ...

Columns are found by name: ``id``; ``type`` (needed with ``wall_types``); x from ``x``,
``xu``, ``xs`` or ``xsu`` (scaled ones are multiplied out with the box); y likewise;
``radius`` or ``diameter``. ``BOX BOUNDS`` flags give periodicity: ``pp`` in x makes
the network periodic in x. Triclinic boxes are accepted only with zero tilt.

**2D or 3D** (``dimension``): a dump whose ``z`` column (or ``zu``, ``zs``, ``zsu``)
holds more than one value is a 3D packing of spheres (``dimension="auto"``, the
default); one without a z column, or with every z equal (``fix enforce2d``), is 2D and
z is ignored. In 3D, z is the compression axis by default (``down="-z"``, gravity along
−z: z is negated), every periodic direction of the box other than the axis (``pp`` in x
and/or y) gets the minimum image, ``dx dy dz`` / ``fx fy fz`` replace ``dx dy`` /
``fx fy``, and walls are planes normal to the axis, made of wall particles
(``wall_types``) as in 2D, or ``fix wall/gran`` contacts (``wall_columns``), read in 3D
as in 2D (roles ``fz``, ``cz`` added; the axis force and contact point are required).

Contacts: a ``dump local`` file of ``compute property/local patom1 patom2`` and
``compute pair/local force [dx dy] [dist]`` (or ``fx fy``), both with ``cutoff radius``
(:data:`RECIPE` gives the input lines), e.g.::

    compute pl all property/local patom1 patom2 cutoff radius
    compute pf all pair/local force dx dy dist cutoff radius
    dump 2 all local 1000 contacts.dump c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]

whose ``ITEM: ENTRIES`` header then reads ``c_pl[1] c_pl[2] c_pf[1] ...``: LAMMPS
names these columns after the computes, not after their meaning. Columns named
meaningfully with ``dump_modify colname`` are recognized by themselves:
``patom1``/``id1``/``i``, ``patom2``/``id2``/``j``, ``force``/``fn``, ``fx``/``fy``,
``dx``/``dy``, ``dist``. Otherwise gnet needs to be told which is which, with
``columns=``: a mapping ``{"i": "c_pl[1]", "j": "c_pl[2]", "fn": "c_pf[1]", "dx":
"c_pf[2]", "dy": "c_pf[3]", "dist": "c_pf[4]"}``, a list naming every ENTRIES column in
order (``["i", "j", "fn", "dx", "dy", "dist"]``, ``"-"`` for a column to ignore), or
either as one comma-separated string (``"i,j,fn,dx,dy,dist"``,
``"i=c_pl[1],j=c_pl[2],fn=c_pf[1]"``).

Sign of ``fx fy``: LAMMPS's ``pair/local fx fy`` is the force on ``patom1`` from
``patom2``, F·(x₁ − x₂)/r with F > 0 for repulsion (checked on real output: its length is
``pair/local force`` and it points from atom 2 to atom 1 in loaded contacts). gnet's
normal force is its projection fn = f·(x₁ − x₂)/|x₁ − x₂| (x₁ − x₂ from dx, dy when
present, else the minimum image of the positions): compressive positive; a damped
separating contact gives fn < 0, handled by ``negative_forces``. The rest of ``fx fy fz``
would be the tangential force, but for LAMMPS output it is round-off: every pair
style's ``single()`` returns the central force fpair·(x₁ − x₂). Central ``fx fy (fz)``
(perpendicular part ≤ :data:`CENTRAL_FORCE_RATIO` of Σ|fn|) are read as normal forces
only: ``ft`` None, ``meta["tangential"]`` false, friction unknown to the analysis;
otherwise the perpendicular part is kept as ``ft``.

Tangential (friction) forces: the ``gran/*`` pair styles give them as ``compute
pair/local p1 p2 p3`` (the tangential force on ``patom1``, checked on real output: with
it every grain of a settled packing is in force balance, with the opposite sign it is
not), read with the roles ``tx ty tz`` (``tx ty`` in 2D; or ``colname`` ``tx``/``ftx``
...): ``columns="i,j,fn,dx,dy,dz,dist,tx,ty,tz"``. They are added to the tangential part
of ``fx fy fz`` when both are given. ``meta["tangential"]`` is true when ``tx ty (tz)``
or ``fx fy (fz)`` that are not central were read; a wall-particle contact then carries,
as its normal force, the axis part of the whole force (normal + tangential) on the grain,
and its in-plane
part as the tangential force (:func:`gnet.io.wall_points.flat_wall_force`); a ``fix
wall/gran`` contact likewise from the fix's force (fy, and fx as tangential).

Walls from ``fix wall/gran`` never appear in ``pair/local``. With the fix's keyword
``contacts``, its per-atom array (1: contact flag, 2–4: force on the particle from the
wall, 5–7: contact point, 8: radius) can be dumped with the particles (``f_ID[1]
f_ID[2] f_ID[3] f_ID[5] f_ID[6]``) and read with ``wall_columns="f_ID"``.
``meta["wall_contacts_source"]`` says where the wall contacts came from; without any, a
warning names the options that supply them.

``fix wall/gran/region ... contacts`` writes an array of the same layout (8 columns), read
the same way (``wall_columns="f_ID"``; its contacts are told apart as floor, lid or side
by their direction, as for several plane fixes). But it holds **one contact per
particle**: a particle touching two faces of the region (an edge or a corner of a
block) keeps one of them, flag 1, and the other is in no output. Checked on real output
(``data/lammps_real/fix_region_3d``): 16 of 51 spheres reach two faces of the block,
the array's force sum is (−2.85, −1.67, 41.35) where the wall's true force is the weight
(0, 0, 40.58). gnet reads what the array holds (Z and the wall forces then lack those
contacts); for every contact, give each face its own ``fix wall/gran`` plane
(``xplane``, ``yplane``, ``zplane``), as ``data/lammps_real/fix_walls_3d`` does.

Choices
-------
* ``down`` defaults to ``"-y"`` in 2D and ``"-z"`` in 3D: LAMMPS packings usually have
  gravity along −y (2D) or −z (3D), so that coordinate is negated to get gnet's
  axis-down convention.
* Wall particles (``wall_types``) are removed from the discs; every wall particle above
  the median height of the other particles belongs to the top wall, the others to the
  bottom wall; the wall node sits at the mean height of its particles. A contact with a
  wall particle becomes a contact with that wall carrying the *vertical component*
  fn·|n·ẑ| of its force (gnet's wall contacts are along the axis ẑ; with tangential
  forces, the axis part of the whole force); its overlap is computed from the real wall
  particle. Contacts between two wall particles are dropped.
* ``fix wall/gran`` contacts (``wall_columns``): the normal force is the projection of
  the wall's force on the unit vector from the contact point to the centre, and the
  contact carries its vertical component, like a wall particle's; the overlap is the
  radius minus the centre's distance to the contact point; the wall is the bottom one
  when the contact point lies below the centre (after ``down``), and it sits at the mean
  height of its contact points. Contacts more than 60° from the vertical (side walls)
  are no edge of this flat view: they are counted in ``meta["side_wall_contacts_dropped"]``
  and listed in ``meta["side_wall_contacts"]`` (particle ids and the wall's normal force),
  which Z and the rattler rule count (:func:`gnet.analysis.packing.side_wall_contacts`);
  the mechanics view (``walls="particles"``) keeps every fix contact, side walls
  included, as a contact with a ``WALL_POINT`` node at its contact point.
* Pairs listed at zero force whose surfaces are apart (``cutoff type``) are dropped and
  counted in ``meta["open_pairs_dropped"]``, pairs with a wall particle included
  (``meta["open_wall_pairs_dropped"]``): :func:`gnet.io.assemble.assemble` does it,
  a wall particle's gap given to it as a negative overlap.
* dx/dy, when present, are checked (up to sign: LAMMPS writes x_i − x_j) against the
  minimum image of the positions; overlaps come from ``dist`` when present, otherwise
  from the positions.
* Without ``timestep`` the last snapshot of the particle dump is used; the contact
  dump must have a snapshot at the same timestep.
"""


from gnet.io.lammps.dump import snapshots
from gnet.io.lammps.parse import (
    CENTRAL_FORCE_RATIO,
    ROLES,
    DumpContacts,
    DumpParticles,
    parse_columns,
    parse_contacts,
    parse_particles,
)
from gnet.io.lammps.read import RECIPE, check_dimension, read_lammps, read_lammps_snapshot
from gnet.io.lammps.walls import WALL_ROLES, particle_wall_contacts
from gnet.io.lammps.write import write_lammps

__all__ = ["CENTRAL_FORCE_RATIO", "RECIPE", "ROLES", "WALL_ROLES", "DumpContacts",
           "DumpParticles", "check_dimension", "parse_columns", "parse_contacts",
           "parse_particles", "particle_wall_contacts", "read_lammps", "read_lammps_snapshot",
           "snapshots", "write_lammps"]
