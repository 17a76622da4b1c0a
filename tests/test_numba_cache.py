"""numba's cache of compiled code under gnet's lock (gnet._numba_cache): two processes
that save two signatures of one function at once, in the order that corrupts numba's own
cache, leave a cache whose every signature runs its own code."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

KERNEL = textwrap.dedent("""
    import numba

    @numba.njit(cache=True)
    def twice(x):
        return x[0] * 2
""")

#: Process A saves the int64 signature, B the float64 one; the events force numba's
#: unsafe order: both read the empty index, A writes its index, B its index and data,
#: A its data last. Both first compile and meet before saving (however long compiling
#: takes under load); under gnet's lock the one that saves second waits for the other's
#: whole save (the short waits for it time out).
SCRIPT = textwrap.dedent("""
    import multiprocessing as mp, sys
    import numpy as np
    if sys.argv[1] == "gnet":
        import gnet  # installs the lock
    WAIT, LONG = 3, 300

    def role(name, ev):
        from numba.core import caching
        cls = caching.IndexDataCacheFile
        load_index, save_index, save_data = cls._load_index, cls._save_index, cls._save_data
        save, saving = cls.save, []
        def in_save(self, key, data):  # before gnet's lock, if any: both have compiled
            saving.append(True)
            ev[name + "_saving"].set()
            ev[("B" if name == "A" else "A") + "_saving"].wait(LONG)
            return save(self, key, data)
        def _load_index(self):
            out = load_index(self)
            if not saving:  # the load before compiling
                return out
            ev[name + "_loaded"].set()
            ev["B_loaded" if name == "A" else "A_index"].wait(WAIT)
            return out
        def _save_index(self, overloads):
            save_index(self, overloads)
            ev[name + "_index"].set()
        def _save_data(self, data_name, data):
            if name == "A":
                ev["B_data"].wait(WAIT)
            save_data(self, data_name, data)
            ev[name + "_data"].set()
        cls._load_index, cls._save_index, cls._save_data = _load_index, _save_index, _save_data
        cls.save = in_save
        import kernel
        kernel.twice(np.array([3], np.int64) if name == "A" else np.array([3.5]))

    def fresh():
        import kernel
        print(kernel.twice(np.array([3.5])), kernel.twice(np.array([3], np.int64)))

    if __name__ == "__main__":
        ctx = mp.get_context("fork")
        ev = {f"{a}_{b}": ctx.Event() for a in "AB"
              for b in ("saving", "loaded", "index", "data")}
        ps = [ctx.Process(target=role, args=(n, ev)) for n in "AB"]
        for p in ps:
            p.start()
        for p in ps:
            p.join()
        p = ctx.Process(target=fresh)
        p.start()
        p.join()
""")


@pytest.mark.skipif(sys.platform != "linux", reason="fork and flock")
@pytest.mark.parametrize("lock", ["gnet", "none"])
def test_concurrent_saves_of_two_signatures(tmp_path, lock):
    (tmp_path / "kernel.py").write_text(KERNEL)
    (tmp_path / "race.py").write_text(SCRIPT)
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}",
           "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    out = subprocess.run([sys.executable, str(tmp_path / "race.py"), lock], env=env,
                         capture_output=True, text=True, timeout=600, check=True).stdout
    if lock == "gnet":
        assert out.split() == ["7.0", "6"]
    else:  # numba alone: the float signature runs the int64 code (the test can fail)
        assert out.split()[0] != "7.0"
