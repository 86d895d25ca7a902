"""One training step with the readout's compiled interpolation against the same step without it, interleaved.

    python benchmarks/bench_readout_step.py [--regimes btz3d,schwarzschild4d,planar2d] [--repeats 15] [--threads 1]

Per regime the step is ``bench_floor.real_step`` (the training step as ``lorentz.train.loop.train`` takes it) on
the regime's default configuration and its first training batches, once with ``encoders.COMPILED`` (training's
interpolation by ``lorentz.field.compiled_interpolation``) and once without (the paths before: grid_sample in 2D,
the CSR product in 3D and 4D), alternating which goes first, from copies of the same weights.  Prints each
median step time, their ratio (median over pairs), and the two steps' loss and largest relative gradient
difference (float32 rounding, the compiled backward adding in another order).
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import torch

import lorentz.field.encoders as enc
from bench_floor import _rel, adam, build, real_step  # benchmarks/, beside this script


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--regimes", default="btz3d,schwarzschild4d,planar2d")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    from lorentz.train.loop import epoch_generator

    print(f"torch {torch.__version__}, {args.threads} thread(s), {args.repeats} interleaved pairs of steps")
    print(f"{'regime':<16} {'compiled ms':>12} {'before ms':>10} {'ratio':>7} {'loss rel':>9} {'grad rel':>9}")
    for name in args.regimes.split(","):
        cfg, task, field, _, _ = build(name, "small")
        clip = cfg.train.grad_clip if cfg.train.grad_clip > 0 else float("inf")
        scene = task.scene()
        batches = [task.batch(epoch_generator(cfg.train.seed, e)) for e in range(1, args.repeats + 3)]
        fields = {k: copy.deepcopy(field) for k in (True, False)}
        opts = {k: adam(f.parameters(), cfg.train.lr) for k, f in fields.items()}
        check = {}
        for k in (True, False):  # the first batch from the same weights: loss and gradients compared
            enc.COMPILED = k
            f = copy.deepcopy(field)
            loss = real_step(f, adam(f.parameters(), cfg.train.lr), scene, *batches[0], clip)
            check[k] = (loss, [p.grad for p in f.parameters()])
        times: dict[bool, list[float]] = {True: [], False: []}
        for i, (pos, neg) in enumerate(batches):
            for k in ((True, False) if i % 2 == 0 else (False, True)):
                enc.COMPILED = k
                t0 = time.perf_counter()
                real_step(fields[k], opts[k], scene, pos, neg, clip)
                if i >= 2:  # two warm-up pairs
                    times[k].append(time.perf_counter() - t0)
        enc.COMPILED = True
        ratio = statistics.median(a / b for a, b in zip(times[True], times[False]))
        grad = max(_rel(a, b) for a, b in zip(check[True][1], check[False][1]))
        ms = {k: 1e3 * statistics.median(v) for k, v in times.items()}
        loss = _rel(check[True][0], check[False][0])
        print(f"{name:<16} {ms[True]:>12.2f} {ms[False]:>10.2f} {ratio:>6.3f}× {loss:>9.1e} {grad:>9.1e}")


if __name__ == "__main__":
    main()
