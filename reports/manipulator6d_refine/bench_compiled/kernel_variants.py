import json, sys, time, importlib.util
import numpy as np, torch
sys.path.insert(0, '/work/main')
torch.set_num_threads(1)
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.plan import PlanConfig
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.scene import scene_from_dict
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D
from lorentz.geometry.metric import MIN_EIGENVALUE
src = open('/work/main/robotics/manipulator6d/compiled_form.py').read().replace("cache=True", "cache=False")
def load(name, s):
    open(f'/tmp/prof/{name}.py', 'w').write(s)
    spec = importlib.util.spec_from_file_location(name, f"/tmp/prof/{name}.py"); m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m); return m
base = load("k_base", src)
fast = load("k_fast", src.replace("@numba.njit(cache=False)", "@numba.njit(cache=False, fastmath=True)"))
f64 = load("k_f64", src)
cfg = apply_overrides(PlanConfig(), ["table_nodes=63"])
field = load_manipulator_field('/work/main/runs/m6d_hinge_tight24_pullback_graze_clamp4/sweep/s2/ckpt.pt')[0].eval()
r = json.load(open('/work/main/runs/m6d_refine_dev91/s0_pullback_p2_table63/suite.json'))['rows'][3]
m = Evaluator6D(field, SuiteOptions6D(plan=cfg)).metric_of(scene_from_dict(r['scene']))[0]
mo = m.motion
D = {k: mod.form_data(mo.arm, mo.weights, mo.bodies, m.weights, m.table, MIN_EIGENVALUE) for k, mod in (("base", base), ("fast", fast))}
D["f64"] = D["base"]._replace(nodes=D["base"].nodes.astype(np.float64))
mods = {"base": base, "fast": fast, "f64": f64}
# realistic candidate batch: via polylines
from robotics.manipulator6d.plan import via_candidates
rng = np.random.default_rng(0)
start, goal = np.asarray(r['start']), np.asarray(r['goal'])
paths, _ = via_candidates(lambda x: None, start, goal, 512, 8, 0, legs=3, stages=1) if False else (None, None)
from robotics.manipulator6d.plan import _leg_polylines
v = np.concatenate([rng.uniform(-np.pi, np.pi, (256, 2, 6)), np.clip((start+goal)/2 + rng.normal(0,1,(256,2,6)), -np.pi, np.pi)])
ends = np.concatenate([np.broadcast_to(start, (512, 1, 6)), v, np.broadcast_to(goal, (512, 1, 6))], axis=1)
P = torch.from_numpy(_leg_polylines(ends, 8))
q = (0.5 * (P[:, 1:] + P[:, :-1])).reshape(-1, 6).contiguous(); dv = (P[:, 1:] - P[:, :-1]).reshape(-1, 6).contiguous()
print(len(q), "configs")
for grad in (False, True):
    ref = base.quadratic_forms(D["base"], q, dv, grad)
    T = {k: [] for k in mods}
    for k in mods:
        out = mods[k].quadratic_forms(D[k], q, dv, grad)
        print(k, grad, "rel diff", float(((out[0]-ref[0]).abs()/ref[0]).max()))
    for rep in range(12):
        order = list(mods) if rep % 2 else list(mods)[::-1]
        for k in order:
            t0 = time.perf_counter(); mods[k].quadratic_forms(D[k], q, dv, grad); T[k].append(time.perf_counter()-t0)
    print("grad" if grad else "value", {k: f"{np.median(x)/len(q)*1e6:.3f} us" for k, x in T.items()})
