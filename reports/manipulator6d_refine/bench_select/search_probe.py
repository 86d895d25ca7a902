"""Scratch diagnosis (issue 15, 2026-12-25), kept as run; see ../select.md.  python reports/manipulator6d_refine/bench_select/search_probe.py VARIANT SEED(S) QUERIES ..."""
import json, sys, time
from pathlib import Path
import numpy as np, torch
ROOT = Path(__file__).resolve().parents[3]; sys.path.insert(0, str(ROOT)); sys.path.insert(0, str(Path(__file__).parent)); torch.set_num_threads(1)
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.scene import scene_from_dict
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D
import roadmap_prototype as roadmap
ROW = ("via_refine=4 via_legs=3 refine_batched=true table_nodes=63 segments=64 iterations=5 refine_levels=1 "
       "refine_precondition=true").split()
variant, seeds, names = sys.argv[1], sys.argv[2].split(","), sys.argv[3].split(",")
extras = [e.split() for e in sys.argv[4:]]
v = f"_{variant}" if variant else ""
for seed in seeds:
    field = load_manipulator_field(ROOT / f"runs/m6d_hinge_tight24_pullback{v}/sweep/s{seed}/ckpt.pt")[0].eval()
    rows = json.loads((ROOT / f"reports/manipulator6d_refine/hinge_tight_pullback{v}_k4_legs3_batched_table63_seg64_it5_pc/s{seed}/suite/suite.json").read_text())["rows"]
    ev = Evaluator6D(field, SuiteOptions6D(plan=apply_overrides(PlanConfig(), ROW)))
    for name in names:
        row = next(r for r in rows if f"{r['level']}#{r['index']}" == name)
        scene = scene_from_dict(row["scene"]); checker = ArmCollision(scene)
        metric, _ = ev.metric_of(scene)
        out = []
        for ex in [[]] + extras:
            if ex and ex[0].startswith('roadmap'):
                kv=dict(e.split('=') for e in ex[1:]); roadmap.CONF.update({k:int(v) for k,v in kv.items()}); roadmap.install(); ex2=[]
            else:
                roadmap.P.via_search=roadmap._orig; ex2=ex
            cfg = apply_overrides(PlanConfig(), ROW + ex2)
            t = time.perf_counter()
            with torch.no_grad():
                plan = plan_joint_path(metric, np.asarray(row["start"]), np.asarray(row["goal"]), cfg)
            dt = time.perf_counter() - t
            path = torch.from_numpy(plan.points)
            out.append(f"[{' '.join(ex) or 'row'}] {'pass' if checker.dense_free(path) else 'FAIL'} {plan.cost:.1f} {1e3*dt:.0f}ms")
        print(f"s{seed} {name} rrt {row['rrt_cost']:.1f} suite {'pass' if row['pass'] else 'FAIL'} {row['learned_cost']:.1f}: " + "; ".join(out), flush=True)
