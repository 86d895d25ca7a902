"""Start-up of every command: ``--help`` wall time, against the bare interpreter in the same run.

    python benchmarks/bench_cli.py [--repeats 3] [--json OUT.json]

Each command runs as a fresh process, as a user types it; the figure is the median of
``--repeats`` runs, and the ratio is against ``python -c pass`` (the floor no command can beat).
Target (issue 14): every ``--help`` within 0.5 s, i.e. torch, sympy, scipy and rerun load only
where a command uses them.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET_SECONDS = 0.5
PY = sys.executable
COMMANDS = {
    "lorentz --help": ["-m", "lorentz", "--help"],
    "lorentz train --help": ["-m", "lorentz", "train", "--help"],
    "lorentz scan --help": ["-m", "lorentz", "scan", "--help"],
    "robotics --help": ["-m", "robotics", "--help"],
    "robotics suite --help": ["-m", "robotics", "suite", "--help"],
    "robotics plan6d --help": ["-m", "robotics", "plan6d", "--help"],
    "analysis.horizon --help": ["-m", "analysis.horizon", "--help"],
    "analysis.report --help": ["-m", "analysis.report", "--help"],
}


def wall(args: list[str], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = subprocess.run([PY, *args], capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if res.returncode != 0:
            raise SystemExit(f"{' '.join(args)} failed: {(res.stderr.strip().splitlines() or ['?'])[-1]}")
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3, help="runs per command; the median is reported (default 3)")
    ap.add_argument("--json", default=None, metavar="OUT", help="also write the figures as JSON")
    args = ap.parse_args()
    base = wall(["-c", "pass"], args.repeats)
    rows = {name: wall(cmd, args.repeats) for name, cmd in COMMANDS.items()}
    print(f"{'command':<28}{'seconds':>9}{'× python -c pass':>18}")
    print(f"{'python -c pass':<28}{base:9.3f}{1.0:18.1f}")
    for k, v in rows.items():
        print(f"{k:<28}{v:9.3f}{v / base:18.1f}{'' if v <= TARGET_SECONDS else '   over 0.5 s'}")
    ok = all(v <= TARGET_SECONDS for v in rows.values())
    print(f"every --help ≤ {TARGET_SECONDS} s: {'met' if ok else 'not met'} (slowest {max(rows.values()):.3f} s)")
    if args.json:
        Path(args.json).write_text(json.dumps({"interpreter": base, "seconds": rows, "met": ok}, indent=2,
                                              allow_nan=False))


if __name__ == "__main__":
    main()
