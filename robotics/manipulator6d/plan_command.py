"""The plan6d command (``python -m robotics plan6d CKPT --scene S --start q1,…,q6 --goal q1,…,q6``)
and the planner options it shares with suite6d: a joint path on a trained manipulator6d field,
planned without collision information (``robotics.manipulator6d.plan``) and checked densely
afterwards.  Light to import: ``--help`` loads no torch; the planner is imported when it runs."""

from __future__ import annotations

import math
import sys
import time

SEARCH_HELP = ("initial paths: via (via-point candidates), astar (lazy grid A*), lattice (whole grid "
               "tabulated, exact shortest path), or several joined by '+', e.g. lattice+via (default via)")

PLAN_HELP = ("override a planner setting (robotics.manipulator6d.plan.PlanConfig), e.g. --plan via_pieces=32; "
             "repeatable")


def add_plan_arguments(p) -> None:
    """--search and --plan, as plan6d and suite6d take them."""
    p.add_argument("--search", default="via", help=SEARCH_HELP)
    p.add_argument("--plan", action="append", default=[], metavar="KEY=VALUE", help=PLAN_HELP)


def plan_config(args, **given):
    """PlanConfig from the command line: the named options, then each --plan key=value."""
    from lorentz.train.config import apply_overrides

    from robotics.manipulator6d.plan import PlanConfig

    return apply_overrides(PlanConfig(search=args.search, **given), args.plan)


def add_arguments(p, host=None) -> None:
    """The plan6d command's arguments (``Command`` plan6d of ``robotics.manipulator6d.plugin``; host unused)."""
    p.add_argument("ckpt", help="a manipulator6d checkpoint (ckpt.pt)")
    p.add_argument("--scene", required=True, help="sphere scene JSON file or a built-in name (T1)")
    p.add_argument("--start", required=True, metavar="Q1,…,Q6", help="start configuration: six joint angles in "
                   "radians, each in [-pi, pi]")
    p.add_argument("--goal", required=True, metavar="Q1,…,Q6", help="goal configuration: six joint angles in radians")
    p.add_argument("--neighbours", default="pairs", choices=["axis", "pairs", "full"], help="grid moves: along one "
                   "joint (axis), also two joints at once (pairs, default), or every combination (full)")
    p.add_argument("--nodes", type=int, default=9, help="joint grid nodes per axis (default 9)")
    p.add_argument("--no-refine", action="store_true", help="skip the geodesic refinement")
    add_plan_arguments(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=plan6d)


def joints(text: str, what: str):
    """Six joint angles in [−π, π] from "q1,…,q6" (float64 array)."""
    import numpy as np

    try:
        q = np.array([float(t) for t in text.split(",")], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{what} takes six joint angles q1,…,q6 in radians, got {text!r}") from None
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueError(f"{what} takes six joint angles q1,…,q6 in radians, got {text!r}")
    if np.any(np.abs(q) > math.pi):
        raise ValueError(f"{what} has a joint outside [-pi, pi]: {text}")
    return q


def plan6d(args) -> int:
    import torch

    from robotics.common.suite_report import load_regime_field
    from robotics.manipulator6d.collision import ArmCollision, joint_path_length
    from robotics.manipulator6d.plan import plan_joint_path
    from robotics.manipulator6d.encoding import scene_metric
    from robotics.manipulator6d.scene import resolve_scene, scene_grid

    start, goal = joints(args.start, "--start"), joints(args.goal, "--goal")
    scene = resolve_scene(args.scene)
    checker = ArmCollision(scene)
    for q, what in ((start, "--start"), (goal, "--goal")):  # no path can start or end in collision
        if bool(checker.collides(torch.from_numpy(q))):
            raise ValueError(f"{what} configuration collides with the scene (clearance "
                             f"{float(checker.clearance(torch.from_numpy(q))):.4g})")
    field, cfg, _ = load_regime_field(args.ckpt, "manipulator6d")
    plan_cfg = plan_config(args, nodes=args.nodes, neighbours=args.neighbours, refine=not args.no_refine)
    t0 = time.perf_counter()
    metric, _ = scene_metric(field, scene_grid(scene, cfg.field), plan_cfg)
    encode_seconds = time.perf_counter() - t0
    with torch.no_grad():
        plan = plan_joint_path(metric, start, goal, plan_cfg)
    if plan.points is None:
        raise ValueError(f"no joint path found ({plan.reason})")
    path = torch.from_numpy(plan.points)
    clearance = checker.min_clearance(path)  # least link–sphere distance along the densified path
    free = checker.dense_free(path)
    out = {"start": start.tolist(), "goal": goal.tolist(), "path": plan.points.tolist(), "cost": plan.cost,
           "astar_cost": plan.astar_cost, "refined": plan.refined, "source": plan.source,
           "length": joint_path_length(path), "clearance": clearance, "expanded": plan.expanded,
           "collision_free": bool(free), "seconds": plan.seconds, "encode_seconds": encode_seconds}
    if args.json:
        from lorentz.train.files import strict_json

        sys.stdout.write(strict_json(out, indent=None) + "\n")
        return 0
    print(f"path       {len(plan.points)} configurations, cost {plan.cost:.6g} "
          f"(metric; initial {plan.source} path {plan.astar_cost:.6g}), joint length {out['length']:.4f}, "
          f"refined {plan.refined}")
    print(f"check      {'collision-free' if free else 'COLLIDES'} (dense, joint steps <= 0.01 rad, after planning), "
          f"least clearance {clearance:.4g}")
    print("time       " + ", ".join(f"{k} {v:.2f} s" for k, v in plan.seconds.items())
          + f"; the scene's encoding {encode_seconds:.2f} s apart")
    for q in plan.points:
        print(",".join(f"{v:.5f}" for v in q))
    return 0
