"""Standalone HTML reports of training runs and sampled fields.

    python -m analysis.report SOURCE --out report.html [--resolution N --slices K]

SOURCE is a checkpoint (``ckpt.pt``), a run directory holding one, a directory of runs or a
scan (``OUT/scan.json`` and/or ``OUT/*/ckpt.pt``: one table like the paper's Tables 2 and 3,
the paper's values side by side), a sampled field (``.npz``) or an analytic reference
(e.g. ``btz:M=0.2``).  A report is one HTML file that opens offline: figures are PNGs
embedded as base64 ``data:`` URLs, there is no script, and every string that comes from a
configuration or a file goes through ``html.escape``.

A Lorentzian source shows the validator's verdict and numbers (``analysis.horizon``), G_tt(r)
per time slice with the reference fits, the rubber sheet of G_tt over a spatial slice, the
signature and cross-term maps; a training run adds its curves, its configuration, the
software versions and the command that reproduces it.  A Riemannian run (e.g. robotics)
shows ½·log det G over the plane with unit-cost ellipses of G⁻¹ instead.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import html
import json
import math
import platform
import shlex
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from lorentz.train.files import write_text_atomic

from analysis import figures as F

E = html.escape
SOFTWARE = ("lorentz", "torch", "numpy", "scipy", "sympy", "matplotlib", "rerun-sdk")

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:0;color:#1b1f24;background:#f6f7f9}
main{max-width:1180px;margin:0 auto;padding:18px 26px 40px;background:#fff}
h1{font-size:1.5em;margin:.2em 0}h2{font-size:1.15em;border-bottom:1px solid #d0d7de;padding-bottom:4px;margin-top:1.6em}
table{border-collapse:collapse;font-size:.88em;margin:.5em 0}td,th{border:1px solid #d0d7de;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f3f6}td.num{text-align:right;font-variant-numeric:tabular-nums}
.verdict{display:inline-block;padding:4px 12px;border-radius:14px;font-weight:600;margin-right:8px}
.good{background:#d9f2df;color:#1a5e2a}.bad{background:#fde2e1;color:#8a1c17}.neutral{background:#e8ecf0;color:#333}
img{max-width:100%;height:auto;display:block;margin:.4em 0}pre{background:#f0f3f6;padding:8px;overflow-x:auto;font-size:.82em}
.note{color:#57606a;font-size:.9em}code{background:#f0f3f6;padding:0 3px}
.findings li{background:#fff4d6;border-left:4px solid #d4a017;margin:3px 0;padding:3px 8px;list-style:none}
"""


# ---------------------------------------------------------------- formatting

def fmt(v: Any) -> str:
    """A value as report text (not yet escaped)."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "—" if not math.isfinite(float(v)) else f"{float(v):.6g}"
    if isinstance(v, (list, tuple)):
        return "—" if len(v) == 0 else ", ".join(fmt(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v, default=str)
    return str(v)


class Link:
    """A table cell that links to a relative path (both escaped)."""

    def __init__(self, href: str, text: str):
        self.href, self.text = href, text


def table(rows: list[tuple], header: tuple | None = None) -> str:
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{E(str(h))}</th>" for h in header) + "</tr>")
    for row in rows:
        cells = []
        for c in row:
            if isinstance(c, Link):
                cells.append(f'<td><a href="{E(c.href)}">{E(c.text)}</a></td>')
                continue
            raw = c if isinstance(c, str) else fmt(c)
            cls = ' class="num"' if isinstance(c, (int, float, np.number)) and not isinstance(c, bool) else ""
            cells.append(f"<td{cls}>{E(raw)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def img(fig, alt: str) -> str:
    return f'<img alt="{E(alt)}" src="data:image/png;base64,{F.png_base64(fig)}">'


def page(title: str, body: list[str]) -> str:
    stamp = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    return ("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{E(title)}</title>"
            f"<style>{CSS}</style></head><body><main>\n" + "\n".join(body) +
            f"\n<p class=\"note\">Generated {E(stamp)} by analysis.report.</p></main></body></html>\n")


def software_versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in SOFTWARE:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def flatten(d: Any, prefix: str = "") -> list[tuple[str, Any]]:
    if isinstance(d, dict):
        out = []
        for k, v in d.items():
            out += flatten(v, f"{prefix}.{k}" if prefix else str(k))
        return out
    return [(prefix, d)]


# ---------------------------------------------------------------- run facts (no analysis needed)

def config_overrides(regime: str, config: dict) -> list[str]:
    """key=value for every configuration leaf that differs from the regime's default."""
    from lorentz.train.config import to_dict
    from lorentz.train.regime import get_regime

    try:
        default = dict(flatten(to_dict(get_regime(regime).default())))
    except KeyError:
        default = {}
    sets = []
    for k, v in flatten(config):
        if k == "regime" or default.get(k, object()) == v or (isinstance(v, list) and default.get(k) == tuple(v)):
            continue
        sets.append(f"{k}={','.join(map(str, v)) if isinstance(v, (list, tuple)) else v}")
    return sets


def reproduce_command(regime: str, config: dict, run_dir: Path) -> str:
    from lorentz.train.regime import get_regime

    try:
        prog = get_regime(regime).program
    except KeyError:
        prog = "lorentz"
    parts = ["python", "-m", prog, "train", regime, "--out", str(run_dir)]
    for s in config_overrides(regime, config):
        parts += ["--set", s]
    return shlex.join(parts)


# ---------------------------------------------------------------- analysis adapter

def analyse_source(source: str, resolution: int | None = None, slices: int | None = None):
    """(result dict of ``analysis.horizon.analyse``, the SampledField it analysed)."""
    from analysis import horizon

    opts = {k: v for k, v in (("resolution", resolution), ("slices", slices)) if v is not None}
    return horizon.analyse_field(source, **opts)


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


def reference_fits(result: dict) -> list[dict]:
    refs = result.get("references") or {}
    return [f for f in (refs.get("fits") or []) if isinstance(f, dict)]


def fit_model(fit: dict, r: np.ndarray) -> np.ndarray | None:
    """G_tt(r) of a fitted model of ``analysis.fits`` (its own parameters, time rescaling α included)."""
    p, m = fit.get("params") or {}, fit.get("model")
    with np.errstate(all="ignore"):
        if m == "btz" and p.get("inv_l2") is not None:
            return p["M"] - p["inv_l2"] * r**2
        if m == "schwarzschild":
            return -p["alpha"] * (1.0 - p["r_s"] / r)
        if m == "reissner-nordstrom":
            return -p["alpha"] * (1.0 - 2.0 * p["M"] / r + p["Q2"] / r**2)
    return None


def fit_curves(result: dict, r: np.ndarray, d: int) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(label, r, G_tt) of each fit over its own radial range."""
    curves = []
    for fit in reference_fits(result):
        lo, hi = fit.get("r_range") or (float(r.min()), float(r.max()))
        rr = np.linspace(max(lo, 1e-6), hi, 200)
        g = fit_model(fit, rr)
        if g is not None:
            curves.append((f"{fit['model']} fit (rel. residual {fmt(fit.get('relative_residual'))})", rr, g))
    return curves


def references_section(result: dict) -> list[str]:
    fits = reference_fits(result)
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


def plane_of(sf, t_index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str]:
    """(x¹, x², G on the plane (N1, N2, d, d), spatial x (N1, N2, d−1), description) at slice t_index;
    further spatial coordinates at their node nearest 0."""
    d = sf.d
    G = sf.G[t_index]
    idx, fixed = [], []
    for k in range(3, d):
        j = int(np.argmin(np.abs(sf.axes[k])))
        idx.append(j)
        fixed.append(f"x{k} = {sf.axes[k][j]:.3g}")
    for j in idx:
        G = G[:, :, j]
    x1, x2 = sf.axes[1], sf.axes[2]
    X = np.stack(np.meshgrid(x1, x2, indexing="ij"), -1)
    if d > 3:
        X = np.concatenate([X, np.broadcast_to(np.array([sf.axes[k][j] for k, j in zip(range(3, d), idx)]),
                                               X.shape[:2] + (d - 3,))], -1)
    what = f"t = {sf.times[t_index]:.3g}" + (", " + ", ".join(fixed) if fixed else "")
    return x1, x2, G, X, what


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
                            fit_curves(result, prof["r"], sf.d))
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


def riemannian_sections(field, cfg) -> list[str]:
    """½ log det G over the (x⁰, x¹) plane of the box with unit-cost ellipses (other axes at 0)."""
    import torch

    from lorentz.viz.plot_geometry import ellipse_strips

    lo, hi = (float(b) for b in cfg.field.box)
    n = cfg.field.n
    res, k = 96, 14
    c = np.linspace(lo, hi, res)
    X = np.zeros((res, res, n))
    X[..., 0], X[..., 1] = np.meshgrid(c, c, indexing="ij")
    ce = lo + (np.arange(k) + 0.5) * (hi - lo) / k
    Xe = np.zeros((k, k, n))
    Xe[..., 0], Xe[..., 1] = np.meshgrid(ce, ce, indexing="ij")
    with torch.no_grad():
        fmap = field.encode()
        G = field(torch.from_numpy(X), fmap).numpy()
        Ge = field(torch.from_numpy(Xe.reshape(-1, n)), fmap).numpy()[:, :2, :2]
    half = 0.5 * np.linalg.slogdet(G)[1]
    ell = ellipse_strips(Ge, Xe[..., :2].reshape(-1, 2), 0.45 * (hi - lo) / k)
    scene = field.scene[0].double().cpu().numpy() if field.scene.dim() == 3 else None
    fig = F.plane_figure(c, c, half, ell, scene, "½ log det G and unit-cost ellipses {δ: δᵀGδ = s²}")
    return ["<h2>The learned metric over the plane</h2>",
            "<p class=\"note\">Colour: ½ log det G (the log of the area element); black: unit-cost ellipses of the "
            "plane block of G (axes ∝ 1/√λ, so small ellipses mark expensive regions); white: the scene's half-density "
            "contour when the field carries a 2-axis scene.</p>", img(fig, "learned metric over the plane")]


def training_sections(data: dict, run_dir: Path) -> list[str]:
    from lorentz.train.config import describe

    from lorentz.train.checkpoint import config_of

    out = []
    history = data.get("history") or []
    fig = F.history_figure(history)
    out.append("<h2>Training</h2>")
    if fig is not None:
        out.append(img(fig, "training curves"))
    if history:
        last = history[-1]
        out.append(table([(k, v) for k, v in last.items() if isinstance(v, (int, float))], ("final metric", "value")))
    cfg = config_of(data)
    out.append("<h2>Configuration</h2>")
    out.append(table([(k, fmt(v)) for k, v in describe(cfg)], ("key", "value")))
    soft = software_versions()
    trained = data.get("software") or {}
    names = list(dict.fromkeys(list(soft) + list(trained)))
    out.append("<h2>Software</h2>")
    out.append(table([(k, soft.get(k, "—"), trained.get(k, "—")) for k in names], ("package", "this report", "training")))
    out.append("<h2>Reproduce</h2>")
    out.append("<pre>" + E(reproduce_command(data["regime"], data["config"], run_dir)) + "\n" +
               E(shlex.join(["python", "-m", "analysis.report", str(run_dir), "--out", str(run_dir / "report.html")])) +
               "</pre>")
    return out


# ---------------------------------------------------------------- single reports

def run_report(ckpt: Path, resolution: int | None = None, slices: int | None = None) -> str:
    from lorentz.train.checkpoint import load_field

    field, cfg, data = load_field(ckpt)
    run_dir = ckpt.parent
    title = f"{data['regime']} — {run_dir.name or run_dir}"
    body = [f"<h1>{E(title)}</h1>",
            f"<p class=\"note\">checkpoint {E(str(ckpt))}, epoch {E(fmt(data.get('epoch')))} of "
            f"{E(fmt(cfg.train.epochs))}, signature {E(str(field.sig))}</p>"]
    if field.sig.is_lorentzian:
        result, sf = analyse_source(str(ckpt), resolution, slices)
        body += verdict_section(result) + field_sections(result, sf)
        body.append(json_section(result))
    else:
        body += riemannian_sections(field, cfg)
    body += training_sections(data, run_dir)
    return page(title, body)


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
    return page(title, body)


# ---------------------------------------------------------------- several runs

def discover_runs(directory: Path) -> list[Path]:
    return sorted(p for p in directory.glob("*/ckpt.pt") if p.is_file())


def run_row(ckpt: Path, validator: dict | None) -> dict:
    from lorentz.train.checkpoint import read_checkpoint

    data = read_checkpoint(ckpt)
    last = next((h for h in reversed(data["history"]) if "separation" in h), data["history"][-1] if data["history"] else {})
    clamp = data["config"].get("field", {}).get("clamp", {})
    return {"tag": ckpt.parent.name, "regime": data["regime"], "epoch": data["epoch"],
            "epochs": data["config"].get("train", {}).get("epochs"), "seed": data["config"].get("train", {}).get("seed"),
            "clamp": clamp, "final": last, "validator": validator,
            "report": (ckpt.parent / "report.html").exists()}


def paper_row(row: dict):
    from lorentz.spacetime.paper import PAPER_DECAY, PAPER_LC

    c = row["clamp"]
    if row["regime"] == "btz3d" and c.get("L_c") == 6.0 and c.get("L_f") == 0.5:
        return "decay", PAPER_DECAY.get((c.get("w"), c.get("r_tr")))
    if row["regime"] == "schwarzschild4d" and c.get("w") == 0.01 and c.get("r_tr") == 0.2 and c.get("L_f") == 0.5:
        return "lc", PAPER_LC.get(c.get("L_c"))
    return None, None


def _ours(row: dict) -> tuple:
    v, f = row["validator"] or {}, row["final"]
    g0 = v.get("g_tt_center", f.get("g_tt_center"))
    hs = v.get("horizons")
    rh = (hs[-1] if hs else None) if v else (f.get("horizon_r") if f.get("horizon_r") == f.get("horizon_r") else None)
    sep = f.get("separation")
    return g0, sep, rh, v.get("verdict", "(training probe)"), v.get("genuine_horizon")


def multi_report(directory: Path, analyse: bool = True, resolution: int | None = None,
                 slices: int | None = None) -> str:
    scan_path = directory / "scan.json"
    validators: dict[str, dict | None] = {}
    kind = None
    if scan_path.exists():
        try:
            scan = json.loads(scan_path.read_text())
            kind = scan.get("kind")
            validators = {r["tag"]: r.get("validator") for r in scan.get("rows", [])}
        except (json.JSONDecodeError, AttributeError, KeyError, TypeError):
            raise ValueError(f"{scan_path} is not a readable scan.json") from None
    ckpts = discover_runs(directory)
    if not ckpts:
        raise ValueError(f"{directory} holds no runs (no */ckpt.pt)")
    rows = []
    for ck in ckpts:
        v = validators.get(ck.parent.name)
        if v is None and analyse:
            try:
                v = analyse_source(str(ck), resolution, slices)[0]
            except ValueError as e:  # a Riemannian run, or a damaged checkpoint: say so in its row
                v = {"verdict": f"not analysed: {str(e).splitlines()[0]}"}
        rows.append(run_row(ck, v))
    title = f"runs in {directory.name or directory}" + (f" — {kind} scan" if kind else "")
    body = [f"<h1>{E(title)}</h1>", f"<p class=\"note\">{len(rows)} runs under {E(str(directory))}</p>"]
    decay = [r for r in rows if paper_row(r)[0] == "decay"]
    lc = [r for r in rows if paper_row(r)[0] == "lc"]
    other = [r for r in rows if paper_row(r)[0] is None]
    link = lambda r: Link(f"{r['tag']}/report.html", "report") if r["report"] else "—"  # noqa: E731
    if decay:
        body.append("<h2>Decay scan (paper Table 2: btz3d, L_c = 6, L_f = 0.5)</h2>")
        trs = []
        for r in sorted(decay, key=lambda r: (-r["clamp"]["w"], -r["clamp"]["r_tr"], r["seed"] or 0)):
            p = paper_row(r)[1] or (None,) * 4
            g0, sep, rh, verdict, gen = _ours(r)
            trs.append((r["clamp"]["w"], r["clamp"]["r_tr"], r["seed"], p[0], p[1], p[2], "✓" if p[3] else "",
                        g0, sep, rh, verdict, gen, f"{r['epoch']}/{r['epochs']}", link(r)))
        body.append(table(trs, ("w", "r_tr", "seed", "paper G_tt(0)", "paper sep", "paper r_h", "paper BH",
                                "G_tt(0)", "sep (fresh)", "r_h", "verdict", "genuine", "epochs", "report")))
    if lc:
        body.append("<h2>L_c scan (paper Table 3: schwarzschild4d, r_tr = 0.20, w = 0.01)</h2>")
        trs = []
        for r in sorted(lc, key=lambda r: (r["clamp"]["L_c"], r["seed"] or 0)):
            p = paper_row(r)[1] or (None,) * 3
            g0, sep, rh, verdict, gen = _ours(r)
            trs.append((r["clamp"]["L_c"], r["seed"], p[0], p[1], p[2], g0, rh, sep, verdict, gen,
                        f"{r['epoch']}/{r['epochs']}", link(r)))
        body.append(table(trs, ("L_c", "seed", "paper G_tt(0)", "paper r_h", "paper sep", "G_tt(0)", "r_h",
                                "sep (fresh)", "verdict", "genuine", "epochs", "report")))
    if other:
        body.append("<h2>Other runs</h2>")
        trs = []
        for r in other:
            g0, sep, rh, verdict, gen = _ours(r)
            trs.append((r["tag"], r["regime"], f"{r['epoch']}/{r['epochs']}", r["final"].get("loss"), sep, g0, rh,
                        verdict, link(r)))
        body.append(table(trs, ("run", "regime", "epochs", "loss", "sep", "G_tt(0)", "r_h", "verdict", "report")))
    body.append("<p class=\"note\">Our G_tt(0), r_h and verdict come from the validator (analysis.horizon) when it "
                "ran, otherwise from the training probe; separation is mean outgoing / ingoing cost on fresh paths "
                "at the last epoch. The paper's values are from its Tables 2 and 3.</p>")
    body.append("<h2>Software</h2>" + table(list(software_versions().items()), ("package", "version")))
    body.append("<h2>Reproduce</h2><pre>" + E(f"python -m analysis.report {directory} --out report.html") + "</pre>")
    return page(title, body)


# ---------------------------------------------------------------- command line

def write_html(text: str, out: Path) -> Path:
    return write_text_atomic(out, text)


def build(source: str, resolution: int | None = None, slices: int | None = None, analyse: bool = True) -> str:
    p = Path(source)
    if p.is_dir():
        if (p / "ckpt.pt").is_file():
            return run_report(p / "ckpt.pt", resolution, slices)
        return multi_report(p, analyse, resolution, slices)
    if p.suffix == ".pt" or (p.exists() and p.suffix != ".npz"):
        return run_report(p, resolution, slices)
    result, sf = analyse_source(source, resolution, slices)
    return field_report(source, result, sf, command=f"python -m analysis.report {source} --out report.html")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m analysis.report", description=__doc__.split("\n\n")[0])
    p.add_argument("source", help="ckpt.pt, a run directory, a directory of runs / a scan, a .npz field or a reference")
    p.add_argument("--out", required=True, help="the HTML file to write")
    p.add_argument("--resolution", type=int, default=None, help="grid nodes per spatial axis for the analysis")
    p.add_argument("--slices", type=int, default=None, help="time slices for the analysis")
    p.add_argument("--no-analyse", action="store_true", help="multi-run report: use scan.json / probes only")
    return p


def main(argv=None) -> int:
    from lorentz.cli import guarded

    @guarded
    def run(argv=None) -> int:
        args = build_parser().parse_args(argv)
        out = write_html(build(args.source, args.resolution, args.slices, not args.no_analyse), Path(args.out))
        print(f"report {out}")
        return 0

    return run(argv)


if __name__ == "__main__":
    raise SystemExit(main())
