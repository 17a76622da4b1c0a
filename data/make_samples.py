"""Regenerate the sample packings of ``data/`` (see data/README.md).

    python data/make_samples.py

A 256-disc linear-law packing from gnet's own MD (``gnet.md.compress``, seed 3) at
Π/Π0 = 1, 0.1, 10, 100, written in gnet's format by ``Packing.write``; the Π0 packing is
also written as LAMMPS dumps, MercuryDPM .data/.fstat and PeGS centres/adjacency files
by gnet's writers (``gnet.io.write_lammps``, ``write_mercury``, ``write_pegs``).
"""

from pathlib import Path

from gnet.io import write_lammps, write_mercury, write_pegs
from gnet.md.protocol import compress

HERE = Path(__file__).resolve().parent
PEGS_SCALE = 0.05  # a_D per pixel: 20 pixels per mean radius


def main() -> None:
    packings = compress(256, seed=3, stages=(1.0, 0.1, 10.0, 100.0), progress=False)
    for pk in packings:
        ratio = pk.meta["pressure_ratio"]
        pk.write(HERE / "gnet" / f"P{ratio:g}")
    ref = next(pk for pk in packings if pk.meta["pressure_ratio"] == 1.0).to_network()
    write_lammps(ref, HERE / "lammps" / "particles.dump", HERE / "lammps" / "contacts.local")
    write_mercury(ref, HERE / "mercury" / "packing.data")
    write_pegs(ref, HERE / "pegs" / "centres.txt", HERE / "pegs" / "adjacency.txt",
               scale=PEGS_SCALE)


if __name__ == "__main__":
    main()
