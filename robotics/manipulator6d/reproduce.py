"""The 6D suite as data for the shared wiring (``robotics.common.suite_report``): run it with a
trained field and write DIR/suite.json (every row, the aggregated table, options, timings),
DIR/rows.jsonl (each row as it is finished), DIR/table.md / table.txt, DIR/suite.md,
DIR/report.html (one offline page: the table, the panels, the failing cases), DIR/scenes/L?_i.json
(each case's scene, for plan6d) and the four Fig. 3 panels DIR/fig3_[a-d].png (+ the strip
DIR/fig3.png).  Light to import (``--help`` of the suite commands loads no torch): the suite itself
(``robotics.manipulator6d.suite``) is imported when it runs."""

from __future__ import annotations

from pathlib import Path

from robotics.common import suite_report as wiring
from robotics.common.suite_report import SuiteSpec, load_regime_field, print_table
from robotics.manipulator6d import suite_defaults as defaults
from robotics.manipulator6d.plan_command import add_plan_arguments, plan_config


def load_manipulator_field(ckpt):
    return load_regime_field(ckpt, "manipulator6d")


def _figures(ev, rows: list[dict], out: Path) -> tuple[list[Path], dict]:
    from robotics.manipulator6d.figures import write_panels
    from robotics.manipulator6d.suite import figure_cases

    items = []
    for level, idx in figure_cases(rows):
        pl = ev.plans[(level, idx)]
        row = next(r for r in rows if r["level"] == level and r["index"] == idx)
        if pl["learned"] is None:
            continue
        items.append({"scene": pl["scene"], "path": pl["learned"],
                      "title": f"{level}#{idx}, {row['spheres']} sphere(s): "
                               f"{'pass' if row['pass'] else 'FAIL'}, sep {row['separation']:.3g}x"})
    return write_panels(items, out), {}


def _progress_line(done: int, total: int, row: dict) -> str:
    return (f"[{done}/{total}] {row['level']}#{row['index']} {'pass' if row['pass'] else 'FAIL'} "
            f"(initial path {'pass' if row['pass_astar'] else 'fail'}) sep {row['separation']:.3g} "
            f"rrt {'ok' if row['rrt_pass'] else 'no'} {row['case_seconds']:.1f}s")


def _add_arguments(p) -> None:
    p.add_argument("--test-paths", type=int, default=defaults.TEST_PATHS,
                   help="straight test paths per scene (separation)")
    p.add_argument("--rrt-seconds", type=float, default=defaults.RRT_SECONDS, help="RRTConnect baseline budget per query")
    p.add_argument("--certify-checks", type=int, default=defaults.CERTIFY_CHECKS,
                   help="collision checks the certifying RRTConnect may spend per query (0: 2 s of wall time)")
    p.add_argument("--compare", default="", help="other neighbour sets to run A* with, e.g. axis")
    p.add_argument("--max-expansions", type=int, default=5000, help="A* expansion limit per query")
    add_plan_arguments(p)


def _options(args, levels: tuple[str, ...], counts: tuple[int, ...]):
    from robotics.manipulator6d.plan import neighbour_offsets
    from robotics.manipulator6d.suite import SuiteOptions6D

    if args.test_paths < 2 or args.rrt_seconds <= 0:
        raise ValueError("--test-paths must be >= 2 and --rrt-seconds > 0")
    compare = tuple(x.strip() for x in args.compare.split(",") if x.strip())
    for k in compare:
        neighbour_offsets(k)
    if args.certify_checks < 0:
        raise ValueError("--certify-checks must be >= 0")
    return SuiteOptions6D(seed=args.suite_seed, levels=levels, counts=counts, test_paths=args.test_paths,
                          certify_checks=args.certify_checks, rrt_seconds=args.rrt_seconds, compare=compare,
                          plan=plan_config(args, max_expansions=args.max_expansions))


def _print_result(result: dict, out: Path, train_seconds: float | None) -> None:
    print_table(SUITE, result)
    print("seconds: " + ", ".join(f"{k} {v:.1f}" for k, v in result["seconds"].items()))


def _stats(options: dict) -> tuple:
    from robotics.manipulator6d.suite import suite_stats

    return suite_stats(tuple(options["compare"]), options["plan"]["search"])


def _evaluator(field, cfg, opts):
    from robotics.manipulator6d.suite import Evaluator6D

    return Evaluator6D(field, opts)


SUITE = SuiteSpec(
    regime="manipulator6d", format="robotics-suite6d", title="6D zero-shot suite", command="suite6d",
    levels=defaults.LEVEL_NAMES, counts=defaults.COUNTS, paper=defaults.PAPER, stats=_stats, evaluator=_evaluator,
    figures=_figures, progress_line=_progress_line, rows_file=True,
    add_arguments=_add_arguments, options=_options, print_result=_print_result, reproduce_dir="suite")


def add_suite_command(p, host=None) -> None:
    """The suite6d command's arguments (``Command`` suite6d of ``robotics.manipulator6d.plugin``; host unused)."""
    wiring.add_suite_command(p, SUITE)


def add_reproduce_command(p, host) -> None:
    """The reproduce6d command's arguments (``Command`` reproduce6d of ``robotics.manipulator6d.plugin``)."""
    wiring.add_reproduce_command(p, SUITE, host)


def evaluate(out_dir, ckpt, options: dict) -> dict:
    """The 6D suite as a sweep's evaluation (``Regime.evaluate`` of manipulator6d; ``wiring.sweep_evaluate``)."""
    return wiring.sweep_evaluate(SUITE, out_dir, ckpt, options)


def evaluation_options(options: dict) -> dict:
    """``sweep --eval`` options of the 6D suite, checked (``wiring.sweep_options``)."""
    return wiring.sweep_options(SUITE, options)
