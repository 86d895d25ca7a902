"""Scratch diagnosis (issue 15, 2026-12-25), kept as run; see ../select.md.  python reports/manipulator6d_refine/bench_select/retune.py VARIANT SEED(S) QUERIES ..."""
import json, sys
from pathlib import Path
import numpy as np, torch
ROOT = Path(__file__).resolve().parents[3]; sys.path.insert(0, str(ROOT)); sys.path.insert(0, str(Path(__file__).parent)); torch.set_num_threads(1)
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path, finely_priced
from robotics.common.planning import refine_geodesics
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.scene import scene_from_dict
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D
ROW = ("via_refine=4 via_legs=3 refine_batched=true table_nodes=63 segments=64 iterations=5 refine_levels=1 "
       "refine_precondition=true select_points=1024").split()
variant, seed, names = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
v = f"_{variant}" if variant else ""
field = load_manipulator_field(ROOT / f"runs/m6d_hinge_tight24_pullback{v}/sweep/s{seed}/ckpt.pt")[0].eval()
rows = json.loads((ROOT / f"reports/manipulator6d_refine/hinge_tight_pullback{v}_k4_legs3_batched_table63_seg64_it5_pc/s{seed}/suite/suite.json").read_text())["rows"]
cfg = apply_overrides(PlanConfig(), ROW)
ev = Evaluator6D(field, SuiteOptions6D(plan=cfg))
for name in names:
    row = next(r for r in rows if f"{r['level']}#{r['index']}" == name)
    scene = scene_from_dict(row["scene"]); ch = ArmCollision(scene)
    metric, _ = ev.metric_of(scene)
    with torch.no_grad():
        plan = plan_joint_path(metric, np.asarray(row["start"]), np.asarray(row["goal"]), cfg)
    out = [f"select: {plan.cost:.1f} clr {ch.min_clearance(torch.from_numpy(plan.points)):+.3f}"]
    for seg, it in ((256, 5), (256, 20), (512, 10)):
        r = refine_geodesics(metric, [plan.points], -np.pi, np.pi, segments=seg, iterations=it, levels=1, precondition=True)[0]
        fine = finely_priced(metric, [r.points], 1024)[0]
        out.append(f"re-refined {seg}x{it}: own {r.cost:.1f} fine {fine:.1f} clr {ch.min_clearance(torch.from_numpy(r.points)):+.3f}")
    print(name, "; ".join(out), flush=True)
