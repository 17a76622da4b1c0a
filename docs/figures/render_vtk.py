"""Render docs/figures/vtk_run_2d.png from the .vtu that ``gnet analyze --vtk`` wrote for
the last frame of the real LAMMPS run data/lammps_real/run_2d, with VTK's off-screen
renderer through pyvista (``pip install ".[docs]"``):

    gnet analyze data/lammps_real/run_2d --wall-types 2 \\
        --local-columns i,j,fn,dx,dy,dist,tx,ty --communities --vtk --out results/run_2d
    python docs/figures/render_vtk.py results/run_2d/vtk/run_2d_00024.vtu
"""

import sys
from pathlib import Path

import numpy as np
import pyvista as pv


def main(path: str, out: str = "docs/figures/vtk_run_2d.png") -> None:
    grid = pv.read(path)
    kind = np.asarray(grid.cell_data["cell_kind"])
    contacts = grid.extract_cells(np.flatnonzero(kind == 1))
    particles = grid.extract_cells(np.flatnonzero(kind == 0))
    walls = grid.extract_cells(np.flatnonzero(kind == 2))
    discs = particles.glyph(scale="radius", factor=2.0, orient=False,
                            geom=pv.Disc(inner=0.0, outer=0.5, c_res=24))
    plot = pv.Plotter(off_screen=True, window_size=(1100, 700))
    plot.add_mesh(discs, scalars="community", cmap="tab20", show_scalar_bar=False,
                  opacity=0.55)
    plot.add_mesh(contacts, scalars="force", cmap="inferno_r", line_width=4,
                  scalar_bar_args={"title": "normal force"})
    if walls.n_cells:
        plot.add_mesh(walls, color="black", line_width=3)
    plot.view_xy()
    plot.camera.up = (0.0, -1.0, 0.0)  # gnet's y points down: the floor at the bottom
    plot.reset_camera(bounds=discs.bounds)
    plot.camera.zoom(1.25)
    plot.background_color = "white"
    plot.screenshot(out)
    print(out)


if __name__ == "__main__":
    main(*sys.argv[1:])
