"""torch.compile (inductor, CPU) of one regime's training forward — scene encoding, path costs and the
loss — against the same step eager, in one process, one torch thread.

    python benchmarks/bench_compile.py REGIME [--steps 11]

Prints the eager step's median, the first compiled step's wall time (compilation included) and the
compiled step's median.  Why it exists (issue 14): the btz3d and planar2d steps sit 2.5–2.8× their
FLOP floors because of per-operation overhead of small kernels (``bench_floor.py``), the case
kernel fusion is for; this says what fusion buys and what it costs at the start of a run.  Not
used by training: see ``reports/bench_compile.txt`` for the measured figures.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from bench_floor import ALL_REGIMES, build  # noqa: E402

from lorentz.train.loop import adam, batch_costs, epoch_generator  # noqa: E402
from lorentz.train.loss import causal_contrastive_loss  # noqa: E402


def forward(field, scene, pos, neg):
    fmap = field.encode(scene)
    cp, cn = batch_costs(field, fmap, pos, neg)
    return causal_contrastive_loss(cp, cn)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("regime", choices=ALL_REGIMES, help="the regime whose default step is timed")
    ap.add_argument("--steps", type=int, default=11, help="timed steps each way (median of all but the first two)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    cfg, task, field, _, _ = build(args.regime, "small")
    scene = task.scene()
    batches = [task.batch(epoch_generator(cfg.train.seed, e)) for e in range(1, args.steps + 1)]
    clip = cfg.train.grad_clip if cfg.train.grad_clip > 0 else float("inf")
    opt = adam(field.parameters(), cfg.train.lr)

    def step(fwd, pos, neg):
        loss = fwd(field, scene, pos, neg)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(field.parameters(), clip)
        opt.step()

    def median_ms(fwd) -> float:
        times = []
        for pos, neg in batches:
            t0 = time.perf_counter()
            step(fwd, pos, neg)
            times.append(time.perf_counter() - t0)
        return 1e3 * statistics.median(times[2:])

    eager = median_ms(forward)
    print(f"{args.regime}: eager step median {eager:.1f} ms", flush=True)
    compiled = torch.compile(forward)
    t0 = time.perf_counter()
    step(compiled, *batches[0])
    print(f"{args.regime}: first compiled step (compilation included) {time.perf_counter() - t0:.1f} s", flush=True)
    comp = median_ms(compiled)
    print(f"{args.regime}: compiled step median {comp:.1f} ms = {comp / eager:.2f}× eager", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
