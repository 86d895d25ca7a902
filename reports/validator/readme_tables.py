#!/usr/bin/env python3
"""The README's validator tables (3D/4D runs, the 3D decay scan, the 4D L_c scan), from the JSONs.

    python reports/validator/readme_tables.py > /tmp/readme_tables.md

Standalone (standard library and ``tabulate.py`` beside it).  Every number is read from
reports/validator/<group>/<tag>.json; the paper's values are those of lorentz/spacetime/paper.py,
quoted in the README's prose, not here.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from tabulate import counted, f, k0, load, table, tv  # noqa: E402

SHORT_KIND = {"black_hole": "BH"}


def horizons_text(surfaces) -> str:
    return ", ".join(f"{SHORT_KIND.get(s['kind'], s['kind'])} {s['r_median']:.3f}" for s in counted(surfaces)) or "—"


def sep_pair(d) -> str:
    s = d["static"].get("separation") or {}
    return f"{f(s.get('fresh'))}× / {f(s.get('frozen_t0'))}×" if s else "—"


def per_slice_text(d) -> str:
    ps = d["per_slice"]
    texts = [(p["t"], p["verdict"], horizons_text(p["horizon_surfaces"]), p["static_limit"]) for p in ps]
    if len({(v, h, tuple(round(r, 3) for r in sl)) for _, v, h, sl in texts}) == 1:
        _, v, h, sl = texts[0]
        return f"every slice: {v} — {h}; static limit {', '.join(f'{r:.3f}' for r in sl) or '—'}"
    return "; ".join(f"{tv(t)}: {v}" + (f" ({h})" if h != "—" else "") for t, v, h, _ in texts)


def main_table(runs) -> list[str]:
    rows = []
    for t, d in runs:
        sy = d.get("symmetry") or {}
        rows.append([t, d["verdict"], per_slice_text(d), sep_pair(d), f(d["static"]["twist"]), f(sy.get("anisotropy")),
                     f"{f(d['genuine_horizon'])} / {f(d['black_hole_horizon'])}"])
    return table(["run", "verdict", "per slice (counted horizons)", "separation fresh / frozen", "twist", "anisotropy",
                  "genuine / BH every slice"], rows)


def early(d) -> str:
    return " / ".join(p["verdict"] for p in d["per_slice"] if p["t"] < 0)


def decay_table(default, static) -> list[str]:
    st = dict(static)
    rows = []
    for t, d in default:
        w, r = t.split("_")[0][1:], t.split("_")[1][3:]
        s = st.get(t)
        p = s["per_slice"][k0(s)] if s else None
        rows.append([w, r, f"{d['verdict']}: {early(d)}", sep_pair(d), s["verdict"] if s else "—",
                     horizons_text(p["horizon_surfaces"]) if p else "—",
                     (", ".join(f"{x:.3f}" for x in p["static_limit"]) or "—") if p else "—",
                     f(s["static"]["twist"]) if s else "—"])
    return table(["w", "r_tr", "default: verdict, early slices t = −1 / −0.5", "sep fresh / frozen", "static: verdict",
                  "static: horizons (kind r)", "static: G_tt = 0", "static: twist"], rows)


def lc_table(runs) -> list[str]:
    rows = []
    for t, d in runs:
        c = d.get("clamp") or {}
        first = d["per_slice"][0]
        rows.append([t.split("_")[0][2:], d["verdict"], early(d), sep_pair(d), f(first.get("g_tt_center")),
                     f(c.get("ceiling")), ", ".join(tv(d["per_slice"][k]["t"]) for k in c.get("slices_at_ceiling") or [])
                     or "none"])
    return table(["L_c", "verdict", "early slices t = −1 / −0.5", "sep fresh / frozen", "G_tt(0) at t = −1",
                  "clamp ceiling −e^{2L(0)}", "slices at the ceiling"], rows)


def main() -> int:
    data = load()
    out = ["### runs (main)", ""] + main_table(data.get("main", [])) + ["", "### decay", ""]
    out += decay_table(data.get("decay", []), data.get("decay_static", [])) + ["", "### 4d_lc", ""]
    out += lc_table(data.get("4d_lc", []))
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
