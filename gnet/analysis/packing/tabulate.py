"""Every table of ``gnet analyze`` for a list of packings (:func:`packing_tables`), and the
ensemble means behind them.

* **Ensembles**: a statistic of several packings is the mean of the per-packing values,
  its error the standard error over packings (NaN for one packing).
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from gnet._files import command_with
from gnet._validate import as_array, as_positive
from gnet.analysis.forces import lower_shares, node_F_q
from gnet.analysis.packing.contacts import (
    FRICTION_UNKNOWN,
    contact_summary,
    friction_state,
    packing_particles,
    rattler_hint,
    rattler_rule,
)
from gnet.analysis.packing.options import DEFAULT_BIN_WIDTH as DEFAULT_BIN_WIDTH
from gnet.analysis.packing.options import (
    MechanicsOptions,
    RattlerOptions,
    ScalarOptions,
    StatisticsOptions,
    resolved_options,
)
from gnet.analysis.packing.pairs import bottom_K1, pair_correlation
from gnet.analysis.packing.scalar_model import scalar_model
from gnet.network import ForceNetwork

log = logging.getLogger(__name__)
#: Phases of long work (logger ``gnet.phases``, INFO): ``gnet analyze`` shows them for
#: long inputs.
phases = logging.getLogger("gnet.phases")


def _mean_err(values: np.ndarray) -> tuple[float, float]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return np.nan, np.nan
    if v.size == 1:
        return float(v[0]), np.nan
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size))


def combine(frames: list[pd.DataFrame], keys: list[str], value: str) -> pd.DataFrame:
    """Mean and standard error over packings of per-packing tables with identical ``keys``
    rows: columns ``keys``, ``value``, ``value_err``, ``pairs`` (summed), ``realizations``.

    One row per key that any packing has (in order of first appearance). The mean and
    error are over the packings whose value is finite there (``realizations`` counts
    them; the error is NaN for fewer than two); a key where no packing has a value (e.g.
    a K1 bin without a pair: ``pairs`` 0) is kept as a row with ``value`` and
    ``value_err`` NaN and ``realizations`` 0."""
    stacked = pd.concat([f.assign(_p=p) for p, f in enumerate(frames)], ignore_index=True)
    rows = []
    for key, g in stacked.groupby(keys, sort=False):
        m, e = _mean_err(g[value].to_numpy(float))
        rows.append((*(key if isinstance(key, tuple) else (key,)), m, e, int(g["pairs"].sum()),
                     int(np.isfinite(g[value].to_numpy(float)).sum())))
    return pd.DataFrame(rows, columns=[*keys, value, f"{value}_err", "pairs", "realizations"])


def fit_contacts(pressure_ratio, n_contacts, n_contacts_err=None) -> pd.DataFrame:
    """Fit N_C = N0 + a (Π/Π0)^b across a pressure series (paper Fig. "md_contacts").

    ``scipy.optimize.curve_fit`` of the three parameters (weights 1/σ when errors are
    given and positive, else unweighted with errors scaled by the residuals), started
    at N0 = min N_C, b = 0.5 and a from the largest pressure. Needs at least 4 distinct
    pressures. Rows ``N0``, ``a``, ``b``: columns ``model``, ``group``, ``quantity``,
    ``parameter``, ``value``, ``error``, ``xmin``, ``xmax``, ``method``.
    """
    from scipy.optimize import curve_fit

    x = as_array("pressure_ratio", pressure_ratio, shape=(None,), positive=True)
    y = as_array("n_contacts", n_contacts, shape=x.shape)
    sigma = None
    if n_contacts_err is not None:
        e = as_array("n_contacts_err", n_contacts_err, shape=x.shape, finite=False)
        if np.all(np.isfinite(e) & (e > 0)):
            sigma = e
    if np.unique(x).size < 4:
        raise ValueError(f"pressure_ratio: the fit N_C = N0 + a (Pi/Pi0)^b needs at least 4 "
                         f"distinct pressures, got {np.unique(x).size}")

    def model(p, n0, a, b):
        return n0 + a * p ** b

    b0 = 0.5
    a0 = (y.max() - y.min()) / max(x.max() ** b0, 1e-12)
    try:
        popt, pcov = curve_fit(model, x, y, p0=(y.min(), a0 if a0 > 0 else 1.0, b0),
                               sigma=sigma, absolute_sigma=sigma is not None, maxfev=20000)
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"fit_contacts: the fit did not converge ({exc})") from None
    err = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(3, np.nan)
    method = "curve_fit" + (", weights 1/N_C_err" if sigma is not None else ", unweighted")
    return pd.DataFrame({
        "model": "N_C = N0 + a (Pi/Pi0)^b", "group": "all", "quantity": "N_C",
        "parameter": ["N0", "a", "b"], "value": popt, "error": err,
        "xmin": float(x.min()), "xmax": float(x.max()), "method": method,
    })


def _geometry_kw(net: ForceNetwork, part: pd.DataFrame) -> dict:
    """Coordinates and periodic lengths of the particles of ``part`` in the argument
    layout of :func:`pair_correlation`: 2D (x = in-plane, y = axis, box_x) or 3D
    (x, y = the two in-plane directions, z = the axis, box_x, box_y), whatever the
    network's axis."""
    names = "xyz"
    plane = net.plane_axes
    box = [None if not np.isfinite(net.box[k]) else float(net.box[k]) for k in plane]
    if net.dim == 2:
        return {"x": part[names[plane[0]]], "y": part[names[net.axis]], "box_x": box[0]}
    return {"x": part[names[plane[0]]], "y": part[names[plane[1]]],
            "z": part[names[net.axis]], "box_x": box[0], "box_y": box[1]}


def _shares(net: ForceNetwork, nodes: np.ndarray) -> np.ndarray:
    """q_c of the lower contacts of ``nodes`` (:func:`gnet.analysis.forces.lower_shares`)."""
    sh = lower_shares(net)
    return sh["q_c"].to_numpy()[np.isin(sh["node"].to_numpy(), nodes)]


def axis_flip(net: ForceNetwork) -> str:
    """How the coordinate along the compression axis relates to the file's (packings.csv
    ``axis_flip``): ``"y = -y_file"`` (``z`` in 3D) when the reader negated it to make it
    point down (``meta["down"]`` starting with "-"), ``"none"`` when it is the file's, and
    ``"not from a file"`` for a network that names no ``down``."""
    down = net.meta.get("down")
    if not isinstance(down, str) or len(down) != 2:
        return "not from a file"
    return f"{down[1]} = -{down[1]}_file" if down[0] == "-" else "none"


def _packing_record(net, min_contacts: int, rattlers: RattlerOptions,
                    statistics: StatisticsOptions, scalar: ScalarOptions | None):
    """Everything the tables need from one packing (``min_contacts`` its rattler rule)."""
    force_tol, keep_rattlers = rattlers.force_tol, rattlers.keep
    j_max, k_max, tol = statistics.j_max, statistics.k_max, statistics.tol
    dr, r_max = statistics.dr, statistics.r_max
    part = packing_particles(net, min_contacts=min_contacts, force_tol=force_tol)
    summ = contact_summary(net, min_contacts=min_contacts, force_tol=force_tol)
    a = part.attrs["a_D"]
    h = summ["layer_spacing"] * a
    use = part if keep_rattlers else part[~part["rattler"]]
    rec = {"particles": part, "summary": summ}
    corr = pair_correlation(values={"F": use["F"], "q": use["q"]}, **_geometry_kw(net, use),
                            a_D=a, layer_spacing=h, j_max=j_max, k_max=k_max, tol=tol)
    for qty in ("F", "q"):
        rec[f"corr_{qty}"] = corr[qty]
        v = use[qty].to_numpy()
        rec[qty] = v[np.isfinite(v)]
    rec["qc"] = _shares(net, use["node"].to_numpy())
    wall = part[part["F_wall"] > 0]
    geo = _geometry_kw(net, wall)
    plane = {"box_x": geo["box_x"]} if net.dim == 2 else {
        "y": geo["y"], "box_x": geo["box_x"], "box_y": geo["box_y"]}
    rec["K1"] = bottom_K1(geo["x"], wall["F_wall"], **plane, a_D=a, dr=dr, r_max=r_max)
    if scalar is not None:
        sm = scalar_model(net, min_contacts=min_contacts, force_tol=force_tol)
        F, q, _ = node_F_q(sm)
        idx = use["node"].to_numpy()
        Fs, qs = F[idx], q[idx]
        ok = np.isfinite(sm.displacement[idx])
        scale = float(Fs[ok].mean())
        Fs = Fs / scale
        Fs, qs = np.where(ok, Fs, np.nan), np.where(ok, qs, np.nan)
        corr = pair_correlation(values={"F": Fs, "q": qs}, **_geometry_kw(net, use), a_D=a,
                                layer_spacing=h, j_max=j_max, k_max=k_max, tol=tol)
        rec["scalar"] = {"F": Fs[np.isfinite(Fs)], "q": qs[np.isfinite(qs)],
                         "qc": _shares(sm, idx[ok]), "corr_F": corr["F"], "corr_q": corr["q"]}
        rec["scalar"]["tensile"] = int((sm.force < 0).sum())
    return rec


#: Histogram range limits of q: q outside [0, 1] needs tensile forces (scalar model) and
#: can be arbitrarily large where the downward force nearly cancels; such samples are
#: counted in ``attrs["outside"]`` of the histogram.
Q_RANGE = (-1.0, 2.0)


def _bins(samples, width, qty):
    """Bin edges at multiples of ``width`` covering the pooled samples (q: within Q_RANGE)."""
    pooled = np.concatenate([s for s in samples if s.size]) if samples else np.zeros(0)
    if pooled.size == 0:
        raise ValueError(f"no {qty} samples to histogram (every disc excluded?)")
    lo, hi = min(0.0, float(pooled.min())), max(1.0, float(pooled.max()))
    if qty == "q":
        lo, hi = max(lo, Q_RANGE[0]), min(hi, Q_RANGE[1])
    a = np.floor(lo / width) * width
    b = np.ceil(hi / width) * width
    return np.arange(round((b - a) / width) + 1) * width + a


def _checked_inputs(nets, labels, pressures, widths):
    """The inputs of :func:`packing_tables` checked once, before any work: ``nets`` a
    ForceNetwork or a non-empty sequence of them, one label and one pressure (all given
    or none, each > 0) per packing, and the histogram bin widths ``widths`` ({name:
    value}) finite numbers > 0. Returns (nets, labels, pressures) as lists."""
    if isinstance(nets, ForceNetwork):
        nets = [nets]
    nets = list(nets)
    if not nets:
        raise ValueError("nets: no packing given")
    bad = next((k for k, n in enumerate(nets) if not isinstance(n, ForceNetwork)), None)
    if bad is not None:
        raise TypeError(f"nets[{bad}]: expected a ForceNetwork (e.g. from "
                        f"gnet.io.read_packing), got {type(nets[bad]).__name__}")
    npk = len(nets)
    labels = [str(k) for k in range(npk)] if labels is None else list(labels)
    if len(labels) != npk:
        raise ValueError(f"labels: expected {npk} labels, got {len(labels)}")
    pressures = [None] * npk if pressures is None else list(pressures)
    if len(pressures) != npk:
        raise ValueError(f"pressures: expected {npk} values, got {len(pressures)}")
    known = [p for p in pressures if p is not None]
    if known and len(known) != npk:
        raise ValueError("pressures: known for some packings only; give every packing a "
                         "pressure or none")
    for p in known:
        as_positive("pressures", p)
    for name, width in widths.items():
        as_positive(name, width)
    return nets, labels, pressures


def packing_tables(nets, *, pressures=None, labels=None, rattlers: RattlerOptions | None = None,
                   statistics: StatisticsOptions | None = None,
                   scalar: ScalarOptions | None = None, mechanics: MechanicsOptions | None = None,
                   **deprecated) -> dict[str, pd.DataFrame]:
    """Every table of ``gnet analyze`` for a list of packings.

    Parameters
    ----------
    nets : ForceNetwork or sequence of them
        Packings (an ensemble, or a pressure series).
    pressures : sequence of float, optional
        Π/Π0 of every packing (or None entries). Packings with the same value form one
        ensemble; the tables then have a ``Pi`` column, and with at least 4 distinct
        pressures ``fits`` gets the N_C = N0 + a(Π/Π0)^b fit. Without pressures all
        packings form one ensemble.
    labels : sequence of str, optional
        Name of every packing (the ``packing`` column); default 0, 1, ...
    rattlers : RattlerOptions, optional
        The rattler rule of every packing and whether the samples keep the rattlers
        (default ``RattlerOptions()``: the rule from each packing's metadata or
        tangential forces, rattlers left out). ``packings`` records ``friction``: "yes",
        "no" (given, or :func:`friction_state`) or "unknown".
    statistics : StatisticsOptions, optional
        The ranges of the correlations and of K1 and the histogram bin widths (default
        ``StatisticsOptions()``).
    scalar : ScalarOptions, optional
        Also solve :func:`scalar_model` on each packing and add the tables
        ``histogram_F_scalar``, ``histogram_q_scalar``, ``histogram_qc_scalar``,
        ``correlation_F_scalar``, ``correlation_q_scalar`` (default None: not).
    mechanics : MechanicsOptions, optional
        Also the mechanics of :mod:`gnet.analysis.mechanics` on every packing, or on the
        networks ``mechanics.nets`` (with its tangential forces when it has them; default
        None: not): per particle the Love–Weber stress
        (``s_xx``, ``s_xy``, ``s_yy``, …, ``s_pressure``, ``s_shear``, ``s_1``) and its
        force chain (``chain``, −1 for none) in ``particles``; per packing the average
        stress (``stress_xx`` …, ``stress_pressure``, ``stress_deviator``), the volume it
        is taken over and how it was found (``stress_volume``, ``stress_volume_from``:
        :func:`gnet.analysis.mechanics.stress_volume` of the packing in ``nets``; a
        packing without one is a ValueError), the walls (``wall_area``,
        ``wall_stress_floor``, ``wall_stress_lid``, ``wall_stress_sides``, ``wall_stress``:
        :func:`gnet.analysis.mechanics.packing_stress`), the fabric (``fabric_xx`` …,
        ``fabric_anisotropy``) and the chains (``chains``, ``chain_fraction``,
        ``chain_load_fraction``) in ``packings``; and the table ``chains`` (one row per
        chain: ``packing``, ``chain``, ``length``, ``load``, ``load_fraction``).
    **deprecated
        The former flat keywords (``keep_rattlers``, ``friction``, ``min_contacts``,
        ``force_tol``, ``j_max``, ``k_max``, ``tol``, ``dr``, ``r_max``, ``bin_width_F``,
        ``bin_width_q``, ``mechanics_nets``, and ``scalar``/``mechanics`` as booleans),
        for one release: each works as before, with a DeprecationWarning naming its new
        spelling (:mod:`gnet.analysis.packing.options`).

    Returns
    -------
    dict of DataFrame
        ``particles`` (per disc, with ``packing``), ``packings`` (one row per packing:
        contact numbers, δR, δS_MD, pressure, the rattler rule ``min_contacts`` and
        ``rattler_rule``, and what the reader did: ``negative_contacts`` and
        ``negative_force_share`` (tensile rows and their share of Σ|fn|,
        ``meta["negative_forces"]``), ``open_pairs_dropped``, ``wall_contacts``,
        ``wall_source`` (``meta["wall_contacts_source"]``, empty when the reader does not
        say); 0 for a network not read from a file), ``tangential`` (whether the network
        carries tangential forces, ``net.ft``), ``histogram_F``, ``histogram_q``
        (:func:`gnet.analysis.histograms.histogram`), ``correlation_F``,
        ``correlation_q`` (``quantity``, ``group``, ``k``, ``j``, ``C``, ``C_err``,
        ``pairs``, ``realizations``), ``histogram_qc`` (P̃(q_c) over the lower contacts of
        the included particles, :func:`gnet.analysis.forces.lower_shares`; quantity
        ``q_c``, bins of ``bin_width_q``), ``K1``, ``fits`` (P(F) gamma and gaussian, P̃(q)
        gaussian per ensemble via :func:`gnet.analysis.tables.lattice_fits`, and the
        N_C fit), and the scalar-model tables when asked.
    """
    opt = resolved_options(dict(rattlers=rattlers, statistics=statistics, scalar=scalar,
                                mechanics=mechanics), deprecated)
    rattlers, statistics = opt["rattlers"], opt["statistics"]
    scalar, mechanics = opt["scalar"], opt["mechanics"]
    nets, labels, pressures = _checked_inputs(nets, labels, pressures,
                                              {"bin_width_F": statistics.bin_width_F,
                                               "bin_width_q": statistics.bin_width_q})
    known = [p for p in pressures if p is not None]
    rules = [_rule_of(lab, n, rattlers.friction, rattlers.min_contacts)
             for lab, n in zip(labels, nets)]
    recs = [_record_of(lab, n, mc, why, opt) for lab, n, (mc, why) in zip(labels, nets, rules)]
    by_p = bool(known)
    keys = sorted(set(known)) if by_p else [None]
    parts = []
    for lab, p, r in zip(labels, pressures, recs):
        df = r["particles"].copy()
        df.insert(0, "packing", lab)
        if by_p:
            df.insert(1, "Pi", p)
        parts.append(df)
    rows = [_packings_row(lab, (p if by_p else None), r, n, rule, opt)
            for lab, p, r, n, rule in zip(labels, pressures, recs, nets, rules)]
    out = {"particles": pd.concat(parts, ignore_index=True), "packings": pd.DataFrame(rows)}
    if mechanics is not None:
        phases.info("mechanics (stress, fabric, force chains) of %d packing(s)", len(nets))
        _add_mechanics(out, nets, labels, mechanics.nets)
    phases.info("histograms and fits")
    sources = [("", lambda r: r)] + ([("_scalar", lambda r: r["scalar"])]
                                     if scalar is not None else [])
    groups = [(key, [r for r, p in zip(recs, pressures) if p == key]) for key in keys]
    for suffix, get in sources:
        out.update(_histograms(groups, get, suffix, statistics, by_p))
    _add_k1_and_fits(out, groups, by_p)
    for df in out.values():
        df.attrs.update(realizations=len(nets), keep_rattlers=bool(rattlers.keep))
    return out


def _record_of(lab, n: ForceNetwork, mc: int, why: str, opt: dict) -> dict:
    """:func:`_packing_record` of packing ``lab`` under the rattler rule ``mc`` (``why``:
    how it was chosen), its errors naming the packing; warns of a packing without a wall
    contact and of one with more than half its discs rattlers."""
    rattlers = opt["rattlers"]
    phases.info("contacts, rattlers and correlations of packing %s (%d nodes with the "
                "walls, %d contacts)", lab, n.n_nodes, n.n_edges)
    try:
        rec = _packing_record(n, mc, rattlers, opt["statistics"], opt["scalar"])
    except ValueError as exc:
        raise ValueError(f"packing {lab}: {exc}") from None
    summ = rec["summary"]
    if summ["wall_contacts"] == 0:
        log.warning("packing %s: no contact with a wall (wall source: %s); F and the "
                    "rattlers see no support from the walls: walls the file does not list "
                    "(LAMMPS fix wall/gran, for one) are missing", lab,
                    n.meta.get("wall_contacts_source", "not recorded"))
    if summ["rattler_fraction"] > 0.5:
        log.warning("packing %s: %d of %d discs are rattlers with %d contacts (%s)%s", lab,
                    summ["rattlers"], summ["N"], mc, why,
                    rattler_hint(n, mc, rattlers.force_tol, command=True,
                                 keyword="rattlers=RattlerOptions(min_contacts=2)"))
    return rec


def _packings_row(lab, p, r: dict, n: ForceNetwork, rule, opt: dict) -> dict:
    """The row of packing ``lab`` in ``packings`` (``p`` its Π/Π0, None without a
    pressure series; ``r`` its record, ``rule`` its rattler rule)."""
    friction = opt["rattlers"].friction
    row = {"packing": lab}
    if p is not None:
        row["Pi"] = p
    row["pressure"] = n.meta.get("pressure", np.nan)
    row.update(r["summary"])
    row["min_contacts"], row["rattler_rule"] = rule
    row["friction"] = friction if friction != "auto" else friction_state(n)[0]
    neg = n.meta.get("negative_forces") or {}
    row["negative_contacts"] = int(neg.get("count", 0))
    row["negative_force_share"] = float(neg.get("share", 0.0))
    row["open_pairs_dropped"] = int(n.meta.get("open_pairs_dropped", 0))
    row["wall_source"] = str(n.meta.get("wall_contacts_source", ""))
    row["tangential"] = n.ft is not None
    row["F_mean"] = float(r["particles"].attrs["F_scale"])
    row["axis_flip"] = axis_flip(n)
    if opt["scalar"] is not None:
        row["scalar_tensile_edges"] = r["scalar"]["tensile"]
    return row


def _histograms(groups, get, suffix: str, statistics: StatisticsOptions, by_p: bool) -> dict:
    """The tables ``histogram_F``, ``histogram_q``, ``correlation_F``, ``correlation_q``
    and ``histogram_qc`` (each + ``suffix``) of the records ``groups`` ([(Π/Π0 or None,
    records)], one per ensemble), ``get(record)`` the samples of one record."""
    from gnet.analysis.histograms import histogram

    recs = [r for _, sel in groups for r in sel]
    out = {}
    for qty, width in (("F", statistics.bin_width_F), ("q", statistics.bin_width_q)):
        bins = _bins([get(r)[qty] for r in recs], width, qty)
        hs, cs = [], []
        for key, sel in groups:
            sel = [get(r) for r in sel]
            h = histogram([s[qty] for s in sel], bins, group="all")
            h.insert(0, "quantity", qty)
            c = combine([s[f"corr_{qty}"] for s in sel], ["k", "j"], "C")
            c.insert(0, "group", "all")
            c.insert(0, "quantity", qty)
            if by_p:
                h.insert(0, "Pi", key)
                c.insert(0, "Pi", key)
            hs.append(h)
            cs.append(c)
        out[f"histogram_{qty}{suffix}"] = pd.concat(hs, ignore_index=True)
        out[f"correlation_{qty}{suffix}"] = pd.concat(cs, ignore_index=True)
    bins = _bins([get(r)["qc"] for r in recs], statistics.bin_width_q, "q")
    hs = []
    for key, sel in groups:
        h = histogram([get(r)["qc"] for r in sel], bins, group="all")
        h.insert(0, "quantity", "q_c")
        if by_p:
            h.insert(0, "Pi", key)
        hs.append(h)
    out[f"histogram_qc{suffix}"] = pd.concat(hs, ignore_index=True)
    return out


def _add_k1_and_fits(out: dict, groups, by_p: bool) -> None:
    """Add ``K1`` and ``fits`` (per ensemble of ``groups``, [(Π/Π0 or None, records)],
    and the N_C fit over at least 4 pressures) to the tables ``out``."""
    from gnet.analysis.tables import lattice_fits

    k1 = []
    fits = []
    for key, sel in groups:
        k = combine([r["K1"] for r in sel], ["r_left", "r_right", "r"], "K1")
        hF = out["histogram_F"]
        hq = out["histogram_q"]
        if by_p:
            k.insert(0, "Pi", key)
            hF, hq = hF[hF["Pi"] == key], hq[hq["Pi"] == key]
        k1.append(k)
        f = lattice_fits(hF.reset_index(drop=True), hq.reset_index(drop=True))
        if by_p:
            f.insert(0, "Pi", key)
        fits.append(f)
    out["K1"] = pd.concat(k1, ignore_index=True)
    if by_p and len(groups) >= 4:
        pk = out["packings"]
        agg = pk.groupby("Pi")["N_C"].agg(["mean", "std", "count"])
        err = (agg["std"] / np.sqrt(agg["count"])).to_numpy()
        try:
            fits.append(fit_contacts(agg.index.to_numpy(float), agg["mean"].to_numpy(float),
                                     err if np.all(np.isfinite(err) & (err > 0)) else None))
        except ValueError as exc:
            log.warning("N_C fit: %s", exc)
    out["fits"] = pd.concat(fits, ignore_index=True)


def _rule_of(lab, net: ForceNetwork, friction, min_contacts) -> tuple[int, str]:
    """:func:`rattler_rule` of packing ``lab``, its errors naming it; logs a warning when
    the packing's friction is unknown and ``friction`` does not say."""
    if friction == "auto" and friction_state(net)[0] == "unknown":
        log.warning("packing %s: %s; packings.csv records friction = unknown; a frictional "
                    "run: %s; a frictionless one: %s", lab, FRICTION_UNKNOWN,
                    command_with("--friction", "yes",
                                 keyword="rattlers=RattlerOptions(friction='yes')"),
                    command_with("--friction", "no",
                                 keyword="rattlers=RattlerOptions(friction='no')"))
    try:
        return rattler_rule(net, friction=friction, min_contacts=min_contacts)
    except ValueError as exc:
        raise ValueError(f"packing {lab}: {exc}") from None


def _mechanics_views(nets, views) -> list:
    """The networks the mechanics are computed on: ``views`` (one per packing) or
    ``nets``."""
    if views is None:
        return list(nets)
    views = [views] if isinstance(views, ForceNetwork) else list(views)
    if len(views) != len(nets):
        raise ValueError(f"mechanics_nets: expected {len(nets)} networks, one per packing, "
                         f"got {len(views)}")
    return views


def _flat_nodes(flat: ForceNetwork, view: ForceNetwork, nodes: np.ndarray) -> np.ndarray:
    """The nodes of ``flat`` that are the particles ``nodes`` of its mechanics ``view``
    (by file id; the same nodes when ``view`` is ``flat``)."""
    if view is flat:
        return nodes
    if flat.id is None or view.id is None:
        raise ValueError("mechanics_nets: the packings and their mechanics views need file "
                         "ids to be matched (network.id)")
    where = pd.Series(np.arange(flat.n_nodes), index=flat.id)
    found = where.reindex(view.id[nodes]).to_numpy()
    if np.isnan(found.astype(float)).any():
        raise ValueError("mechanics_nets: a particle of the mechanics view is not in the "
                         "packing (its file id is missing)")
    return found.astype(np.int64)


def _average_stress(net: ForceNetwork, W, V, how) -> dict:
    """The ``stress_*`` and ``wall_*`` columns of one packing's row in ``packings``."""
    from gnet.analysis import mechanics as mech

    ps = mech.packing_stress(net, packing_volume=V, moments=W).iloc[0]
    row = {"stress_" + k[2:]: v for k, v in ps.items() if k.startswith("s_")}
    row.update(stress_pressure=ps["pressure"], stress_deviator=ps["deviator"],
               stress_volume=V, stress_volume_from=how)
    row.update({k: ps[k] for k in ("wall_area", "wall_stress_floor", "wall_stress_lid",
                                   "wall_stress_sides", "wall_stress")})
    return row


def _add_mechanics(out: dict, nets, labels, views=None) -> None:
    """Add the stress, fabric and force-chain columns and the ``chains`` table to the
    tables of :func:`packing_tables` (``mechanics=True``), computed on ``views``
    (``mechanics_nets``)."""
    from gnet.analysis import mechanics as mech

    per, rows, chain_tables = [], [], []
    for lab, flat, net in zip(labels, nets, _mechanics_views(nets, views)):
        V, how = mech.stress_volume(flat)
        if V is None:
            raise ValueError(f"packing {lab}: the mechanics need the packing's volume: {how} "
                             "(LAMMPS dumps state their box; MercuryDPM: --periodic-x; PeGS: "
                             "--box-x; the library: packing_tables(mechanics="
                             "MechanicsOptions(nets=...)) of networks with "
                             "meta['box_bounds'])")
        # the geometry and the contact moments once, shared by all four
        geo = mech.contacts(net)
        W = mech.moments(net, geo)
        st = mech.stress(net, packing_volume=V, moments=W)
        chain, chains = mech.force_chains(net, particle_stress=st, geometry=geo)
        cols = [c for c in st.columns if c.startswith("s_") and c != "s_1"]
        p = st[["node", *cols]].assign(s_pressure=st["pressure"], s_shear=st["shear"],
                                       s_1=st["s_1"])
        p["chain"] = chain.to_numpy()
        p["node"] = _flat_nodes(flat, net, p["node"].to_numpy())
        p.insert(0, "packing", lab)
        per.append(p)
        row = _average_stress(net, W, V, how)
        fb = mech.fabric(net, geometry=geo).iloc[0]
        row.update({"fabric_" + k[2:]: v for k, v in fb.items() if k.startswith("R_")})
        row["fabric_anisotropy"] = fb["anisotropy"]
        row.update(chains=len(chains), chain_fraction=chains.attrs["fraction_in_chains"],
                   chain_load_fraction=chains.attrs["load_fraction"])
        rows.append(row)
        chains.insert(0, "packing", lab)
        chain_tables.append(chains)
    parts = out["particles"]
    extra = pd.concat(per, ignore_index=True)
    out["particles"] = parts.merge(extra, on=["packing", "node"], how="left", validate="1:1")
    out["particles"]["chain"] = out["particles"]["chain"].fillna(-1).astype(int)
    mech_rows = pd.DataFrame(rows)
    out["packings"] = pd.concat([out["packings"], mech_rows], axis=1)
    out["chains"] = pd.concat(chain_tables, ignore_index=True)
