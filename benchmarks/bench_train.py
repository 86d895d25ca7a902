"""Time one training epoch of the 3D (and 4D) regime against a straightforward implementation
of the same equations, in one run, and print the ratio.

Ours:      float32 CNN/MLP, float64 assembly from one eigendecomposition (cartan_exp with
           its Daleckii–Krein backward), positive and negative paths in one batch.
Baseline:  everything float64, ‖H‖ by torch.linalg.matrix_norm(ord=2), E by
           torch.linalg.matrix_exp, positive and negative paths evaluated separately.

    python benchmarks/bench_train.py [--epochs 20] [--regimes btz3d,schwarzschild4d] [--threads 1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from lorentz.geometry.basis import assemble
from lorentz.train.checkpoint import build_field
from lorentz.geometry.clamp import cartan_factor
from lorentz.train.config import apply_overrides
from lorentz.train.loss import causal_contrastive_loss
from lorentz.geometry.cost import midpoints_and_steps, segment_costs
from lorentz.train.regime import get_regime
from lorentz.train.loop import adam, batch_costs, epoch_generator


def straightforward_metric(field, fmap, x):
    t = field.coefficients(x, fmap)
    H = assemble(t, field.cfg.n)
    s = torch.linalg.matrix_norm(H, ord=2)
    L = field.cfg.clamp.scale(field.spatial_radius(x))
    E = torch.linalg.matrix_exp(cartan_factor(s, L)[..., None, None] * H)
    eta = field.sig.eta(torch.float64)
    return E.transpose(-1, -2) @ eta @ E


def straightforward_step(field, opt, pos, neg):
    costs = []
    for paths in (pos, neg):
        fmap = field.encode()
        mids, steps = midpoints_and_steps(paths)
        costs.append(segment_costs(straightforward_metric(field, fmap, mids), steps).sum(-1))
    loss = causal_contrastive_loss(*costs)
    opt.zero_grad()
    loss.backward()
    opt.step()
    return float(loss.detach())


def our_step(field, opt, pos, neg):
    fmap = field.encode()
    cp, cn = batch_costs(field, fmap, pos, neg)
    loss = causal_contrastive_loss(cp, cn)
    opt.zero_grad()
    loss.backward()
    opt.step()
    return float(loss.detach())


def time_epochs(step, field, task, epochs, seed):
    opt = adam(field.parameters(), 3e-3)
    batches = [task.batch(epoch_generator(seed, e)) for e in range(1, epochs + 2)]
    step(field, opt, *batches[0])  # warm-up
    times = []
    for b in batches[1:]:
        t0 = time.perf_counter()
        step(field, opt, *b)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--epochs", type=int, default=20)
    ap.add_argument("--regimes", default="btz3d,schwarzschild4d")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} thread(s), median of {args.epochs} epochs (training step only)")
    print(f"{'regime':<16} {'ours s/epoch':>13} {'baseline s/epoch':>17} {'speed-up':>9}")
    for name in args.regimes.split(","):
        regime = get_regime(name)
        cfg = regime.default()
        ours = build_field(cfg)
        base_cfg = apply_overrides(cfg, ["network_dtype=float64"])
        base = build_field(base_cfg)
        task = regime.make_task(cfg)
        t_ours = time_epochs(our_step, ours, task, args.epochs, 0)
        t_base = time_epochs(straightforward_step, base, task, args.epochs, 0)
        print(f"{name:<16} {t_ours:>13.4f} {t_base:>17.4f} {t_base / t_ours:>8.2f}×")


if __name__ == "__main__":
    main()
