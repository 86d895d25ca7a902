"""The planar suite as data for the shared wiring (``robotics.common.suite_report``): run it with a
trained field, write DIR/suite.json (every row, the aggregated table, options, timings),
DIR/table.md / table.txt, DIR/suite.md (table and figures), DIR/report.html (one offline page),
DIR/scenes/L?_i.json (each case's scene, for plan2d) and the four Fig. 2 panels DIR/fig2_[a-d].png
(+ the strip DIR/fig2.png).  Light to import (``--help`` of the suite commands loads no torch):
the suite itself (``robotics.planar2d.suite``) is imported when it runs."""

from __future__ import annotations

from pathlib import Path

from robotics.common import suite_report as wiring
from robotics.common.suite_report import SuiteSpec, ints, load_regime_field, print_table
from robotics.planar2d import suite_defaults as defaults


def load_planar_field(ckpt: str | Path):
    return load_regime_field(ckpt, "planar2d")


def _figures(ev, rows: list[dict], out: Path) -> tuple[list[Path], dict]:
    import numpy as np

    from robotics.planar2d.figures import write_panels
    from robotics.planar2d.suite import hard_cases

    picks = hard_cases(rows)
    items = []
    for level, idx in picks:
        pl = ev.plans[(level, idx)]
        metric, _ = ev.metric_of(pl["scene"])
        row = next(r for r in rows if r["level"] == level and r["index"] == idx)
        kinds = ", ".join(sorted(set(row["kinds"])))
        straight = np.stack([pl["start"], pl["goal"]])
        items.append({"scene": pl["scene"], "metric": metric, "start": pl["start"], "goal": pl["goal"],
                      "paths": {"learned": pl["learned"], "refined": pl["refined"], "oracle": pl["oracle"],
                                "straight": straight},
                      "title": f"{level}#{idx}: {kinds}\n{'pass' if row['pass'] else 'FAIL'}, "
                               f"separation {row['separation']:.3g}×"})
    return write_panels(items, out), {"figure_cases": [{"level": lv, "index": i} for lv, i in picks]}


def _progress_line(done: int, total: int, row: dict) -> str:
    mark = "pass" if row["pass"] else "FAIL"
    return f"[{done}/{total}] {row['level']}#{row['index']} {mark} sep {row['separation']:.3g}   "


def _add_arguments(p) -> None:
    p.add_argument("--test-paths", default=f"{defaults.TEST_POS},{defaults.TEST_NEG}", metavar="POS,NEG",
                   help="test paths per scene")
    p.add_argument("--no-refine", action="store_true", help="skip the geodesic refinement column")


def _options(args, levels: tuple[str, ...], counts: tuple[int, ...]):
    from robotics.planar2d.suite import SuiteOptions

    tp = ints(args.test_paths, "--test-paths")
    if len(tp) != 2 or min(tp) < 1:
        raise ValueError("--test-paths takes POS,NEG (two positive integers)")
    return SuiteOptions(seed=args.suite_seed, levels=levels, counts=counts, test_pos=tp[0], test_neg=tp[1],
                        refine=not args.no_refine)


def failing_rows(result: dict) -> list[str]:
    return [f"{r['level']}#{r['index']} (seed {r['seed']}): start {r['start']}, goal {r['goal']}"
            for r in result["rows"] if not r["pass"]]


def _print_result(result: dict, out: Path, train_seconds: float | None) -> None:
    print_table(SUITE, result)
    fails = failing_rows(result)
    if fails:
        print("failed scenes: " + "; ".join(fails))
    train = "" if train_seconds is None else f"train {train_seconds:.1f} s, "
    print(f"{train}suite {result['seconds']['suite']:.1f} s; wrote {out / 'suite.json'}")


def _stats(options: dict) -> tuple:
    from robotics.planar2d.suite import STATS

    return STATS


def _evaluator(field, cfg, opts):
    from robotics.planar2d.suite import Evaluator2D

    return Evaluator2D(field, opts, cfg.pools.clearance)


SUITE = SuiteSpec(
    regime="planar2d", format="robotics-suite2d", title="Planar zero-shot suite", command="suite",
    levels=defaults.LEVEL_NAMES, counts=defaults.COUNTS, paper=defaults.PAPER, stats=_stats, evaluator=_evaluator,
    figures=_figures, progress_line=_progress_line, overwrite=True,
    add_arguments=_add_arguments, options=_options, print_result=_print_result)


def add_suite_command(p, host=None) -> None:
    """The suite command's arguments (``Command`` suite of ``robotics.planar2d.plugin``; host unused)."""
    wiring.add_suite_command(p, SUITE)


def add_reproduce_command(p, host) -> None:
    """The reproduce2d command's arguments (``Command`` reproduce2d of ``robotics.planar2d.plugin``)."""
    wiring.add_reproduce_command(p, SUITE, host)


def evaluate(out_dir, ckpt, options: dict) -> dict:
    """The planar suite as a sweep's evaluation (``Regime.evaluate`` of planar2d; ``wiring.sweep_evaluate``)."""
    return wiring.sweep_evaluate(SUITE, out_dir, ckpt, options)


def evaluation_options(options: dict) -> dict:
    """``sweep --eval`` options of the planar suite, checked (``wiring.sweep_options``)."""
    return wiring.sweep_options(SUITE, options)
