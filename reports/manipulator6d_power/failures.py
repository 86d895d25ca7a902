#!/usr/bin/env python3
"""Where the learned planner's failing paths collide, and what the metric says there.

    python reports/manipulator6d_power/failures.py CKPT SUITE_DIR/rows.jsonl

For every failing query of the suite rows: re-plan it (the suite's planner, via + refinement), find
the deepest colliding configuration of the densified path, the link and the sphere it hits (and where
along the link, t ∈ [0, 1]), G's largest eigenvalue there against its median and maximum along the
path (every fifth dense configuration), and all six eigenvalues of G at the deepest point.  ``replanned`` is shared with
``reports/manipulator6d_pricing/repriced.py``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from robotics.common.suite_report import load_regime_field  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision, densify  # noqa: E402
from robotics.manipulator6d.kinematics import PAPER_ARM  # noqa: E402
from robotics.manipulator6d.plan import plan_joint_path  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D  # noqa: E402


def replanned(ckpt: str, rows_path: str, failing_only: bool = True):
    """(row, checker, metric, plan) of every failing row (every row: ``failing_only=False``),
    re-planned with the suite's planner."""
    torch.set_num_threads(1)
    field, _, _ = load_regime_field(ckpt, "manipulator6d")
    evaluator = Evaluator6D(field, SuiteOptions6D())  # the suite's scene encoding and planner settings
    for r in (json.loads(line) for line in open(rows_path) if line.strip()):
        if r["pass"] and failing_only:
            continue
        scene = scene_from_dict(r["scene"])
        metric, _ = evaluator.metric_of(scene)
        with torch.no_grad():
            plan = plan_joint_path(metric, np.array(r["start"]), np.array(r["goal"]), evaluator.opts.plan)
        yield r, ArmCollision(scene), metric, plan


def main(ckpt: str, rows_path: str) -> None:
    o = PAPER_ARM.origins(torch.zeros(6, dtype=torch.float64))
    print("link lengths", (o[1:] - o[:-1]).norm(dim=-1).numpy().round(3))
    for r, ch, metric, plan in replanned(ckpt, rows_path):
        pts = densify(torch.from_numpy(plan.points))
        c = ch.link_sphere_clearance(pts)  # (N, 6, S)
        cm = c.flatten(1).amin(1)
        i = int(cm.argmin())
        link, sph = divmod(int(c[i].flatten().argmin()), c.shape[-1])
        oo = PAPER_ARM.origins(pts[i])
        d = oo[link + 1] - oo[link]
        t = float((ch.centers[sph] - oo[link]) @ d / (d @ d)) if float(d @ d) > 0 else 0.0
        with torch.no_grad():
            top = torch.linalg.eigvalsh(metric(pts[::5]).double())[:, -1]
            at_hit = torch.linalg.eigvalsh(metric(pts[i:i + 1]).double())[0]
        print(r["level"], r["index"], f"depth {-float(cm[i]):.3f} link {link} t {min(max(t, 0), 1):.2f} "
              f"sphere r {float(ch.radii[sph]):.2f}", f"λmax at hit {float(top[i // 5]):.2f}, path median "
              f"{float(top.median()):.2f}, max {float(top.max()):.2f}, colliding frac {float((cm < 0).double().mean()):.2f}",
              "| eigenvalues at the deepest point", " ".join(f"{v:.4g}" for v in at_hit.tolist()))


if __name__ == "__main__":
    main(*sys.argv[1:3])
