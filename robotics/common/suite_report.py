"""One wiring for both zero-shot suites: load the field, run the suite, write DIR/suite.json (every
row, the aggregated table, options, timings), DIR/table.md / table.txt, DIR/suite.md,
DIR/report.html, DIR/scenes/L?_i.json and the figure panels.

What differs per regime is data, a ``SuiteSpec`` (``robotics.planar2d.reproduce.SUITE``,
``robotics.manipulator6d.reproduce.SUITE``): the evaluator, the paper's values, the statistics,
the figure writer, the progress line, the command-line options of its suite command.  Importing
this module (and a spec) loads no torch: the suite and reproduce commands build their arguments
from it for ``--help``, and the suite itself is imported when it runs.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from lorentz.train.options import positive_int
from lorentz.train.budget import require
from lorentz.train.files import strict_json

from robotics.common.suite_files import write_suite_files
from robotics.common.suite_tables import table_lines


def load_regime_field(ckpt, regime: str):
    """(field, config, checkpoint data) of ``ckpt``, which must hold a ``regime`` run."""
    from lorentz.train.checkpoint import load_field

    field, cfg, data = load_field(ckpt)
    if data["regime"] != regime:
        raise ValueError(f"{ckpt} holds a {data['regime']} run; this command needs a {regime} checkpoint")
    return field, cfg, data


@dataclass(frozen=True)
class SuiteSpec:
    """A regime's suite, as data.

    regime / train_scene: the checkpoint's regime, and the scene its reproduce command trains on.
    format / title / command: suite.json's "format", the page title, the suite command's name (the
    commands themselves, with their help, are the regime's ``Command`` declarations).
    levels / counts: the default levels and scenes per level of the command line.
    paper: the paper's values per level; stats(options): the table's statistics, for the
    suite's options as a dict (as in suite.json).
    evaluator(field, cfg, opts): an object with ``opts``, ``case(level, index)`` and ``__call__(case)``.
    figures(evaluator, rows, out): (written figure paths, extra suite.json keys).
    progress_line(done, total, row): a finished row's line; overwrite: show it on the progress bar (else log it).
    rows_file: also stream every row into DIR/rows.jsonl as it is finished.
    add_arguments(parser) / options(args, levels, counts): the regime's own suite options.
    print_result(result, out, train_seconds): what the suite commands print at the end.
    reproduce_dir: where reproduce writes the suite, relative to --out ("" = --out itself)."""

    regime: str
    format: str
    title: str
    command: str
    levels: tuple[str, ...]
    counts: tuple[int, ...]
    paper: dict
    stats: Callable[[dict], tuple]
    evaluator: Callable[[Any, Any, Any], Any]
    figures: Callable[[Any, list, Path], tuple[list[Path], dict]]
    progress_line: Callable[[int, int, dict], str]
    add_arguments: Callable[[Any], None]
    options: Callable[[Any, tuple[str, ...], tuple[int, ...] | None], Any]
    print_result: Callable[[dict, Path, float | None], None]
    overwrite: bool = False
    rows_file: bool = False
    train_scene: str = "T1"
    reproduce_dir: str = ""

    @property
    def default_counts(self) -> dict[str, int]:
        return dict(zip(self.levels, self.counts))

    def counts_for(self, levels: tuple[str, ...], counts: tuple[int, ...] | None) -> tuple[int, ...]:
        """The given counts, or the defaults of the named levels (10 for a level without one)."""
        return counts if counts is not None else tuple(self.default_counts.get(lv, 10) for lv in levels)


def _progress(spec: SuiteSpec, out: Path, quiet: bool, total: int):
    """(show(done, total, row), close()): every finished row into rows.jsonl (``rows_file``) and a
    progress bar on standard error, the row's line as its postfix (``overwrite``) or logged above it."""
    from tqdm import tqdm

    stream = (out / "rows.jsonl").open("w", encoding="utf-8") if spec.rows_file else None
    bar = tqdm(total=total, desc=spec.command, unit="scene", file=sys.stderr, disable=quiet, dynamic_ncols=True)

    def show(done, total, row):
        if stream is not None:
            stream.write(strict_json(row, indent=None) + "\n")
            stream.flush()
        bar.update(1)
        line = spec.progress_line(done, total, row)
        if spec.overwrite:
            bar.set_postfix_str(line.strip(), refresh=False)
        else:
            bar.write(line, file=sys.stderr)

    def close():
        bar.close()
        if stream is not None:
            stream.close()

    return show, close


def suite_report(spec: SuiteSpec, ckpt, out, opts, figures: bool = True, quiet: bool = False,
                 train_seconds: float | None = None, command: str | None = None, workers: int = 1) -> dict:
    """Run ``spec``'s suite with the field in ``ckpt`` (in ``workers`` processes if more than one,
    ``robotics.common.suite_workers``); write the outputs into ``out``; return suite.json's dict."""
    from robotics.common.suites import aggregate, run_suite

    out = Path(out)
    field, cfg, data = load_regime_field(ckpt, spec.regime)  # a bad checkpoint leaves no output folder
    out.mkdir(parents=True, exist_ok=True)
    levels = opts.levels_used()
    ev = spec.evaluator(field, cfg, opts)
    opts = ev.opts
    show, close = _progress(spec, out, quiet, sum(lv.count for lv in levels))
    t0 = time.perf_counter()
    try:
        if workers > 1:
            from robotics.common.suite_workers import evaluate_in_workers

            rows, plans = evaluate_in_workers(spec.evaluator, ckpt, opts, levels, workers, show)
            ev.plans.update(plans)
        else:
            rows = run_suite(levels, ev.case, ev, show)
    finally:
        close()
    seconds = {"suite": time.perf_counter() - t0}
    if train_seconds is not None:
        seconds["train"] = train_seconds
    stats = spec.stats(dataclasses.asdict(opts))
    result = {"format": spec.format, "version": 1, "checkpoint": str(Path(ckpt)), "epoch": int(data["epoch"]),
              "train_scene": cfg.scene, "options": dataclasses.asdict(opts),
              "levels": [dataclasses.asdict(lv) for lv in levels], "table": aggregate(rows, levels, stats),
              "paper": spec.paper, "rows": rows, "seconds": seconds, "workers": workers, "figures": []}
    if figures and rows:
        written, extra = spec.figures(ev, rows, out)
        result["figures"] = [p.name for p in written]
        result.update(extra)
    write_suite_files(out, result, stats, spec.title,
                      command or f"python -m robotics {spec.command} {ckpt} --out {out}")
    return result


def print_table(spec: SuiteSpec, result: dict) -> None:
    print("\n".join(table_lines(result["table"], spec.stats(result["options"]), spec.paper)))


# --- the suite commands' arguments, shared by suite / suite6d / reproduce2d / reproduce6d ------

def ints(text: str, what: str) -> tuple[int, ...]:
    try:
        return tuple(int(t) for t in text.split(",") if t.strip())
    except ValueError:
        raise ValueError(f"{what} takes comma-separated integers, got {text!r}") from None


def add_suite_arguments(p, spec: SuiteSpec, out: bool = True) -> None:
    """The suite options of ``spec`` on parser ``p``; out: also --out, --threads and --quiet (a
    reproduce command has them from training)."""
    if out:
        p.add_argument("--out", required=True, help="output directory (suite.json, table.md, figures)")
    p.add_argument("--levels", default=",".join(spec.levels), help="comma-separated difficulty levels, default "
                   + ",".join(spec.levels))
    p.add_argument("--counts", default=None, help="scenes per level, default " + ",".join(map(str, spec.counts)))
    p.add_argument("--suite-seed", type=int, default=0, help="seeds the scenes and queries of the suite (default 0)")
    spec.add_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="do not draw the figure panels")
    if out:
        p.add_argument("--threads", type=positive_int, default=1, help="torch CPU threads (default 1; per worker)")
        p.add_argument("--workers", type=positive_int, default=1,
                       help="evaluate the cases in this many processes (default 1); the rows are the same")
        p.add_argument("--quiet", action="store_true", help="no progress lines")


def suite_options(spec: SuiteSpec, args):
    """The suite options from the arguments of ``add_suite_arguments`` (validated)."""
    levels = tuple(x.strip() for x in args.levels.split(",") if x.strip())
    counts = spec.counts_for(levels, ints(args.counts, "--counts") if args.counts else None)
    opts = spec.options(args, levels, counts)
    opts.levels_used()  # validates
    # the test paths of one case, priced at every point: (count × points × n) float64 and the metric there
    paths = sum(v for k, v in dataclasses.asdict(opts).items() if k.startswith("test_") and isinstance(v, int))
    require(paths * 64 * 6 * 8.0 * 40, f"{paths} test paths per scene")
    return opts


# --- the suite and reproduce commands of a regime ------------------------------------------------

def add_suite_command(p, spec: SuiteSpec) -> None:
    """The arguments of ``spec``'s suite command (``CKPT --out DIR …``) on its subparser ``p``."""
    p.add_argument("ckpt", help=f"a {spec.regime} checkpoint (ckpt.pt)")
    add_suite_arguments(p, spec)
    p.set_defaults(run=lambda args: _suite(spec, args))


def add_reproduce_command(p, spec: SuiteSpec, host) -> None:
    """The arguments of ``spec``'s reproduce command (train, then the suite) on its subparser ``p``;
    host: the program's ``train(regime, args, scene)``, ``print_run`` and ``add_train_arguments``."""
    host.add_train_arguments(p)
    add_suite_arguments(p, spec, out=False)
    p.set_defaults(run=lambda args: _reproduce(spec, host, args))


def _suite(spec: SuiteSpec, args) -> int:
    out = Path(args.out)
    result = suite_report(spec, args.ckpt, out, suite_options(spec, args), figures=not args.no_figures,
                          quiet=args.quiet, command=args.command_line, workers=args.workers)
    spec.print_result(result, out, None)
    return 0


def _reproduce(spec: SuiteSpec, host, args) -> int:
    """Train the spec's regime on its scene (paper settings), then its suite into OUT/reproduce_dir."""
    opts = suite_options(spec, args)
    t0 = time.perf_counter()
    state, ckpt = host.train(spec.regime, args, spec.train_scene)
    train_s = time.perf_counter() - t0
    host.print_run(state, ckpt)
    out = Path(args.out) / spec.reproduce_dir
    result = suite_report(spec, ckpt, out, opts, figures=not args.no_figures, quiet=args.quiet,
                          train_seconds=train_s, command=args.command_line)
    spec.print_result(result, out, train_s)
    return 0


# --- the suite as a sweep's evaluation (``Regime.evaluate`` / ``Regime.evaluate_options``) -------

class _OptionParser:
    """argparse for ``sweep --eval key=value`` options: a bad one is a ValueError, not an exit."""

    @staticmethod
    def build(spec: SuiteSpec):
        import argparse

        class P(argparse.ArgumentParser):
            def error(self, message):  # type: ignore[override]
                raise ValueError(f"--eval: {message}")

        p = P(prog="--eval", add_help=False)
        add_suite_arguments(p, spec, out=False)
        return p


def _argv(spec: SuiteSpec, options: dict[str, str]) -> list[str]:
    """``{key: text}`` as the suite command's arguments: key → --key (underscores as dashes); a flag
    (an option without a value, e.g. no_figures) takes true/false."""
    p = _OptionParser.build(spec)
    flags = {a.dest for a in p._actions if a.nargs == 0}
    argv: list[str] = []
    for key, text in options.items():
        dest = key.replace("-", "_")
        if dest in flags:
            if text.strip().lower() not in ("1", "true", "yes", "on", "0", "false", "no", "off"):
                raise ValueError(f"--eval {key}={text}: a switch, give true or false")
            argv += [f"--{dest.replace('_', '-')}"] if text.strip().lower() in ("1", "true", "yes", "on") else []
        else:
            argv += [f"--{dest.replace('_', '-')}", text]
    return argv


def sweep_options(spec: SuiteSpec, options: dict[str, str]) -> dict:
    """``sweep --eval`` options for ``spec``'s suite (the suite command's options by name, e.g.
    levels=L1,L2 counts=3,3 suite_seed=1 no_figures=false), checked by the suite's own parser and
    option builder; returns them as given ({key: text}), since they are plain text for the task."""
    argv = _argv(spec, options)
    args = _OptionParser.build(spec).parse_args(argv)
    suite_options(spec, args)  # validates levels, counts and the regime's own options
    return dict(options)


def sweep_evaluate(spec: SuiteSpec, out_dir, ckpt, options: dict) -> dict:
    """Run ``spec``'s suite on ``ckpt`` into OUT_DIR/suite (suite.json and its tables; figures only
    with no_figures=false), options as ``sweep_options`` returns them (default: the suite command's
    defaults, no figures).  Returns {"suite": {table (per level and All, timing statistics left out),
    rows [{level, index, pass, separation}]}, "metrics": {suite.pass_rate, suite.median_separation,
    suite.strong_separation} (over all scenes), "seconds": the suite's timings}."""
    from robotics.common.suites import TABLE1, aggregate

    options = {"no_figures": "true", **options}
    args = _OptionParser.build(spec).parse_args(_argv(spec, options))
    opts = suite_options(spec, args)
    result = suite_report(spec, ckpt, Path(out_dir) / "suite", opts, figures=not args.no_figures, quiet=True)
    stats = [s for s in spec.stats(result["options"]) if not s.key.endswith(("_ms", "_seconds"))]
    levels = [lv for lv in opts.levels_used()]
    table = aggregate(result["rows"], levels, stats)
    every = table["All"]
    names = dict(zip(("suite.pass_rate", "suite.median_separation", "suite.strong_separation"),
                     (s.label for s in TABLE1)))
    rows = [{"level": r["level"], "index": r["index"], "pass": bool(r["pass"]), "separation": r.get("separation")}
            for r in result["rows"]]
    return {"suite": {"format": result["format"], "options": result["options"], "table": table, "rows": rows},
            "metrics": {k: every[label] for k, label in names.items()}, "seconds": result["seconds"]}
