"""The figures of ``gnet paper`` that no other family draws, and the driver that draws
every figure of the paper from the tables of :func:`gnet.paper.run`.

Own figures (each returns a ``matplotlib.figure.Figure`` built without pyplot):
:func:`no_correlation` (Fig. "qm_no_correlation"), :func:`md_distributions`
(Fig. "md_pcF"), :func:`md_q` (Fig. "md_pq"), :func:`md_contacts`
(Fig. "md_contacts"), :func:`md_networks` (Fig. "md_sample"), :func:`hist_match`
(Fig. "hist_match"), :func:`correlation_comparison` (Fig. "correlation_comp"),
:func:`iteration_profile` (the boundary correlations of Sec. IV.A.3, no figure in the
paper). :func:`paper_figures` draws these and those of :mod:`gnet.plots.lattice` and
:mod:`gnet.plots.crossover`, titles each with what it shows and the paper's label, and
saves PNG and PDF.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from gnet._validate import as_frame
from gnet.plots import save_figure
from gnet.plots.style import PALETTE, family_colors, legend, title
from gnet.plots.style import figure as _style_figure
from gnet.qmodel import density

#: Version of the paper's figures: bump it when a figure's drawing changes (what it shows,
#: its legend, its layout). A finished ``figures`` part of ``gnet paper`` made with another
#: version is drawn again on resume; the other parts are not.
VERSION = 2


def _figure(ncols: int = 1, width: float = 5.0, height: float = 4.0, nrows: int = 1):
    return _style_figure(nrows, ncols, width=width, height=height)


def no_correlation(elastic_F, elastic_q, qmodel_F, qmodel_q, *, group: str = "bulk"):
    """P(F) of the uniform-k elastic network against the q-model with uncorrelated
    gaussian q (σ = 0.25 before truncation), P̃(q) of both in an inset."""
    for df, what in ((elastic_F, "elastic_F"), (qmodel_F, "qmodel_F"), (elastic_q, "elastic_q"),
                     (qmodel_q, "qmodel_q")):
        as_frame(what, df, ("group", "center", "P"))
    fig, axes = _figure()
    ax = axes[0][0]
    inset = ax.inset_axes([0.58, 0.5, 0.38, 0.42])
    for hF, hq, label, style, c in ((elastic_F, elastic_q, "elastic, uniform k", "-", PALETTE[0]),
                                    (qmodel_F, qmodel_q, "q-model, gaussian q", "--",
                                     PALETTE[3])):
        dF, dq = hF[hF["group"] == group], hq[hq["group"] == group]
        ax.plot(dF["center"], dF["P"], style, color=c, label=label)
        inset.plot(dq["center"], dq["P"], style, color=c)
    x = np.linspace(1e-3, 4, 300)
    ax.plot(x, density(x), color="0.6", lw=2, zorder=0, label=r"$4Fe^{-2F}$ (uniform q)")
    ax.set_xlim(0, 4)
    ax.set_xlabel("F (units of the mean force)")
    ax.set_ylabel("P(F)")
    legend(ax)
    inset.set_xlim(-0.1, 1.1)
    inset.set_xlabel("q", fontsize=8)
    inset.set_ylabel(r"$\tilde P(q)$", fontsize=8)
    inset.tick_params(labelsize=7)
    return fig


def md_distributions(hist_F, corr_F, *, fits=None):
    """MD P(F) per pressure (left, with 4F e^{−2F} and the gaussian fit of the highest
    pressure) and C_0(j) per pressure (right)."""
    as_frame("hist_F", hist_F, ("Pi", "center", "P"))
    as_frame("corr_F", corr_F, ("Pi", "k", "j", "C", "C_err"))
    fig, (axes,) = _figure(2, height=3.8)
    a, b = axes
    pis = sorted(set(hist_F["Pi"]))
    colors, bar = family_colors(pis, fig, b, label=r"$\Pi/\Pi_0$")
    for c, p in zip(colors, pis):
        d = hist_F[hist_F["Pi"] == p]
        label = None if bar else f"Π/Π0 = {p:g}"
        a.plot(d["center"], d["P"], color=c, label=label)
        e = corr_F[(corr_F["Pi"] == p) & (corr_F["k"] == 0)]
        b.errorbar(e["j"], e["C"], yerr=e["C_err"], color=c, marker="o", ms=3, capsize=2,
                   label=label)
    x = np.linspace(1e-3, 4, 300)
    a.plot(x, density(x), "k--", label="q-model $4Fe^{-2F}$")
    if fits is not None and not fits.empty:
        f = fits[(fits["Pi"] == pis[-1]) & (fits["quantity"] == "F")
                 & (fits["model"] == "gaussian") & (fits["space"] == "linear")]
        p = f.set_index("parameter")["value"]
        if {"S", "norm"} <= set(p.index):
            a.plot(x, p["norm"] * np.exp(-((x - 1) / p["S"]) ** 2), color="0.5", ls=":",
                   label=f"gaussian S = {p['S']:.2f} (Π/Π0 = {pis[-1]:g})")
    a.set_xlim(0, 4)
    a.set_xlabel("F (units of the mean force)")
    a.set_ylabel("P(F)")
    legend(a)
    b.axhline(0, color="0.6", lw=0.8)
    b.set_xlabel(r"j (units of $2a_D$)")
    b.set_ylabel(r"$C_0(j)$")
    if not bar:
        legend(b)
    return fig


def md_q(hist_q):
    """MD P̃(q) per pressure: a colour map of P̃(q) over q (across) and the pressures (one
    row each, bottom to top in increasing Π/Π0) with a colour bar, when there are more
    pressures than a legend holds (:data:`~gnet.plots.style.MAX_LEGEND`); else one
    curve per pressure."""
    from gnet.plots.style import MAX_LEGEND, SEQUENTIAL

    as_frame("hist_q", hist_q, ("Pi", "center", "P"))
    fig, axes = _figure()
    ax = axes[0][0]
    pis = sorted(set(hist_q["Pi"]))
    h = hist_q[(hist_q["center"] >= -0.1) & (hist_q["center"] <= 1.1)]
    if len(pis) > MAX_LEGEND:
        grid = h.pivot_table(index="Pi", columns="center", values="P").reindex(pis)
        centers = grid.columns.to_numpy(float)
        width = float(np.median(np.diff(centers))) if centers.size > 1 else 1.0
        edges = np.concatenate([centers - width / 2, [centers[-1] + width / 2]])
        mesh = ax.pcolormesh(edges, np.arange(len(pis) + 1) - 0.5, grid.to_numpy(float),
                             cmap=SEQUENTIAL, shading="flat")
        ax.set_yticks(range(len(pis)), [f"{p:g}" for p in pis], fontsize=7)
        ax.set_ylabel(r"$\Pi/\Pi_0$ (one row each)")
        fig.colorbar(mesh, ax=ax, pad=0.02).set_label(r"$\tilde P(q)$")
    else:
        colors, _ = family_colors(pis, label=r"$\Pi/\Pi_0$")
        for c, p in zip(colors, pis):
            d = h[h["Pi"] == p]
            ax.plot(d["center"], d["P"], color=c, label=f"Π/Π0 = {p:g}", drawstyle="steps-mid")
        ax.set_ylabel(r"$\tilde P(q)$")
        legend(ax)
    ax.set_xlabel("q")
    return fig


def md_contacts(packings, fits=None):
    """N_C and Z against Π/Π0 (log x), mean ± standard error over packings, with the fit
    N_C = N0 + a (Π/Π0)^b."""
    as_frame("packings", packings, ("Pi", "N_C", "Z"))
    g = packings.groupby("Pi")[["N_C", "Z"]]
    m, s, n = g.mean(), g.std(ddof=1), g.count()
    err = (s / np.sqrt(n)).fillna(0.0)
    fig, axes = _figure(1, 5.0, 2.6, nrows=2)
    ax, zx = axes[0][0], axes[1][0]
    ax.errorbar(m.index, m["N_C"], yerr=err["N_C"], fmt="o", color=PALETTE[0], label="$N_C$")
    if fits is not None and not fits.empty:
        f = fits[fits["quantity"] == "N_C"].set_index("parameter")["value"] \
            if "quantity" in fits.columns else pd.Series(dtype=float)
        if {"N0", "a", "b"} <= set(f.index):
            x = np.geomspace(m.index.min(), m.index.max(), 100)
            ax.plot(x, f["N0"] + f["a"] * x ** f["b"], color=PALETTE[0],
                    label=f"$N_0 + a(\\Pi/\\Pi_0)^b$\nN0 = {f['N0']:.0f}, b = {f['b']:.2f}")
    ax.set_ylabel("contacts $N_C$")
    legend(ax)
    zx.errorbar(m.index, m["Z"], yerr=err["Z"], fmt="s", color=PALETTE[3], label="Z")
    zx.axhline(4, color=PALETTE[3], ls=":", lw=1, label="2d = 4 (isostatic)")
    zx.set_ylabel("coordination Z")
    legend(zx)
    for a in (ax, zx):
        a.set_xscale("log")
        a.set_xlabel(r"$\Pi/\Pi_0$")
    return fig


def md_networks(packings: dict):
    """Contact networks (width ∝ force, rescaled per panel) of {Π/Π0: Packing}, two
    panels a row, each sized to its packing's aspect (equal scales) so that the drawings,
    not blank margins, fill the canvas; each panel's title gives N_C, Z and the mean
    force that the line width shows."""
    from gnet.plots.network import PAD, draw_network

    if not packings:
        raise ValueError("packings: no packing to draw")
    k = len(packings)
    ncols = 2 if k > 1 else 1
    nrows = int(np.ceil(k / ncols))
    nets = {ratio: pk.to_network() for ratio, pk in sorted(packings.items())}
    aspect = max((float(np.ptp(n.pos[:, n.axis])) + 2 * PAD) / (n.box_x + 2 * PAD)
                 if np.isfinite(n.box_x) else 1.0 for n in nets.values())
    fig, axes = _figure(ncols, 3.6, 3.6 * min(max(aspect, 0.4), 2.5) + 0.85, nrows)
    flat = axes.ravel()
    for ax, (ratio, net) in zip(flat, nets.items()):
        pk = packings[ratio]
        draw_network(net, ax)
        f = np.abs(net.force[net.force != 0])
        ax.get_legend().remove()
        ax.set_title(f"Π = {ratio:g} Π0: N_C = {pk.n_contacts}, Z = {pk.Z:.2f}\n"
                     f"line width ∝ force (mean {f.mean():.3g}, max {f.max():.3g})",
                     fontsize=8)
    for ax in flat[k:]:
        ax.set_visible(False)
    return fig


def hist_match(net_hist, md_hist, best, deviation=None, *, extra_pairs=((100, 0), (10, 10),
                                                                          (1, 100))):
    """(a) MD P(F) at each pressure beside the network P(F) of its best match n (and the
    paper's pairs); (b) δS_MD and s·δS_N against the actual or equivalent pressure."""
    as_frame("net_hist", net_hist, ("n", "center", "P"))
    as_frame("md_hist", md_hist, ("Pi", "center", "P"))
    fig, (axes,) = _figure(2)
    a, b = axes
    pairs = [(float(r.Pi), int(r.n)) for r in best.itertuples()] if best is not None else []
    have_n, have_pi = set(net_hist["n"]), set(md_hist["Pi"])
    shown = [(p, n) for p, n in extra_pairs if p in have_pi and n in have_n] or pairs[:3]
    for c, (p, n) in zip(PALETTE, shown):
        m = md_hist[md_hist["Pi"] == p]
        d = net_hist[net_hist["n"] == n]
        a.plot(m["center"], m["P"], color=c, label=f"MD Π/Π0 = {p:g}")
        a.plot(d["center"], d["P"], color=c, ls="--", label=f"network n = {n}")
    a.set_xlim(0, 4)
    a.set_xlabel("F (units of the mean force)")
    a.set_ylabel("P(F)")
    legend(a)
    if best is not None:
        import textwrap

        txt = ", ".join(f"{p:g}→{n}" for p, n in pairs)
        a.set_title("\n".join(textwrap.wrap(f"best L1 matches Π/Π0→n: {txt}", 48)), fontsize=7)
    if deviation is not None and not deviation.empty:
        for c, (system, marker) in zip(PALETTE, (("MD", "o"), ("network", "s"))):
            d = deviation[(deviation["system"] == system) & np.isfinite(deviation["Pi"])]
            b.errorbar(d["Pi"], d["dS"], yerr=d["dS_err"], fmt=marker, ms=4, color=c,
                       label=r"$\delta S_{MD}$" if system == "MD" else r"$s\,\delta S_N$ at c/n")
        b.set_xscale("log")
        b.set_yscale("log")
        legend(b)
    b.set_xlabel(r"$\Pi/\Pi_0$ (actual or equivalent)")
    b.set_ylabel(r"$\delta S$")
    return fig


def correlation_comparison(table):
    """C_0(1), C_2(0) (left) and C̃_0(1), C̃_2(0) (right) of MD (filled) and networks
    (open, at Π_eq = c/n) against pressure (the table of
    :func:`gnet.analysis.compare.correlation_comparison`: ``system``, ``Pi``,
    ``quantity``, ``k``, ``j``, ``C``, ``C_err``)."""
    from gnet.analysis.compare import CORRELATION_VALUES

    as_frame("table", table, ("system", "Pi", "quantity", "k", "j", "C", "C_err"))
    fig, (axes,) = _figure(2)
    for ax, quantity, ylabel in zip(axes, ("F", "q"), ("force-force correlation $C_k(j)$",
                                                       r"q-q correlation $\tilde C_k(j)$")):
        values = [key for key in CORRELATION_VALUES if key[0] == quantity]
        for c, (_, k, j) in zip((PALETTE[0], PALETTE[3]), values):
            name = CORRELATION_VALUES[(quantity, k, j)]
            for system, fill in (("MD", True), ("network", False)):
                d = table[(table["system"] == system) & (table["quantity"] == quantity)
                          & (table["k"] == k) & (table["j"] == j)]
                d = d[np.isfinite(d["Pi"])]
                ax.errorbar(d["Pi"], d["C"], yerr=d["C_err"].fillna(0.0), marker="o", ms=4,
                            color=c, mfc=c if fill else "none", ls="-" if fill else "--",
                            capsize=2, label=f"{name.replace('~', '̃')} {system}")
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel(r"$\Pi/\Pi_0$ (MD) or $c/n$ (networks; n = 0 at 100)")
        ax.set_ylabel(ylabel)
        legend(ax)
    return fig


def iteration_profile(profile):
    """C_0(1) per band of rows at the first and last kept iteration, per lattice width,
    with the q-model's finite-size value −1/(Lx − 1)."""
    as_frame("profile", profile,
             ("n", "quantity", "row_start", "row_stop", "C", "C_err", "expected"))
    fig, axes = _figure()
    ax = axes[0][0]
    p = profile[profile["quantity"] == "F"]
    keys = ["lx"] if "lx" in p.columns else []
    groups = list(p.groupby(keys)) if keys else [((None,), p)]
    for lx_key, d in groups:
        lx = lx_key[0] if isinstance(lx_key, tuple) else lx_key
        for n, ls in ((d["n"].min(), ":"), (d["n"].max(), "-")):
            e = d[d["n"] == n]
            mid = 0.5 * (e["row_start"] + e["row_stop"])
            ax.errorbar(mid, e["C"], yerr=e["C_err"], ls=ls, marker=".",
                        label=f"Lx = {lx}, n = {n}")
        expected = float(d["expected"].iloc[0])
        ax.axhline(expected, color="0.6", lw=0.8, ls="--",
                   label="q-model −1/(Lx − 1) = " + f"{expected:.3f}".replace("-", "−")
                   + (f", Lx = {lx}" if keys else ""))
    ax.set_xlabel("row (0 = top)")
    ax.set_ylabel("$C_0(1)$ per band of rows")
    legend(ax, below=True, ncols=2)
    return fig


# ---------------------------------------------------------------------- driver
#: The paper's figure numbers, by the LaTeX label of each (their order in the paper).
FIGURE_NUMBERS = {"lattice": 1, "md_sample": 2, "scalar_pF_128c.dists": 3, "scalar_cF_128c": 4,
                  "scalar_pq_128c": 5, "scalar_cq_128c": 6, "qm_no_correlation": 7,
                  "iter_pFq_16c": 8, "iter_cFq_16c": 9, "iter_dS_16c": 10, "md_pcF": 11,
                  "md_pq": 12, "md_contacts": 13, "hist_match": 14, "correlation_comp": 15}


def figure_reference(label: str) -> str:
    """What a figure's title says of the paper's figure: "paper Fig. 3" for a label of
    :data:`FIGURE_NUMBERS`, "paper Fig. 11, Hertz (Sec. IV.B text)" for a label that
    starts with one, else the label itself (a section: "Sec. IV.A.3 (no figure)")."""
    head, _, rest = label.partition(" ")
    if head in FIGURE_NUMBERS:
        rest = rest.strip("()")
        return f"paper Fig. {FIGURE_NUMBERS[head]}" + (f", {rest}" if rest else "")
    return label


def _save(fig, folder: Path, name: str, label: str, text: str) -> dict:
    title(fig, f"{text}  [{figure_reference(label)}]")
    save_figure(fig, folder / f"{name}.png", close=False)
    save_figure(fig, folder / f"{name}.pdf")
    return {"name": name, "label": label, "title": text}


def paper_figures(tables: dict, preset, folder, md_packings: dict | None = None, *,
                  progress: bool = False) -> list[dict]:
    """Draw and save every figure of the paper that has data; returns one record per
    figure (``name``, ``label``, ``title``). Figures whose tables are missing (a part
    that failed or a preset without it) are skipped. ``md_packings`` maps Π/Π0 to the
    :class:`~gnet.md.Packing` drawn in Fig. "md_sample" (skipped when empty)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from tqdm.auto import tqdm

    from gnet.plots import crossover as cplots
    from gnet.plots import lattice as lplots

    folder = Path(folder)
    t = tables
    lx_el = max(lx for lx, _ in preset.elastic)
    lx_cx = preset.crossover[0][0]
    lx_q = min(lx for lx, _ in preset.qmodel)

    def el(name):
        d = t[f"elastic_{name}"]
        return d[d["lx"] == lx_el].drop(columns="lx")

    def cx(name):
        d = t[f"crossover_{name}"]
        return d[d["lx"] == lx_cx].drop(columns="lx")

    def qm(name, q_dist):
        d = t[f"qmodel_{name}"]
        return d[(d["lx"] == lx_q) & (d["q_dist"] == q_dist)].drop(columns=["lx", "q_dist"])

    def md(name, law="linear"):
        return t[f"md_{law}_{name}"].drop(columns="law")

    def elastic_uniform_k(name):
        d = t[f"elastic_{name}"]
        return d[(d["lx"] == lx_q) & (d["dist"] == "uniform-k")].drop(columns=["lx", "dist"])

    ns = [n for n in (0, 1, 10, 20, 100) if n in set(cx("histogram_F")["n"])]
    jobs = [
        ("md_sample", "md_sample", "MD contact networks at "
         + ", ".join(f"{p:g}" for p in sorted(md_packings or {})) + " Π0 (linear law)",
         lambda: md_networks(md_packings or {})),
        ("scalar_pF", "scalar_pF_128c.dists",
         f"P(F) of elastic networks, four spring distributions, Lx = {lx_el}, vs q-model",
         lambda: lplots.plot_P_F(el("histogram_F"))),
        ("scalar_cF", "scalar_cF_128c", f"C₀(j) and Cₖ(0), elastic networks, Lx = {lx_el}",
         lambda: lplots.plot_correlation(el("correlation_F"))),
        ("scalar_pq", "scalar_pq_128c", f"P̃(q) of elastic networks with gaussian fits, "
         f"Lx = {lx_el}", lambda: lplots.plot_P_q(el("histogram_q"), el("fits"))),
        ("scalar_cq", "scalar_cq_128c", f"C̃₀(j) and C̃ₖ(0), elastic networks, "
         f"Lx = {lx_el}", lambda: lplots.plot_correlation(el("correlation_q"))),
        ("qm_no_correlation", "qm_no_correlation",
         f"correlated (elastic, uniform k) vs uncorrelated (gaussian-q q-model) q, Lx = {lx_q}",
         lambda: no_correlation(elastic_uniform_k("histogram_F"),
                                elastic_uniform_k("histogram_q"),
                                qm("histogram_F", "gaussian"), qm("histogram_q", "gaussian"))),
        ("iter_pFq", "iter_pFq_16c", f"P(F) and P̃(q) along the iteration, bottom layers, "
         f"Lx = {lx_cx}",
         lambda: cplots.distributions(cx("histogram_F"), cx("histogram_q"), group="bottom",
                                      ns=ns)),
        ("iter_cFq", "iter_cFq_16c", f"C₀(1), C₂(0), C̃₀(1), C̃₂(0) along the iteration, "
         f"Lx = {lx_cx}", lambda: cplots.correlations(cx("correlation_values"))),
        ("iter_dS", "iter_dS_16c", "strain deviation $\\delta S_N$ against n with power-law "
         f"fits, Lx = {lx_cx}", lambda: cplots.strain_deviation(cx("crossover"), cx("fits"))),
        ("iter_profile", "Sec. IV.A.3 (no figure)",
         "C₀(1) per band of rows, elastic (n = 0) and fully iterated networks",
         lambda: iteration_profile(t["crossover_profile"])),
        ("md_pcF", "md_pcF", f"MD P(F) and C₀(j) against pressure, linear law, "
         f"N = {preset.md_n}",
         lambda: md_distributions(md("histogram_F"), md("correlation_F"), fits=md("fits"))),
        ("md_pq", "md_pq", f"MD P̃(q) against pressure, linear law, N = {preset.md_n}",
         lambda: md_q(md("histogram_q"))),
        ("md_contacts", "md_contacts", f"contacts N_C and Z against pressure with the N_C fit, "
         f"N = {preset.md_n}", lambda: md_contacts(md("packings"), md("fits"))),
        ("md_hertz_pcF", "md_pcF (Hertz, Sec. IV.B text)",
         f"MD P(F) and C₀(j) against pressure, Hertz law, N = {preset.md_n}",
         lambda: md_distributions(md("histogram_F", "hertz"), md("correlation_F", "hertz"),
                                  fits=md("fits", "hertz"))),
        ("hist_match", "hist_match", "P(F) matches of networks and MD; δS scaling",
         lambda: hist_match(cx("histogram_F").query("group == 'bottom'"), md("histogram_F"),
                            t.get("compare_best"), t.get("compare_deviation"))),
        ("correlation_comp", "correlation_comp",
         "nearest-neighbour correlations of MD and networks against pressure",
         lambda: correlation_comparison(t["compare_correlations"])),
    ]
    records = []
    for name, label, text, make in tqdm(jobs, desc="figures", unit="fig", disable=not progress,
                                         leave=False):
        try:
            fig = make()
        except (KeyError, ValueError) as exc:  # the part's tables are missing or too small
            import logging

            logging.getLogger(__name__).info("figure %s skipped: %s", name, exc)
            continue
        records.append(_save(fig, folder, name, label, text))
    return records
