"""The readout's n-linear interpolation, forward and backward to the feature map, by its code paths in one
run: the 2^d corner gathers, the CSR product, torch's grid_sample (2D and 3D) and the compiled loops (training,
``lorentz.field.compiled_interpolation``), at
each regime's training batch (2D: 64² grid, 15,360 points; 3D: 12³, 9,600; 4D: 12⁴, 9,600), 20
features, points without gradient: forward and backward to the feature map (training; the library
takes the compiled loops), then forward alone at the training batch and
at 448 points, what one call of the horizon finder evaluates (validation, planning, recording; the
library takes grid_sample in 2D and 3D).  Prints each path's median time and its ratio to the
gathers, and the largest difference between the paths' outputs.

    python benchmarks/bench_interpolation.py [--repeats 30] [--threads 1]
"""

from __future__ import annotations

import argparse

import torch

import lorentz.field.encoders as enc
from bench_conv import median_ms  # benchmarks/, beside this script

CASES = [("2D", (20, 64, 64), 15360), ("3D", (20, 12, 12, 12), 9600), ("4D", (20, 12, 12, 12, 12), 9600)]


def interpolate(path: str, fmap: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """One path, whatever the library's choice for this grid would be."""
    if path == "grid_sample":
        return enc._grid_sample(fmap, x, -1.0, 1.0)
    if path == "compiled":
        from lorentz.field.compiled_interpolation import CompiledInterpolation
        return CompiledInterpolation.apply(fmap, x, -1.0, 1.0)
    enc.GRID_SAMPLE, enc.SPARSE_PRODUCT, enc.COMPILED = False, path == "csr", False
    try:
        return enc.multilinear_interpolate(fmap, x, -1.0, 1.0)
    finally:
        enc.GRID_SAMPLE, enc.SPARSE_PRODUCT, enc.COMPILED = True, True, True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} thread(s), median of {args.repeats}")
    print(f"{'grid':<5} {'points':>6} {'pass':<17} {'path':<12} {'ms':>8} {'× gathers':>10} {'max |diff|':>11}")
    for backward in (True, False):
        for name, shape, points in CASES:
            for P in ((points,) if backward else (points, 448)):
                g = torch.Generator().manual_seed(0)
                fmap = torch.randn(*shape, generator=g, requires_grad=backward)
                x = torch.rand(P, len(shape) - 1, generator=g) * 2.2 - 1.1  # a few points outside the box
                paths = (["gathers", "csr"] + (["grid_sample"] if len(shape) - 1 in (2, 3) else [])
                         + (["compiled"] if backward else []))
                ref = interpolate("gathers", fmap, x).detach()
                base = None
                for path in paths:
                    diff = (interpolate(path, fmap, x).detach() - ref).abs().max().item()
                    run = (lambda: interpolate(path, fmap, x).square().sum().backward()) if backward else \
                        (lambda: interpolate(path, fmap, x))
                    ms = median_ms(run, args.repeats)
                    base = base or ms
                    how = "forward+backward" if backward else "forward, no grad"
                    print(f"{name:<5} {P:>6} {how:<17} {path:<12} {ms:>8.2f} {ms / base:>9.2f}× {diff:>11.1e}")


if __name__ == "__main__":
    main()
