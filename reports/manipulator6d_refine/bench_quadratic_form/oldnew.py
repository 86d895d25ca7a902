"""Interleaved in one process: the planner of an older commit (e386d49, before the quadratic forms, for
``s0_p{1,2}.txt``; 6d281c5 for ``../bench_precondition/``; its packages renamed old_lorentz, old_robotics) against
the working tree's, on the same checkpoint, scenes and queries, each plan checked by the suite's dense test.  The
old packages are made by

    mkdir -p /tmp/oldpkg && git archive COMMIT lorentz robotics | tar -x -C /tmp/oldpkg && cd /tmp/oldpkg &&
    mv lorentz old_lorentz && mv robotics old_robotics && grep -rl "lorentz\|robotics" --include=*.py . | xargs sed -i -E
      's/(^|[^_a-zA-Z])lorentz\./\1old_lorentz./g; s/(^|[^_a-zA-Z])robotics\./\1old_robotics./g;
       s/^from lorentz import/from old_lorentz import/; s/^import lorentz$/import old_lorentz/;
       s/^from robotics import/from old_robotics import/'

then   python reports/manipulator6d_refine/bench_quadratic_form/oldnew.py CKPT SUITE_JSON POWER LIMIT [OLD [NEW]]
(LIMIT 0: all; OLD and NEW: more planner overrides for each, space-separated, e.g. "refine_levels=3")."""
import json, sys, time, statistics
import numpy as np, torch
sys.path.insert(0, "/work/main"); sys.path.insert(0, "/tmp/oldpkg")
torch.set_num_threads(1)
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.scene import scene_from_dict
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D
from robotics.manipulator6d.collision import ArmCollision
import old_robotics.manipulator6d.plan as oplan
import old_robotics.manipulator6d.reproduce as orep
import old_robotics.manipulator6d.scene as oscene
import old_robotics.manipulator6d.suite as osuite
import old_lorentz.train.config as oconf
import old_lorentz.train.regime as oreg
from old_robotics.manipulator6d.plugin import MANIPULATOR6D as OLD_M6D
oreg.register_regime(OLD_M6D)
ckpt, suite_json, power, limit = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
old_extra, new_extra = (sys.argv[5:7] + ["", ""])[:2]
sets = ("via_refine=4 refine_batched=true via_legs=3 table_nodes=63 segments=64 iterations=5 metric_power=" + power).split()
new_field = load_manipulator_field(ckpt)[0].eval()
old_field = orep.load_manipulator_field(ckpt)[0].eval()
cfg_new = apply_overrides(PlanConfig(), sets + new_extra.split())
cfg_old = oconf.apply_overrides(oplan.PlanConfig(), sets + old_extra.split())
ev_new = Evaluator6D(new_field, SuiteOptions6D(plan=cfg_new))
ev_old = osuite.Evaluator6D(old_field, osuite.SuiteOptions6D(plan=cfg_old))
rows = json.loads(open(suite_json).read())["rows"][:limit or None]
out = {"old": [], "new": []}; passes = {"old": 0, "new": 0}; rel = []
for i, row in enumerate(rows):
    m_new, _ = ev_new.metric_of(scene_from_dict(row["scene"]))
    m_old, _ = ev_old.metric_of(oscene.scene_from_dict(row["scene"]))
    checker = ArmCollision(scene_from_dict(row["scene"]))
    s, g = np.asarray(row["start"]), np.asarray(row["goal"])
    cost = {}
    for key in (("old", "new") if i % 2 == 0 else ("new", "old")):
        with torch.no_grad():
            p = (oplan.plan_joint_path(m_old, s, g, cfg_old) if key == "old" else plan_joint_path(m_new, s, g, cfg_new))
        out[key].append([p.seconds[k] for k in ("total", "field", "refine")])
        passes[key] += bool(p.points is not None and checker.dense_free(torch.from_numpy(p.points)))
        cost[key] = p.cost
    rel.append(abs(cost["new"] - cost["old"]) / cost["old"])
print(f"{len(rows)} queries of {suite_json}, checkpoint {ckpt}, G^{power}, {' '.join(sets)}; old +[{old_extra}], "
      f"new +[{new_extra}]")
for k in ("old", "new"):
    med = np.round(1e3 * np.median(np.array(out[k]), 0), 1)
    print(f"{k}: pass {passes[k]}/{len(rows)}, plan ms median {med[0]} (pricing {med[1]}, refinement {med[2]})")
r = np.array(out["new"])[:, 0] / np.array(out["old"])[:, 0]
print(f"new / old plan time, median over queries {np.median(r):.3f} [quartiles {np.quantile(r, 0.25):.3f}, {np.quantile(r, 0.75):.3f}]")
print(f"final cost |new − old| / old: median {np.median(rel):.1e}, max {max(rel):.1e}")
