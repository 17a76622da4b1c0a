"""Run the LAMMPS input scripts that made the fixtures in this folder.

    python data/lammps_real/run.py [case ...]      (default: every case)

Each case folder holds one ``in.<case>`` script; it is run in its folder with the
``lammps`` Python module (``pip install "lammps[mpi]"``, see data/README.md), and the
LAMMPS version is added to the ``lammps.json`` the script writes.
"""

import ctypes
import json
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _lammps():
    # the lammps[mpi] wheel links libmpi.so.12, which the mpich wheel puts in <venv>/lib
    lib = Path(sys.prefix) / "lib" / "libmpi.so.12"
    if lib.is_file():
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
    import lammps

    return lammps


def dump_files(script: str) -> list[str]:
    """The file names of the ``dump`` commands of an input script (LAMMPS's ``*`` kept)."""
    words = (line.split() for line in script.splitlines())
    return [w[5] for w in words if len(w) > 5 and w[0] == "dump"]


def run(case: str) -> None:
    folder = HERE / case
    dumps = dump_files((folder / f"in.{case}").read_text())
    for pattern in ("*.dump", "*.local", "*.dump.gz", "*.local.gz", "variants/*", *dumps):
        for old in folder.glob(pattern):
            old.unlink()  # the scripts append snapshots to their dumps
    for name in dumps:  # LAMMPS opens a dump file in an existing folder only
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
    lmp = _lammps().lammps(cmdargs=["-log", "none", "-echo", "none", "-screen", "none"])
    cwd = os.getcwd()
    try:
        os.chdir(folder)
        lmp.file(f"in.{case}")
        version = lmp.version()
    finally:
        lmp.close()
        os.chdir(cwd)
    meta_path = folder / "lammps.json"
    meta = json.loads(meta_path.read_text())
    meta["lammps_version"] = version
    meta_path.write_text(json.dumps(meta, indent=1) + "\n")


if __name__ == "__main__":
    for name in sys.argv[1:] or sorted(p.name for p in HERE.iterdir() if (p / f"in.{p.name}").is_file()):
        run(name)
