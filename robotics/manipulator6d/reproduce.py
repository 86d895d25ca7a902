"""Wiring for the 6D suite: run it with a trained field and write DIR/suite.json (every row,
the aggregated table, options, timings), DIR/rows.jsonl (each row as it is finished),
DIR/table.md / table.txt, DIR/suite.md, DIR/report.html (one offline page: the table, the
panels, the failing cases), DIR/scenes/L?_i.json (each case's scene, for plan6d) and the four
Fig. 3 panels DIR/fig3_[a-d].png (+ the strip DIR/fig3.png)."""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

from lorentz.train.checkpoint import load_field

from robotics.common.suites import aggregate, run_suite, table_lines, write_suite_files


def load_manipulator_field(ckpt):
    field, cfg, data = load_field(ckpt)
    if data["regime"] != "manipulator6d":
        raise ValueError(f"{ckpt} holds a {data['regime']} run; this command needs a manipulator6d checkpoint")
    return field, cfg, data


def suite_report(ckpt, out, opts, figures: bool = True, quiet: bool = False, extra: dict | None = None,
                 command: str | None = None) -> dict:
    from robotics.manipulator6d.figures import write_panels
    from robotics.manipulator6d.suite import PAPER, Evaluator6D, figure_cases, suite_stats

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    field, cfg, data = load_manipulator_field(ckpt)
    levels = opts.levels_used()
    ev = Evaluator6D(field, opts)
    stream = (out / "rows.jsonl").open("w", encoding="utf-8")

    def progress(done, total, row):
        stream.write(json.dumps(row, default=float) + "\n")
        stream.flush()
        if not quiet:
            print(f"[{done}/{total}] {row['level']}#{row['index']} {'pass' if row['pass'] else 'FAIL'} "
                  f"(initial path {'pass' if row['pass_astar'] else 'fail'}) sep {row['separation']:.3g} "
                  f"rrt {'ok' if row['rrt_pass'] else 'no'} {row['case_seconds']:.1f}s", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    rows = run_suite(levels, ev.case, ev, progress)
    stream.close()
    suite_s = time.perf_counter() - t0
    stats = suite_stats(opts.compare, opts.plan.search)
    agg = aggregate(rows, levels, stats)
    result = {"format": "robotics-suite6d", "version": 1, "checkpoint": str(ckpt), "epoch": int(data["epoch"]),
              "train_scene": cfg.scene, "options": dataclasses.asdict(opts),
              "levels": [dataclasses.asdict(lv) for lv in levels], "table": agg, "paper": PAPER, "rows": rows,
              "seconds": {"suite": suite_s, **(extra or {})}, "figures": []}
    if figures and rows:
        items = []
        for level, idx in figure_cases(rows):
            pl = ev.plans[(level, idx)]
            row = next(r for r in rows if r["level"] == level and r["index"] == idx)
            if pl["learned"] is None:
                continue
            items.append({"scene": pl["scene"], "path": pl["learned"],
                          "title": f"{level}#{idx}, {row['spheres']} sphere(s): "
                                   f"{'pass' if row['pass'] else 'FAIL'}, sep {row['separation']:.3g}x"})
        result["figures"] = [p.name for p in write_panels(items, out)]
    write_suite_files(out, result, stats, "6D zero-shot suite",
                      command or f"python -m robotics suite6d {ckpt} --out {out}")
    return result


def print_table(result: dict) -> None:
    from robotics.manipulator6d.suite import PAPER, suite_stats

    stats = suite_stats(tuple(result["options"]["compare"]), result["options"]["plan"]["search"])
    print("\n".join(table_lines(result["table"], stats, PAPER)))
    print("seconds: " + ", ".join(f"{k} {v:.1f}" for k, v in result["seconds"].items()))
