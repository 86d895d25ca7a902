"""Every option the G² planner chose among on some suite queries: its cost under G² and its least clearance.

    python reports/manipulator6d_refine/query_options.py CKPT L1#1 [L3#1 …]

The planner of the hinge-tight G² row (four batched starts, three-leg candidates, metric_power = 2) on the 91-query
suite (suite seed 0).  ``plan_joint_path`` keeps the cheapest of its options (each candidate unrefined, and each
refinement that lowered the cost); this script reads that list where the planner takes the minimum of it (the
module's ``min`` wrapped for the one call), then measures each option with the dense collision check.  Question:
where the chosen path collides, does another option clear (so that a different choice among them would pass)?"""
import sys

import torch

torch.set_num_threads(1)
import robotics.manipulator6d.plan as P
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D, LEVELS
from robotics.manipulator6d.collision import ArmCollision

ckpt, which = sys.argv[1], sys.argv[2:]
field, cfg, _ = load_manipulator_field(ckpt)
plan = P.PlanConfig(via_refine=4, via_legs=3, refine_batched=True, metric_power=2)
ev = Evaluator6D(field, SuiteOptions6D(plan=plan))
captured = []
orig_min = min
def spy_min(*args, key=None):
    if key is not None and len(args) == 1 and isinstance(args[0], list) and args[0] and len(args[0][0]) == 6:
        captured.append(list(args[0]))
    return orig_min(*args, key=key) if key else orig_min(*args)
P.min = spy_min
for w in which:
    lv, idx = w.split("#")
    level = [l for l in LEVELS if l.name == lv][0]
    case = ev.case(level, int(idx))
    checker = ArmCollision(case.scene)
    metric, _ = ev.metric_of(case.scene)
    captured.clear()
    with torch.no_grad():
        res = P.plan_joint_path(metric, case.start, case.goal, plan)
    opts = captured[-1]
    print(w, "chosen cost", round(res.cost, 3), "clearance", round(checker.min_clearance(torch.from_numpy(res.points)), 4))
    for c, pts, c0, p0, refined, src in sorted(opts, key=lambda o: o[0]):
        print(f"   {src:8s} refined={refined!s:5s} cost {c:9.3f}  clearance {checker.min_clearance(torch.from_numpy(pts)):+.4f}")
