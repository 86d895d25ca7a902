#!/usr/bin/env python3
"""Tables of the validator's JSON results (schema lorentz-horizon/2) as markdown.

Reads reports/validator/<group>/<tag>.json (group: main, decay, decay_static, 4d_lc), and if present
reports/validator/errors.log, logs/run_all.log (the validator version, first line) and
diag_null_centre.json (``diag_null_centre.py``: finders and static limit about the grid origin);
prints markdown to stdout.  Standalone: Python standard library only (json for the inputs).

    python reports/validator/tabulate.py > reports/validator/tables.md

Conventions (analysis/verdicts.py, analysis/horizons.py, analysis/validate.py of the version that
wrote the JSONs):
* a surface *counts* when kind != "marginal", resolved and converged (analysis.verdicts.counted from
  commit f2adbc4 on; before it converged was not required), and a null surface when G_tt ≥ 0 on it
  within its accuracy (``g_tt_consistent``, from commit 58f0bac on);
* field-level ``horizon_surfaces`` belong to the median-over-time field (null surfaces are searched
  only when the field is stationary and are merged into every slice); per-slice ones to each slice;
* static limit: the per-slice reading uses the live G_tt of the checkpoint; the field-level one is
  read from the median field on the grid with cubic splines, which ring on steep learned G_tt (many
  spurious G_tt = 0 surfaces), so the tables show the per-slice reading first;
* radii are in box units (box [-1, 1]) about the slice's centre; h is the grid spacing.
"""

from __future__ import annotations

import json
import math
import re
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
GROUPS = ("main", "decay", "decay_static", "4d_lc")
MAIN_ORDER = ["btz3d_s0", "btz3d_s1", "btz3d_s2", "btz3d_static_s0", "btz3d_static_s1", "btz3d_static_s2",
              "sch4d_s0", "sch4d_static_s0"]
SHORT = {"trapped_surface": "trap", "null_surface": "null"}
COINCIDE = 1.0  # a static-limit surface and a horizon coincide within this many grid spacings


# ---------------------------------------------------------------- helpers

def counted(surfaces):
    return [s for s in surfaces or [] if s.get("kind") not in (None, "marginal") and s.get("resolved", True)
            and s.get("converged", True) and s.get("g_tt_consistent", True)]


def f(x, nd=3):
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            return str(x)
        ax = abs(x)
        if ax != 0 and (ax >= 1e4 or ax < 1e-3):
            return f"{x:.{max(nd - 1, 1)}e}"
        return f"{x:.{nd}g}" if ax >= 1 else f"{x:.{nd}f}"
    return str(x)


def tv(t):
    return f"{t:g}"


def method(m):
    return "+".join(SHORT.get(p, p) for p in m.split("+"))


def surf(s, extra=False):
    out = f"{s['kind']}@{s['r_median']:.3f} ({method(s['method'])}"
    if s.get("orientation"):
        out += f", {s['orientation']}"
    if extra:
        out += f", res {f(s.get('residual_max'), 2)}"
        if "null_surface" in s["method"] and s.get("g_tt_min") is not None:
            out += f", G_tt {f(s['g_tt_min'], 2)}…{f(s['g_tt_max'], 2)}"
            if s.get("g_tt_consistent") is False:
                out += f", G_tt < 0 by {f(s.get('g_tt_deficit'), 2)} h"
        if s.get("resolution") is not None and s["resolution"] > 0.5:
            out += f", resolution {f(s['resolution'], 2)}"
        if not s.get("converged", True):
            out += ", not converged"
        if not s.get("resolved", True):
            out += ", unresolved"
    return out + ")"


def surfaces_text(surfaces, extra=True):
    return "; ".join(surf(s, extra) + ("" if counted([s]) else " [not counted]") for s in surfaces) or "none"


def natural(tag):
    return [float(x) if re.fullmatch(r"[0-9.]+", x) else x for x in re.findall(r"[0-9.]+|[^0-9.]+", tag)]


def order(group, tags):
    if group == "main":
        return [t for t in MAIN_ORDER if t in tags] + sorted(set(tags) - set(MAIN_ORDER))
    if group in ("decay", "decay_static"):  # the run order: W 0.08 → 0.01, r_tr 0.35 → 0.1
        def key(t):
            m = re.match(r"w([0-9.]+)_rtr([0-9.]+)_s(\d+)", t)
            return (-float(m[1]), -float(m[2]), int(m[3])) if m else (0, 0, 0)
        return sorted(tags, key=key)
    return sorted(tags, key=natural)


def load():
    data = {}
    for g in GROUPS:
        d = HERE / g
        if not d.is_dir():
            continue
        res = {p.stem: json.loads(p.read_text()) for p in d.glob("*.json")}
        data[g] = [(t, res[t]) for t in order(g, list(res))]
    return data


def load_diag():
    p = HERE / "diag_null_centre.json"
    if not p.exists():
        return {}
    out = {}
    for r in json.loads(p.read_text())["records"]:
        out.setdefault(r["run"], {})[r["centre_kind"]] = r
    return out


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |" for r in rows]
    return out


def grouped(pairs):
    """[(t, text)] → 't=-1,-0.5:a t=0,0.5,1:b' (equal consecutive texts grouped; 'all N: a' when one)."""
    if len({v for _, v in pairs}) == 1:
        return f"all {len(pairs)}: {pairs[0][1]}"
    groups = []
    for t, v in pairs:
        if groups and groups[-1][1] == v:
            groups[-1][0].append(t)
        else:
            groups.append(([t], v))
    return " ".join("t=" + ",".join(tv(t) for t in ts) + f":{v}" for ts, v in groups)


def per_slice_compact(d):
    return grouped([(p["t"], p["verdict"]) for p in d["per_slice"]])


def sl_radii(radii):
    return ", ".join(f"{r:.3f}" for r in radii) if radii else "–"


def sl_slices(d):
    """The per-slice static limit (live G_tt), grouped over slices."""
    return grouped([(p["t"], sl_radii(p["static_limit"])) for p in d["per_slice"]])


def signs_slices(d):
    return grouped([(p["t"], "".join("+" if s > 0 else "−" for s in p["g_tt_signs"]) or "0") for p in d["per_slice"]])


def outer_null(surfaces):
    nulls = [s for s in counted(surfaces) if "null_surface" in s["method"]]
    return max(nulls, key=lambda s: s["r_median"]) if nulls else None


def outer_counted(surfaces):
    c = counted(surfaces)
    return max(c, key=lambda s: s["r_median"]) if c else None


def slice_horizons(d):
    """Counted surfaces per slice, compact (slices with none left out; identical sets collapsed)."""
    parts = [(p["t"], ", ".join(surf(s) for s in counted(p["horizon_surfaces"]))) for p in d["per_slice"]]
    if len({x for _, x in parts}) == 1:
        return f"all: {parts[0][1] or '–'}"
    return "; ".join(f"t={tv(t)}: {x}" for t, x in parts if x) or "–"


def sep(d):
    s = d["static"].get("separation")
    if not s:
        return "–"
    return f"{f(s['fresh'])} / {f(s['frozen_t0'])} / {f(s['t_reversed'])}"


def k0(d):
    return min(range(len(d["per_slice"])), key=lambda k: abs(d["per_slice"][k]["t"]))


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def coincidence(static_limit, horizons, h):
    """Each G_tt = 0 radius against the nearest counted horizon."""
    rows = []
    for r in static_limit:
        near = min(horizons, key=lambda s: abs(s["r_median"] - r)) if horizons else None
        if near is None:
            rows.append(f"{r:.3f}: no counted horizon")
            continue
        dd = abs(near["r_median"] - r) / h
        rows.append(f"{r:.3f}: {'≈' if dd <= COINCIDE else 'nearest'} {near['kind']}@{near['r_median']:.3f} "
                    f"({method(near['method'])}{', ' + near['orientation'] if near.get('orientation') else ''}; {dd:.1f} h)")
    return "; ".join(rows) or "–"


# ---------------------------------------------------------------- sections

def overview(data):
    L = ["## Overview (one row per checkpoint)", "",
         "horizons: counted surfaces of the median field, kind@r_median (trap = trapped-surface finder, null = "
         "null-surface finder; where the median field has none, the slices' counted surfaces); outer null: "
         "g_tt_min / g_tt_max / residual_max of the outermost counted null surface; static limit: per slice, live "
         "G_tt; stat / static: is_stationary / is_static; BH: black_hole_horizon; genuine: genuine_horizon; "
         "sep: fresh / frozen_t0 / t_reversed; aniso: symmetry.anisotropy.", ""]
    rows = []
    for g, runs in data.items():
        for t, d in runs:
            st, sy = d["static"], d.get("symmetry") or {}
            on = outer_null(d["horizon_surfaces"])
            hz = ", ".join(f"{s['kind']}@{s['r_median']:.3f} ({method(s['method'])})" for s in counted(d["horizon_surfaces"]))
            if not hz and any(counted(p["horizon_surfaces"]) for p in d["per_slice"]):
                hz = "– (slices: " + slice_horizons(d) + ")"
            rows.append([f"{g}/{t}", d["verdict"], per_slice_compact(d), hz or "–",
                         f"{f(on['g_tt_min'], 2)} / {f(on['g_tt_max'], 2)} / {f(on['residual_max'], 2)}" if on else "–",
                         sl_slices(d), f(st["is_stationary"]), f(st["twist"]), f(st["is_static"]),
                         f(d["black_hole_horizon"]), f(d["genuine_horizon"]), sep(d), f(sy.get("anisotropy"))])
    L += table(["run", "verdict", "per-slice verdicts", "horizons", "outer null", "static limit", "stat", "twist",
                "static", "BH", "genuine", "sep", "aniso"], rows)
    return L + [""]


def group_sections(g, runs, diag):
    h = runs[0][1]["grid"]["spacing"]
    L = [f"## {g} (h = {h:g})", "", "### Verdicts", ""]
    L += table(["run", "verdict", "verdict_over_time", "per-slice verdicts", "black_hole_horizon", "genuine_horizon",
                "genuine_reason"],
               [[t, d["verdict"], d["verdict_over_time"], per_slice_compact(d), f(d["black_hole_horizon"]),
                 f(d["genuine_horizon"]), d["genuine_reason"]] for t, d in runs])
    L += ["", "### Horizons and static limit", ""]
    rows = []
    for t, d in runs:
        on = outer_null(d["horizon_surfaces"])
        rows.append([t, ", ".join(surf(s) for s in counted(d["horizon_surfaces"])) or "–",
                     f"{f(on['g_tt_min'])} / {f(on['g_tt_max'])} / {f(on['residual_max'])}" if on else "–",
                     slice_horizons(d), sl_slices(d), signs_slices(d),
                     f"{sl_radii(d['static_limit'])} ({len(d['static_limit'])})"])
    L += table(["run", "horizons (median field, counted)", "outer null: g_tt_min / g_tt_max / residual_max",
                "counted horizons per slice", "static limit per slice (live G_tt)", "G_tt signs per slice",
                "static limit of the median field (grid splines; count)"], rows)
    L += ["", "### Stationarity, staticity, separation, symmetry", ""]
    rows = []
    for t, d in runs:
        st, sy = d["static"], d.get("symmetry") or {}
        rows.append([t, f(st["is_stationary"]), f(st.get("max_local_change")), f(st["twist"]), f(st.get("rotating")),
                     f(st["is_static"]), sep(d), f(st.get("separation_from_time")), f(sy.get("anisotropy")),
                     f(d["signature"]["violations"])])
    L += table(["run", "is_stationary", "max_local_change", "twist (tol 0.02)", "rotating", "is_static",
                "separation fresh / frozen_t0 / t_reversed", "separation_from_time", "anisotropy",
                "signature violations"], rows)
    td = [(t, d) for t, d in runs if d["static"]["is_stationary"] is False]
    if td:
        L += ["", "### Early slices of the time-dependent runs (t = -1, -0.5): every surface found", "",
              "kind@r_median (finder, orientation, largest scaled residual, G_tt range on null surfaces, resolution "
              "where > 0.5); `[not counted]`: marginal, unresolved or not converged.  Static limit and G_tt signs: "
              "live G_tt about the slice's centre.", ""]
        rows = []
        for t, d in td:
            for p in d["per_slice"]:
                if p["t"] < 0:
                    rows.append([t, tv(p["t"]), p["verdict"], str(p["g_tt_signs"]), sl_radii(p["static_limit"]),
                                 surfaces_text(p["horizon_surfaces"]), f(p.get("g_tt_center")),
                                 f"({', '.join(f'{c:.3f}' for c in p['centre'])}) {p.get('centre_method', '')}"])
        L += table(["run", "t", "slice verdict", "G_tt signs", "static limit", "horizon surfaces",
                    "G_tt at the origin bin", "slice centre"], rows)
    stat = [(t, d) for t, d in runs if d["static"]["is_stationary"]]
    if stat:
        L += ["", "### Stationary runs: the G_tt = 0 surfaces against the horizons", "",
              f"Validator: the slice nearest t = 0 (all slices are equal), its static limit (live G_tt, about the slice "
              f"centre) against its counted surfaces (null surfaces of the median field merged in); '≈': median radii "
              f"within {COINCIDE:g} h.  About the origin: `diag_null_centre.py` (same finders and static limit, "
              f"started at the grid origin instead of the validator's centre).  Null-surface orientation: future = "
              f"black-hole-like, past = white-hole-like.", ""]
        rows = []
        for t, d in stat:
            p = d["per_slice"][k0(d)]
            hz = counted(p["horizon_surfaces"])
            off = dist(p["centre"], [0.0] * len(p["centre"]))
            row = [t, d["verdict"], str(p["g_tt_signs"]), sl_radii(p["static_limit"]),
                   f"{off:.3f} ({off / h:.1f} h; {p.get('centre_method', '')})",
                   coincidence(p["static_limit"], hz, h), surfaces_text(p["horizon_surfaces"])]
            o = diag.get(f"{g}/{t}", {}).get("grid origin")
            if o:
                hz_o = counted(o["null"] + o["trapped"])
                row += [f"{str(o['g_tt_signs'])} {sl_radii(o['static_limit'])}", coincidence(o["static_limit"], hz_o, h),
                        surfaces_text(o["null"] + o["trapped"])]
            else:
                row += ["–", "–", "–"]
            rows.append(row)
        L += table(["run", "verdict", "G_tt signs", "static limit", "slice centre: distance from origin",
                    "static limit vs counted horizons", "all surfaces of the slice",
                    "about the origin: G_tt signs, static limit", "about the origin: static limit vs counted horizons",
                    "about the origin: all surfaces"], rows)
    return L + [""]


def stats(xs):
    if not xs:
        return "–"
    m = statistics.fmean(xs)
    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
    return f"{m:.3f} ± {sd:.3f} (n={len(xs)}, {min(xs):.3f}–{max(xs):.3f})"


def counts(items):
    c = {}
    for x in items:
        c[x] = c.get(x, 0) + 1
    return ", ".join(f"{k} ×{v}" for k, v in sorted(c.items()))


def summary(data, diag):
    main = dict(data.get("main", []))
    L = ["## Cross-seed summary (3D, seeds 0/1/2)", "",
         "Mean ± sample standard deviation (n, min–max).  Outer horizon: the outermost counted surface of the median "
         "field (validator) / of the slice nearest t = 0 about the grid origin (`diag_null_centre.py`).  Static limit: "
         "live G_tt on the slice nearest t = 0, about the validator's slice centre.", ""]
    rows = []
    for name, tags in (("btz3d (default: G may depend on t)", [f"btz3d_s{s}" for s in range(3)]),
                       ("btz3d_static (frozen_axes=0)", [f"btz3d_static_s{s}" for s in range(3)])):
        runs = [(t, main[t]) for t in tags if t in main]
        if not runs:
            continue
        outer = [outer_counted(d["horizon_surfaces"]) for _, d in runs]
        outer_r = [s["r_median"] for s in outer if s]
        kinds = [f"{s['kind']} ({method(s['method'])})" if s else "none" for s in outer]
        slice_out = [s for _, d in runs for p in d["per_slice"] for s in [outer_counted(p["horizon_surfaces"])] if s]
        sls = [d["per_slice"][k0(d)]["static_limit"] for _, d in runs]
        origin = [diag.get(f"main/{t}", {}).get("grid origin") for t, _ in runs]
        o_out = [outer_counted(o["null"] + o["trapped"]) if o else None for o in origin]
        rows.append([name, len(runs), counts(d["verdict"] for _, d in runs),
                     counts(p["verdict"] for _, d in runs for p in d["per_slice"]),
                     ", ".join(kinds), stats(outer_r),
                     f"{len(slice_out)}/{sum(len(d['per_slice']) for _, d in runs)} ({counts(s['kind'] for s in slice_out)})",
                     stats([x[0] for x in sls if len(x) >= 2]), stats([x[-1] for x in sls if x]),
                     (", ".join(f"{s['kind']}@{s['r_median']:.3f}" if s else "none" for s in o_out) + "; "
                      + stats([s["r_median"] for s in o_out if s])) if any(origin) else "–",
                     stats([d["static"]["twist"] for _, d in runs]),
                     stats([d["symmetry"]["anisotropy"] for _, d in runs if d.get("symmetry")])])
    L += table(["runs", "n", "field verdicts", "slice verdicts (all slices)", "outermost counted horizon (median field)",
                "its r_median", "slices with a counted horizon (kinds)", "inner static limit", "outer static limit",
                "about the origin: outermost counted horizon", "twist", "anisotropy"], rows)
    return L + [""]


def main():
    data = load()
    diag = load_diag()
    L = ["# Validator results (schema lorentz-horizon/2)", "",
         "Generated by `reports/validator/tabulate.py` from `reports/validator/<group>/<tag>.json` "
         "(`python -m analysis.horizon CKPT --json OUT`, default options: 5 slices t = -1 … 1, 65² (3D) / 33³ (4D) "
         "nodes, live geometry).  Radii in box units (box [-1, 1]) about the slice's centre; h = grid spacing.  "
         "*Counted* surfaces: kind ≠ marginal, resolved and converged (as `analysis.verdicts.counted`).  Field-level "
         "horizons: median-over-time field (null surfaces only searched when the field is stationary).  Static "
         "limit: per slice from the live G_tt (the median field's reading from grid splines is listed apart: it "
         "rings on steep learned G_tt).", ""]
    log = HERE / "logs" / "run_all.log"
    if log.exists():
        L += ["Validator version: " + log.read_text().splitlines()[0].strip().removeprefix("validator: "), ""]
    err = HERE / "errors.log"
    if err.exists() and err.read_text().strip():
        L += ["## Validator errors", "", "```", err.read_text().strip(), "```", ""]
    else:
        L += ["Validator errors: none (every run exited 0).", ""]
    L += overview(data)
    L += summary(data, diag)
    for g, runs in data.items():
        if runs:
            L += group_sections(g, runs, diag)
    print("\n".join(L))


if __name__ == "__main__":
    sys.exit(main())
