"""Fits of a learned G_tt(r) profile to the reference forms (scipy ``curve_fit``).

  btz                 (3D)  G_tt = M − r²/ℓ²                    fitted M, 1/ℓ²;  r_h = ℓ√M
  schwarzschild       (4D)  G_tt = −α(1 − r_s/r),  r ≥ r_core   fitted α, r_s;   M = r_s/2, r_h = r_s
  reissner-nordstrom  (4D)  G_tt = −α(1 − 2M/r + Q²/r²), r ≥ r_core   fitted α, M, Q²;  r± = M ± √(M² − Q²)

α is a rescaling of t (a change of coordinates, so the curvature does not depend on it).
Each fit reports its parameters, its horizon(s) beside the validator's horizons, the RMS
residual (absolute and relative to the RMS of the profile) and the fitted reference's Ricci
and Kretschmann scalars at the radii where the field's own are reported.

Sanity: a fit whose parameters leave their physical range (α ≤ 0: the far region is not
timelike; M < 0, r_s < 0, Q² < 0, 1/ℓ² ≤ 0), whose horizon lies outside the box (r > r_max), or
whose relative residual exceeds 0.5 is flagged (``flags``, ``valid`` false) and its curvature
is not reported, so that it is not compared with the field's.
"""

from __future__ import annotations

import math
import warnings

import numpy as np


# ---------------------------------------------------------------- the fitted forms (one copy)

def g_tt_btz(r, M, inv_l2):
    """BTZ: G_tt = M − r²/ℓ²."""
    return M - inv_l2 * r**2


def g_tt_schwarzschild(r, alpha, r_s):
    """Schwarzschild with t rescaled by √α: G_tt = −α(1 − r_s/r)."""
    return -alpha * (1.0 - r_s / r)


def g_tt_reissner_nordstrom(r, alpha, M, Q2):
    """Reissner–Nordström with t rescaled by √α: G_tt = −α(1 − 2M/r + Q²/r²)."""
    return -alpha * (1.0 - 2.0 * M / r + Q2 / r**2)


def fit_g_tt(fit: dict, r: np.ndarray) -> np.ndarray | None:
    """G_tt(r) of a fit dict (``reference_fits``' entries: model and params), or None."""
    p, m = fit.get("params") or {}, fit.get("model")
    with np.errstate(all="ignore"):
        if m == "btz" and p.get("inv_l2") is not None:
            return g_tt_btz(r, p["M"], p["inv_l2"])
        if m == "schwarzschild":
            return g_tt_schwarzschild(r, p["alpha"], p["r_s"])
        if m == "reissner-nordstrom":
            return g_tt_reissner_nordstrom(r, p["alpha"], p["M"], p["Q2"])
    return None


def result_fits(result: dict) -> list[dict]:
    """The fit dicts of an analysis result (``result['references']['fits']``)."""
    refs = result.get("references") or {}
    return [f for f in (refs.get("fits") or []) if isinstance(f, dict)]


def fit_curves(result: dict, r: np.ndarray | None = None, points: int = 200) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(label, r, G_tt) of each fit of an analysis result over its own radial range (that of the
    profile radii ``r`` for a fit without one)."""
    curves = []
    for fit in result_fits(result):
        if fit.get("r_range"):
            lo, hi = fit["r_range"]
        elif r is not None and len(r):
            lo, hi = float(np.min(r)), float(np.max(r))
        else:
            continue
        rr = np.linspace(max(lo, 1e-6), hi, points)
        g = fit_g_tt(fit, rr)
        if g is not None:
            rel = fit.get("relative_residual")
            rel = "—" if rel is None or not math.isfinite(float(rel)) else f"{float(rel):.6g}"
            curves.append((f"{fit['model']} fit (rel. residual {rel})", rr, g))
    return curves


# ---------------------------------------------------------------- fitting


def _summary(model: str, r: np.ndarray, f: np.ndarray, pred: np.ndarray, params: dict, horizons: list[float],
             crossings: list[float], reference: str | None, inv_r: np.ndarray | None, r_max: float | None = None) -> dict:
    res = f - pred
    rms = float(np.sqrt(np.mean(res**2)))
    scale = float(np.sqrt(np.mean(f**2)))
    outer = horizons[-1] if horizons else None
    crossing = crossings[-1] if crossings else None
    out = {"model": model, "params": params, "horizons": horizons, "crossings": crossings, "flags": [],
           "horizon_minus_crossing": outer - crossing if outer is not None and crossing is not None else None,
           "residual_rms": rms, "relative_residual": rms / scale if scale > 0 else None,
           "r_range": [float(r.min()), float(r.max())], "points": int(len(r)), "reference": reference,
           "ricci": None, "kretschmann": None}
    _flags(out, r_max)
    if reference is not None and inv_r is not None and not out["flags"]:
        with np.errstate(all="ignore"):
            R, K = invariants(model, params, np.asarray(inv_r, dtype=np.float64))
        out["ricci"], out["kretschmann"] = R.tolist(), K.tolist()
    out["valid"] = not out["flags"]
    return out


def invariants(model: str, params: dict, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Ricci, Kretschmann) of a fitted form at radii r, in closed form (the sympy derivations of
    ``analysis.references`` give the same, tested; closed forms spare the fit a symbolic derivation):
    BTZ R = −6/ℓ², K = 12/ℓ⁴; Schwarzschild R = 0, K = 48M²/r⁶; Reissner–Nordström R = 0,
    K = (48M²r² − 96MQ²r + 56Q⁴)/r⁸.  α (a rescaling of t) changes neither."""
    if model == "btz":
        b = params["inv_l2"]
        return np.full(r.shape, -6.0 * b), np.full(r.shape, 12.0 * b * b)
    M = params["M"]
    if model == "schwarzschild":
        return np.zeros(r.shape), 48.0 * M * M / r**6
    q2 = params["Q2"]
    return np.zeros(r.shape), (48.0 * M * M * r * r - 96.0 * M * q2 * r + 56.0 * q2 * q2) / r**8


RESIDUAL_LIMIT = 0.5


def _flags(out: dict, r_max: float | None) -> list[str]:
    """Fill out["flags"] with what is unphysical about a fit; returns the list."""
    p, flags = out["params"], out["flags"]
    if p.get("alpha") is not None and p["alpha"] <= 0:
        flags.append(f"alpha = {p['alpha']:.4g} <= 0: the far region is not timelike in the fitted form")
    for key in ("M", "r_s", "Q2", "inv_l2"):
        v = p.get(key)
        if v is not None and (v < 0 or (key == "inv_l2" and v == 0)):
            flags.append(f"{key} = {v:.4g} is outside its physical range")
    if r_max is not None and any(h > r_max for h in out["horizons"]):
        flags.append(f"fitted horizon {max(out['horizons']):.4g} lies outside the box (r_max = {r_max:.4g})")
    if out["relative_residual"] is not None and out["relative_residual"] > RESIDUAL_LIMIT:
        flags.append(f"relative residual {out['relative_residual']:.3g} > {RESIDUAL_LIMIT:g}: the form does not fit")
    return flags


def _curve_fit(fn, r, f, p0):
    from scipy.optimize import OptimizeWarning, curve_fit  # scipy.optimize loads where a fit runs

    """Least squares in relative terms: σ_k = max(|f_k|, median|f|), so that a few large
    values near a pole or a saturated centre do not decide the fit alone."""
    sigma = np.maximum(np.abs(f), np.median(np.abs(f)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        try:
            p, _ = curve_fit(fn, r, f, p0=p0, sigma=sigma, maxfev=20000)
        except (RuntimeError, ValueError):
            return None
    return p if np.all(np.isfinite(p)) else None


def fit_btz(r: np.ndarray, f: np.ndarray, crossings: list[float], inv_r: np.ndarray | None = None,
            r_max: float | None = None) -> dict | None:
    if len(r) < 3:
        return None
    c = np.polyfit(r**2, f, 1)  # start: linear in r²
    p = _curve_fit(g_tt_btz, r, f, [c[1], -c[0]])
    if p is None:
        return None
    M, b = float(p[0]), float(p[1])
    ell = 1.0 / math.sqrt(b) if b > 0 else None
    horizons = [ell * math.sqrt(M)] if ell is not None and M > 0 else []
    ref = f"btz:M={M:.17g},l={ell:.17g}" if ell is not None else None
    return _summary("btz", r, f, g_tt_btz(r, M, b), {"M": M, "l": ell, "inv_l2": b}, horizons, crossings, ref, inv_r, r_max)


def fit_schwarzschild(r: np.ndarray, f: np.ndarray, crossings: list[float], r_core: float,
                      inv_r: np.ndarray | None = None, r_max: float | None = None) -> dict | None:
    sel = r >= r_core
    rr, ff = r[sel], f[sel]
    if len(rr) < 3:
        return None
    # start: f = −α + α r_s / r is linear in 1/r
    c = np.polyfit(1.0 / rr, ff, 1)
    alpha0 = -c[1] if c[1] != 0 else 1.0
    p = _curve_fit(g_tt_schwarzschild, rr, ff, [alpha0, c[0] / alpha0])
    if p is None:
        return None
    a, rs = float(p[0]), float(p[1])
    horizons = [rs] if rs > 0 else []
    ref = f"schwarzschild:M={rs / 2:.17g}" if rs >= 0 else None
    out = _summary("schwarzschild", rr, ff, g_tt_schwarzschild(rr, a, rs), {"alpha": a, "r_s": rs, "M": rs / 2}, horizons,
                   crossings, ref, inv_r, r_max)
    out["r_core"] = r_core
    return out


def fit_reissner_nordstrom(r: np.ndarray, f: np.ndarray, crossings: list[float], r_core: float,
                           inv_r: np.ndarray | None = None, r_max: float | None = None) -> dict | None:
    sel = r >= r_core
    rr, ff = r[sel], f[sel]
    if len(rr) < 4:
        return None
    c = np.polyfit(1.0 / rr, ff, 2)  # f = −α + 2αM/r − αQ²/r²
    a0 = -c[2] if c[2] != 0 else 1.0
    p = _curve_fit(g_tt_reissner_nordstrom, rr, ff, [a0, c[1] / (2 * a0), -c[0] / a0])
    if p is None:
        return None
    a, M, q2 = (float(v) for v in p)
    disc = M * M - q2
    horizons = sorted(v for v in ([M - math.sqrt(disc), M + math.sqrt(disc)] if disc >= 0 else []) if v > 0)
    ref = f"reissner-nordstrom:M={M:.17g},Q={math.sqrt(q2):.17g}" if q2 >= 0 and M >= 0 else None
    pred = g_tt_reissner_nordstrom(rr, a, M, q2)
    out = _summary("reissner-nordstrom", rr, ff, pred, {"alpha": a, "M": M, "Q2": q2,
                                                         "Q": math.sqrt(q2) if q2 >= 0 else None},
                   horizons, crossings, ref, inv_r, r_max)
    out["r_core"] = r_core
    return out


def reference_fits(d: int, r: np.ndarray, f: np.ndarray, crossings: list[float], r_core: float,
                   inv_r: np.ndarray | None = None, r_max: float | None = None) -> list[dict]:
    """The fits that apply in dimension d: BTZ in 3D; Schwarzschild and Reissner–Nordström in 4D."""
    fits = []
    if d == 3:
        fits.append(fit_btz(r, f, crossings, inv_r, r_max))
    elif d == 4:
        fits.append(fit_schwarzschild(r, f, crossings, r_core, inv_r, r_max))
        fits.append(fit_reissner_nordstrom(r, f, crossings, r_core, inv_r, r_max))
    return [x for x in fits if x is not None]
