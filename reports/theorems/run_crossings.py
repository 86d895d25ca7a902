"""Run the theorem checks on every learned checkpoint, one after another in this one process (one
torch thread), and write reports/theorems/crossings.json and crossings.md.

    python reports/theorems/run_crossings.py [--runs runs] [--out reports/theorems]

Per checkpoint: ``analysis.crossings.analyse_checkpoint`` (the G_tt = 0 crossings on 5 slices, the
cross terms against the bound) and ``analysis.theorems.pairing_check`` (statement 2: the separation of
paired fresh worldlines under G(0, x), and with its cross terms removed, radial only, tangential only).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analysis.crossings import analyse_checkpoint  # noqa: E402
from analysis.sampled import LiveField  # noqa: E402
from analysis.theorems import pairing_check  # noqa: E402
from lorentz.train.files import to_jsonable, write_text_atomic  # noqa: E402

GROUPS = ("main", "decay", "decay_static", "4d_lc")


def fmt(v, spec=".3g"):
    return "—" if v is None else format(v, spec)


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--runs", default=str(ROOT / "runs"))
    p.add_argument("--out", default=str(ROOT / "reports" / "theorems"))
    p.add_argument("--table-only", action="store_true", help="rewrite crossings.md from crossings.json")
    args = p.parse_args()
    if args.table_only:
        rows = json.loads(Path(args.out, "crossings.json").read_text())["checkpoints"]
        write_text_atomic(Path(args.out) / "crossings.md", table(rows))
        return 0
    torch.set_num_threads(1)
    rows = []
    for group in GROUPS:
        for ckpt in sorted(Path(args.runs, group).glob("*/ckpt.pt")):
            t0 = time.time()
            res = analyse_checkpoint(ckpt)
            live = LiveField(ckpt)
            pair = pairing_check(live.field, live.fmap, live.d, live.cfg.paths)
            name = f"{group}/{ckpt.parent.name}"
            rows.append({"name": name, "path": str(ckpt.relative_to(ROOT)), "clamp": res["clamp"],
                         "frozen_axes": res["source"]["frozen_axes"], "summary": res["summary"],
                         "slices": [{"t": s["t"], "centre": s["centre"], "summary": s["summary"],
                                     "extremes": s["crossings"]} for s in res["slices"]],
                         "pairing": pair, "seconds": round(time.time() - t0, 1)})
            m = res["summary"]
            print(f"{name}: {m['count']} crossings, |b| min {fmt(m.get('b_min'))}, ratio min {fmt(m.get('ratio_min'))}, "
                  f"paired sep {pair['frozen']:.3g} → {pair['no_cross']:.15g} without cross terms ({time.time() - t0:.1f} s)",
                  flush=True)
    out = Path(args.out)
    write_text_atomic(out / "crossings.json", json.dumps(to_jsonable({"schema": "lorentz-crossings-report/1",
                                                                      "checkpoints": rows}), indent=1) + "\n")
    write_text_atomic(out / "crossings.md", table(rows))
    return 0


def table(rows: list[dict]) -> str:
    lines = ["# G_tt = 0 crossings of the learned fields, and the static pairing", "",
             "Made by `python reports/theorems/run_crossings.py` (JSON: `crossings.json`). Crossings: 5 slices over",
             "t ∈ [−1, 1], rays from the validator's centre (64 in 3D, 200 in 4D), 400 samples each, roots by",
             "bisection on the live field. b = G_ti at the root; bound = sqrt(|det G|/(|det S| ‖S⁻¹‖₂)) with",
             "|det G| = exp(2 tr H̃); ratio = |b|/bound (≥ 1 by the theorem). r_lim: the radius about the origin",
             "beyond which the clamp L(r) ≤ asinh 1 and no crossing can exist; r₀ max: the largest crossing radius",
             "about the origin. Spread: least max μ − min μ at a crossing (≥ ln(3+2√2) = 1.763).",
             "Paired separation: mean(out)/mean(in) on 256 paired fresh worldlines (one seed: outgoing = ingoing",
             "with its spatial track reversed) under G(0, x); then with G_ti removed (the theorem: exactly 1),",
             "radial part only, tangential part only.", "",
             "| checkpoint | crossings | slices with | \\|b\\| min | \\|b\\| median | ratio min | \\|b\\|/σ_min min | spread min | r₀ max / r_lim "
             "| paired sep | no G_ti: sep − 1 | radial only | tangential only |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        m, pr = r["summary"], r["pairing"]
        with_c = sum(1 for s in r["slices"] if s["summary"]["count"])
        lines.append(f"| {r['name']} | {m['count']} | {with_c}/{len(r['slices'])} | {fmt(m.get('b_min'))} | "
                     f"{fmt(m.get('b_median'))} | {fmt(m.get('ratio_min'), '.6f')} | {fmt(m.get('ratio_sigma_min'))} | "
                     f"{fmt(m.get('mu_spread_min'))} | {fmt(m.get('r_origin_max'))} / {fmt(r['clamp']['r_limit'])} | "
                     f"{pr['frozen']:.3g} | {pr['no_cross'] - 1:+.1e} | {pr['radial_only']:.3g} | {pr['tangential_only']:.3g} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
