"""The HTML page of one analysed field (``python -m analysis.horizon … --html``, and the field
part of ``analysis.report``): the validator's verdict and numbers, G_tt(r) per time slice with
the reference fits, the rubber sheet, the signature and cross-term maps, and all the numbers.

The formatting helpers shared by the reports (``fmt``, ``table``, ``Link``), the page itself, its
stylesheet and the PNG embedding are ``lorentz.viz.html``'s.  This module imports
no analysis driver (``horizon``, ``report``): those import it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lorentz.viz.html import (E, Link, flatten, fmt, generated_note, img, page, software_versions,  # noqa: F401
                              table)

from analysis import figures as F
from analysis.fits import fit_curves, result_fits
from analysis.profiles import plane_of

# ---------------------------------------------------------------- sections

def verdict_section(result: dict) -> list[str]:
    v = result.get("verdict", "—")
    genuine = result.get("genuine_horizon")
    cls = "good" if genuine else ("bad" if genuine is False else "neutral")
    reason = result.get("genuine_reason") or ""
    out = ["<h2>Verdict</h2>",
           f'<p><span class="verdict {cls}">{E(str(v))}</span>'
           f'genuine horizon: <b>{E(fmt(genuine))}</b> — {E(str(reason))}</p>']
    notes = [str(n) for n in result.get("notes") or []]
    if notes:  # the validator's plain-language findings: saturated clamp, time dependence, violations, …
        out.append('<ul class="findings">' + "".join(f"<li>{E(n)}</li>" for n in notes) + "</ul>")
    clamp = result.get("clamp") or {}
    if clamp.get("note") and clamp["note"] not in notes:
        out.append(f'<p class="note">clamp: {E(clamp["note"])}</p>')
    keys = [("verdict", "verdict"), ("horizons", "horizons (median radii about the centre)"),
            ("static_limit", "static limit G_tt = 0 (radii)"), ("centre", "centre"),
            ("black_hole_horizon", "black-hole horizon on every slice"), ("g_tt_center", "G_tt at the centre"),
            ("g_tt_far", "G_tt far (median)"), ("genuine_horizon", "genuine horizon"),
            ("signature.violations", "signature violations"), ("signature.points", "points checked"),
            ("signature.degenerate", "degenerate points"), ("static.is_stationary", "stationary"),
            ("static.is_static", "static (stationary, twist-free)"),
            ("static.max_local_change", "largest local relative change over time"), ("static.twist", "twist of ξ = G_tμ"),
            ("static.separation.fresh", "separation, fresh paths"),
            ("static.separation.frozen_t0", "separation, field frozen at t = 0"),
            ("static.separation.t_reversed", "separation, t reversed"),
            ("clamp.saturated_share", "clamp saturation share"), ("clamp.center_at_ceiling", "centre at clamp ceiling"),
            ("cross_terms.max_abs", "max |G_ti|"), ("cross_terms.radial_max", "max radial G_ti"),
            ("cross_terms.tangential_max", "max tangential G_ti"), ("cross_terms.far_relative", "far |G_ti| / |G_tt|"),
            ("symmetry.anisotropy", "anisotropy (median)")]
    flat = dict(flatten(result))
    rows = [(label, flat[k]) for k, label in keys if k in flat]
    out.append(table(rows, ("quantity", "value")))
    surfaces = result.get("horizon_surfaces") or []
    if surfaces:
        out.append("<h3>Horizon surfaces (median-over-time field)</h3>")
        out.append(table([(s.get("kind"), s.get("method"), s.get("r_median"), s.get("r_min"), s.get("r_max"),
                           s.get("area"), s.get("resolved"), s.get("converged")) for s in surfaces],
                         ("kind", "method", "r median", "r min", "r max", "area", "resolved", "converged")))
    per = result.get("per_slice") or []
    if per:
        out.append("<h3>Per time slice</h3>")
        out.append(table([(p.get("t"), p.get("verdict"), p.get("centre"),
                           ", ".join(f"{s.get('kind')} {fmt(s.get('r_median'))}" for s in p.get("horizon_surfaces") or []),
                           p.get("static_limit"), p.get("g_tt_center"), p.get("g_tt_far")) for p in per],
                         ("t", "verdict", "centre", "horizon surfaces", "static limit", "G_tt(0)", "G_tt far")))
    return out


def references_section(result: dict) -> list[str]:
    fits = result_fits(result)
    out = []
    if fits:
        out += ["<h3>Reference fits</h3>",
                table([(f.get("model"), fmt({k: round(v, 6) if isinstance(v, float) else v
                                             for k, v in (f.get("params") or {}).items()}),
                        f.get("horizons"), f.get("crossings"), f.get("horizon_minus_crossing"),
                        f.get("residual_rms"), f.get("relative_residual"), f.get("r_range"), f.get("reference"))
                       for f in fits],
                      ("model", "parameters", "fitted horizons", "crossings", "horizon − crossing", "RMS residual",
                       "relative residual", "r range", "as reference"))]
    inv = (result.get("references") or {}).get("invariants") or {}
    if inv.get("r") and (inv.get("ricci") or inv.get("kretschmann")):
        fig = F.invariants_figure(np.asarray(inv["r"], dtype=float), inv.get("ricci"), inv.get("kretschmann"),
                                  [(f["model"], f.get("ricci"), f.get("kretschmann")) for f in fits])
        out += ["<h3>Curvature invariants</h3>",
                f"<p class=\"note\">The field's own Ricci and Kretschmann scalars ({E(str(inv.get('method', '')))}, "
                f"slice t = {E(fmt(inv.get('t')))}) beside those of the fitted references.</p>",
                img(fig, "Ricci and Kretschmann scalars")]
    return out


def field_sections(result: dict, sf) -> list[str]:
    prof = result.get("profile") or {}
    if "g_tt" not in prof:
        from analysis.profiles import g_tt_profiles

        prof = g_tt_profiles(sf)
    prof = {k: np.asarray(prof[k], dtype=np.float64) for k in ("r", "g_tt", "g_tt_over_time")}
    out = ["<h2>G_tt(r) per time slice</h2>",
           "<p class=\"note\">Angular medians over shells of one grid spacing; the black line is the median over time; "
           "dotted red lines mark the horizon radii of the validator; dashed lines are the fitted references.</p>"]
    horizons = result.get("horizons") or []
    fig = F.profiles_figure(prof["r"], prof["g_tt"], sf.times, prof["g_tt_over_time"], horizons,
                            fit_curves(result, prof["r"]))
    out.append(img(fig, "G_tt(r) per time slice"))
    out += references_section(result)
    if sf.d >= 3:
        t0 = int(np.argmin(np.abs(sf.times)))
        shown = sorted({0, t0, len(sf.times) - 1})  # first, t ≈ 0, last: a static field looks the same in each
        sheets = []
        for k in shown:
            x1, x2, G, X, what = plane_of(sf, k)
            sheets.append((f"G_tt over (x¹, x²), {what}", G[..., 0, 0]))
        x1, x2, G, X, what = plane_of(sf, t0)
        out += ["<h2>Rubber sheet</h2>", img(F.sheet_figure(x1, x2, sheets), "rubber-sheet surface of G_tt")]
        out += ["<h2>Signature and cross terms</h2>",
                img(F.maps_figure(x1, x2, G, X, f"slice {what}"), "signature and cross-term maps")]
    return out


def json_section(result: dict) -> str:
    return ("<h2>All numbers</h2><details><summary>analysis JSON</summary><pre>" +
            E(json.dumps(result, indent=1, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))) +
            "</pre></details>")


def field_report(source: str, result: dict, sf, command: str | None = None) -> str:
    """Report of any analysed source (``analysis.horizon … --html``): verdict, figures, numbers."""
    title = f"analysis of {Path(source).name if Path(source).exists() else source}"
    body = [f"<h1>{E(title)}</h1>", f"<p class=\"note\">source {E(str(source))}</p>"]
    body += verdict_section(result) + field_sections(result, sf) + [json_section(result)]
    body.append("<h2>Software</h2>" + table(list(software_versions().items()), ("package", "version")))
    if command:
        body.append("<h2>Reproduce</h2><pre>" + E(command) + "</pre>")
    return page(title, body, footer=generated_note("analysis.report"))
