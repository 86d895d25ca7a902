"""2D planning: per-query planning time in-process and the 90-scene suite, against baselines in one run.

    python benchmarks/bench_planar2d.py [CKPT] [--scenes 20] [--no-suite] [--json OUT.json]

Without CKPT a planar2d field is trained first (``python -m robotics train planar2d``, T1, the
paper's settings; about 2 minutes), in a temporary directory.

  learned query   raster + encoder + edge costs of the 64² roadmap (16-connected) + shortest path,
                  the median over the first ``--scenes`` L5 suite queries (what ``plan2d`` does
                  in-process, without refinement); its parts are reported separately
  oracle query    exact occupancy table + shortest path on the same queries (the baseline that
                  knows the obstacles)
  suite           ``python -m robotics suite CKPT`` (90 scenes, refinement on, no figures), wall
                  time and pass rates, in one process and with ``--workers 2`` (this machine's two
                  cores; the rows are checked to be the same)
Targets (issue 14): learned query ≤ 100 ms median, suite ≤ 30 s with the pass rate it had.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

QUERY_TARGET_MS, SUITE_TARGET_S = 100.0, 30.0


def train_checkpoint(out: Path) -> Path:
    cmd = [sys.executable, "-m", "robotics", "train", "planar2d", "--out", str(out), "--quiet", "--no-rerun",
           "--no-report"]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    if res.returncode != 0:
        raise SystemExit(f"training failed: {(res.stderr.strip().splitlines() or ['?'])[-1]}")
    return out / "ckpt.pt"


def query_times(ckpt: Path, scenes: int) -> dict:
    from robotics.planar2d.paths import occupancy_costs, plan_baseline, plan_metric
    from robotics.planar2d.raster import scene_tensor
    from robotics.planar2d.reproduce import load_planar_field
    from robotics.planar2d.suite import LEVELS, Evaluator2D, SuiteOptions

    field, cfg, _ = load_planar_field(ckpt)
    ev = Evaluator2D(field, SuiteOptions(), cfg.pools.clearance)
    parts: dict[str, list[float]] = {k: [] for k in ("raster", "encoder", "costs", "search", "learned", "oracle")}
    for i in range(scenes):
        case = ev.case(LEVELS[4], i)
        with torch.no_grad():
            t0 = time.perf_counter()
            grid = scene_tensor(case.scene, cfg.field.grid_shape[0], world=cfg.field.box)
            t1 = time.perf_counter()
            fmap = field.encode(grid)
            t2 = time.perf_counter()
            plan = plan_metric(lambda x: field(x, fmap), ev.rm, case.start, case.goal)
            t3 = time.perf_counter()
        occ = occupancy_costs(case.scene, ev.rm, 0.0)
        plan_baseline(ev.rm, occ, case.start, case.goal)
        t4 = time.perf_counter()
        for k, v in (("raster", t1 - t0), ("encoder", t2 - t1), ("costs", plan.seconds["costs"]),
                     ("search", plan.seconds["search"]), ("learned", t3 - t0), ("oracle", t4 - t3)):
            parts[k].append(1e3 * v)
    return {k: statistics.median(v) for k, v in parts.items()}


def suite(ckpt: Path, workers: int = 1) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "robotics", "suite", str(ckpt), "--out", tmp, "--no-figures", "--quiet",
               "--workers", str(workers)]
        t0 = time.perf_counter()
        res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
        wall = time.perf_counter() - t0
        if res.returncode != 0:
            raise SystemExit(f"suite failed: {(res.stderr.strip().splitlines() or ['?'])[-1]}")
        result = json.loads((Path(tmp) / "suite.json").read_text())
    table = result["table"]
    rows = [{k: v for k, v in r.items() if not k.endswith(("_ms", "_seconds"))} for r in result["rows"]]
    return {"wall_seconds": wall, "suite_seconds": result["seconds"]["suite"], "scenes": len(result["rows"]),
            "workers": workers, "rows": rows,
            "pass_rate": table["All"]["Pass rate (%)"], "pass_refined": table["All"]["Pass after refinement (%)"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ckpt", nargs="?", default=None, help="a planar2d checkpoint (default: train one first)")
    ap.add_argument("--scenes", type=int, default=20, help="L5 queries timed in-process (default 20)")
    ap.add_argument("--no-suite", action="store_true", help="skip the 90-scene suite")
    ap.add_argument("--json", default=None, metavar="OUT", help="also write the figures as JSON")
    args = ap.parse_args()
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        ckpt = Path(args.ckpt) if args.ckpt else train_checkpoint(Path(tmp) / "p2d")
        trained = None if args.ckpt else time.perf_counter() - t0
        q = query_times(ckpt, args.scenes)
        s = s2 = None
        if not args.no_suite:
            s, s2 = suite(ckpt, 1), suite(ckpt, 2)
            if s2.pop("rows") != s.pop("rows"):
                raise SystemExit("the suite's rows differ between one process and two workers")
    print(f"planar2d, median of {args.scenes} L5 queries, one torch thread" +
          (f" (field trained here in {trained:.0f} s)" if trained else ""))
    for k in ("raster", "encoder", "costs", "search"):
        print(f"  {k:<16}{q[k]:8.1f} ms")
    print(f"learned query     {q['learned']:8.1f} ms   {q['learned'] / q['oracle']:.2f}× the oracle's "
          f"{q['oracle']:.1f} ms; target ≤ {QUERY_TARGET_MS:g} ms: {'met' if q['learned'] <= QUERY_TARGET_MS else 'not met'}")
    ok = q["learned"] <= QUERY_TARGET_MS
    if s is not None:
        print(f"suite, 1 process  {s['suite_seconds']:8.1f} s    {s['scenes']} scenes ({s['wall_seconds']:.1f} s with "
              f"start-up), pass {s['pass_rate']:.0f}%, after refinement {s['pass_refined']:.0f}%")
        print(f"suite, 2 workers  {s2['suite_seconds']:8.1f} s    {s['suite_seconds'] / s2['suite_seconds']:.2f}× faster, "
              f"the same rows; target ≤ {SUITE_TARGET_S:g} s: "
              f"{'met' if s2['suite_seconds'] <= SUITE_TARGET_S else 'not met'} (one process: "
              f"{'met' if s['suite_seconds'] <= SUITE_TARGET_S else 'not met'})")
        ok = ok and s2["suite_seconds"] <= SUITE_TARGET_S
    if args.json:
        Path(args.json).write_text(json.dumps({"query_ms": q, "suite": s, "suite_workers": s2, "train_seconds": trained,
                                               "met": ok}, indent=2, allow_nan=False))


if __name__ == "__main__":
    main()
