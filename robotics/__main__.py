"""python -m robotics train REGIME --scene T1 --out DIR [--set key=value …]
                  plan2d CKPT --scene SCENE --start x,y --goal x,y [--json] [--refine]
                  suite CKPT --out DIR [--levels L1,L5 --counts 10,50] [--no-figures]
                  reproduce2d --out DIR [--set key=value …]   (train on T1, then the suite)
                  plan6d CKPT --scene SCENE --start q1,…,q6 --goal q1,…,q6 [--json]
                  suite6d CKPT --out DIR [--counts 1,10,10,10,10,50]
                  reproduce6d --out DIR [--set key=value …]   (train manipulator6d on T1, then suite6d)
                  config REGIME"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from lorentz.cli import add_train_arguments, guarded, run_sets, run_training, summary_lines, train_options
from lorentz.train.config import describe
from lorentz.train.regime import get_regime

from robotics.manipulator6d import cli as cli6d
from robotics.planar2d.scene import check_in_world, load_scene


def _point(text: str, what: str) -> np.ndarray:
    try:
        v = np.array([float(t) for t in text.split(",")], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{what} takes x,y (two numbers), got {text!r}") from None
    if v.shape != (2,):
        raise ValueError(f"{what} takes x,y (two numbers), got {text!r}")
    check_in_world(v, what)
    return v


def _ints(text: str, what: str) -> tuple[int, ...]:
    try:
        return tuple(int(t) for t in text.split(",") if t.strip())
    except ValueError:
        raise ValueError(f"{what} takes comma-separated integers, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m robotics", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a robotics regime")
    t.add_argument("regime", help="e.g. planar2d")
    t.add_argument("--scene", default=None, help="training scene: a built-in name (T1) or a JSON file")
    add_train_arguments(t)

    pl = sub.add_parser("plan2d", help="plan a path on a trained planar field (no obstacle knowledge)")
    pl.add_argument("ckpt")
    pl.add_argument("--scene", required=True, help="scene JSON file or a built-in name (T1)")
    pl.add_argument("--start", required=True, metavar="X,Y")
    pl.add_argument("--goal", required=True, metavar="X,Y")
    pl.add_argument("--refine", action="store_true", help="geodesic refinement after A*")
    pl.add_argument("--json", action="store_true", help="print JSON")

    s = sub.add_parser("suite", help="the planar zero-shot suite L1-L5 with baselines and Fig. 2")
    s.add_argument("ckpt")
    _suite_arguments(s)

    r = sub.add_parser("reproduce2d", help="train planar2d on T1 (paper settings) and run the suite")
    add_train_arguments(r)
    _suite_arguments(r, out=False)

    cli6d.add_commands(sub, add_train_arguments)

    cm = sub.add_parser("compare", help="suite results side by side, with pass rates on the queries they share")
    cm.add_argument("suites", nargs="+", metavar="SUITE", help="a suite directory (suite.json) or suite.json")
    cm.add_argument("--json", action="store_true", help="print JSON")

    c = sub.add_parser("config", help="print a regime's default configuration")
    c.add_argument("regime")
    return p


def _suite_arguments(p, out: bool = True) -> None:
    if out:
        p.add_argument("--out", required=True, help="output directory (suite.json, table.md, fig2_*.png)")
    p.add_argument("--levels", default="L1,L2,L3,L4,L5")
    p.add_argument("--counts", default=None, help="scenes per level, default 10,10,10,10,50")
    p.add_argument("--suite-seed", type=int, default=0)
    p.add_argument("--test-paths", default="100,200", metavar="POS,NEG", help="test paths per scene")
    p.add_argument("--no-refine", action="store_true", help="skip the geodesic refinement column")
    p.add_argument("--no-figures", action="store_true")
    if out:
        p.add_argument("--threads", type=int, default=1)
        p.add_argument("--quiet", action="store_true")


def suite_options(args):
    from robotics.planar2d.suite import SuiteOptions

    levels = tuple(x.strip() for x in args.levels.split(",") if x.strip())
    default = dict(zip(("L1", "L2", "L3", "L4", "L5"), (10, 10, 10, 10, 50)))
    counts = _ints(args.counts, "--counts") if args.counts else tuple(default.get(lv, 10) for lv in levels)
    tp = _ints(args.test_paths, "--test-paths")
    if len(tp) != 2 or min(tp) < 1:
        raise ValueError("--test-paths takes POS,NEG (two positive integers)")
    opts = SuiteOptions(seed=args.suite_seed, levels=levels, counts=counts, test_pos=tp[0], test_neg=tp[1],
                        refine=not args.no_refine)
    opts.levels_used()  # validates
    return opts


def _train(regime: str, args, scene: str | None) -> tuple:
    sets = run_sets(regime, args.out, scene) + list(args.sets)
    return run_training(regime, args.out, sets, resume=args.resume, force=args.force, device=args.device,
                        quiet=args.quiet, options=train_options(args))


def _print_run(state, ckpt: Path) -> None:
    print("\n".join(summary_lines(state, ckpt)))
    for name, what in (("train.rrd", "recording "), ("report.html", "report    ")):
        if (ckpt.parent / name).exists():
            print(f"{what} {ckpt.parent / name}")


def _print_table(result: dict) -> None:
    from robotics.planar2d.reproduce import failing_rows
    from robotics.planar2d.suite import PAPER, STATS
    from robotics.common.suites import table_lines

    print("\n".join(table_lines(result["table"], STATS, PAPER)))
    fails = failing_rows(result)
    if fails:
        print("failed scenes: " + "; ".join(fails))


POINT_OPTIONS = ("--start", "--goal")


def _join_negative_points(argv: list[str]) -> list[str]:
    """Let ``--start -1,0.5`` through: argparse would take "-1,0.5" for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in POINT_OPTIONS and i + 1 < len(argv) and argv[i + 1][:1] == "-" and argv[i + 1][1:2] in "0123456789.":
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


@guarded
def main(argv=None) -> int:
    argv = _join_negative_points(list(sys.argv[1:] if argv is None else argv))
    args = build_parser().parse_args(argv)
    args.command_line = "python -m robotics " + shlex.join(argv)  # written into suite reports
    import torch

    if args.command == "config":
        for k, v in describe(get_regime(args.regime).default()):
            print(f"{k:<28} {v}")
        return 0
    torch.set_num_threads(max(1, getattr(args, "threads", 1)))
    if args.command == "train":
        get_regime(args.regime)
        state, ckpt = _train(args.regime, args, args.scene)
        _print_run(state, ckpt)
        return 0
    if args.command == "plan2d":
        return _plan2d(args)
    if args.command == "compare":
        return _compare(args)
    if args.command in cli6d.COMMANDS:
        return cli6d.run(args, _train)
    from robotics.planar2d.reproduce import suite_report

    if args.command == "suite":
        opts = suite_options(args)
        result = suite_report(args.ckpt, args.out, opts, figures=not args.no_figures, quiet=args.quiet,
                              command=args.command_line)
        _print_table(result)
        print(f"suite {result['seconds']['suite']:.1f} s; wrote {Path(args.out) / 'suite.json'}")
        return 0
    # reproduce2d
    opts = suite_options(args)
    t0 = time.perf_counter()
    state, ckpt = _train("planar2d", args, "T1")
    train_s = time.perf_counter() - t0
    _print_run(state, ckpt)
    result = suite_report(ckpt, args.out, opts, figures=not args.no_figures, quiet=args.quiet,
                          extra={"seconds": {"train": train_s}}, command=args.command_line)
    _print_table(result)
    print(f"train {train_s:.1f} s, suite {result['seconds']['suite']:.1f} s; wrote {Path(args.out) / 'suite.json'}")
    return 0


def _compare(args) -> int:
    from lorentz.train.files import read_json

    from robotics.common.suites import compare_results

    results = {}
    for s in args.suites:
        path = Path(s) / "suite.json" if Path(s).is_dir() else Path(s)
        res = read_json(path, "suite result")
        if not isinstance(res, dict) or not str(res.get("format", "")).startswith("robotics-suite"):
            raise ValueError(f"{path} is not a robotics suite result (suite.json)")
        results[s] = res
    common, rows = compare_results(results)
    if args.json:
        json.dump({"common_queries": common, "suites": rows}, sys.stdout, default=float)
        sys.stdout.write("\n")
        return 0
    w = max(len(r["name"]) for r in rows)
    print(f"{'suite':<{w}}  queries  pass  pass %  on {common} common  median sep")
    for r in rows:
        print(f"{r['name']:<{w}}  {r['queries']:>7}  {r['pass']:>4}  {r['pass_pct']:>6.1f}  "
              f"{r['common_pass']:>4} ({r['common_pct']:5.1f}%)  {r['median_sep']:>10.2f}")
    return 0


def _plan2d(args) -> int:
    from robotics.planar2d.collision import path_clearance
    from robotics.planar2d.paths import Roadmap, plan_metric
    from robotics.planar2d.raster import scene_tensor
    from robotics.planar2d.reproduce import load_planar_field

    start, goal = _point(args.start, "--start"), _point(args.goal, "--goal")
    scene = load_scene(args.scene)
    field, cfg, _ = load_planar_field(args.ckpt)
    pc = cfg.pools
    with torch_no_grad():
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


def torch_no_grad():
    import torch

    return torch.no_grad()


def run(argv=None) -> int:
    try:
        return main(argv)
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    raise SystemExit(run())
