"""``python -m lorentz sweep REGIME --out DIR --grid key=v1,v2,… --seeds 0-4 …``: the command's
arguments (light: nothing heavy is imported for ``--help``) and what it does."""

from __future__ import annotations

from lorentz.cli import add_config_arguments, config_file_sets
from lorentz.train.options import positive_int

BACKEND_HELP = ("local (default): worker processes on this machine; ray: Ray remote tasks, one CPU each "
                "(pip install 'lorentz[cluster]'), on a local Ray or the cluster of --address. On a cluster the "
                "tasks write DIR/<tag>/ themselves, so DIR must be on a filesystem every node mounts at the same path")


def add_arguments(p) -> None:
    """The sweep command's arguments on its subparser ``p``."""
    from lorentz.train.regime import regime_names

    p.add_argument("regime", help="one of: " + ", ".join(regime_names()))
    p.add_argument("--out", required=True, help="sweep directory: DIR/<tag>/ per point and seed (checkpoint, "
                   "result.json), DIR/results.jsonl, DIR/report.html, DIR/sweep.json")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,…|NAME",
                   help="one swept key and its values (split on ; instead when a value holds commas, e.g. "
                   "grid_shape=6,6,6;8,8,8), or a named grid of the paper's tables: decay (btz3d), lc "
                   "(schwarzschild4d); repeat for a cartesian product")
    p.add_argument("--seeds", default="0", help="training seeds: a range 0-4 or a list 0,2,5 (default 0)")
    add_config_arguments(p)
    p.add_argument("--eval", dest="eval_options", action="append", default=[], metavar="KEY=VALUE",
                   help="an option of the regime's evaluation: the validator's resolution, slices, seed, paths, t "
                   "(btz3d, schwarzschild4d), the suite's levels, counts, suite_seed, … (planar2d, manipulator6d)")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help=BACKEND_HELP)
    p.add_argument("--address", default=None, metavar="auto|ray://HOST:10001",
                   help="with --backend ray: the Ray cluster to join (passed to ray.init); without it, a local Ray "
                   "with --workers CPUs")
    p.add_argument("--workers", type=positive_int, default=None, help="tasks at once (default 2; with --address, "
                   "the cluster's CPUs)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-report", action="store_true", help="do not write DIR/report.html")


def eval_options(items: list[str]) -> dict[str, str]:
    """``--eval key=value`` items as {key: value} (ValueError, one line, for one without =)."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--eval takes key=value, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def prepare(args):
    """(sweep, tasks, configs) from the parsed arguments, every value checked (``grid.build_sweep``)."""
    from lorentz.sweep.grid import build_sweep, parse_seeds

    seeds = parse_seeds(args.seeds)
    sets = config_file_sets(args.config, args.regime) + list(args.sets)
    if args.address is not None and args.backend != "ray":
        raise ValueError("--address is for --backend ray")
    return build_sweep(args.regime, list(args.grid), seeds, sets, eval_options(args.eval_options), args.out)


def summary_lines(lines: list[dict]) -> list[str]:
    """One line per task: tag, status, separation, and the verdict or the suite's pass rate."""
    out = []
    for ln in lines:
        ev = ln.get("evaluation") or {}
        sep = (ln.get("metrics") or {}).get("separation")
        extra = (ev.get("verdicts") or {}).get("verdict")
        if extra is None and "suite.pass_rate" in (ev.get("metrics") or {}):
            extra = f"pass {ev['metrics']['suite.pass_rate']:.0f}%"
        text = ln["error"] if ln["status"] != "done" else (
            f"sep {sep:.3g}×" if isinstance(sep, (int, float)) else "sep —") + (f"  {extra}" if extra else "")
        out.append(f"{ln['tag']:<32} {ln['status']:<8} {text}")
    return out


def run(args) -> int:
    """The sweep command: run it, print one line per task and where the results are; exit status 0
    when every task is done, 1 when one failed (its one-line error is in results.jsonl)."""
    from pathlib import Path

    from lorentz.sweep.engine import RESULTS, run_sweep

    sweep, tasks, configs = prepare(args)
    res = run_sweep(sweep, tasks, configs, args.out, backend=args.backend, workers=args.workers, address=args.address,
                    quiet=args.quiet, report=not args.no_report)
    print("\n".join(summary_lines(res["lines"])))
    out = Path(args.out)
    print(f"{res['ran']} run, {res['skipped']} already done, {res['failed']} not done; {res['seconds']:.1f} s")
    print(f"results    {out / RESULTS}" + ("" if args.no_report else f"\nreport     {out / 'report.html'}"))
    return 1 if res["failed"] else 0
