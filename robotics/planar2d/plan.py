"""The plan2d command (``python -m robotics plan2d CKPT --scene S --start x,y --goal x,y``): a path
on a trained planar field, planned without obstacle knowledge and checked exactly afterwards.
Light to import: ``--help`` loads no torch; the planner is imported when it runs."""

from __future__ import annotations

import json
import sys


def add_arguments(p, host=None) -> None:
    """The plan2d command's arguments (``Command`` plan2d of ``robotics.planar2d.plugin``; host unused)."""
    p.add_argument("ckpt", help="a planar2d checkpoint (ckpt.pt)")
    p.add_argument("--scene", required=True, help="scene JSON file or a built-in name (T1)")
    p.add_argument("--start", required=True, metavar="X,Y", help="start point in world coordinates, e.g. -1.2,-1.0")
    p.add_argument("--goal", required=True, metavar="X,Y", help="goal point in world coordinates, e.g. 1.2,1.0")
    p.add_argument("--refine", action="store_true", help="geodesic refinement after A*")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=plan2d)


def point(text: str, what: str):
    """A point x,y in the world (float64 array)."""
    import numpy as np

    from robotics.planar2d.scene import check_in_world

    try:
        v = np.array([float(t) for t in text.split(",")], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{what} takes x,y (two numbers), got {text!r}") from None
    if v.shape != (2,):
        raise ValueError(f"{what} takes x,y (two numbers), got {text!r}")
    check_in_world(v, what)
    return v


def plan2d(args) -> int:
    import torch

    from robotics.common.suite_report import load_regime_field
    from robotics.planar2d.collision import path_clearance
    from robotics.planar2d.paths import Roadmap, plan_metric
    from robotics.planar2d.raster import scene_tensor
    from robotics.planar2d.scene import load_scene

    start, goal = point(args.start, "--start"), point(args.goal, "--goal")
    scene = load_scene(args.scene)
    field, cfg, _ = load_regime_field(args.ckpt, "planar2d")
    pc = cfg.pools
    with torch.no_grad():
        fmap = field.encode(scene_tensor(scene, cfg.field.grid_shape[0], world=cfg.field.box))
    rm = Roadmap.build(pc.roadmap_nodes, pc.roadmap_radius, world=cfg.field.box)
    plan = plan_metric(lambda x: field(x, fmap), rm, start, goal, refine=args.refine)
    if plan.points is None:
        raise ValueError("no path between start and goal on the roadmap")
    clear = float(path_clearance(scene, plan.points)) if scene.obstacles else None
    free = clear is None or clear > 0
    out = {"start": start.tolist(), "goal": goal.tolist(), "path": plan.points.tolist(), "cost": plan.cost,
           "length": plan.length, "refined": plan.refined, "collision_free": free,
           "clearance": clear, "seconds": plan.seconds}
    if args.json:
        json.dump(out, sys.stdout, allow_nan=False, default=float)
        sys.stdout.write("\n")
    else:
        print(f"path       {len(plan.points)} points from ({start[0]:g}, {start[1]:g}) to ({goal[0]:g}, {goal[1]:g})")
        print(f"cost       {plan.cost:.6g} (metric)   length {plan.length:.4f}   refined {plan.refined}")
        ctext = "no obstacles" if clear is None else f"clearance {clear:.4f}"
        print(f"check      {'collision-free' if free else 'COLLIDES'} (exact, after planning; {ctext})")
        for p in plan.points:
            print(f"{p[0]:.5f},{p[1]:.5f}")
    return 0
