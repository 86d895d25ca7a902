import json, sys, time
import numpy as np, torch
sys.path.insert(0, '/work/main')
torch.set_num_threads(1)
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.scene import scene_from_dict
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D
from robotics.manipulator6d.collision import ArmCollision
ROW = "via_refine=4 via_legs=3 refine_batched=true table_nodes=63 segments=64 iterations=5 refine_levels=1 refine_precondition=true select_points=256".split()
D = "/work/main/runs/m6d_refine/hinge_tight_pullback_graze_clamp4_k4_legs3_batched_table63_seg64_it5_pc_sel256_compiled"
cases = [(3, "L5", 24), (3, "L3", 1), (0, "L3", 1), (0, "L1", 1)]
variants = [[], ["via=2048"], ["via_legs=4"], ["via_refine=8"], ["via=2048", "via_refine=8"], ["via_seed=1"], ["via_seed=2"]]
for seed, level, index in cases:
    field = load_manipulator_field(f'/work/main/runs/m6d_hinge_tight24_pullback_graze_clamp4/sweep/s{seed}/ckpt.pt')[0].eval()
    rows = json.load(open(f"{D}/s{seed}/suite/suite.json"))["rows"]
    r = [x for x in rows if x["level"] == level and x["index"] == index][0]
    scene = scene_from_dict(r["scene"]); checker = ArmCollision(scene)
    base = apply_overrides(PlanConfig(), ROW)
    m = Evaluator6D(field, SuiteOptions6D(plan=base)).metric_of(scene)[0]
    out = []
    for v in variants:
        cfg = apply_overrides(PlanConfig(), ROW + v)
        with torch.no_grad():
            p = plan_joint_path(m, np.asarray(r["start"]), np.asarray(r["goal"]), cfg)
        ok = checker.dense_free(torch.from_numpy(p.points))
        out.append(f"{' '.join(v) or 'row'}: {'pass' if ok else 'FAIL'} {p.cost:.2f} {1e3*p.seconds['total']:.0f}ms")
    print(f"s{seed} {level}#{index}: " + "; ".join(out), flush=True)
