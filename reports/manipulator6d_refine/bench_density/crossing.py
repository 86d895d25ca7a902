"""Where the G table row's path of one test-suite query collides, and what the learned workspace metric g is there:
the deepest configuration's clearance per link and sphere, how many of the dense configurations collide, g's eigenvalues at the readout points with their distance
to the nearest sphere's surface, the metric lengths of the planned and RRTConnect's paths.

    python reports/manipulator6d_refine/bench_density/crossing.py SEED QUERY [ROW]      (e.g. 0 L5#26)

ROW (default: the base pull-back row): the NAME of runs/m6d_hinge_tight24_pullback_NAME/sweep and of its suites
../hinge_tight_pullback_NAME_k4_legs3_batched_table63_seg64_it5_pc (e.g. graze, clamp5).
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
from robotics.manipulator6d.collision import ArmCollision, densify  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D  # noqa: E402

from query_density import ROW, SUITES  # noqa: E402


def main() -> int:
    seed, name = sys.argv[1], sys.argv[2]
    variant = f"_{sys.argv[3]}" if len(sys.argv) > 3 else ""
    field = load_manipulator_field(ROOT / f"runs/m6d_hinge_tight24_pullback{variant}/sweep/s{seed}/ckpt.pt")[0].eval()
    suites = SUITES.with_name(SUITES.name.replace("pullback_", f"pullback{variant}_", 1))
    rows = json.loads((suites / f"s{seed}/suite/suite.json").read_text())["rows"]
    row = next(r for r in rows if f"{r['level']}#{r['index']}" == name)
    cfg = apply_overrides(PlanConfig(), ROW)
    scene = scene_from_dict(row["scene"])
    checker = ArmCollision(scene)
    metric, fmap = Evaluator6D(field, SuiteOptions6D(plan=cfg)).metric_of(scene)
    with torch.no_grad():
        plan = plan_joint_path(metric, np.asarray(row["start"]), np.asarray(row["goal"]), cfg)
        path = densify(torch.from_numpy(plan.points))
        clr = checker.link_sphere_clearance(path)  # (K, links, spheres)
        k = int(clr.flatten(1).amin(1).argmin())
        print(f"{name} at seed {seed}: spheres (centre, radius)",
              [(np.round(c, 3).tolist(), round(float(r), 3)) for c, r in zip(scene.centers, scene.radii)])
        print(f"deepest configuration {k} of {len(path)}; clearance per link (rows) and sphere (columns):")
        print(clr[k].numpy().round(3))
        pts = field.points(path[k][None])[0]
        lam = torch.linalg.eigvalsh(field.workspace_metric(pts, fmap))
        surface = ((pts[:, None] - torch.from_numpy(scene.centers)[None]).norm(dim=-1)
                   - torch.from_numpy(scene.radii)[None]).amin(-1)
        for i in range(len(pts)):
            print(f"  readout point {i}: {float(surface[i]):+.3f} from the nearest sphere's surface, "
                  f"g's eigenvalues {lam[i].numpy().round(2).tolist()}")
        inside = checker.clearance(path) < 0
        print(f"configurations in collision: {int(inside.sum())} of {len(path)} (dense check)")
        print(f"metric length: planned {plan.cost:.2f}, RRTConnect's {row.get('rrt_cost'):.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
