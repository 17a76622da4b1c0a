"""The tables of every real LAMMPS fixture (data/lammps_real/*), pinned.

A change to the shared reading mechanism (gnet.io) or to the analysis must leave them
unchanged: every table of ``packing_tables(net, mechanics=MechanicsOptions())`` is compared
column by column with tests/reference/test_real_tables_pinned/<fixture>/<table>.csv
(integers, flags and strings exactly, floats to the tolerance tests/conftest.py states)."""

from pathlib import Path

import pytest

from gnet.analysis.packing import MechanicsOptions, RattlerOptions, packing_tables
from gnet.io.lammps import read_lammps

REAL = Path(__file__).resolve().parents[1] / "data" / "lammps_real"
PW, FW, S3 = REAL / "particle_walls", REAL / "fix_walls", REAL / "spheres_3d"
COLS_2D = "i,j,fn,dx,dy,dist"
COLS_3D = "i,j,fn,dx,dy,dz,dist"

#: Each fixture: the particle dump, the contact dump and the reader's options.
FIXTURES = {
    "particle_walls": (PW / "particles.dump", PW / "contacts.local",
                       dict(wall_types=[2], columns=COLS_2D)),
    "particle_walls_cutoff_type": (PW / "particles.dump",
                                   PW / "variants" / "contacts_cutoff_type.local",
                                   dict(wall_types=[2], columns=COLS_2D)),
    "particle_walls_ft": (PW / "particles.dump", PW / "variants" / "contacts_ft.local",
                          dict(wall_types=[2], columns="i,j,fn,dx,dy,dist,tx,ty,-")),
    "fix_walls": (FW / "particles.dump", FW / "contacts.local", dict(wall_columns="f_floor")),
    "spheres_3d": (S3 / "particles.dump", S3 / "contacts.local",
                   dict(wall_types=[2], columns=COLS_3D)),
    "spheres_3d_ft": (S3 / "particles.dump", S3 / "variants" / "contacts_ft.local",
                      dict(wall_types=[2], columns="i,j,fn,dx,dy,dz,dist,fx,fy,fz,tx,ty,tz,-")),
    **{case: (REAL / case / "particles.dump", REAL / case / "contacts.local",
              dict(wall_types=[2])) for case in ("granular_floor_2d", "granular_pile_3d")},
    "fix_walls_3d": (REAL / "fix_walls_3d" / "particles.dump",
                     REAL / "fix_walls_3d" / "contacts.local",
                     dict(wall_columns="f_floor,f_sidex,f_sidey")),
}


#: The rattler rule of a fixture whose file leaves friction unknown and whose rule depends
#: on it (3D, normal forces only): the frictionless free-surface rule, 3 contacts, the
#: rule these tables were pinned with (the run is frictional, mu = 0.5: friction="yes"
#: would give 2 and other rattlers; the pins keep F and q as they were).
RULES = {"spheres_3d": RattlerOptions(min_contacts=3)}

TABLES = ["K1", "chains", "correlation_F", "correlation_q", "fits", "histogram_F",
          "histogram_q", "histogram_qc", "packings", "particles"]

#: (open_pairs_dropped, open_wall_pairs_dropped) of each fixture: zero-force pairs whose
#: gap is open, counted by the reader (data/README.md).
OPEN_PAIRS_DROPPED = {name: (0, 0) for name in FIXTURES} | {"particle_walls_cutoff_type": (199, 14)}


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_real_fixture_tables_are_unchanged(name, pinned):
    particles, contacts, options = FIXTURES[name]
    net = read_lammps(particles, contacts, **options)
    # the mechanics on the true geometry: wall particles kept as particles
    view = read_lammps(particles, contacts, **options, walls="particles")
    tables = packing_tables(net, mechanics=MechanicsOptions(nets=[view]),
                            rattlers=RULES.get(name, RattlerOptions()))
    assert sorted(tables) == TABLES
    for table in TABLES:
        pinned(f"{name}/{table}", tables[table])
    dropped = (net.meta["open_pairs_dropped"], net.meta.get("open_wall_pairs_dropped", 0))
    assert dropped == OPEN_PAIRS_DROPPED[name]
