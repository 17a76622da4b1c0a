"""Regenerate the sample packings of ``data/`` (see data/README.md).

    python data/make_samples.py                  # everything, from gnet's MD
    python data/make_samples.py mercury pegs     # only these formats, from data/gnet/P1

A 256-disc linear-law packing from gnet's own MD (``gnet.md.compress``, seed 3) at
Π/Π0 = 1, 0.1, 10, 100, written in gnet's format by ``Packing.write``; the Π0 packing is
also written as LAMMPS dumps, MercuryDPM .data/.fstat and PeGS2 centres/adjacency files
by gnet's writers (``gnet.io.write_lammps``, ``write_mercury``, ``write_pegs``). Naming
formats rewrites only those files, from the stored Π0 packing (after a writer changes).
The real-tool fixtures (``data/mercury_real``, ``data/pegs_real``) are not made here.
"""

import sys
from pathlib import Path

from gnet.io import read_packing, write_lammps, write_mercury, write_pegs
from gnet.md.protocol import compress

HERE = Path(__file__).resolve().parent
PEGS_SCALE = 0.05  # a_D per pixel: 20 pixels per mean radius
WRITERS = {
    "lammps": lambda net: write_lammps(net, HERE / "lammps" / "particles.dump",
                                       HERE / "lammps" / "contacts.local"),
    "mercury": lambda net: write_mercury(net, HERE / "mercury" / "packing.data"),
    "pegs": lambda net: write_pegs(net, HERE / "pegs" / "centres.txt",
                                   HERE / "pegs" / "adjacency.txt", scale=PEGS_SCALE),
}


def main(formats=()) -> None:
    unknown = set(formats) - set(WRITERS)
    if unknown:
        raise SystemExit(f"unknown format(s) {sorted(unknown)}; choose from {sorted(WRITERS)}")
    if formats:
        ref = read_packing(HERE / "gnet" / "P1")
    else:
        packings = compress(256, seed=3, stages=(1.0, 0.1, 10.0, 100.0), progress=False)
        for pk in packings:
            pk.write(HERE / "gnet" / f"P{pk.meta['pressure_ratio']:g}")
        ref = next(pk for pk in packings if pk.meta["pressure_ratio"] == 1.0).to_network()
    for name in formats or WRITERS:
        WRITERS[name](ref)


if __name__ == "__main__":
    main(sys.argv[1:])
