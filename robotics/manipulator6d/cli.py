"""The 6D subcommands of ``python -m robotics`` (added to its parser by ``add_commands``):

  plan6d CKPT --scene SCENE --start q1,…,q6 --goal q1,…,q6 [--json] [--neighbours pairs] [--no-refine]
  suite6d CKPT --out DIR [--levels L0,…] [--counts …] [--test-paths 1000] [--compare axis]
  reproduce6d --out DIR [--set key=value …]      train manipulator6d on T1, then suite6d into DIR/suite

and the 6D training extras: ``train manipulator6d --scene T1|FILE`` caches its pools in
OUT/pools, records OUT/train.rrd and writes OUT/report.html.
"""

from __future__ import annotations

import json
import math
import shlex
import sys
import time
from pathlib import Path

import numpy as np

COMMANDS = ("plan6d", "suite6d", "reproduce6d")


def add_commands(sub, add_train_arguments) -> None:
    p = sub.add_parser("plan6d", help="plan a joint path on a trained manipulator6d field (no collision info)")
    p.add_argument("ckpt")
    p.add_argument("--scene", required=True, help="sphere scene JSON file or a built-in name (T1)")
    p.add_argument("--start", required=True, metavar="Q1,…,Q6")
    p.add_argument("--goal", required=True, metavar="Q1,…,Q6")
    p.add_argument("--neighbours", default="pairs", choices=["axis", "pairs", "full"])
    p.add_argument("--nodes", type=int, default=9, help="joint grid nodes per axis (default 9)")
    p.add_argument("--no-refine", action="store_true", help="skip the geodesic refinement")
    p.add_argument("--search", default="via", help=SEARCH_HELP)
    p.add_argument("--plan", action="append", default=[], metavar="KEY=VALUE", help=PLAN_HELP)
    p.add_argument("--json", action="store_true", help="print JSON")
    s = sub.add_parser("suite6d", help="the 6D zero-shot suite L0-L5 with the RRTConnect baseline and Fig. 3")
    s.add_argument("ckpt")
    s.add_argument("--out", required=True)
    _suite_arguments(s)
    s.add_argument("--threads", type=int, default=1)
    r = sub.add_parser("reproduce6d", help="train manipulator6d on T1 (paper settings), then suite6d")
    add_train_arguments(r)
    _suite_arguments(r)


SEARCH_HELP = ("initial paths: via (via-point candidates), astar (lazy grid A*), lattice (whole grid "
               "tabulated, exact shortest path), or several joined by '+', e.g. lattice+via (default via)")

PLAN_HELP = "override a planner setting (robotics.plan6d.PlanConfig), e.g. --plan via_pieces=32; repeatable"


def plan_config(args, **given):
    """PlanConfig from the command line: the named options, then each --plan key=value."""
    from lorentz.train.config import apply_overrides

    from robotics.manipulator6d.plan import PlanConfig

    return apply_overrides(PlanConfig(search=args.search, **given), args.plan)


def _suite_arguments(p) -> None:
    p.add_argument("--levels", default="L0,L1,L2,L3,L4,L5")
    p.add_argument("--counts", default=None, help="scenes per level, default 1,10,10,10,10,50")
    p.add_argument("--suite-seed", type=int, default=0)
    p.add_argument("--test-paths", type=int, default=1000, help="straight test paths per scene (separation)")
    p.add_argument("--rrt-seconds", type=float, default=10.0, help="RRTConnect baseline budget per query")
    p.add_argument("--certify-checks", type=int, default=250_000,
                   help="collision checks the certifying RRTConnect may spend per query (0: 2 s of wall time)")
    p.add_argument("--compare", default="", help="other neighbour sets to run A* with, e.g. axis")
    p.add_argument("--max-expansions", type=int, default=5000, help="A* expansion limit per query")
    p.add_argument("--search", default="via", help=SEARCH_HELP)
    p.add_argument("--plan", action="append", default=[], metavar="KEY=VALUE", help=PLAN_HELP)
    p.add_argument("--no-figures", action="store_true")


def _joints(text: str, what: str) -> np.ndarray:
    try:
        q = np.array([float(t) for t in text.split(",")], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{what} takes six joint angles q1,…,q6 in radians, got {text!r}") from None
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueError(f"{what} takes six joint angles q1,…,q6 in radians, got {text!r}")
    if np.any(np.abs(q) > math.pi):
        raise ValueError(f"{what} has a joint outside [-pi, pi]: {text}")
    return q


def suite_options(args):
    from robotics.manipulator6d.suite import SuiteOptions6D

    levels = tuple(x.strip() for x in args.levels.split(",") if x.strip())
    default = dict(zip(("L0", "L1", "L2", "L3", "L4", "L5"), (1, 10, 10, 10, 10, 50)))
    try:
        counts = tuple(int(c) for c in args.counts.split(",")) if args.counts else tuple(default.get(lv, 10)
                                                                                        for lv in levels)
    except ValueError:
        raise ValueError(f"--counts takes comma-separated integers, got {args.counts!r}") from None
    if args.test_paths < 2 or args.rrt_seconds <= 0:
        raise ValueError("--test-paths must be >= 2 and --rrt-seconds > 0")
    compare = tuple(x.strip() for x in args.compare.split(",") if x.strip())
    from robotics.manipulator6d.plan import neighbour_offsets

    for k in compare:
        neighbour_offsets(k)
    if args.certify_checks < 0:
        raise ValueError("--certify-checks must be >= 0")
    opts = SuiteOptions6D(seed=args.suite_seed, levels=levels, counts=counts, test_paths=args.test_paths,
                          certify_checks=args.certify_checks,
                          rrt_seconds=args.rrt_seconds, compare=compare,
                          plan=plan_config(args, max_expansions=args.max_expansions))
    opts.levels_used()
    return opts


def run(args, train_fn) -> int:
    if args.command == "plan6d":
        return plan6d(args)
    from robotics.manipulator6d.reproduce import print_table, suite_report

    if args.command == "suite6d":
        result = suite_report(args.ckpt, args.out, suite_options(args), figures=not args.no_figures,
                              command=args.command_line)
        print_table(result)
        return 0
    opts = suite_options(args)
    from lorentz.cli import summary_lines

    t0 = time.perf_counter()
    state, ckpt = train_fn("manipulator6d", args, "T1")
    train_s = time.perf_counter() - t0
    print("\n".join(summary_lines(state, ckpt)))
    result = suite_report(ckpt, Path(args.out) / "suite", opts, figures=not args.no_figures,
                          extra={"train": train_s}, command=args.command_line)
    print_table(result)
    return 0


def plan6d(args) -> int:
    import torch

    from robotics.manipulator6d.collision import ArmCollision, joint_path_length
    from robotics.manipulator6d.plan import plan_joint_path
    from robotics.manipulator6d.reproduce import load_manipulator_field
    from robotics.manipulator6d.scene import resolve_scene, voxelize

    start, goal = _joints(args.start, "--start"), _joints(args.goal, "--goal")
    scene = resolve_scene(args.scene)
    checker = ArmCollision(scene)
    for q, what in ((start, "--start"), (goal, "--goal")):
        if bool(checker.collides(torch.from_numpy(q))):
            print(f"warning: {what} configuration collides with the scene", file=sys.stderr)
    field, cfg, _ = load_manipulator_field(args.ckpt)
    with torch.no_grad():
        fmap = field.encode(voxelize(scene, cfg.field.grid_shape[0], cfg.field.box))
        plan = plan_joint_path(lambda x: field(x, fmap), start, goal,
                               plan_config(args, nodes=args.nodes, neighbours=args.neighbours,
                                           refine=not args.no_refine))
    if plan.points is None:
        raise ValueError(f"no joint path found ({plan.reason})")
    free = checker.dense_free(torch.from_numpy(plan.points))
    out = {"start": start.tolist(), "goal": goal.tolist(), "path": plan.points.tolist(), "cost": plan.cost,
           "astar_cost": plan.astar_cost, "refined": plan.refined,
           "length": joint_path_length(torch.from_numpy(plan.points)), "expanded": plan.expanded,
           "collision_free": bool(free), "seconds": plan.seconds}
    if args.json:
        json.dump(out, sys.stdout, allow_nan=False, default=float)
        sys.stdout.write("\n")
        return 0
    print(f"path       {len(plan.points)} configurations, cost {plan.cost:.6g} "
          f"(metric; initial {plan.source} path {plan.astar_cost:.6g}), joint length {out['length']:.4f}, "
          f"refined {plan.refined}")
    print(f"check      {'collision-free' if free else 'COLLIDES'} (dense, joint steps <= 0.01 rad, after planning)")
    print("time       " + ", ".join(f"{k} {v:.2f} s" for k, v in plan.seconds.items()))
    for q in plan.points:
        print(",".join(f"{v:.5f}" for v in q))
    return 0


# --- standalone entry point: python -m robotics.cli6d … (the same commands, plus train) ------

def build_parser():
    import argparse

    from lorentz.cli import add_train_arguments

    p = argparse.ArgumentParser(prog="python -m robotics.cli6d", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train manipulator6d")
    t.add_argument("regime", choices=["manipulator6d"])
    t.add_argument("--scene", default=None, help="training scene: a built-in name (T1) or a JSON file")
    add_train_arguments(t)
    add_commands(sub, add_train_arguments)
    return p


SCENE_SPECS: dict = {}
TRAIN_SETS: dict = {}


def train(regime: str, args, scene: str | None):
    from lorentz.cli import run_training, train_options

    install(SCENE_SPECS, TRAIN_SETS)
    sets = list(TRAIN_SETS[regime](args)) + list(args.sets)
    if scene is not None:
        sets = [f"scene={SCENE_SPECS[regime](scene)}"] + sets
    options = train_options(args)
    return run_training(regime, args.out, sets, resume=args.resume, force=args.force, device=args.device,
                        quiet=args.quiet, options=options)


def _main(argv=None) -> int:
    import torch

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.command_line = "python -m robotics.cli6d " + shlex.join(argv)  # written into suite reports
    torch.set_num_threads(max(1, getattr(args, "threads", 1)))
    if args.command == "train":
        from lorentz.cli import summary_lines

        state, ckpt = train(args.regime, args, args.scene)
        print("\n".join(summary_lines(state, ckpt)))
        return 0
    return run(args, train)


def main(argv=None) -> int:
    from lorentz.cli import guarded

    from robotics.manipulator6d.ompl import OMPLMissing  # noqa: F401  (a ValueError: one line, exit 2)
    from robotics.manipulator6d.scene import SceneError  # noqa: F401  (a ValueError as well)

    return guarded(_main)(argv)


if __name__ == "__main__":
    raise SystemExit(main())
