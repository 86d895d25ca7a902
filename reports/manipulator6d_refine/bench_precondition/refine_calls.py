"""The 6D refinement alone, variants against a converged reference on the same starts: field calls, the final
cost over the converged one, and the time (one process, one thread).

    python reports/manipulator6d_refine/bench_precondition/refine_calls.py SEED QUERIES VARIANT ...

SEED picks the pull-back checkpoint (runs/m6d_hinge_tight24_pullback/sweep/sSEED) and its dev suite
(runs/m6d_refine_dev91/sSEED_pullback_p2_table63/suite.json), the first QUERIES queries; per query the G table row's
four starts (``via_search``) are refined by ``refine_geodesics`` (64 segments, 5 iterations, 3 levels) with each
VARIANT's overrides (comma-separated KEY=VALUE of precondition, levels, iterations, segments; "" for none), and
against 60 iterations on 3 levels as the converged cost.  Printed per variant: the median calls, the median and
largest least final cost over the converged one, the median ms.  The numbers in ``budget.md`` (seed 1, 16
queries): "" "precondition=True,levels=1,iterations=5" …"""
import json, sys, time, statistics
from pathlib import Path
import numpy as np, torch
ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))
torch.set_num_threads(1)
from lorentz.train.config import apply_overrides  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, via_search, TimedMetric, LIMIT  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D  # noqa: E402
from robotics.common.planning import refine_geodesics  # noqa: E402

seed, n = int(sys.argv[1]), int(sys.argv[2])
variants = [[kv.split("=") for kv in v.split(",")] if v else [] for v in sys.argv[3:]]
field = load_manipulator_field(str(ROOT / f"runs/m6d_hinge_tight24_pullback/sweep/s{seed}/ckpt.pt"))[0].eval()
rows = json.loads((ROOT / f"runs/m6d_refine_dev91/s{seed}_pullback_p2_table63/suite.json").read_text())["rows"][:n]
cfg = apply_overrides(PlanConfig(), "via_refine=4 refine_batched=true via_legs=3 metric_power=1 table_nodes=63".split())
ev = Evaluator6D(field, SuiteOptions6D(plan=cfg))
res = {i: [] for i in range(len(variants))}
for row in rows:
    tm = TimedMetric(ev.metric_of(scene_from_dict(row["scene"]))[0])
    with torch.no_grad():
        paths = [c[1] for c in via_search(tm, np.asarray(row["start"]), np.asarray(row["goal"]), cfg)]
    best = min(r.cost for r in refine_geodesics(tm, paths, -LIMIT, LIMIT, segments=64, iterations=60, levels=3))
    for i, v in enumerate(variants):
        kw = dict(segments=64, iterations=5, levels=3)
        kw.update({k: (val == "True") if k == "precondition" else int(val) for k, val in v})
        t0 = time.perf_counter()
        r = refine_geodesics(tm, paths, -LIMIT, LIMIT, **kw)
        res[i].append((r[0].iterations, min(x.cost for x in r) / best, time.perf_counter() - t0))
for i, v in enumerate(sys.argv[3:]):
    calls, rel, dt = zip(*res[i])
    print(f"[{v}] calls {statistics.median(calls)}, cost / converged median {statistics.median(rel):.4f} "
          f"max {max(rel):.4f}, ms {1e3 * statistics.median(dt):.1f}")
