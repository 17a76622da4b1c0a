"""The iteration from the elastic network (n = 0) towards the q-model.

Run: python examples/crossover.py
"""

from gnet import crossover

for it in crossover.iterate(16, 500, n_iter=100, seed=0, record=[0, 1, 10, 20, 50, 100]):
    print(f"n = {it.n:3d}: dS_N = {it.dS_N:.2e}, max |f - f_qmodel| = {it.df_max:.3f}, "
          f"rms = {it.df_rms:.4f}")
