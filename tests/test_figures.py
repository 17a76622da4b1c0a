"""Every figure gnet saves passes a layout check: all text inside the canvas, every axes
labelled on both axes, figure and panel titles that do not overlap, legends outside the
data area, no legend or inset over data points, panels that fill at least a third of
the canvas (no axes squeezed into a strip by its legend), at most a third of the canvas
blank, no isolated dots on a log-scale histogram (an empty bin merged, not a gap), and no
wall drawn in a contact network that no contact touches (a free surface has no lid).

The figures are caught as they are saved (``Figure.savefig`` is wrapped) while the real
commands run at tiny sizes, so a figure added to any command is checked without a new
test."""

import matplotlib
import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text

from gnet.cli import main
from gnet.plots import style
from gnet.plots.lattice import plot_P_F

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """(path, figure) of every figure the commands save, at tiny sizes."""
    out = tmp_path_factory.mktemp("figs")
    caught = []
    original = Figure.savefig

    def record(fig, fname, *args, **kwargs):
        caught.append((str(fname), fig))
        return original(fig, fname, *args, **kwargs)

    mp = pytest.MonkeyPatch()
    mp.setattr(Figure, "savefig", record)
    try:
        for argv in (["paper", "--preset", "tiny", "--out", str(out / "paper"), "--no-progress"],
                     ["elastic", "--lx", "8", "--ly", "40", "--realizations", "2", "--dist",
                      "all", "--out", str(out / "el"), "--no-progress"],
                     ["crossover", "--lx", "8", "--ly", "30", "--realizations", "2",
                      "--iterations", "8", "--out", str(out / "cx"), "--no-progress"],
                     ["analyze", "data/gnet/P1", "--mechanics", "--out", str(out / "an")],
                     ["analyze", "data/mercury_real/spheres_3d/packing.data", "--periodic-x",
                      "--periodic-y", "--mechanics", "--out", str(out / "an3d")],
                     ["analyze", "data/lammps_real/granular_floor_2d", "--wall-types", "2",
                      "--mechanics", "--out", str(out / "pile")],
                     ["analyze", "data/gnet/P0.1", "data/gnet/P1", "--pressure-from", "meta",
                      "--topology", "--communities", "0.5,1", "--out", str(out / "shape")],
                     ["md", "--n", "16", "--stages", "1", "--out", str(out / "md"),
                      "--no-progress"],
                     ["study", "topology", "--preset", "_tiny", "--workers", "1", "--out",
                      str(out / "topology"), "--no-progress"]):
            assert main(argv) == 0, argv
    finally:
        mp.undo()
    # one record per figure (PNG and PDF of the same figure are one figure)
    seen, unique = set(), []
    for path, fig in caught:
        if id(fig) not in seen:
            seen.add(id(fig))
            unique.append((path, fig))
    return unique


def _problems(fig) -> list[str]:
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    r = canvas.get_renderer()
    W, H = canvas.get_width_height()
    out = []

    def outside(b):
        return b.x0 < -1 or b.y0 < -1 or b.x1 > W + 1 or b.y1 > H + 1

    # tick labels exist for ticks outside the view limits too (not drawn): an axes' tight
    # box holds exactly the drawn ones, every other text is checked on its own
    ticks = set()
    for a in fig.axes:
        for axis in (a.xaxis, a.yaxis):
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks.update((id(tick.label1), id(tick.label2)))
        if a.get_visible() and outside(a.get_tightbbox(r)):
            b = a.get_tightbbox(r)
            out.append(f"axes {a.get_title()!r} (labels, ticks) outside the canvas "
                       f"({b.x0:.0f}..{b.x1:.0f} x {b.y0:.0f}..{b.y1:.0f} of {W} x {H})")
    for t in fig.findobj(Text):
        if id(t) in ticks or not t.get_visible() or not t.get_text().strip():
            continue
        b = t.get_window_extent(r)
        if outside(b):
            out.append(f"text {t.get_text()[:40]!r} outside the canvas ({b.x0:.0f}..{b.x1:.0f} "
                       f"x {b.y0:.0f}..{b.y1:.0f} of {W} x {H})")
    axes = [a for a in fig.axes if a.get_visible() and a.axison]
    titles = [fig._suptitle] if fig._suptitle is not None else []
    for a in axes:
        if hasattr(a, "_colorbar"):
            continue
        if not a.get_xlabel().strip():
            out.append(f"axes {a.get_title()!r} has no x label")
        if not a.get_ylabel().strip():
            out.append(f"axes {a.get_title()!r} has no y label")
        titles += [t for t in (a.title, a._left_title, a._right_title) if t.get_text().strip()]
    boxes = [(t.get_text()[:30], t.get_window_extent(r)) for t in titles]
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            if boxes[i][1].overlaps(boxes[j][1]):
                out.append(f"titles {boxes[i][0]!r} and {boxes[j][0]!r} overlap")
    for a in axes:
        leg = a.get_legend()
        if leg is None:
            continue
        lb = leg.get_window_extent(r)
        for other in axes:
            if hasattr(other, "_colorbar"):
                continue
            if lb.overlaps(other.bbox):
                out.append(f"legend of {a.get_title()!r} lies over the data of "
                           f"{other.get_title()!r}")
    main = [a for a in axes if not hasattr(a, "_colorbar") and a.get_axes_locator() is None]
    out += _covers_data(fig, main, r)
    out += _share_and_blank(fig, main, r, W, H)
    out += [p for a in main for p in _isolated_dots(a) + _walls_without_contacts(a)]
    return out


def _data_points(ax):
    """Display coordinates of the data points drawn in ``ax`` (lines' vertices, collections'
    offsets and segment ends) that lie inside its axes box."""
    from matplotlib.collections import LineCollection

    pts = [line.get_transform().transform(line.get_xydata()) for line in ax.get_lines()
           if len(line.get_xydata())]
    for c in ax.collections:
        if isinstance(c, LineCollection):
            segs = [s for s in c.get_segments() if len(s)]
            if segs:
                pts.append(c.get_transform().transform(np.concatenate(segs)))
        elif len(c.get_offsets()):
            pts.append(c.get_offset_transform().transform(np.asarray(c.get_offsets())))
    if not pts:
        return np.empty((0, 2))
    xy = np.concatenate(pts)
    xy = xy[np.isfinite(xy).all(axis=1)]
    b = ax.bbox
    return xy[(xy[:, 0] > b.x0) & (xy[:, 0] < b.x1) & (xy[:, 1] > b.y0) & (xy[:, 1] < b.y1)]


def _covers_data(fig, main, r) -> list[str]:
    """Legends (of axes or of the figure) and insets with a data point under them."""
    boxes = [(f"legend of {a.get_title()!r}", a.get_legend().get_window_extent(r))
             for a in main if a.get_legend() is not None]
    boxes += [("figure legend", leg.get_window_extent(r)) for leg in fig.legends]
    boxes += [(f"inset of {a.get_title()!r}", c.get_tightbbox(r))
              for a in main for c in a.child_axes if c.get_visible()]
    out = []
    for what, box in boxes:
        for a in main:
            pts = _data_points(a)
            inside = ((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0)
                      & (pts[:, 1] < box.y1))
            if inside.any():
                out.append(f"{what} covers {int(inside.sum())} data point(s) of "
                           f"{a.get_title()!r}")
    return out


#: The least share of the canvas that the panels (axes boxes) take together.
MIN_AXES_SHARE = 0.33
#: The most of the canvas that may be blank: covered by no panel, label, legend or title.
MAX_BLANK = 0.35


def _share_and_blank(fig, main, r, W, H) -> list[str]:
    share = sum(a.bbox.width * a.bbox.height for a in main) / (W * H)
    covered = np.zeros((H, W), bool)

    def cover(b):
        covered[max(0, int(H - b.y1)):max(0, int(np.ceil(H - b.y0))),
                max(0, int(b.x0)):max(0, int(np.ceil(b.x1)))] = True

    for a in fig.axes:
        if a.get_visible():
            cover(a.get_tightbbox(r))
    for t in fig.legends + ([fig._suptitle] if fig._suptitle is not None else []):
        cover(t.get_window_extent(r))
    blank = 1.0 - covered.mean()
    out = []
    if share < MIN_AXES_SHARE:
        out.append(f"the panels take {share:.0%} of the canvas (< {MIN_AXES_SHARE:.0%}): "
                   "squeezed by a legend, or a canvas too large for them")
    if blank > MAX_BLANK:
        out.append(f"{blank:.0%} of the canvas is blank (> {MAX_BLANK:.0%})")
    return out


def _isolated_dots(ax) -> list[str]:
    """A log-scale curve with a finite point between two gaps (NaN) or a gap and an end."""
    if ax.get_yscale() != "log":
        return []
    out = []
    for line in ax.get_lines():
        y = np.asarray(line.get_ydata(), float)
        if y.size < 3 or np.isfinite(y).all():
            continue
        ok = np.isfinite(y)
        left = np.concatenate([[False], ok[:-1]])
        right = np.concatenate([ok[1:], [False]])
        dots = int((ok & ~left & ~right).sum())
        if dots:
            out.append(f"{dots} isolated dot(s) on the log axes {ax.get_title()!r} "
                       f"({line.get_label()!r}): empty bins break the curve")
    return out


def _walls_without_contacts(ax) -> list[str]:
    """A wall of a network drawing (a horizontal two-point line across the drawing, as
    :func:`gnet.plots.network.draw_network` draws one) that no contact segment ends on."""
    from matplotlib.collections import LineCollection

    segs = [s for c in ax.collections if isinstance(c, LineCollection)
            for s in c.get_segments() if len(s)]
    if not segs:
        return []
    ends = np.concatenate(segs)
    span = np.ptp(ends[:, 0]) if ends.size else 0.0
    out = []
    for line in ax.get_lines():
        xy = line.get_xydata()
        if len(xy) != 2 or xy[0, 1] != xy[1, 1] or abs(xy[1, 0] - xy[0, 0]) < 0.75 * span:
            continue
        if not np.isclose(ends[:, 1], xy[0, 1], atol=1e-6 * max(1.0, span)).any():
            out.append(f"a wall at {'xyz'[1]} = {xy[0, 1]:.3g} in {ax.get_title()!r} that no "
                       "contact touches (the packing has no such wall)")
    return out


def test_every_saved_figure_passes_the_layout_check(saved):
    # paper (tiny: no Hertz), elastic, crossover, analyze (2D and 3D), md
    assert len(saved) >= 15 + 4 + 3 + 4 + 4 + 1
    side = [fig for _, fig in saved if any(a.get_ylabel().startswith("z (") for a in fig.axes)]
    assert len(side) == 2  # the 3D network.png and chains.png: x–z slabs, z down
    report = {path: p for path, fig in saved if (p := _problems(fig))}
    assert not report, "\n".join(f"{k}:\n  " + "\n  ".join(v) for k, v in report.items())
    # the free-surface LAMMPS pile: drawn as in the file (y up from the floor at y = 0),
    # with the floor and no lid (the wall check above finds a wall no contact touches)
    pile = [fig for path, fig in saved if "pile" in path and "network.png" in path]
    assert len(pile) == 1
    (ax,) = [a for a in pile[0].axes if a.get_ylabel()]
    assert ax.get_ylabel() == "y (LAMMPS length units)" and not ax.yaxis_inverted()
    assert -1.5 < ax.get_ylim()[0] < 0 < 6 < ax.get_ylim()[1] < 10
    assert len([line for line in ax.get_lines() if line.get_gid() == "wall"]) == 1


def test_the_check_catches_what_it_claims():
    """A figure with a title off the canvas, an unlabelled axes and a legend over the
    data fails (the checker can fail)."""
    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="line")
    ax.legend(loc="center")
    fig.suptitle("a title much too long for a figure of three inches, running off both edges")
    found = " ".join(_problems(fig))
    assert "outside the canvas" in found
    assert "no x label" in found and "no y label" in found
    assert "lies over the data" in found


def test_the_check_catches_squeezed_blank_covered_dotted_and_walled_figures():
    """Each of the checks added for issue 25 fails on a figure made to fail it."""
    from matplotlib.collections import LineCollection

    def labelled(fig, ax):
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        return fig, ax

    fig = Figure(figsize=(6, 4), layout="constrained")  # a legend that squeezes the axes
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="a label so long that the legend beside the axes takes "
                                  "more than half of the width of the figure")
    style.legend(labelled(fig, ax)[1])
    assert "of the canvas (< 33%)" in " ".join(_problems(fig))
    fig = Figure(figsize=(12, 12))  # a small panel in a large canvas
    labelled(fig, fig.add_axes([0.1, 0.1, 0.3, 0.3]))[1].plot([0, 1], [0, 1])
    assert "of the canvas is blank" in " ".join(_problems(fig))
    fig = Figure(figsize=(5, 4), layout="constrained")  # an inset over the data
    ax = fig.subplots()
    ax.plot(np.linspace(0, 1, 50), np.linspace(0, 1, 50))
    inset = ax.inset_axes([0.3, 0.3, 0.4, 0.4])
    labelled(fig, inset)
    assert "inset of '' covers" in " ".join(_problems(labelled(fig, ax)[0]))
    fig = Figure(figsize=(5, 4), layout="constrained")  # an isolated dot on a log axes
    ax = fig.subplots()
    ax.plot([1, 2, 3, 4, 5], [1, 0.5, np.nan, 0.1, np.nan], marker=".")
    ax.set_yscale("log")
    assert "1 isolated dot(s)" in " ".join(_problems(labelled(fig, ax)[0]))
    fig = Figure(figsize=(5, 4), layout="constrained")  # a lid that no contact touches
    ax = fig.subplots()
    ax.add_collection(LineCollection([[(0, 0), (1, 1)], [(2, 1), (3, 0)]]))
    ax.plot([0, 3], [0, 0])  # the floor: contacts end on it
    ax.plot([0, 3], [2, 2])  # the lid: none does
    ax.set_xlim(-1, 4)
    ax.set_ylim(-1, 3)
    found = [p for p in _problems(labelled(fig, ax)[0]) if "wall" in p]
    assert len(found) == 1 and "a wall at y = 2" in found[0]


def test_log_histograms_merge_empty_bins():
    """An empty bin inside a log-scale P(F) is merged with the filled bin after it: the
    curve has one point for the two at their mean density (the integral of P is kept),
    no gap and no line at a level that no bin has; the linear panel shows P = 0."""
    from gnet.plots.style import merge_empty_bins

    centers = np.arange(0.05, 3.0, 0.1)
    P = np.exp(-centers)
    P[10] = 0.0
    P[-3:] = [0.0, 0.0, 0.0]  # an empty tail is not drawn
    h = pd.DataFrame({"group": "bulk", "bin_left": centers - 0.05, "bin_right": centers + 0.05,
                      "center": centers, "P": P, "P_err": 0.01 * P})
    fig = plot_P_F(h)
    log_ax = fig.axes[1]
    assert log_ax.get_yscale() == "log"
    x, y = log_ax.get_lines()[0].get_xydata().T
    assert np.isfinite(y).all() and y.size == centers.size - 1 - 3
    np.testing.assert_allclose(x[10], 0.5 * (centers[10] + centers[11]))
    np.testing.assert_allclose(y[10], 0.5 * P[11])
    np.testing.assert_allclose(np.delete(y, 10), np.delete(P[:-3], [10, 11]))
    lin = fig.axes[0].get_lines()[0].get_ydata()
    assert lin[10] == 0.0  # the linear panel shows the empty bin as P = 0
    # the integral of P over the filled range is kept, whatever the empty runs
    rng = np.random.default_rng(1)
    q = rng.exponential(size=200) * (rng.random(200) < 0.4)
    q[0] = q[-1] = 1.0
    c, m, e = merge_empty_bins(np.arange(200.0), q, np.ones(200))
    runs = np.diff(np.concatenate([[-1], np.flatnonzero(q > 0)]))
    np.testing.assert_allclose((m * runs).sum(), q.sum())
    np.testing.assert_allclose(e, np.sqrt(runs) / runs)
    assert (m > 0).all() and (np.diff(c) > 0).all()
    empty = merge_empty_bins(np.arange(3.0), np.zeros(3))
    assert empty[0].size == 0 and empty[2] is None


def test_long_families_get_a_colour_bar():
    fig = Figure()
    ax = fig.subplots()
    colors, bar = style.family_colors([0.01, 0.1, 1, 2, 5, 10, 20, 50, 100], fig, ax,
                                       label="Π/Π0")
    assert bar and len(colors) == 9 and len(fig.axes) == 2
    colors, bar = style.family_colors([1, 10], fig, ax)
    assert not bar and colors[0] != colors[1]


def test_paper_figures_name_the_papers_figure_numbers():
    from gnet.plots.paper import FIGURE_NUMBERS, figure_reference

    assert figure_reference("scalar_pF_128c.dists") == "paper Fig. 3"
    assert figure_reference("md_pcF (Hertz, Sec. IV.B text)") == \
        "paper Fig. 11, Hertz, Sec. IV.B text"
    assert figure_reference("Sec. IV.A.3 (no figure)") == "Sec. IV.A.3 (no figure)"
    assert sorted(FIGURE_NUMBERS.values()) == list(range(1, 16))


def test_md_q_is_a_colour_map_for_many_pressures_and_curves_for_few():
    """14 pressures: one row of P̃(q) per pressure in a colour map (the values in the
    cells, a colour bar, the pressures as the row labels); 3 pressures: 3 curves."""
    from matplotlib.collections import QuadMesh

    from gnet.plots.paper import iteration_profile, md_q

    pis = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 35, 50, 100]
    centers = np.arange(0.025, 1.0, 0.05)
    h = pd.DataFrame([{"Pi": p, "center": c, "P": 1.0 + k + c} for k, p in enumerate(pis)
                      for c in centers])
    fig = md_q(h)
    ax = fig.axes[0]
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    cells = np.asarray(mesh.get_array()).reshape(len(pis), centers.size)
    np.testing.assert_allclose(cells, 1.0 + np.arange(len(pis))[:, None] + centers[None, :])
    assert [t.get_text() for t in ax.get_yticklabels()] == [f"{p:g}" for p in pis]
    assert len(fig.axes) == 2 and not ax.get_lines()  # the colour bar; no curves
    few = md_q(h[h["Pi"].isin([1, 10, 100])])
    assert len(few.axes[0].get_lines()) == 3 and few.axes[0].get_legend() is not None
    # iter_profile: the q-model's -1/(Lx - 1) line is in the legend, with its value
    prof = pd.DataFrame({"n": [0, 0, 9, 9], "quantity": "F", "row_start": [0, 10, 0, 10],
                         "row_stop": [10, 20, 10, 20], "C": [-0.3, -0.3, -0.1, -0.1],
                         "C_err": 0.01, "expected": -1 / 15, "lx": 16})
    texts = [t.get_text() for t in iteration_profile(prof).legends[0].get_texts()]
    assert "q-model −1/(Lx − 1) = −0.067, Lx = 16" in texts


def test_iter_dS_legend_shows_the_exponent_and_sigma_of_row_IV32():
    """Fig. iter_dS draws what row IV.32 uses: the unweighted fit of the mean curve, with
    sigma the per-realization se combined with the paper's 0.02 (not the mean of the
    per-realization fits, nor the weighted fit); the claim on the same table quotes the
    same two numbers."""
    from gnet import claims
    from gnet.paper import PRESETS
    from gnet.plots.crossover import strain_deviation

    lx = PRESETS["tiny"].crossover[0][0]
    n = np.arange(0, 11)
    table = pd.DataFrame({"n": n, "dS_N": 0.3 * np.maximum(n, 1) ** -1.7, "dS_N_err": 0.01})
    rows = [("linear least squares of ln y on ln x, weights y/yerr", -1.60, 0.001),
            ("linear least squares of ln y on ln x, unweighted, errors from residuals",
             -1.71, 0.004),
            ("mean and standard error of 5 per-realization unweighted fits", -1.80, 0.05)]
    fits = pd.DataFrame([{"lx": lx, "n_min": 1, "n_max": 10, "model": "power_law",
                          "parameter": "b", "value": v, "error": e, "method": m}
                         for m, v, e in rows])
    texts = [t.get_text() for t in strain_deviation(table, fits).legends[0].get_texts()]
    sigma = np.hypot(0.05, 0.02)
    assert any(t.startswith(f"$\\alpha$ = -1.71 ± {sigma:.2f} (fit of the mean") for t in texts)
    assert not any("-1.80" in t or "-1.60" in t for t in texts)
    c = next(c for c in claims.CLAIMS if c.id == "IV.32")
    m = c.measure(claims.Data({"crossover_fits": fits}, PRESETS["tiny"]))
    assert m.value == -1.71 and f"sigma with the paper's 0.02: {sigma:.3f}" in m.note
