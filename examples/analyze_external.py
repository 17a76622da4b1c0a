"""From a packing file to the paper's tables, in a dozen lines.

    python examples/analyze_external.py [PACKING] [OUT]

PACKING defaults to the sample LAMMPS dumps in data/lammps (any format gnet reads
works: a gnet packing folder, LAMMPS dumps, MercuryDPM .data/.fstat, PeGS files).
"""

import sys
from pathlib import Path

from gnet.analysis.packing import RattlerOptions, ScalarOptions, packing_tables
from gnet.io import read_packing, write_table

root = Path(__file__).resolve().parents[1]
path = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "data" / "lammps"
out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("results") / "analyze_external"

# LAMMPS names dump-local columns after the computes, so say which is which; wall
# particles are atom type 2. y points up in LAMMPS files: the reader flips it (down="-y").
options = {"wall_types": [2], "columns": ["i", "j", "fn", "dx", "dy", "dist"]}
net = read_packing(path, **(options if "lammps" in str(path) else {}))
# A file of normal forces does not say whether its run was frictional, and the rattler rule
# depends on it: the sample is gnet's frictionless MD packing (data/README.md), say so.
tables = packing_tables([net], scalar=ScalarOptions(),       # + the scalar model
                        rattlers=RattlerOptions(friction="no"))
for name, df in tables.items():
    write_table(df, out / f"{name}.csv")
print(tables["packings"][["N", "N_C", "Z", "Z_nr", "rattlers", "dR", "dS_MD"]]
      .round({"Z": 3, "Z_nr": 3}).to_string(index=False, float_format="{:.3g}".format))
c = tables["correlation_F"]
c01 = float(c[(c.k == 0) & (c.j == 1)].C.iloc[0])
c01_scalar = float(tables["correlation_F_scalar"].query("k == 0 and j == 1").C.iloc[0])
print(f"C_0(1) = {c01:.3f} (packing), {c01_scalar:.3f} (scalar model on its contact graph)")
