"""Fits of the paper's functional forms to histograms and curves, as tidy tables.

The paper (Fig. "scalar_pF_128c") fits P(F) ∝ F^A e^{−BF} to the networks with random
k^{-1} and P(F) ∝ e^{−(F−1)²/S²} to those with random k (its caption prints
e^{+(F−1)²/S²}, a typo: the curves are peaked), and gaussians peaked at q = ½ of width
σ_q to P̃(q). The crossover section fits power laws. It does not say how the fits were
made; gnet's method is stated in each docstring, because the numbers depend on it.

Every fit returns a DataFrame with one row per parameter: ``model``, ``group`` (and
``quantity`` when the histogram has one), ``parameter``, ``value``, ``error`` (one
standard deviation from the covariance of the fit), ``xmin``, ``xmax`` (the range
actually fitted), ``n_points`` (bins or points used), ``chi2_dof`` (χ² per degree of
freedom) and ``method``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import optimize, special

from gnet._validate import as_array, as_frame, as_int

_HIST_COLUMNS = ("group", "bin_left", "bin_right", "center", "P", "P_err", "count")
#: Default minimum count of a bin to enter a histogram fit.
MIN_COUNT = 5


def _select(h: pd.DataFrame, xmin, xmax, min_count, positive_x: bool):
    keep = (h["count"].to_numpy() >= min_count) & (h["P"].to_numpy() > 0)
    x = h["center"].to_numpy(float)
    if xmin is not None:
        keep &= x >= xmin
    if xmax is not None:
        keep &= x <= xmax
    if positive_x:
        keep &= x > 0
    s = h[keep]
    P = s["P"].to_numpy(float)
    err = s["P_err"].to_numpy(float)
    poisson = P / np.sqrt(s["count"].to_numpy(float))  # √count / (n·width)
    sigma = np.where(np.isfinite(err) & (err > 0), err, poisson)
    return s, s["center"].to_numpy(float), P, sigma


def _moments(x, P, width):
    w = P * width
    m = float(np.sum(w * x) / np.sum(w))
    v = float(np.sum(w * (x - m) ** 2) / np.sum(w))
    return m, max(v, 1e-12)


def _curve_fit(model, x, P, sigma, p0, what, group):
    """curve_fit whose failures (no convergence, no covariance estimate: scipy only warns
    then and returns an infinite covariance) are a ValueError, never a result.

    The models are exponentials, which a trial step of the optimizer can overflow (an
    infinite residual: the step is rejected); that overflow is silenced during the
    search only. The fitted model itself must be finite at every bin, or the fit is
    refused."""
    try:
        with warnings.catch_warnings(), np.errstate(over="ignore"):
            warnings.simplefilter("error", optimize.OptimizeWarning)
            popt, pcov = optimize.curve_fit(model, x, P, p0=p0, sigma=sigma,
                                            absolute_sigma=True, maxfev=20000)
    except (RuntimeError, optimize.OptimizeWarning, ValueError) as exc:
        raise ValueError(f"{what}: the fit did not converge for group {group!r} ({exc}); "
                         "try another range (xmin/xmax) or more realizations") from None
    if not (np.all(np.isfinite(popt)) and np.all(np.isfinite(np.diag(pcov)))):
        raise ValueError(f"{what}: the fit for group {group!r} has no finite parameter errors "
                         "(too few informative bins); try another range or more realizations")
    perr = np.sqrt(np.clip(np.diag(pcov), 0, None))
    chi2 = _chi2(_finite_model(model, x, popt, what, group), P, sigma)
    return popt, perr, chi2


def _finite_model(model, x, params, what, group) -> np.ndarray:
    """``model(x, *params)``, refused (ValueError) where it overflows at a bin."""
    with np.errstate(over="ignore"):
        values = model(x, *params)
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{what}: the fitted model overflows float64 at some bins for group "
                         f"{group!r}; try another range (xmin/xmax)")
    return values


def _norm(lnc: float, elnc: float) -> tuple:
    """The prefactor's row: ``norm`` (c and its error) where c = e^{ln c} and its error fit
    in float64, else ``ln_norm`` (ln c and its error, the fitted parameter itself): a very
    narrow peak (A, B in the thousands) has c beyond 1e308, which never becomes inf."""
    if not np.isfinite(lnc):
        raise ValueError(f"the fitted ln c is {lnc}; no prefactor")
    with np.errstate(over="ignore"):
        c = np.exp(lnc)
        e = c * elnc
    if np.isfinite(c) and np.isfinite(e):
        return ("norm", c, e)
    return ("ln_norm", lnc, elnc)


SPACES = ("linear", "log")


def _check_space(space):
    if space not in SPACES:
        raise ValueError(f"space: expected one of {SPACES}, got {space!r}")


def _lsq(X, y, w=None):
    """Linear least squares y ≈ X·coef with weights w (None: unweighted, and the
    covariance is scaled by the residual variance). Returns coef, cov."""
    n, p = X.shape
    scale = w is None
    w = np.ones(n) if w is None else w
    Xw, yw = X * w[:, None], y * w
    coef, *_ = np.linalg.lstsq(Xw, yw, rcond=None)
    cov = np.linalg.pinv(Xw.T @ Xw)
    if scale:
        rss = float(np.sum((yw - Xw @ coef) ** 2))
        cov = cov * rss / max(n - p, 1)
    return coef, cov


def _chi2(model_values, P, sigma) -> float:
    return float(np.sum(((model_values - P) / sigma) ** 2))


def _table(model, group, quantity, params, span, chi2, n_free, method, space="linear"):
    xmin, xmax, n = span
    dof = n - n_free
    df = pd.DataFrame({
        "model": model, "group": group,
        "parameter": [p for p, _, _ in params],
        "value": [float(v) for _, v, _ in params],
        "error": [float(e) for _, _, e in params],
        "space": space, "xmin": float(xmin), "xmax": float(xmax), "n_points": n,
        "chi2_dof": chi2 / dof if dof > 0 else np.nan, "method": method,
    })
    if quantity is not None:
        df.insert(0, "quantity", quantity)
    return df


def _span(s: pd.DataFrame):
    return s["bin_left"].min(), s["bin_right"].max(), len(s)


def _per_group(hist_df, fit_one, what):
    as_frame("hist_df", hist_df, _HIST_COLUMNS,
             hint=" (the output of gnet.analysis.histogram / lattice_histogram)")
    frames = []
    for group, h in hist_df.groupby("group", sort=False):
        quantity = h["quantity"].iloc[0] if "quantity" in h.columns else None
        frames.append(fit_one(h, group, quantity))
    out = pd.concat(frames, ignore_index=True)
    out.attrs.update(hist_df.attrs)
    return out


def fit_gamma(hist_df: pd.DataFrame, *, xmin=None, xmax=None, min_count: int = MIN_COUNT,
              space: str = "linear") -> pd.DataFrame:
    """Fit P(F) = c F^A e^{−BF} to each group of a histogram.

    The bins used are those with ``count >= min_count``, P > 0, centre > 0 and centre in
    [xmin, xmax]; the model is evaluated at the bin centres. Two methods, because the
    paper does not say which it used and the answers differ by tens of percent when the
    model is not exact (the random-k^{-1} P(F) are not exact gamma laws):

    * ``space="linear"`` (default): nonlinear least squares (``scipy.optimize.curve_fit``)
      of the model to the densities P, weighted by 1/P_err (``absolute_sigma``; a bin
      whose P_err is 0 or NaN gets the Poisson error P/√count). The peak dominates. The
      start is the gamma law of the histogram's mean and variance (A + 1 = mean²/var,
      B = mean/var).
    * ``space="log"``: ordinary (unweighted) linear least squares of ln P on
      (1, ln F, −F), every bin weighing the same, as a straight-line fit on the paper's
      log plot would; the tails weigh as much as the peak. Errors from the residual
      variance.

    Rows: ``A``, ``B``, ``norm`` (c; ``ln_norm``, ln c, where c or its error exceeds
    float64, as for a very narrow peak); ``chi2_dof`` is always χ² against P_err in linear
    space, so that the two methods compare; ``space`` says which method.
    """
    min_count = as_int("min_count", min_count, minimum=1)
    _check_space(space)

    def model(x, lnc, A, B):
        return np.exp(lnc + A * np.log(x) - B * x)

    def one(h, group, quantity):
        s, x, P, sigma = _select(h, xmin, xmax, min_count, positive_x=True)
        if len(s) < 4:
            raise ValueError(f"fit_gamma: group {group!r} has {len(s)} usable bins (count >= "
                             f"{min_count}, centre > 0, in range); need at least 4")
        if space == "log":
            coef, cov = _lsq(np.column_stack([np.ones_like(x), np.log(x), -x]), np.log(P))
            (lnc, A, B), (elnc, eA, eB) = coef, np.sqrt(np.diag(cov))
            chi2 = _chi2(_finite_model(model, x, coef, "fit_gamma", group), P, sigma)
            how = "least squares of ln P on (1, ln F, -F), unweighted"
        else:
            m, v = _moments(x, P, (s["bin_right"] - s["bin_left"]).to_numpy(float))
            A0, B0 = m * m / v - 1.0, m / v
            lnc0 = (A0 + 1) * np.log(B0) - special.gammaln(A0 + 1)
            (lnc, A, B), (elnc, eA, eB), chi2 = _curve_fit(model, x, P, sigma, (lnc0, A0, B0),
                                                           "fit_gamma", group)
            how = "curve_fit of c F^A exp(-B F) to P, weights 1/P_err"
        params = [("A", A, eA), ("B", B, eB), _norm(lnc, elnc)]
        return _table("gamma", group, quantity, params, _span(s), chi2, 3,
                      f"{how}, bins with count >= {min_count}", space)

    return _per_group(hist_df, one, "fit_gamma")


def fit_gaussian(hist_df: pd.DataFrame, *, center: float | None = 1.0, xmin=None, xmax=None,
                 min_count: int = MIN_COUNT, space: str = "linear") -> pd.DataFrame:
    """Fit P(x) = c e^{−(x−x0)²/S²} to each group of a histogram.

    ``center`` fixes x0 (1 for the paper's P(F) of random-k networks, 0.5 for P̃(q));
    ``center=None`` fits it too. Bins and the two methods as in :func:`fit_gamma`:
    ``space="linear"``, ``curve_fit`` of the model to P with weights 1/P_err (start: the
    histogram's variance); ``space="log"``, unweighted least squares of ln P on
    (1, (x−x0)²) (or on (1, x, x²) with a free centre), errors from the residual
    variance and propagated to S and x0. Rows: ``S`` (the paper's width in
    e^{−(F−1)²/S²}), ``sigma`` = S/√2 (the standard deviation of the gaussian, the
    paper's σ_q for P̃(q)), ``norm`` (c; ``ln_norm``, ln c, where c exceeds float64) and
    ``center`` (x0; error 0 when fixed).
    """
    min_count = as_int("min_count", min_count, minimum=1)
    _check_space(space)
    if center is not None and not np.isfinite(center):
        raise ValueError(f"center: expected a finite number or None, got {center!r}")

    def model(x, lnc, S, x0):
        return np.exp(lnc - ((x - x0) / S) ** 2)

    def one(h, group, quantity):
        s, x, P, sigma = _select(h, xmin, xmax, min_count, positive_x=False)
        n_free = 2 if center is not None else 3
        if len(s) < n_free + 1:
            raise ValueError(f"fit_gaussian: group {group!r} has {len(s)} usable bins (count "
                             f">= {min_count}, in range); need at least {n_free + 1}")
        if space == "log":
            lnc, S, x0, elnc, eS, ex0 = _gaussian_log(x, np.log(P), center, group)
            how = "least squares of ln P, unweighted"
        else:
            m, v = _moments(x, P, (s["bin_right"] - s["bin_left"]).to_numpy(float))
            S0 = np.sqrt(2 * v)
            lnc0 = -0.5 * np.log(np.pi * S0 * S0)
            if center is None:
                popt, perr, _ = _curve_fit(model, x, P, sigma, (lnc0, S0, m), "fit_gaussian",
                                           group)
                x0, ex0 = popt[2], perr[2]
            else:
                def fixed(x, lnc, S):
                    return model(x, lnc, S, center)
                popt, perr, _ = _curve_fit(fixed, x, P, sigma, (lnc0, S0), "fit_gaussian", group)
                x0, ex0 = float(center), 0.0
            lnc, S, elnc, eS = popt[0], abs(popt[1]), perr[0], perr[1]
            how = "curve_fit of c exp(-(x-x0)^2/S^2) to P, weights 1/P_err"
        chi2 = _chi2(_finite_model(model, x, (lnc, S, x0), "fit_gaussian", group), P, sigma)
        params = [("S", S, eS), ("sigma", S / np.sqrt(2), eS / np.sqrt(2)), _norm(lnc, elnc),
                  ("center", x0, ex0)]
        where = "free centre" if center is None else f"centre fixed at {center:g}"
        return _table("gaussian", group, quantity, params, _span(s), chi2, n_free,
                      f"{how}, {where}, bins with count >= {min_count}", space)

    return _per_group(hist_df, one, "fit_gaussian")


def _gaussian_log(x, lnP, center, group):
    """ln P = lnc − (x−x0)²/S² by linear least squares; (lnc, S, x0) and their errors."""
    if center is not None:
        coef, cov = _lsq(np.column_stack([np.ones_like(x), -((x - center) ** 2)]), lnP)
        lnc, u = coef  # u = 1/S²
        if u <= 0:
            raise ValueError(f"fit_gaussian: group {group!r}: ln P is not concave, no gaussian")
        S = u ** -0.5
        eS = 0.5 * u ** -1.5 * np.sqrt(cov[1, 1])
        return lnc, S, float(center), np.sqrt(cov[0, 0]), eS, 0.0
    coef, cov = _lsq(np.column_stack([np.ones_like(x), x, x * x]), lnP)
    a, b, c = coef  # ln P = a + b x + c x², c = −1/S², x0 = −b/(2c)
    if c >= 0:
        raise ValueError(f"fit_gaussian: group {group!r}: ln P is not concave, no gaussian")
    S, x0 = (-c) ** -0.5, -b / (2 * c)
    lnc = a - b * b / (4 * c)
    jac = np.array([[0.0, 0.0, 0.5 * (-c) ** -1.5],            # dS/d(a, b, c)
                    [0.0, -1 / (2 * c), b / (2 * c * c)],      # dx0
                    [1.0, -b / (2 * c), b * b / (4 * c * c)]])  # dlnc
    e = np.sqrt(np.diag(jac @ cov @ jac.T))
    return lnc, S, x0, e[2], e[0], e[1]


def fit_power_law(x, y, yerr=None, *, xmin=None, xmax=None) -> pd.DataFrame:
    """Fit y = a x^b by weighted linear least squares of ln y on ln x.

    Points with x > 0, y > 0 and xmin <= x <= xmax are used (at least 3). With ``yerr``
    the weights are y/yerr (the error of ln y) and the parameter errors come from the
    covariance as it is; without, the fit is unweighted and the errors are scaled by the
    residual variance. Rows: ``a`` (prefactor), ``b`` (exponent); ``group`` is ``"all"``.
    """
    x = as_array("x", x, shape=(None,))
    y = as_array("y", y, shape=(x.size,))
    if yerr is not None:
        yerr = as_array("yerr", yerr, shape=(x.size,), nonnegative=True)
    keep = (x > 0) & (y > 0)
    if xmin is not None:
        keep &= x >= xmin
    if xmax is not None:
        keep &= x <= xmax
    if yerr is not None:
        keep &= yerr > 0
    n = int(keep.sum())
    if n < 3:
        raise ValueError(f"fit_power_law: {n} usable points (x > 0, y > 0, in range"
                         f"{', yerr > 0' if yerr is not None else ''}); need at least 3")
    lx, ly = np.log(x[keep]), np.log(y[keep])
    w = None if yerr is None else y[keep] / yerr[keep]
    X = np.column_stack([np.ones(n), lx])
    coef, cov = _lsq(X, ly, w)
    chi2 = float(np.sum(((ly - X @ coef) * (1.0 if w is None else w)) ** 2))
    lna, b = coef
    ea, eb = np.sqrt(np.diag(cov))
    params = [("a", np.exp(lna), np.exp(lna) * ea), ("b", b, eb)]
    weights = "weights y/yerr" if yerr is not None else "unweighted, errors from residuals"
    return _table("power_law", "all", None, params, (x[keep].min(), x[keep].max(), n), chi2, 2,
                  f"linear least squares of ln y on ln x, {weights}")
