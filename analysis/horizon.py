"""python -m analysis.horizon SOURCE [options]: the validator of Lorentzian metric fields.

SOURCE is a lorentz checkpoint (sampled in float64 on a grid), a sampled field (.npz, see
``analysis.sampled``) or a named analytic reference such as ``schwarzschild-ks:M=0.15`` or
``btz-ef:M=0.5,l=1`` (see ``analysis.references``).  Every check runs on all three.

Exit status: 0 when the analysis ran; 2 with one line on standard error for input it cannot
use (missing or damaged file, wrong keys or shapes, non-symmetric or non-finite G, unknown
reference or parameter, bad option); 1 when ``--expect VERDICT`` was given and differs.

Python API: ``analyse(source, **options) -> dict``, the JSON result (``analyse_field`` returns
(result, SampledField) from one sampling; ``summary_lines(result)`` is the table).  Options
and defaults are ``DEFAULTS``: resolution, slices, times, chunk, device, margin, zero_tol,
static_tol, symmetry_samples, paths, seed, fit_core, save_field.  Its schema
("lorentz-horizon/2"; radii and coordinates in grid units, arrays as lists, NaN/inf → null;
the README documents every key with its definition):

  schema              "lorentz-horizon/2"
  source              {kind: checkpoint|sampled|reference, name, meta}
  grid                {shape [N_0..], dimension d, spacing h, times [..], r_max, points, resolution}
  verdict             the field's verdict (``analysis.verdicts``): black_hole | rotating_black_hole |
                      charged_black_hole | distorted_black_hole | dynamical_black_hole | white_hole |
                      cosmological_horizon | black_hole_and_cosmological_horizon | unresolved_horizon |
                      shell_flip | ergoregion | g_tt_patch | g_tt_flip | no_horizon | inverted_horizon | inverted_shell | g_tt_positive_everywhere |
                      multiple_crossings | degenerate | time_dependent
  verdict_over_time   the verdict of the median-over-time field
  horizons            median radii (about the centre, ascending) of the counted horizon surfaces of
                      the median-over-time field — null or trapped surfaces, not G_tt roots
  horizon_surfaces    [{kind black_hole|inner|white_hole|cosmological|marginal, method trapped_surface|
                       null_surface (joined by + when both find it), condition, r_median, r_min, r_max,
                       area (length in 2+1; null where the chart is singular on it), centre, residual_max,
                       root_displacement_max (the largest pointwise Newton step |eq/∂_ρ eq| to
                       the root, in grid spacings; ≤ 3 on every accepted surface), converged,
                       resolution, resolved, bifurcate, orientation, inside_sign, outside_sign,
                       g_tt_min, g_tt_max, null surfaces: g_tt_deficit, g_tt_consistent}] (outermost first;
                       marginal, unresolved or unconverged ones, and null ones with G_tt < 0, do not count)
  static_limit, static_limit_surfaces   radii of the G_tt = 0 surfaces; [{r_median, r_min, r_max, inside_sign,
                      orientation (stationary fields: future | past | time_symmetric)}]
  g_tt_signs          signs of G_tt from the centre outwards (the pattern behind shell_flip, g_tt_flip, …)
  g_tt_negative_rays  share of the rays from the centre with G_tt < 0 all along (ergoregion, g_tt_patch)
  centre, centre_method   the structure's centre on the median-over-time field and how it was found
  black_hole_horizon  an outermost future-trapped (black-hole) horizon on every slice
  genuine_horizon, genuine_reason   the paper's claim (verdict black_hole on every slice, no signature
                      violations) and, if not, what failed
  touches             radii where the angular-median G_tt comes within tolerance of zero without a sign change
  g_tt_center, g_tt_center_r, g_tt_far, far_range   G_tt in the innermost radial bin about the grid
                      origin (median over time) and over r ∈ [0.85, 0.95]·r_max
  signature           {expected, points, violations, degenerate, margin, violation_patterns, violation_r_range,
                       min_abs_eigenvalue_ratio, det_identity {max_abs_log_error, median_abs_log_error} | null}
  profile             {r [B], counts [B], g_tt_over_time [B], g_tt [T][B], g_tt_mean [T][B], bin_width,
                       signs, sign_changes, tolerance, crossings [{r, inside_sign, bracket}]} (about the origin)
  per_slice           [{t, centre, centre_method, twist {twist, twist_median, twist_p95, axis}, verdict,
                       horizons, horizon_surfaces, black_hole_horizon, static_limit, static_limit_surfaces,
                       g_tt_signs, g_tt_negative_rays, g_tt_center, g_tt_far, g_tt_profile {signs, crossings, touches, …}}]
  static              {is_stationary, is_static (stationary and twist-free), tolerance, max_local_change,
                       local_change_p99, horizon_spread, centre_drift, twist, twist_tolerance, twist_per_slice,
                       rotating, rotation_axis, time_derivative, geometry, separation {paths, fresh, frozen_t0,
                       t_reversed, log_share_retained_frozen} | null, separation_from_time, reason}
  clamp               {saturated_share, saturated_share_core, saturation_threshold, L_center,
                       ceiling = −exp(2 L(0)), center_relative_gap, center_at_ceiling, note} | null
  cross_terms         {max_abs, radial_max, tangential_max, far_abs, far_radial, far_tangential,
                       max_relative, far_relative, relative_to, far_range}
  symmetry            {anisotropy (median), anisotropy_p95, anisotropy_max, samples, method, r_range, centre,
                       measure} | null (d = 2) — about the field's centre
  references          {fits [{model, params, horizons, crossings (the validator's horizons), flags, valid,
                       horizon_minus_crossing, residual_rms, relative_residual, r_range, points, reference,
                       ricci, kretschmann (null when flagged), r_core?}],
                       invariants {t, r, ricci, kretschmann, ricci_median, kretschmann_median, method,
                       time_derivatives, noise_sigma, noise_amplified, noise_flag, reliable},
                       source (a named reference's closed-form facts: horizons with kinds, static limit,
                       expected verdict, curvature) | null}
  notes               plain-language findings (a saturated clamp, time dependence, unresolved surfaces,
                      flagged fits, noisy curvature)
  options             the options the analysis ran with
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from lorentz.train.files import to_jsonable

from analysis.checks import (CEILING_TOL, SIGNATURE_MARGIN, TIME_SHARE, clamp_check, cross_terms, separation_check,
                     signature_check, symmetry_check)
from analysis.curvature import field_invariants
from analysis.fits import reference_fits
from analysis.profiles import REL_TOL, g_tt_profiles, radial_bins
from analysis.reference_common import ReferenceError
from analysis.reference_forms import FORMS, looks_like_reference
from analysis.sampled import MIN_NODES, FieldError, LiveField, SampledField, grid_axes, sample_live, sample_reference
from analysis.stationarity import STATIONARY_TOL
from analysis.validate import analyse_horizons, genuine_horizon
from analysis.verdicts import VERDICTS

SCHEMA = "lorentz-horizon/2"
DEFAULTS = dict(resolution=None, slices=5, times=None, chunk=32768, device="cpu", margin=SIGNATURE_MARGIN,
                zero_tol=REL_TOL, static_tol=STATIONARY_TOL, symmetry_samples=2000, paths=256, seed=0, fit_core=None,
                save_field=None)


def _public(x: Any) -> Any:
    """x without the keys that start with '_' (internal surface data), at every depth."""
    if isinstance(x, dict):
        return {k: _public(v) for k, v in x.items() if not str(k).startswith("_")}
    if isinstance(x, (list, tuple)):
        return [_public(v) for v in x]
    return x


def jsonable(x: Any) -> Any:
    """The result as plain JSON values (``lorentz.train.files.to_jsonable``: numpy → Python, NaN/inf →
    None), keys starting with '_' dropped."""
    return to_jsonable(_public(x))


def _within_budget(axes: tuple, opts: dict) -> None:
    """Refuse a grid (and path and symmetry samples) the memory budget cannot hold, before sampling."""
    from lorentz.train.budget import grid_bytes, require

    d = len(axes)
    shape = tuple(len(a) for a in axes)
    samples = 2 * opts["paths"] + opts["symmetry_samples"]
    need = grid_bytes(shape, d) + samples * 64 * d * d * 8.0 * 24
    require(need, f"a {' × '.join(map(str, shape))} grid of {d} × {d} metrics "
                  f"({opts['paths']} paths, {opts['symmetry_samples']} symmetry samples)")


def load_source(source: Any, opts: dict) -> tuple[SampledField, LiveField | None, Any, str, str]:
    """(sampled field, live checkpoint or None, reference or None, kind, name)."""
    grid_opts = opts["resolution"] is not None or opts["times"] is not None or opts["slices"] != DEFAULTS["slices"]
    if isinstance(source, SampledField):
        if grid_opts:
            raise FieldError("resolution and time-slice options apply to checkpoints and references, not to a sampled field")
        return source, None, None, "sampled", source.meta.get("name", "<SampledField>")
    text = str(source)
    path = Path(text)
    if path.exists():
        if path.suffix.lower() == ".npz":
            if grid_opts:
                raise FieldError("resolution and time-slice options apply to checkpoints and references, not to a sampled field")
            return SampledField.load(path), None, None, "sampled", str(path)
        live = LiveField(path, device=opts["device"], chunk=opts["chunk"])
        axes = grid_axes(live.d, live.box, opts["resolution"], opts["slices"], opts["times"])
        _within_budget(axes, opts)
        return sample_live(live, axes), live, None, "checkpoint", str(path)
    if looks_like_reference(text):
        from analysis.references import parse_reference  # sympy: only for a named reference

        ref = parse_reference(text)
        include_origin = ref.regular_at_origin
        axes = grid_axes(ref.dimension, (-1.0, 1.0), opts["resolution"], opts["slices"], opts["times"], include_origin)
        _within_budget(axes, opts)
        return sample_reference(ref, axes, opts["chunk"]), None, ref, "reference", ref.name
    if path.suffix or os.sep in text:
        raise FieldError(f"no such file: {text}")
    raise ReferenceError(f"{text!r} is neither a file nor a known reference (references: {', '.join(sorted(FORMS))})")


def analyse(source: Any, **options) -> dict:
    """Run every check on SOURCE (path, reference name or SampledField); the JSON-ready result."""
    return analyse_field(source, **options)[0]


def _static_section(st: dict, sep: dict | None) -> dict:
    """The ``static`` key: stationarity and twist (``analysis.stationarity``), the path separation
    under the field, frozen and reversed in time (checkpoints), and the reason in words."""
    out = {k: st[k] for k in ("is_stationary", "is_static", "tolerance", "max_local_change", "local_change_p99",
                              "horizon_spread", "centre_drift", "twist", "twist_tolerance", "twist_per_slice",
                              "rotating", "rotation_axis", "time_derivative", "geometry")}
    out.update(separation=sep, separation_from_time=None)
    reasons = []
    if st["is_stationary"] is None:
        reasons.append("stationarity unknown: one slice of a field not known to be time-independent")
    elif not st["is_stationary"]:
        reasons.append(f"G changes by up to {st['max_local_change']:.3g} (relative, pointwise) across time slices "
                       f"(tolerance {st['tolerance']:g})")
    elif not st["is_static"]:
        reasons.append(f"stationary but ξ = G_tμ twists (twist {st['twist']:.3g} > {st['twist_tolerance']:g}): rotating")
    if sep is not None:
        share = sep["log_share_retained_frozen"]
        out["separation_from_time"] = bool(share is not None and share < TIME_SHARE)
        if out["separation_from_time"]:
            reasons.append(f"the path separation comes from time dependence (fresh {sep['fresh']:.3g}×, frozen at t=0 "
                           f"{sep['frozen_t0']:.3g}×, t reversed {sep['t_reversed']:.3g}×)")
            out["is_stationary"] = out["is_static"] = False
    out["reason"] = "; ".join(reasons) if reasons else (
        "static: G is time-independent pointwise and ξ = G_tμ is hypersurface-orthogonal")
    return out


def analyse_field(source: Any, **options) -> tuple[dict, SampledField]:
    """(``analyse`` result, the SampledField it ran on), sampling SOURCE once."""
    unknown = set(options) - set(DEFAULTS)
    if unknown:
        raise TypeError(f"unknown option(s): {', '.join(sorted(unknown))}")
    opts = {**DEFAULTS, **options}
    sf, live, ref, kind, name = load_source(source, opts)
    if opts["save_field"] is not None:
        sf.save(opts["save_field"])
    bins = radial_bins(sf)
    prof = g_tt_profiles(sf, opts["zero_tol"], bins)
    sig = signature_check(sf, opts["margin"])
    sep = separation_check(live, opts["paths"], opts["seed"]) if live is not None else None
    metric = live.metric if live is not None else ref.metric if ref is not None else None
    known = None if ref is None else not ref.time_dependent
    hz = analyse_horizons(sf, metric, live=live is not None, stationary_tol=opts["static_tol"], known_stationary=known,
                          symmetry=lambda c: symmetry_check(sf, live, opts["symmetry_samples"], opts["seed"], centre=c))
    sym = hz.pop("symmetry")
    static = _static_section(hz["stationarity"], sep)
    clamp = clamp_check(sf, prof["g_tt_center"], prof["g_tt_center_r"], [p["g_tt_center"] for p in prof["per_slice"]])
    cross = cross_terms(sf, bins, tuple(prof["far_range"]))
    inv = field_invariants(sf, bins)
    core = opts["fit_core"] if opts["fit_core"] is not None else max(0.1 * sf.r_max, 2.0 * sf.spatial_spacing)
    fits = reference_fits(sf.d, prof["r"], prof["g_tt_over_time"], hz["horizons"], core, prof["r"], sf.r_max)
    genuine, why = genuine_horizon(hz, sig["violations"])

    notes = []
    if clamp and clamp.get("center_at_ceiling"):
        notes.append(clamp["note"])
    elif clamp and clamp.get("slices_at_ceiling"):
        ts = ", ".join(f"{sf.times[k]:g}" for k in clamp["slices_at_ceiling"])
        notes.append(f"at t = {ts} G_tt at the centre is the clamp ceiling {clamp['ceiling']:.6g} "
                     f"(within {100 * CEILING_TOL:g}%): a saturated clamp, not geometry")
    if static["is_static"] is False:
        notes.append("the field is not static: " + static["reason"])
    if sig["violations"]:
        notes.append(f"{sig['violations']} of {sig['points']} points have the wrong signature")
    if prof["over_time"]["touches"]:
        notes.append("G_tt touches zero without changing sign at r = " +
                     ", ".join(f"{t:.4g}" for t in prof["over_time"]["touches"]))
    unresolved = [s for p in hz["per_slice"] for s in p["horizon_surfaces"] if not s.get("resolved", True)]
    if unresolved:
        notes.append(f"{len(unresolved)} candidate horizon surface(s) are not resolved by the grid (the metric changes "
                     "by more than half its size across a cell there) and do not count")
    for f in fits:
        if f["flags"]:
            notes.append(f"the {f['model']} fit is flagged: " + "; ".join(f["flags"]))
    if inv.get("noise_flag"):
        notes.append(inv["noise_flag"])
    per_slice = []
    for p, q in zip(hz["per_slice"], prof["per_slice"]):
        per_slice.append({**p, "g_tt_center": q["g_tt_center"], "g_tt_far": q["g_tt_far"],
                          "g_tt_profile": {k: q[k] for k in ("signs", "crossings", "touches", "sign_changes", "tolerance")}})
    result = {
        "schema": SCHEMA,
        "source": {"kind": kind, "name": name, "meta": sf.meta},
        "grid": {"shape": list(sf.shape), "dimension": sf.d, "spacing": sf.spatial_spacing,
                 "times": sf.times, "r_max": sf.r_max, "points": int(np.prod(sf.shape)),
                 "resolution": [len(a) for a in sf.axes[1:]]},
        "verdict": hz["verdict"], "verdict_over_time": hz["verdict_over_time"],
        "horizons": hz["horizons"], "horizon_surfaces": hz["horizon_surfaces"],
        "static_limit": hz["static_limit"], "static_limit_surfaces": hz["static_limit_surfaces"],
        "g_tt_signs": hz["g_tt_signs"], "centre": hz["centre"], "centre_method": hz["centre_method"],
        "black_hole_horizon": hz["black_hole_horizon"], "genuine_horizon": genuine, "genuine_reason": why,
        "touches": prof["over_time"]["touches"],
        "g_tt_center": prof["g_tt_center"], "g_tt_center_r": prof["g_tt_center_r"],
        "g_tt_far": prof["g_tt_far"], "far_range": prof["far_range"],
        "signature": sig,
        "profile": {"r": prof["r"], "counts": prof["counts"], "g_tt_over_time": prof["g_tt_over_time"],
                    "g_tt": prof["g_tt"], "g_tt_mean": prof["g_tt_mean"], "bin_width": prof["bin_width"],
                    **{k: v for k, v in prof["over_time"].items() if k not in ("verdict", "horizons")}},
        "per_slice": per_slice,
        "static": static, "clamp": clamp, "cross_terms": cross, "symmetry": sym,
        "references": {"fits": fits, "invariants": inv, "source": ref.facts() if ref is not None else None},
        "notes": notes,
        "options": {k: v for k, v in opts.items()},
    }
    return jsonable(result), sf


# ---------------------------------------------------------------- table

def _f(v, fmt="{:.4g}") -> str:
    return "—" if v is None else fmt.format(v)


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:.3g}" for x in v) + ")"


def _surface(x: dict) -> str:
    flags = ("" if x.get("resolved", True) else ", unresolved") + ("" if x.get("converged", True) else ", not converged")
    return f"{x['kind']} r {x['r_median']:.4g} [{x['r_min']:.4g}, {x['r_max']:.4g}] ({x['method']}{flags})"


def summary_lines(res: dict, profile_rows: int = 12) -> list[str]:
    """A readable table of an ``analyse`` result."""
    g, s, st, ct = res["grid"], res["signature"], res["static"], res["cross_terms"]
    meta = res["source"]["meta"]
    src = res["source"]["kind"] + " " + res["source"]["name"]
    if res["source"]["kind"] == "checkpoint":
        src += f" ({meta.get('regime')}, epoch {meta.get('epoch')})"
    ts = ", ".join(f"{t:g}" for t in g["times"])
    L = [f"{'source':<12} {src}",
         f"{'grid':<12} {' × '.join(map(str, g['shape']))} (t first), h = {_f(g['spacing'], '{:.4g}')}, t ∈ {{{ts}}}, "
         f"r ≤ {_f(g['r_max'], '{:.3g}')}",
         f"{'verdict':<12} {res['verdict']}   (median over time: {res['verdict_over_time']}; per slice: "
         + ", ".join(p["verdict"] for p in res["per_slice"]) + ")",
         f"{'horizons':<12} " + (", ".join(_surface(x) for x in res["horizon_surfaces"]) or "—")
         + f"   centre {_vec(res['centre'])} ({res['centre_method']})",
         f"{'static limit':<12} " + (", ".join(f"G_tt = 0 at r {_f(x['r_median'], '{:.4g}')} [{_f(x['r_min'], '{:.4g}')}, {_f(x['r_max'], '{:.4g}')}]"
                                               for x in res["static_limit_surfaces"]) or "—")
         + f"   G_tt signs from the centre {res['g_tt_signs']}"
         + (f"   touches: {', '.join(f'{t:.4g}' for t in res['touches'])}" if res["touches"] else ""),
         f"{'per slice':<12} " + "; ".join(f"t = {_f(p['t'], '{:g}')}: " + (", ".join(_surface(x) for x in p["horizon_surfaces"])
                                                                   or "no horizon") for p in res["per_slice"]),
         f"{'black hole':<12} {'yes' if res['black_hole_horizon'] else 'no'} (an outermost future-trapped horizon on "
         "every slice)",
         f"{'G_tt':<12} centre {_f(res['g_tt_center'], '{:.6g}')} (r = {_f(res['g_tt_center_r'], '{:.3g}')})   far "
         f"{_f(res['g_tt_far'], '{:.6g}')} (r ∈ [{_f(res['far_range'][0], '{:.3g}')}, {_f(res['far_range'][1], '{:.3g}')}])",
         f"{'genuine':<12} {'yes' if res['genuine_horizon'] else 'no'}: {res['genuine_reason']}",
         f"{'signature':<12} {s['violations']} violations, {s['degenerate']} degenerate of {s['points']} points "
         f"(margin {_f(s['margin'], '{:g}')})" + (f", patterns {s['violation_patterns']}" if s["violations"] else "")]
    if s["det_identity"]:
        L.append(f"{'':<12} log|det G| = 2 tr H~: max error {_f(s['det_identity']['max_abs_log_error'], '{:.3g}')}")
    yn = {True: "yes", False: "no", None: "unknown"}
    L.append(f"{'static':<12} {yn[st['is_static']]} (stationary {yn[st['is_stationary']]}: largest local change "
             f"{_f(st['max_local_change'])}, tol {_f(st['tolerance'], '{:g}')}; twist {_f(st['twist'])}, tol {_f(st['twist_tolerance'], '{:g}')}"
             + (", rotating" if st["rotating"] else "") + f"): {st['reason']}")
    L.append(f"{'':<12} ∂_t G: {st['time_derivative']}; geometry read from the {st['geometry']}")
    if st["separation"]:
        sp = st["separation"]
        L.append(f"{'separation':<12} fresh paths {_f(sp['fresh'], '{:.4g}')}×, field frozen at t=0 {_f(sp['frozen_t0'], '{:.4g}')}×, "
                 f"t reversed {_f(sp['t_reversed'], '{:.4g}')}×" + ("  → from time dependence" if st["separation_from_time"] else ""))
    c = res["clamp"]
    if c:
        share = _f(c["saturated_share"], "{:.3%}")
        core = _f(c.get("saturated_share_core"), "{:.3%}")
        L.append(f"{'clamp':<12} saturated at {share} of points (core r < r_tr: {core}); centre G_tt vs ceiling "
                 f"-exp(2 L(0)) = {_f(c.get('ceiling'), '{:.6g}')}: gap {_f(c.get('center_relative_gap'), '{:.3%}')}"
                 + ("  → AT THE CLAMP CEILING" if c.get("center_at_ceiling") else ""))
    L.append(f"{'cross terms':<12} max |G_ti| {_f(ct['max_abs'], '{:.4g}')} (radial {_f(ct['radial_max'], '{:.4g}')}, tangential "
             f"{_f(ct['tangential_max'], '{:.4g}')}); far {_f(ct['far_abs'])} (relative {_f(ct['far_relative'])})")
    sy = res["symmetry"]
    if sy:
        L.append(f"{'symmetry':<12} anisotropy {_f(sy['anisotropy'], '{:.4g}')} (p95 {_f(sy['anisotropy_p95'], '{:.4g}')}, max "
                 f"{_f(sy['anisotropy_max'], '{:.4g}')}; {sy['method']}, {sy['samples']} rotations)")
    inv = res["references"]["invariants"]
    L.append(f"{'curvature':<12} t = {_f(inv['t'], '{:g}')}: Ricci median {_f(inv['ricci_median'])}, Kretschmann median "
             f"{_f(inv['kretschmann_median'])} ({inv['method']})")
    for fit in res["references"]["fits"]:
        ps = ", ".join(f"{k} = {_f(v)}" for k, v in fit["params"].items())
        L.append(f"{'fit ' + fit['model'][:8]:<12} {ps}; horizons {', '.join(f'{h:.4g}' for h in fit['horizons']) or '—'}"
                 f" vs the field's {_f(fit['crossings'][-1] if fit['crossings'] else None)}; residual rms "
                 f"{_f(fit['residual_rms'], '{:.4g}')} (relative {_f(fit['relative_residual'])})"
                 + (f"  FLAGGED: {'; '.join(fit['flags'])}" if fit["flags"] else ""))
    src_ref = res["references"]["source"]
    if src_ref:
        hs = ", ".join(f"{x['kind']} r {_f(x['r_median'], '{:.6g}')} [{_f(x['r_min'], '{:.6g}')}, {_f(x['r_max'], '{:.6g}')}]" for x in src_ref["horizons"])
        L.append(f"{'reference':<12} {src_ref['name']}: expected {src_ref['verdict']}, horizons {hs or '—'}, "
                 f"R = {src_ref['ricci']}, K = {src_ref['kretschmann']}")
    for n in res["notes"]:
        L.append(f"{'note':<12} {n}")
    p = res["profile"]
    r, over = p["r"], p["g_tt_over_time"]
    step = max(1, len(r) // profile_rows)
    times = [q["t"] for q in res["per_slice"]]
    L.append("")
    mean = [None if any(row[i] is None for row in p["g_tt_mean"]) else sum(row[i] for row in p["g_tt_mean"]) / len(times)
            for i in range(len(r))]
    L.append("G_tt(r): angular median per time slice, their median over time, and the angular mean over all slices")
    L.append(f"{'r':>8} {'med(t)':>11} {'mean':>11} " + " ".join(f"{'t=' + format(t, 'g'):>11}" for t in times)
             + f" {'Ricci':>11} {'Kretsch.':>11}")
    for i in list(range(0, len(r), step)) + ([len(r) - 1] if (len(r) - 1) % step else []):
        L.append(f"{r[i]:>8.4f} {_f(over[i], '{:.5g}'):>11} {_f(mean[i], '{:.5g}'):>11} "
                 + " ".join(f"{_f(row[i], '{:.5g}'):>11}" for row in p["g_tt"])
                 + f" {_f(inv['ricci'][i], '{:.4g}'):>11} {_f(inv['kretschmann'][i], '{:.4g}'):>11}")
    return L


# ---------------------------------------------------------------- command line

def _times(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--t takes comma-separated numbers, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    from lorentz.cli import Parser
    from lorentz.train.options import device_name, positive_int

    p = Parser(prog="python -m analysis.horizon", version=True, description="Validate a Lorentzian metric field: horizon verdict "
                "and physics checks for a checkpoint, a sampled field (.npz) or a named reference.")
    p.add_argument("source", help="checkpoint file, sampled field .npz, or reference e.g. schwarzschild-ks:M=0.15 "
                   f"(forms: {', '.join(sorted(FORMS))})")
    p.add_argument("--resolution", type=int, default=None, help="nodes per spatial axis (default 65 in 3D, 33 in 4D;"
                   " one fewer for references singular at r = 0)")
    p.add_argument("--slices", type=int, default=DEFAULTS["slices"], help="time slices over the box (default 5)")
    p.add_argument("--t", dest="times", type=_times, default=None, help="explicit time slices, e.g. 0 or -0.5,0,0.5")
    p.add_argument("--json", dest="json_out", default=None, metavar="OUT", help="write the JSON result ('-': stdout, "
                   "and no table)")
    p.add_argument("--save-field", default=None, metavar="OUT.npz", help="write the sampled field")
    p.add_argument("--rerun", default=None, metavar="OUT.rrd", help="write a Rerun recording: G_tt(r) per time slice, "
                   "signature and cross-term maps, reference fits (open with: rerun OUT.rrd)")
    p.add_argument("--html", default=None, metavar="OUT.html", help="write a standalone HTML report")
    p.add_argument("--expect", default=None, metavar="VERDICT", help="exit 1 unless the verdict is VERDICT")
    p.add_argument("--margin", type=float, default=DEFAULTS["margin"], help="relative eigenvalue margin for the "
                   "signature (default 1e-12)")
    p.add_argument("--zero-tol", type=float, default=DEFAULTS["zero_tol"], help="G_tt counts as zero below this "
                   "fraction of median |G_tt| (default 2e-3)")
    p.add_argument("--static-tol", type=float, default=DEFAULTS["static_tol"], help="largest relative variation of "
                   "G over time for a static field (default 0.05)")
    p.add_argument("--symmetry-samples", type=int, default=DEFAULTS["symmetry_samples"], help="random points and "
                   "spatial rotations for the symmetry check (default 2000)")
    p.add_argument("--paths", type=int, default=DEFAULTS["paths"], help="fresh paths per kind for the separation test")
    p.add_argument("--fit-core", type=float, default=None, help="inner radius of the 4D fits (default max(0.1 r_max, 2h))")
    p.add_argument("--seed", type=int, default=0, help="seeds the separation paths and symmetry samples (default 0)")
    p.add_argument("--device", type=device_name, default="cpu", help="device for evaluating a checkpoint (default cpu)")
    p.add_argument("--threads", type=positive_int, default=1, help="torch CPU threads (default 1)")
    p.add_argument("--max-memory", default=None, metavar="SIZE", help="refuse a request estimated above SIZE "
                   "(e.g. 8G; default half the available memory)")
    return p


def _check_options(args) -> None:
    if args.resolution is not None and args.resolution < MIN_NODES:
        raise FieldError(f"--resolution must be at least {MIN_NODES}")
    if args.slices < 1:
        raise FieldError("--slices must be at least 1")
    if args.times is not None and args.slices != DEFAULTS["slices"]:
        raise FieldError("--t names the time slices itself: give --t or --slices, not both")
    if args.fit_core is not None and not (math.isfinite(args.fit_core) and args.fit_core > 0):
        raise FieldError("--fit-core must be a positive number")
    if args.expect is not None and args.expect not in VERDICTS:
        raise FieldError(f"unknown verdict {args.expect!r} for --expect; known: {', '.join(VERDICTS)}")
    for name in ("margin", "zero_tol", "static_tol"):
        if not (math.isfinite(getattr(args, name)) and getattr(args, name) >= 0):
            raise FieldError(f"--{name.replace('_', '-')} must be a finite number >= 0")
    if args.symmetry_samples < 1 or args.paths < 1:
        raise FieldError("--symmetry-samples and --paths must be positive")
    if args.device != "cpu":
        import torch

        if not torch.cuda.is_available():
            raise FieldError(f"--device {args.device} was asked for but no CUDA device is available")
    from lorentz.train.files import require_writable

    for flag, target in (("--json", args.json_out), ("--save-field", args.save_field), ("--rerun", args.rerun),
                         ("--html", args.html)):
        if target not in (None, "-"):
            require_writable(target, flag, FieldError)


def main(argv: list[str] | None = None) -> int:
    """The command: one line ``error: …`` and exit 2 for any bad input (``lorentz.cli.guarded``)."""
    from lorentz.cli import guarded

    return guarded(_main)(argv)


def _main(argv: list[str] | None) -> int:
    import warnings

    args = build_parser().parse_args(argv)
    with np.errstate(all="ignore"), warnings.catch_warnings():  # the result reports non-finite values itself
        warnings.simplefilter("ignore", RuntimeWarning)
        return _run(args, argv)


def _run(args, argv) -> int:
    from lorentz.train.files import write_text_atomic

    import torch

    torch.set_num_threads(max(1, args.threads))
    _check_options(args)
    if args.max_memory is not None:
        from lorentz.train.budget import set_budget

        set_budget(args.max_memory)
    res, sf = analyse_field(args.source, resolution=args.resolution, slices=args.slices, times=args.times,
                            device=args.device, margin=args.margin, zero_tol=args.zero_tol,
                            static_tol=args.static_tol, symmetry_samples=args.symmetry_samples, paths=args.paths,
                            seed=args.seed, fit_core=args.fit_core, save_field=args.save_field)
    text = json.dumps(res, indent=2, allow_nan=False)
    if args.json_out not in (None, "-"):
        write_text_atomic(Path(args.json_out), text + "\n")
    if args.rerun is not None:
        from analysis.recording import log_analysis

        log_analysis(res, sf, args.rerun, source=str(args.source))
    if args.html is not None:
        import shlex

        from analysis.field_page import field_report

        argv_used = sys.argv[1:] if argv is None else list(argv)
        write_text_atomic(Path(args.html), field_report(str(args.source), res, sf, command=shlex.join(
            ["python", "-m", "analysis.horizon", *argv_used])))
    try:
        print(text if args.json_out == "-" else "\n".join(summary_lines(res)), flush=True)
    except BrokenPipeError:  # e.g. piped into head
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    if args.expect is not None and res["verdict"] != args.expect:
        print(f"expected verdict {args.expect}, got {res['verdict']}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
