"""Cost of the Rerun recording during training, as a ratio against the same run without it.

    python benchmarks/bench_recording.py [--epochs 40] [--every 10] [--regime btz3d]

Both runs train the same configuration from the same seed in this process (one torch thread):
first without observers, then with the regime's first recorder (``Regime.recorders``) writing an .rrd to a
temporary directory, its field views refreshed every ``--every`` epochs (10 is the default
cadence of a 400-epoch run).  Prints both wall times and their ratio.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import torch

from lorentz.train.checkpoint import build_field
from lorentz.cli import prepare_config
from lorentz.train.regime import get_regime, load_object
from lorentz.train.loop import new_state, train


def timed(regime: str, sets: list[str], observers_for) -> float:
    cfg = prepare_config(regime, sets, "cpu")
    state = new_state(cfg, build_field(cfg), torch.device("cpu"))
    task = get_regime(regime).make_task(cfg)
    obs = observers_for(cfg, task)
    t = time.perf_counter()
    train(state, task, obs)
    return time.perf_counter() - t


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--regime", default="btz3d")
    p.add_argument("--epochs", type=int, default=40)
    p.add_argument("--every", type=int, default=10)
    args = p.parse_args()
    torch.set_num_threads(1)
    sets = [f"epochs={args.epochs}"]
    base = timed(args.regime, sets, lambda cfg, task: [])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "train.rrd"
        factory = load_object(get_regime(args.regime).recorders[0])
        rec = timed(args.regime, sets, lambda cfg, task: [factory(path.parent, cfg, {"task": task, "rerun_every": args.every})])
        size = path.stat().st_size
    print(f"{args.regime}, {args.epochs} epochs, field views every {args.every}")
    print(f"without recording  {base:8.2f} s")
    print(f"with recording     {rec:8.2f} s   ({size / 1e6:.1f} MB .rrd)")
    print(f"ratio              {rec / base:8.3f}")


if __name__ == "__main__":
    main()
