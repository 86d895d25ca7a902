#!/usr/bin/env python3
"""Where the learned planner's failing paths collide, and what the metric says there.

    python reports/manipulator6d_power/failures.py CKPT SUITE_DIR/rows.jsonl

For every failing query of the suite rows: re-plan it (the suite's planner, via + refinement), find
the deepest colliding configuration of the densified path, the link and the sphere it hits (and where
along the link, t ∈ [0, 1]), and G's largest eigenvalue there against its median and maximum along the
path (every fifth dense configuration).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import json

import numpy as np
import torch
torch.set_num_threads(1)
from robotics.common.suite_report import load_regime_field
from robotics.manipulator6d.collision import ArmCollision, densify, segment_point_distance
from robotics.manipulator6d.plan import plan_joint_path, PlanConfig
from robotics.manipulator6d.scene import scene_from_dict, voxelize
from robotics.manipulator6d.kinematics import PAPER_ARM
ck = sys.argv[1]; rows = [json.loads(l) for l in open(sys.argv[2])]
field, cfg, _ = load_regime_field(ck, "manipulator6d")
q = torch.zeros(6, dtype=torch.float64)
o = PAPER_ARM.origins(q); print("link lengths", (o[1:]-o[:-1]).norm(dim=-1).numpy().round(3))
for r in rows:
    if r["pass"]: continue
    scene = scene_from_dict(r["scene"]); ch = ArmCollision(scene)
    with torch.no_grad():
        fmap = field.encode(voxelize(scene, cfg.field.grid_shape[0], cfg.field.box))
        metric = lambda x: field(x, fmap)
        plan = plan_joint_path(metric, np.array(r["start"]), np.array(r["goal"]), PlanConfig())
    pts = densify(torch.from_numpy(plan.points))
    c = ch.link_sphere_clearance(pts)  # (N, 6, S)
    cm = c.flatten(1).amin(1); i = int(cm.argmin())
    link, sph = divmod(int(c[i].flatten().argmin()), c.shape[-1])
    oo = PAPER_ARM.origins(pts[i]); p0, p1 = oo[link], oo[link+1]
    d = p1 - p0; cc = ch.centers[sph]; t = float(((cc - p0) @ d) / (d @ d)) if float(d@d) > 0 else 0
    with torch.no_grad():
        G = metric(pts[::5].float() if False else pts[::5])
    tr = torch.linalg.eigvalsh(G.double())[:, -1]
    ii = i // 5
    print(r["level"], r["index"], f"depth {-float(cm[i]):.3f} link {link} t {min(max(t,0),1):.2f} sphere r {float(ch.radii[sph]):.2f}",
          f"λmax at hit {float(tr[ii]):.2f}, path median {float(tr.median()):.2f}, max {float(tr.max()):.2f}, colliding frac {float((cm<0).float().mean()):.2f}")
