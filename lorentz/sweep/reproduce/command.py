"""``python -m lorentz reproduce --out DIR [--seeds 0-4] [--parts 2d,6d,3d,4d] [--backend …]``: the
command's arguments (light: nothing heavy is imported for ``--help``) and what it does."""

from __future__ import annotations

from lorentz.sweep.command import BACKEND_HELP
from lorentz.train.options import positive_int

DEFAULT_PUBLISH = "reports/paper"


def add_arguments(p) -> None:
    """The reproduce command's arguments on its subparser ``p``."""
    p.add_argument("--out", required=True, help="reproduction directory: one sweep directory per part's sweep "
                   "(e.g. DIR/planar2d, DIR/btz3d_decay, DIR/sch4d_static), DIR/index.html, DIR/paper.json, "
                   "DIR/reproduce.json (the plan and the sweeps' wall times); rerun to resume")
    p.add_argument("--seeds", default="0-4", help="training seeds: a range 0-4 or a list 0,2,5 (default 0-4); the "
                   "robot tables and the headline cells get them all, the other cells the first three")
    p.add_argument("--parts", default=None, metavar="2d,6d,3d,4d",
                   help="the parts to run, comma-separated (default: every part the regimes declare: 2d, 6d, 3d, 4d)")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help=BACKEND_HELP)
    p.add_argument("--address", default=None, metavar="auto|ray://HOST:10001",
                   help="with --backend ray: the Ray cluster to join; without it, a local Ray with --workers CPUs")
    p.add_argument("--workers", type=positive_int, default=None, help="tasks at once (default 2; with --address, "
                   "the cluster's CPUs)")
    p.add_argument("--publish", action="store_true", help=f"also copy index.html and paper.json to --to "
                   f"(default {DEFAULT_PUBLISH}) at the end")
    p.add_argument("--page-only", action="store_true", help="run nothing: write the page and JSON from what DIR "
                   "holds now (a running or stopped reproduction gives a partial page), and copy them to --to if given")
    p.add_argument("--to", default=None, metavar="DIR", help=f"where --publish / --page-only copy the page and JSON "
                   f"(--publish: default {DEFAULT_PUBLISH})")
    p.add_argument("--quiet", action="store_true", help="no progress bars (the part and sweep lines remain)")


def run(args) -> int:
    """The reproduce command: check the parts and seeds (one line, exit 2, for a bad one), run every
    sweep, write the page; exit status 0 when every task is done, 1 when one is not."""
    from pathlib import Path

    from lorentz.sweep.grid import parse_seeds
    from lorentz.sweep.reproduce.plan import choose_parts, paper_parts

    if args.address is not None and args.backend != "ray":
        raise ValueError("--address is for --backend ray")
    seeds = parse_seeds(args.seeds)
    parts = choose_parts(args.parts, paper_parts())
    if args.page_only:
        from lorentz.sweep.reproduce.page import write_paper

        if not Path(args.out).is_dir():
            raise FileNotFoundError(f"--out {args.out}: no such directory (nothing to make a page of)")
        page = write_paper(args.out, args.to)
        done = sum(s["done"] for p in page["paper"]["parts"] for s in p["sweeps"])
        tasks = sum(s["tasks"] for p in page["paper"]["parts"] for s in p["sweeps"])
        print(f"{done} of {tasks} tasks done; page {page['html']}" + (f" (and {page['published']})"
                                                                        if page["published"] else ""))
        return 0
    from lorentz.sweep.reproduce.run import run_reproduction

    publish = (args.to or DEFAULT_PUBLISH) if args.publish else None
    res = run_reproduction(parts, args.out, seeds, backend=args.backend, workers=args.workers, address=args.address,
                           quiet=args.quiet, publish=publish)
    print(f"{res['ran']} run, {res['skipped']} already done, {res['failed']} not done; {res['seconds']:.1f} s")
    return 1 if res["failed"] else 0
