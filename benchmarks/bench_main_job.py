"""The README's main job end to end, phase by phase, against its pure training steps in the same run.

    python benchmarks/bench_main_job.py [--regime btz3d] [--epochs 400] [--json OUT.json]

Phases, each a fresh process as a user runs it (one torch thread):
  pure steps     400 training steps in this process: batch, encode, costs, loss, backward, Adam;
                 no held-out evaluation, no observers (the floor the job is measured against), timed
                 before the commands and again after them; the baseline is the mean of the two
  train only     ``python -m lorentz train REGIME --no-rerun --no-report`` (steps + evaluation +
                 checkpoints + start-up)
  train          ``python -m lorentz train REGIME`` as the README runs it (+ Rerun recording + report.html)
  validator      ``python -m analysis.horizon OUT/ckpt.pt --html OUT/analysis.html``
  import torch   ``python -c "import torch"``: the start-up each of the job's two processes pays before
                 its own work (the median of three)
The job is ``train`` + ``validator``; the target (issue 14) is ≤ 40 s and ≤ 1.5× the pure steps.
Where the rest of the time goes: each training run's wall time less its own steps (Σ step_seconds
of its checkpoint) is its overhead; the bare run's is evaluation, checkpoints and start-up, the
difference between the two runs' overheads is recording and report.html.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

from lorentz.train.loop import adam, batch_costs, epoch_generator
from lorentz.train.loss import causal_contrastive_loss
from lorentz.train.regime import get_regime

TARGET_SECONDS, TARGET_RATIO = 40.0, 1.5


def pure_steps(regime: str, epochs: int) -> float:
    reg = get_regime(regime)
    cfg = reg.default()
    task, field = reg.make_task(cfg), reg.make_field(cfg)
    opt = adam(field.parameters(), cfg.train.lr)
    t0 = time.perf_counter()
    for e in range(1, epochs + 1):
        pos, neg = task.batch(epoch_generator(cfg.train.seed, e))
        cp, cn = batch_costs(field, field.encode(), pos, neg)
        loss = causal_contrastive_loss(cp, cn)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    return time.perf_counter() - t0


def step_seconds(ckpt: Path) -> float:
    """The training steps' own time in a finished run: Σ step_seconds over its history."""
    return sum(h["step_seconds"] for h in torch.load(ckpt, weights_only=True)["history"])


def timed(cmd: list[str]) -> float:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    dt = time.perf_counter() - t0
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {(res.stderr.strip().splitlines() or ['?'])[-1]}")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--regime", default="btz3d", help="regime to train (default btz3d, the README's main job)")
    ap.add_argument("--epochs", type=int, default=400, help="training epochs (default 400, the paper's)")
    ap.add_argument("--train-only", action="store_true", help="only the pure steps and the training command "
                    "(e.g. the 4D target: 400 epochs ≤ 90 s)")
    ap.add_argument("--json", default=None, metavar="OUT", help="also write the figures as JSON")
    args = ap.parse_args()
    torch.set_num_threads(1)
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        bare, full = Path(tmp) / "bare", Path(tmp) / "full"
        ep = ["--set", f"train.epochs={args.epochs}", "--quiet"]
        rows = {"pure steps, before": pure_steps(args.regime, args.epochs)}
        if not args.train_only:
            rows["train only"] = timed([py, "-m", "lorentz", "train", args.regime, "--out", str(bare), "--no-rerun",
                                        "--no-report", *ep])
        rows["train"] = timed([py, "-m", "lorentz", "train", args.regime, "--out", str(full), *ep])
        if not args.train_only:
            rows["validator"] = timed([py, "-m", "analysis.horizon", str(full / "ckpt.pt"), "--html",
                                       str(full / "analysis.html")])
            rows["import torch (one process)"] = sorted(timed([py, "-c", "import torch"]) for _ in range(3))[1]
        steps = step_seconds(full / "ckpt.pt")
        bare_steps = None if args.train_only else step_seconds(bare / "ckpt.pt")
    # the host's speed drifts (by 2× within the hour here): the baseline is the mean of the pure steps
    # timed before and after the commands, both shown
    rows["pure steps, after"] = pure_steps(args.regime, args.epochs)
    rows["pure steps"] = base = 0.5 * (rows["pure steps, before"] + rows["pure steps, after"])
    print(f"{args.regime}, {args.epochs} epochs, one torch thread")
    print(f"{'phase':<34}{'seconds':>9}{'× pure steps':>14}")
    for k, v in rows.items():
        print(f"{k:<34}{v:9.2f}{v / base:14.2f}")
    if args.train_only:
        if args.json:
            Path(args.json).write_text(json.dumps({"regime": args.regime, "epochs": args.epochs, "seconds": rows,
                                                   "steps_inside_train": steps}, indent=2, allow_nan=False))
        return
    job = rows["train"] + rows["validator"]
    # each run's own steps taken out of its own wall time, so that a slower stretch of steps in one
    # run (a shared machine) is not counted as the other run's overhead
    rest_bare, rest_full = rows["train only"] - bare_steps, rows["train"] - steps
    extra = {"steps inside train (step_seconds)": steps,
             "evaluation, checkpoints, start-up": rest_bare,
             "recording + report.html": rest_full - rest_bare}
    for k, v in extra.items():
        print(f"  {k:<32}{v:9.2f}{v / base:14.2f}")
    ok = job <= TARGET_SECONDS and job <= TARGET_RATIO * base
    print(f"{'main job (train + validator)':<34}{job:9.2f}{job / base:14.2f}   target ≤ {TARGET_SECONDS:g} s and "
          f"≤ {TARGET_RATIO:g}×: {'met' if ok else 'not met'}")
    if args.json:
        Path(args.json).write_text(json.dumps({"regime": args.regime, "epochs": args.epochs, "seconds": rows,
                                               "breakdown": extra, "job": job, "ratio": job / base, "met": ok},
                                              indent=2, allow_nan=False))


if __name__ == "__main__":
    main()
