"""python -m lorentz train REGIME --out DIR [--set key=value …] | sweep REGIME --out DIR --grid key=v1,v2 --seeds 0-4 |
reproduce --out DIR [--seeds 0-4] | scan decay|lc --out DIR | config REGIME"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time

from lorentz.cli import (Parser, add_config_arguments, add_json_argument, add_train_arguments, config_file_sets,
                         config_text, guarded, run_training, summary_lines, train_options, write_summary)
from lorentz.sweep.command import add_arguments as add_sweep_arguments
from lorentz.sweep.reproduce.command import add_arguments as add_reproduce_arguments
from lorentz.train.files import require_writable
from lorentz.train.regime import get_regime, regime_names


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="python -m lorentz", description=__doc__, version=True)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a regime")
    t.add_argument("regime", help="one of: " + ", ".join(regime_names()))
    add_train_arguments(t)
    add_json_argument(t)
    w = sub.add_parser("sweep", help="train and evaluate a grid of configuration keys × seeds, on local workers or Ray")
    add_sweep_arguments(w)
    r = sub.add_parser("reproduce", help="all of the paper's tables over seeds, through the sweep engine, and one page")
    add_reproduce_arguments(r)
    s = sub.add_parser("scan", help="the paper's scans: decay (Table 2, 3D) or lc (Table 3, 4D)")
    s.add_argument("kind", choices=["decay", "lc"], help="decay: Table 2 (btz3d, w × r_tr); lc: Table 3 "
                   "(schwarzschild4d, L_c)")
    s.add_argument("--out", required=True, help="scan directory: one run directory per point and seed, and scan.json")
    s.add_argument("--seeds", default="0", help="training seeds: a list 0,1,2 or a range 0-4")
    s.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    add_config_arguments(s)
    c = sub.add_parser("config", help="print a regime's configuration keys: type, default, choices and meaning")
    c.add_argument("regime", help="one of: " + ", ".join(regime_names()))
    c.add_argument("--json", action="store_true", help="print one JSON object {key: {type, default, choices, help}}")
    return p


def _train(args) -> int:
    import torch

    torch.set_num_threads(max(1, args.threads))
    get_regime(args.regime)
    options = train_options(args)
    sets = config_file_sets(args.config, args.regime) + list(args.sets)
    if args.json_out not in (None, "-"):
        require_writable(args.json_out, "--json")
    stdout = sys.stdout
    # with --json -, standard output carries the JSON alone: every other line goes to standard error
    quiet_out = contextlib.redirect_stdout(sys.stderr) if args.json_out == "-" else contextlib.nullcontext()
    with quiet_out:
        t0 = time.perf_counter()
        state, ckpt = run_training(args.regime, args.out, sets, resume=args.resume, force=args.force,
                                   device=args.device, quiet=args.quiet, options=options)
        seconds = time.perf_counter() - t0
        print("\n".join(summary_lines(state, ckpt)))
        if options["rerun"] and (ckpt.parent / "train.rrd").exists():
            print(f"recording  {ckpt.parent / 'train.rrd'} (open: rerun {ckpt.parent / 'train.rrd'})")
        if options["report"] and (ckpt.parent / "report.html").exists():
            print(f"report     {ckpt.parent / 'report.html'}")
        print(f"validate: python -m analysis.horizon {ckpt}")
    if args.json_out is not None:
        write_summary(args.json_out, state, ckpt, seconds, stdout)
    return 0


@guarded
def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "config":
        print(config_text(args.regime, as_json=args.json))
        return 0
    if args.command == "train":
        return _train(args)
    if args.command == "sweep":
        from lorentz.sweep.command import run

        return run(args)
    if args.command == "reproduce":
        from lorentz.sweep.reproduce.command import run as reproduce

        return reproduce(args)
    from lorentz.scan import REGIMES, run_scan, table_lines
    from lorentz.sweep.grid import build_sweep, parse_seeds

    if args.workers < 1:
        raise ValueError("--workers must be at least 1")
    seeds = parse_seeds(args.seeds)
    extra = config_file_sets(args.config, REGIMES[args.kind]) + list(args.sets)
    build_sweep(REGIMES[args.kind], [args.kind], seeds, extra)  # a bad key or value is refused before any worker starts
    rows = run_scan(args.kind, args.out, list(seeds), args.workers, extra)
    print("\n".join(table_lines(args.kind, rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
