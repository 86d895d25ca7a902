"""python -m robotics train REGIME --scene T1 --out DIR [--set key=value …]
                  plan2d CKPT --scene SCENE --start x,y --goal x,y [--json] [--refine]
                  suite CKPT --out DIR [--levels L1,L5 --counts 10,50] [--no-figures]
                  reproduce2d --out DIR [--set key=value …]   (train on T1, then the suite)
                  plan6d CKPT --scene SCENE --start q1,…,q6 --goal q1,…,q6 [--json]
                  suite6d CKPT --out DIR [--counts 1,10,10,10,10,50]
                  reproduce6d --out DIR [--set key=value …]   (train manipulator6d on T1, then suite6d)
                  compare SUITE_DIR … [--json]
                  config REGIME

Training a regime with --scene caches what it derives from the run directory (for manipulator6d
its pools in OUT/pools), records OUT/train.rrd and writes OUT/report.html."""

# Each robot regime declares its own commands (``Regime.commands``: name, help, the function that
# adds its arguments); the parser lists them all, and imports the module that fills one only when
# that command is chosen, so ``--help`` loads no torch.

from __future__ import annotations

import argparse
import os
import shlex
import sys
from pathlib import Path

from lorentz.cli import (Parser, add_json_argument, add_train_arguments, config_file_sets, config_text, guarded,
                         run_sets, run_training, summary_lines, train_options, write_summary)
from lorentz.train.budget import set_budget
from lorentz.train.regime import get_regime, load_object, regime_names

def regime_commands() -> list:
    """The commands the robot regimes declare (``Regime.commands``), in regime order."""
    return [c for n in regime_names() if get_regime(n).program == "robotics" for c in get_regime(n).commands]


def build_parser(chosen=None) -> argparse.ArgumentParser:
    """The command line; chosen: the regime commands whose arguments are built (None: every one),
    the others are listed with their help alone (their modules are not imported)."""
    p = Parser(prog="python -m robotics", description=__doc__, version=True,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a robotics regime")
    robots = [n for n in regime_names() if get_regime(n).program == "robotics"]
    t.add_argument("regime", help="one of: " + ", ".join(robots))
    t.add_argument("--scene", default=None, help="training scene: a built-in name (T1) or a JSON file")
    add_train_arguments(t)
    add_json_argument(t)
    t.set_defaults(run=_train_command)

    host = argparse.Namespace(train=_train, print_run=_print_run, add_train_arguments=add_train_arguments)
    for command in regime_commands():  # each robot regime's own plan / suite / reproduce commands
        c = sub.add_parser(command.name, help=command.help)
        if chosen is None or command.name in chosen:
            load_object(command.add)(c, host)

    cm = sub.add_parser("compare", help="suite results side by side, with pass rates on the queries they share")
    cm.add_argument("suites", nargs="+", metavar="SUITE", help="a suite directory (suite.json) or suite.json")
    cm.add_argument("--json", action="store_true", help="print JSON")
    cm.set_defaults(run=_compare)

    c = sub.add_parser("config", help="print a regime's configuration keys: type, default, choices and meaning")
    c.add_argument("regime", help="one of: " + ", ".join(regime_names()))
    c.add_argument("--json", action="store_true", help="print one JSON object {key: {type, default, choices, help}}")
    c.set_defaults(run=_config)
    for command in sub.choices.values():  # the memory budget, on every command that loads or trains
        if command is not c and not any("--max-memory" in a.option_strings for a in command._actions):
            command.add_argument("--max-memory", default=None, metavar="SIZE", help="refuse a request estimated "
                                 "above SIZE (e.g. 8G; default half the available memory)")
    return p


def _train(regime: str, args, scene: str | None) -> tuple:
    sets = run_sets(regime, args.out, scene) + config_file_sets(args.config, regime) + list(args.sets)
    return run_training(regime, args.out, sets, resume=args.resume, force=args.force, device=args.device,
                        quiet=args.quiet, options=train_options(args))


def _print_run(state, ckpt: Path) -> None:
    print("\n".join(summary_lines(state, ckpt)))
    for name, what in (("train.rrd", "recording "), ("report.html", "report    ")):
        if (ckpt.parent / name).exists():
            print(f"{what} {ckpt.parent / name}")


def _train_command(args) -> int:
    import contextlib
    import time

    from lorentz.train.files import require_writable

    get_regime(args.regime)
    if args.json_out not in (None, "-"):
        require_writable(args.json_out, "--json")
    stdout = sys.stdout
    # with --json -, standard output carries the JSON alone: every other line goes to standard error
    with contextlib.redirect_stdout(sys.stderr) if args.json_out == "-" else contextlib.nullcontext():
        t0 = time.perf_counter()
        state, ckpt = _train(args.regime, args, args.scene)
        seconds = time.perf_counter() - t0
        _print_run(state, ckpt)
    if args.json_out is not None:
        write_summary(args.json_out, state, ckpt, seconds, stdout)
    return 0


def _config(args) -> int:
    print(config_text(args.regime, as_json=args.json))
    return 0


def _compare(args) -> int:
    import math

    from lorentz.train.files import read_json, strict_json

    from robotics.common.suites import compare_results

    results = {}
    for s in args.suites:
        path = Path(s) / "suite.json" if Path(s).is_dir() else Path(s)
        res = read_json(path, "suite result")
        if not isinstance(res, dict) or not str(res.get("format", "")).startswith("robotics-suite"):
            raise ValueError(f"{path} is not a robotics suite result (suite.json)")
        rows = res.get("rows")
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise ValueError(f"{path} has no list of rows")
        # strict JSON writes a non-finite number as null: a row without a separation reads as NaN
        res["rows"] = [{**r, "separation": math.nan if r.get("separation") is None else r["separation"]}
                       for r in rows]
        results[s] = res
    common, rows = compare_results(results)
    if args.json:
        sys.stdout.write(strict_json({"common_queries": common, "suites": rows}, indent=None) + "\n")
        return 0
    w = max(len(r["name"]) for r in rows)
    print(f"{'suite':<{w}}  queries  pass  pass %  on {common} common  median sep")
    for r in rows:
        print(f"{r['name']:<{w}}  {r['queries']:>7}  {r['pass']:>4}  {r['pass_pct']:>6.1f}  "
              f"{r['common_pass']:>4} ({r['common_pct']:5.1f}%)  {_num(r['median_sep'], '.2f'):>10}")
    return 0


def _num(v, spec: str) -> str:
    return "–" if v is None or v != v else format(v, spec)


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


def chosen_command(argv: list[str]) -> str | None:
    """The command ``argv`` names: its first word that is not an option (the program itself takes
    no option with a value), or None."""
    return next((a for a in argv if not a.startswith("-")), None)


@guarded
def main(argv=None) -> int:
    argv = _join_negative_points(list(sys.argv[1:] if argv is None else argv))
    args = build_parser(chosen=(chosen_command(argv),)).parse_args(argv)
    args.command_line = "python -m robotics " + shlex.join(argv)  # written into suite reports
    if getattr(args, "max_memory", None) is not None:
        set_budget(args.max_memory)
    if args.run is not _config:
        import torch

        torch.set_num_threads(max(1, getattr(args, "threads", 1)))
    return args.run(args)


def run(argv=None) -> int:
    try:
        return main(argv)
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    raise SystemExit(run())
