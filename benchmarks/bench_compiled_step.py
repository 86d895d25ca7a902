"""One training step with one of the library's compiled loops against the same step without it, interleaved.

    python benchmarks/bench_compiled_step.py [--switch readout|cartan] [--regimes btz3d,schwarzschild4d,planar2d]
                                             [--repeats 15] [--threads 1]

The switches (each a module flag the library reads at every call):
  readout   ``lorentz.field.encoders.COMPILED``: training's interpolation by ``lorentz.field.compiled_interpolation``
            against the paths before (grid_sample in 2D, the CSR product in 3D and 4D);
  cartan    ``lorentz.geometry.symexp.COMPILED``: the 3×3 clamped exponential by ``lorentz.geometry.compiled_cartan``
            against its closed form as tensor operations (btz3d only: other n do not take it).

Per regime the step is ``bench_floor.real_step`` (the training step as ``lorentz.train.loop.train`` takes it) on
the regime's default configuration and its first training batches, once with the switch on and once off,
alternating which goes first, from copies of the same weights.  Prints each median step time, their ratio (median
over pairs), and the two steps' loss and largest relative gradient difference (rounding: float32 networks, the
compiled loops adding in another order).
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import torch

import lorentz.field.encoders as enc
import lorentz.geometry.symexp as symexp
from bench_floor import _rel, adam, build, real_step  # benchmarks/, beside this script


SWITCHES = {"readout": enc, "cartan": symexp}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--switch", choices=tuple(SWITCHES), default="readout", help="which compiled loops to time "
                    "against the path without them (default readout)")
    ap.add_argument("--regimes", default=None, help="comma-separated regimes (default: btz3d,schwarzschild4d,"
                    "planar2d for readout, btz3d for cartan)")
    ap.add_argument("--repeats", type=int, default=15, help="timed pairs of steps (default 15)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    args = ap.parse_args()
    module = SWITCHES[args.switch]
    regimes = args.regimes or ("btz3d" if args.switch == "cartan" else "btz3d,schwarzschild4d,planar2d")
    torch.set_num_threads(args.threads)
    from lorentz.train.loop import epoch_generator

    print(f"torch {torch.__version__}, {args.threads} thread(s), {args.repeats} interleaved pairs of steps, "
          f"switch {module.__name__}.COMPILED")
    print(f"{'regime':<16} {'compiled ms':>12} {'before ms':>10} {'ratio':>7} {'loss rel':>9} {'grad rel':>9}")
    for name in regimes.split(","):
        cfg, task, field, _, _ = build(name, "small")
        clip = cfg.train.grad_clip if cfg.train.grad_clip > 0 else float("inf")
        scene = task.scene()
        batches = [task.batch(epoch_generator(cfg.train.seed, e)) for e in range(1, args.repeats + 3)]
        fields = {k: copy.deepcopy(field) for k in (True, False)}
        opts = {k: adam(f.parameters(), cfg.train.lr) for k, f in fields.items()}
        check = {}
        for k in (True, False):  # the first batch from the same weights: loss and gradients compared
            module.COMPILED = k
            f = copy.deepcopy(field)
            loss = real_step(f, adam(f.parameters(), cfg.train.lr), scene, *batches[0], clip)
            check[k] = (loss, [p.grad for p in f.parameters()])
        times: dict[bool, list[float]] = {True: [], False: []}
        for i, (pos, neg) in enumerate(batches):
            for k in ((True, False) if i % 2 == 0 else (False, True)):
                module.COMPILED = k
                t0 = time.perf_counter()
                real_step(fields[k], opts[k], scene, pos, neg, clip)
                if i >= 2:  # two warm-up pairs
                    times[k].append(time.perf_counter() - t0)
        module.COMPILED = True
        ratio = statistics.median(a / b for a, b in zip(times[True], times[False]))
        grad = max(_rel(a, b) for a, b in zip(check[True][1], check[False][1]))
        ms = {k: 1e3 * statistics.median(v) for k, v in times.items()}
        loss = _rel(check[True][0], check[False][0])
        print(f"{name:<16} {ms[True]:>12.2f} {ms[False]:>10.2f} {ratio:>6.3f}× {loss:>9.1e} {grad:>9.1e}")


if __name__ == "__main__":
    main()
