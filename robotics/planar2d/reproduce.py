"""Wiring for the planar suite: run it with a trained field, write DIR/suite.json (every row,
the aggregated table, options, timings), DIR/table.md / table.txt, DIR/suite.md (table and
figures), DIR/report.html (one offline page), DIR/scenes/L?_i.json (each case's scene, for plan2d) and the four Fig. 2 panels
DIR/fig2_[a-d].png (+ the strip DIR/fig2.png)."""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from lorentz.train.checkpoint import load_field

from robotics.planar2d.figures import write_panels
from robotics.planar2d.suite import PAPER, STATS, Evaluator2D, SuiteOptions, hard_cases
from robotics.common.suites import aggregate, run_suite, write_suite_files


def load_planar_field(ckpt: str | Path):
    field, cfg, data = load_field(ckpt)
    if data["regime"] != "planar2d":
        raise ValueError(f"{ckpt} holds a {data['regime']} run; this command needs a planar2d checkpoint")
    return field, cfg, data


def _progress(quiet: bool):
    if quiet:
        return None

    def show(done, total, row):
        mark = "pass" if row["pass"] else "FAIL"
        print(f"\r[{done}/{total}] {row['level']}#{row['index']} {mark} sep {row['separation']:.3g}   ",
              end="" if done < total else "\n", file=sys.stderr, flush=True)

    return show


def suite_report(ckpt: str | Path, out: str | Path, opts: SuiteOptions = SuiteOptions(), figures: bool = True,
                 quiet: bool = False, extra: dict | None = None, command: str | None = None) -> dict:
    """Run the suite with the field in ``ckpt``; write the outputs into ``out``; return suite.json's dict."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    field, cfg, data = load_planar_field(ckpt)
    levels = opts.levels_used()
    ev = Evaluator2D(field, opts, cfg.pools.clearance)
    opts = ev.opts
    t0 = time.perf_counter()
    rows = run_suite(levels, ev.case, ev, _progress(quiet))
    suite_seconds = time.perf_counter() - t0
    agg = aggregate(rows, levels, STATS)
    result = {
        "format": "robotics-suite2d", "version": 1,
        "checkpoint": str(Path(ckpt)), "epoch": int(data["epoch"]), "train_scene": cfg.scene,
        "options": dataclasses.asdict(opts),
        "levels": [dataclasses.asdict(lv) for lv in levels],
        "table": agg, "paper": PAPER, "rows": rows,
        "seconds": {"suite": suite_seconds, **(extra or {}).get("seconds", {})},
        "figures": [],
    }
    if figures and rows:
        picks = hard_cases(rows)
        items = []
        for level, idx in picks:
            pl = ev.plans[(level, idx)]
            metric, _ = ev.metric_of(pl["scene"])
            row = next(r for r in rows if r["level"] == level and r["index"] == idx)
            kinds = ", ".join(sorted(set(row["kinds"])))
            straight = np.stack([pl["start"], pl["goal"]])
            items.append({"scene": pl["scene"], "metric": metric, "start": pl["start"], "goal": pl["goal"],
                          "paths": {"learned": pl["learned"], "refined": pl["refined"], "oracle": pl["oracle"],
                                    "straight": straight},
                          "title": f"{level}#{idx}: {kinds}\n{'pass' if row['pass'] else 'FAIL'}, "
                                   f"separation {row['separation']:.3g}×"})
        result["figures"] = [p.name for p in write_panels(items, out)]
        result["figure_cases"] = [{"level": lv, "index": i} for lv, i in picks]
    write_suite_files(out, result, STATS, "Planar zero-shot suite",
                      command or f"python -m robotics suite {ckpt} --out {out}")
    return result


def failing_rows(result: dict) -> list[str]:
    return [f"{r['level']}#{r['index']} (seed {r['seed']}): start {r['start']}, goal {r['goal']}"
            for r in result["rows"] if not r["pass"]]
