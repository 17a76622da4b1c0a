"""The tables of every real LAMMPS fixture (data/lammps_real/*), pinned bit for bit.

A change to the shared reading mechanism (gnet.io.assemble) or to the analysis must
leave them unchanged; the hashes were taken before the open-pair gap check moved from
gnet.io.lammps into assemble (issue 15 follow-up)."""

import hashlib
from pathlib import Path

import pandas as pd
import pytest

from gnet.analysis.packing import packing_tables
from gnet.io.lammps import read_lammps

REAL = Path(__file__).resolve().parents[1] / "data" / "lammps_real"
PW, FW, S3 = REAL / "particle_walls", REAL / "fix_walls", REAL / "spheres_3d"
COLS_2D = "i,j,fn,dx,dy,dist"
COLS_3D = "i,j,fn,dx,dy,dz,dist"

FIXTURES = {
    "particle_walls": lambda: read_lammps(PW / "particles.dump", PW / "contacts.local",
                                          wall_types=[2], columns=COLS_2D),
    "particle_walls_cutoff_type": lambda: read_lammps(
        PW / "particles.dump", PW / "variants" / "contacts_cutoff_type.local",
        wall_types=[2], columns=COLS_2D),
    "particle_walls_ft": lambda: read_lammps(
        PW / "particles.dump", PW / "variants" / "contacts_ft.local", wall_types=[2],
        columns="i,j,fn,dx,dy,dist,tx,ty,-"),
    "fix_walls": lambda: read_lammps(FW / "particles.dump", FW / "contacts.local",
                                     wall_columns="f_floor"),
    "spheres_3d": lambda: read_lammps(S3 / "particles.dump", S3 / "contacts.local",
                                      wall_types=[2], columns=COLS_3D),
    "spheres_3d_ft": lambda: read_lammps(
        S3 / "particles.dump", S3 / "variants" / "contacts_ft.local", wall_types=[2],
        columns="i,j,fn,dx,dy,dz,dist,fx,fy,fz,tx,ty,tz,-"),
}


def digest(tables: dict[str, pd.DataFrame]) -> dict[str, str]:
    """sha256 (16 hex digits) of every table's values, index and column names."""
    out = {}
    for name, df in sorted(tables.items()):
        h = hashlib.sha256(pd.util.hash_pandas_object(df, index=True).to_numpy().tobytes())
        h.update(repr(list(df.columns)).encode())
        out[name] = h.hexdigest()[:16]
    return out


#: Computed at 819de99+ec22709 (before the change), LAMMPS 22 Jul 2025 files. The two
#: ``*_ft`` packings tables changed once, on purpose: friction "auto" reads their
#: tangential forces (frictional, 2 contacts; the rule and, in 3D, min_contacts 3 -> 2);
#: the ratio in the rule text is over the particle-particle contacts (0.12 and 0.18).
PINNED = {
    'fix_walls': {
        'K1': 'c9a53467074d6523',
        'chains': 'b230c85444c54855',
        'correlation_F': 'd027d11910f04951',
        'correlation_q': '573e938b2bbc4664',
        'fits': 'b3185ea80bf6950a',
        'histogram_F': 'a82aca6211774dd1',
        'histogram_q': 'd0641e5632e9356b',
        'histogram_qc': '021bf80590bf277a',
        'packings': '0577568d121c7385',
        'particles': '4b3e8cef0d79fbea',
        'open_pairs_dropped': '0',
        'open_wall_pairs_dropped': '0',
    },
    'particle_walls': {
        'K1': 'c02b7ac30c43257f',
        'chains': '24355bd998022f04',
        'correlation_F': 'a51f9f14fe9cd97b',
        'correlation_q': 'c058fae373745e4e',
        'fits': 'fba12fa021320edb',
        'histogram_F': 'f717b2c87bb4d854',
        'histogram_q': 'c560b6256d7c8ab9',
        'histogram_qc': '982ce838c3ea0f87',
        'packings': '6a2ce08eaeb7b72f',
        'particles': 'fe8d74f2ced08011',
        'open_pairs_dropped': '0',
        'open_wall_pairs_dropped': '0',
    },
    'particle_walls_cutoff_type': {
        'K1': 'c02b7ac30c43257f',
        'chains': '24355bd998022f04',
        'correlation_F': 'a51f9f14fe9cd97b',
        'correlation_q': 'c058fae373745e4e',
        'fits': 'fba12fa021320edb',
        'histogram_F': 'f717b2c87bb4d854',
        'histogram_q': 'c560b6256d7c8ab9',
        'histogram_qc': '982ce838c3ea0f87',
        'packings': 'a7806db4db351137',
        'particles': 'fe8d74f2ced08011',
        'open_pairs_dropped': '199',
        'open_wall_pairs_dropped': '14',
    },
    'particle_walls_ft': {
        'K1': '7b6dc026060533ee',
        'chains': '2fb02fa1ca368d7b',
        'correlation_F': 'a51f9f14fe9cd97b',
        'correlation_q': '39f4ea7cd02c80be',
        'fits': 'fba12fa021320edb',
        'histogram_F': 'f717b2c87bb4d854',
        'histogram_q': 'c560b6256d7c8ab9',
        'histogram_qc': '74c3b9261877d233',
        'packings': '082a9e54ecfd299a',  # friction 'auto' reads ft (was 5e4a8b10189692ef)
        'particles': '220679aff46c7304',
        'open_pairs_dropped': '0',
        'open_wall_pairs_dropped': '0',
    },
    'spheres_3d': {
        'K1': '343eeb076dcca3c0',
        'chains': 'fb8a333e608e1e62',
        'correlation_F': 'c8fa899f10523b02',
        'correlation_q': '298f05b5bb514a55',
        'fits': 'aec97d3cb4542a9a',
        'histogram_F': '02568335ac14aa4d',
        'histogram_q': '7fbb5c214e1749d8',
        'histogram_qc': '9103ae7476b949b9',
        'packings': '45ad76bf131569ea',
        'particles': '664bdc37283fadca',
        'open_pairs_dropped': '0',
        'open_wall_pairs_dropped': '0',
    },
    'spheres_3d_ft': {
        'K1': '871d3cc5ede4755e',
        'chains': 'a5dc82dba6a474a3',
        'correlation_F': 'c8fa899f10523b02',
        'correlation_q': '25896c8dc008008b',
        'fits': 'fffa6601d2176898',
        'histogram_F': '02568335ac14aa4d',
        'histogram_q': '65958d0b9ed47856',
        'histogram_qc': 'b2be11d2214b9542',
        'packings': 'b43a45a0fdaa3b89',  # friction 'auto' reads ft (was 4460acf2b0775705)
        'particles': '75c90bd1ed94ca7b',
        'open_pairs_dropped': '0',
        'open_wall_pairs_dropped': '0',
    },
}


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_real_fixture_tables_are_unchanged(name):
    net = FIXTURES[name]()
    got = digest(packing_tables(net, mechanics=True))
    got["open_pairs_dropped"] = str(net.meta["open_pairs_dropped"])
    got["open_wall_pairs_dropped"] = str(net.meta.get("open_wall_pairs_dropped", 0))
    assert got == PINNED[name]
