#!/usr/bin/env python3
"""The learned planner's failing paths priced again, finely.

    python reports/manipulator6d_pricing/repriced.py CKPT SUITE_DIR/rows.jsonl

For every failing query: re-plan it (the suite's planner), then print the initial path's cost as the
search priced it (the midpoint rule on its 16 segments) and at 2,048 points, whether it is free, the
final (refined) path's cost as priced (128 segments) and at 2,048 points, and RRTConnect's cost from the
suite row (the midpoint rule on its simplified path's segments).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import json

import numpy as np
import torch
torch.set_num_threads(1)
from robotics.common.suite_report import load_regime_field
from robotics.common.planning import polyline_cost, resample_polyline
from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.plan import plan_joint_path, PlanConfig
from robotics.manipulator6d.scene import scene_from_dict, voxelize
ck = sys.argv[1]; rows = [json.loads(l) for l in open(sys.argv[2])]
field, cfg, _ = load_regime_field(ck, "manipulator6d")
for r in rows:
    if r["pass"]: continue
    scene = scene_from_dict(r["scene"]); ch = ArmCollision(scene)
    with torch.no_grad():
        fmap = field.encode(voxelize(scene, cfg.field.grid_shape[0], cfg.field.box))
        metric = lambda x: field(x, fmap)
        plan = plan_joint_path(metric, np.array(r["start"]), np.array(r["goal"]), PlanConfig())
        init = torch.from_numpy(plan.astar_points)
        fin = torch.from_numpy(plan.points)
        fine = lambda p, k: polyline_cost(metric, resample_polyline(p, k).numpy())
        print(r["level"], r["index"], f"initial: priced {plan.astar_cost:.1f}, at 2048 pts {fine(init, 2048):.1f}, free {ch.dense_free(init)};",
              f"final: {plan.cost:.1f}, at 2048 pts {fine(fin, 2048):.1f}; rrt_cost(suite) {r['rrt_cost']:.1f}; refined {plan.refined}")
