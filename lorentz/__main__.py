"""python -m lorentz train REGIME --out DIR [--set key=value …] | scan decay|lc --out DIR | config REGIME"""

from __future__ import annotations

import argparse

from lorentz.cli import Parser, add_train_arguments, guarded, run_training, summary_lines, train_options
from lorentz.train.config import describe
from lorentz.train.regime import get_regime, regime_names


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="python -m lorentz", description=__doc__, version=True)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a regime")
    t.add_argument("regime", help="one of: " + ", ".join(regime_names()))
    add_train_arguments(t)
    s = sub.add_parser("scan", help="the paper's scans: decay (Table 2, 3D) or lc (Table 3, 4D)")
    s.add_argument("kind", choices=["decay", "lc"])
    s.add_argument("--out", required=True)
    s.add_argument("--seeds", default="0", help="comma-separated seeds, e.g. 0,1,2")
    s.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    s.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    c = sub.add_parser("config", help="print a regime's default configuration")
    c.add_argument("regime")
    return p


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise ValueError(f"--seeds takes comma-separated integers, got {text!r}") from None
    if not seeds or min(seeds) < 0:
        raise ValueError(f"--seeds takes comma-separated integers >= 0, got {text!r}")
    return seeds


@guarded
def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "config":
        for k, v in describe(get_regime(args.regime).default()):
            print(f"{k:<28} {v}")
        return 0
    if args.command == "train":
        import torch

        torch.set_num_threads(max(1, args.threads))
        get_regime(args.regime)
        options = train_options(args)
        state, ckpt = run_training(args.regime, args.out, args.sets, resume=args.resume, force=args.force,
                                   device=args.device, quiet=args.quiet, options=options)
        print("\n".join(summary_lines(state, ckpt)))
        if options["rerun"] and (ckpt.parent / "train.rrd").exists():
            print(f"recording  {ckpt.parent / 'train.rrd'} (open: rerun {ckpt.parent / 'train.rrd'})")
        if options["report"] and (ckpt.parent / "report.html").exists():
            print(f"report     {ckpt.parent / 'report.html'}")
        print(f"validate: python -m analysis.horizon {ckpt}")
        return 0
    from lorentz.scan import run_scan, table_lines

    if args.workers < 1:
        raise ValueError("--workers must be at least 1")

    rows = run_scan(args.kind, args.out, _seeds(args.seeds), args.workers, args.sets)
    print("\n".join(table_lines(args.kind, rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
