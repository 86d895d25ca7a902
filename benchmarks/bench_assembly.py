"""The metric assembly H ↦ G = exp(H̃) η exp(H̃) forward and backward, by the compiled loops against the tensor path.

    python benchmarks/bench_assembly.py [--repeats 21] [--threads 1]

Per case (each regime's n, signature and training batch: btz3d 9,600 3×3 Lorentzian, schwarzschild4d 9,600 4×4,
manipulator6d 4,560 6×6 Riemannian), ``lorentz.geometry.metric.clamped_metric`` with a gradient to H, once with
``symexp.COMPILED`` (``lorentz.geometry.compiled_cartan``) and once without, interleaved, from the same random H
(scale 1) and clamp bound L = 6, with the same cotangent on G.  Prints the two median times, their ratio (median
over pairs) and the largest relative difference of G and of ∂/∂H.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

import lorentz.geometry.symexp as symexp
from lorentz.geometry.metric import clamped_metric
from lorentz.geometry.signature import from_name

CASES = (("btz3d", 3, "lorentzian", 9600), ("schwarzschild4d", 4, "lorentzian", 9600),
         ("manipulator6d", 6, "riemannian", 4560))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=21, help="timed pairs (default 21; three more warm up)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} thread(s), {args.repeats} interleaved pairs, forward + backward")
    print(f"{'case':<34} {'compiled ms':>12} {'tensor ms':>10} {'ratio':>7} {'G rel':>8} {'dH rel':>8}")
    for name, n, signature, N in CASES:
        sig = from_name(signature, n)
        g = torch.Generator().manual_seed(0)
        A = torch.randn(N, n, n, dtype=torch.float64, generator=g)
        H0, W = 0.5 * (A + A.mT), torch.randn(N, n, n, dtype=torch.float64, generator=g)
        L = torch.full((N,), 6.0, dtype=torch.float64)

        def run(compiled: bool):
            symexp.COMPILED = compiled
            H = H0.clone().requires_grad_(True)
            t0 = time.perf_counter()
            G = clamped_metric(H, L, sig)[0]
            (G * W).sum().backward()
            return time.perf_counter() - t0, G.detach(), H.grad

        times: dict[bool, list[float]] = {True: [], False: []}
        for i in range(args.repeats + 3):
            for k in ((True, False) if i % 2 == 0 else (False, True)):
                dt, _, _ = run(k)
                if i >= 3:
                    times[k].append(dt)
        (_, Ga, da), (_, Gb, db) = run(True), run(False)
        symexp.COMPILED = True
        ratio = statistics.median(a / b for a, b in zip(times[True], times[False]))
        rel = [float((x - y).abs().max() / y.abs().max()) for x, y in ((Ga, Gb), (da, db))]
        ms = {k: 1e3 * statistics.median(v) for k, v in times.items()}
        label = f"{name}: {N:,} {n}×{n} {signature}"
        print(f"{label:<34} {ms[True]:>12.2f} {ms[False]:>10.2f} {ratio:>6.3f}× {rel[0]:>8.1e} {rel[1]:>8.1e}")


if __name__ == "__main__":
    main()
