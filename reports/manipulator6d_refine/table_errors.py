#!/usr/bin/env python3
"""Where the per-scene table of the pull-back's workspace metric prices a query differently from the field.

    python reports/manipulator6d_refine/table_errors.py CKPT SUITE_JSON LEVEL#INDEX [--nodes 63] [--spacing 0.05]
                                                        [--power 2] [--log-scale]

Plans the query (from a suite.json of ``python -m robotics suite6d``) with the row's planner (G^power, four
batched starts, three-leg candidates) on the field itself and on its table; prints each plan's least clearance and its
cost under both metrics; then the segments of the field's own plan that the table over-prices most, with the
readout points there whose largest eigenvalue of g differs by more than 5%, in or out of the voxel box.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from robotics.common.planning import polyline_cost  # noqa: E402
from robotics.common.suite_report import load_regime_field  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.encoding import scene_metric  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path, powered_metric  # noqa: E402
from robotics.manipulator6d.regime import arm_points  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict, scene_grid  # noqa: E402

ROW = dict(via_refine=4, via_legs=3, refine_batched=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ckpt")
    ap.add_argument("suite", help="a suite.json holding the query")
    ap.add_argument("query", help="LEVEL#INDEX, e.g. L5#26")
    ap.add_argument("--nodes", type=int, default=63)
    ap.add_argument("--spacing", type=float, default=0.05)
    ap.add_argument("--power", type=float, default=2.0, help="plan and price under G^power (default 2)")
    ap.add_argument("--log-scale", action="store_true", help="the table reads g's scale geometrically (table_log_scale)")
    args = ap.parse_args()
    row_cfg = dict(ROW, metric_power=args.power)
    torch.set_num_threads(1)
    field, cfg, _ = load_regime_field(args.ckpt, "manipulator6d")
    level, index = args.query.split("#")
    row = next(r for r in json.load(open(args.suite))["rows"] if r["level"] == level and r["index"] == int(index))
    scene = scene_from_dict(row["scene"])
    checker, grid = ArmCollision(scene), scene_grid(scene, cfg.field)
    exact, fmap = scene_metric(field, grid, PlanConfig(**row_cfg))
    table, _ = scene_metric(field, grid, PlanConfig(**row_cfg, table_nodes=args.nodes, table_spacing=args.spacing,
                                                    table_log_scale=args.log_scale))
    start, goal = np.array(row["start"]), np.array(row["goal"])
    with torch.no_grad():
        plans = {name: plan_joint_path(m, start, goal, PlanConfig(**row_cfg)) for name, m in (("field", exact),
                                                                                            ("table", table))}
        for name, plan in plans.items():
            costs = [polyline_cost(powered_metric(m, args.power), plan.points) for m in (exact, table)]
            print(f"plan on the {name}: least clearance {checker.min_clearance(torch.from_numpy(plan.points)):.4f}, "
                  f"cost under the field {costs[0]:.2f}, on the table {costs[1]:.2f}")
        P = torch.from_numpy(plans["field"].points)
        mid, d = 0.5 * (P[1:] + P[:-1]), P[1:] - P[:-1]

        def segment_costs(metric):
            return torch.einsum("bi,bij,bj->b", d, powered_metric(metric, args.power)(mid), d).sqrt()

        ce, ct = segment_costs(exact), segment_costs(table)
        print(f"the field's plan, {len(d)} segments; the table over-prices most:")
        for i in torch.argsort(ct - ce, descending=True)[:5].tolist():
            pts = arm_points(mid[i:i + 1])[0]
            le = torch.linalg.eigvalsh(field.workspace_metric(pts, fmap))[:, -1]
            lt = torch.linalg.eigvalsh(table.table(pts))[:, -1]
            print(f"  segment {i}: field {float(ce[i]):.3f}, table {float(ct[i]):.3f}, "
                  f"clearance {float(checker.clearance(mid[i])):.3f}")
            for k in range(len(pts)):
                if abs(float(lt[k] - le[k])) > 0.05 * float(le[k]):
                    box = "in the box" if bool((pts[k].abs() <= cfg.field.box[1]).all()) else "outside the box"
                    print(f"    point {k} at {[round(float(v), 3) for v in pts[k]]} ({box}): largest eigenvalue of g "
                          f"{float(le[k]):.2f} on the field, {float(lt[k]):.2f} on the table")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
