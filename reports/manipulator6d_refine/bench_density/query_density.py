"""Test-suite queries planned by the G table row (one preconditioned level) with ``readout_density`` 1 and 2, at each
of the pull-back row's five seeds: the dense check and the least clearance (a diagnosis of named failures, not a row).

    python reports/manipulator6d_refine/bench_density/query_density.py L5#26,L1#1,L3#1,L3#0

Reads the checkpoints of ``runs/m6d_hinge_tight24_pullback/sweep`` and the queries of the G row's suites in
``reports/manipulator6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_pc``.
"""
import json
import sys
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))
torch.set_num_threads(1)

from lorentz.train.config import apply_overrides  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D  # noqa: E402

ROW = ("via_refine=4 via_legs=3 refine_batched=true table_nodes=63 segments=64 iterations=5 refine_levels=1 "
       "refine_precondition=true").split()
SUITES = ROOT / "reports/manipulator6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_pc"


def main() -> int:
    names = sys.argv[1].split(",")
    for seed in range(5):
        field = load_manipulator_field(ROOT / f"runs/m6d_hinge_tight24_pullback/sweep/s{seed}/ckpt.pt")[0].eval()
        rows = json.loads((SUITES / f"s{seed}/suite/suite.json").read_text())["rows"]
        for name in names:
            row = next(r for r in rows if f"{r['level']}#{r['index']}" == name)
            scene = scene_from_dict(row["scene"])
            checker = ArmCollision(scene)
            out = []
            for m in (1, 2):
                cfg = apply_overrides(PlanConfig(), ROW + [f"readout_density={m}"])
                metric, _ = Evaluator6D(field, SuiteOptions6D(plan=cfg)).metric_of(scene)
                with torch.no_grad():
                    plan = plan_joint_path(metric, np.asarray(row["start"]), np.asarray(row["goal"]), cfg)
                path = torch.from_numpy(plan.points)
                out.append(f"density {m}: {'pass' if checker.dense_free(path) else 'FAIL'} "
                           f"clearance {checker.min_clearance(path):+.3f}")
            print(f"s{seed} {name} (suite: {'pass' if row['pass'] else 'FAIL'}): " + "; ".join(out), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
