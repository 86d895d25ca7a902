import json, sys, time
import numpy as np, torch
sys.path.insert(0, '/work/main')
torch.set_num_threads(1)
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.plan import PlanConfig
from robotics.manipulator6d.reproduce import load_manipulator_field
from robotics.manipulator6d.scene import scene_from_dict
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D
from robotics.manipulator6d.compiled_form import form_data, quadratic_forms
from lorentz.geometry.metric import MIN_EIGENVALUE
cfg = apply_overrides(PlanConfig(), ["table_nodes=63"])
field = load_manipulator_field('/work/main/runs/m6d_hinge_tight24_pullback_graze_clamp4/sweep/s2/ckpt.pt')[0].eval()
r = json.load(open('/work/main/runs/m6d_refine_dev91/s0_pullback_p2_table63/suite.json'))['rows'][3]
m = Evaluator6D(field, SuiteOptions6D(plan=cfg)).metric_of(scene_from_dict(r['scene']))[0]
mo = m.motion
data = form_data(mo.arm, mo.weights, mo._body, m.weights, m.table, MIN_EIGENVALUE)
g = torch.Generator().manual_seed(0)
q = (torch.rand(3000, 6, generator=g, dtype=torch.float64) * 2 - 1) * np.pi
v = torch.randn(3000, 6, generator=g, dtype=torch.float64) * 0.1
t=time.perf_counter(); s1, dq1, dv1 = quadratic_forms(data, q, v, True); print("compile+run", time.perf_counter()-t)
saved = m.compiled; m.compiled = None; s0, dq0, dv0 = m._form(q, v, 1, gradient=True); m.compiled = saved
for a, b, nm in ((s0, s1, 's'), (dq0, dq1, 'dq'), (dv0, dv1, 'dv')):
    err = ((a - b).abs() / (a.abs().max())).max()
    print(nm, float(err), float(((a-b).abs()/(a.abs()+1e-12)).median()))
s2 = quadratic_forms(data, q, v, False)[0]; print("nograd same", float((s2-s1).abs().max()))
# G itself vs s
G = m(q); sG = torch.einsum('bi,bij,bj->b', v, G, v); print("vs G", float(((sG-s1).abs()/sG).max()))
for B in (256, 3000, 15000):
    qq, vv = q[:B] if B<=3000 else q.repeat(5,1), v[:B] if B <= 3000 else v.repeat(5,1)
    for grad in (False, True):
        for name, fn in (("torch", lambda: (setattr(m, "compiled", None), m._form(qq, vv, 1, gradient=grad), setattr(m, "compiled", saved))), ("numba", lambda: quadratic_forms(data, qq, vv, grad))):
            fn(); t=time.perf_counter()
            for _ in range(10): fn()
            print(B, grad, name, f"{(time.perf_counter()-t)/10*1e3:.2f} ms")
