"""The small-grid 3D convolution by one matrix product (``lorentz.field.encoders.Conv3d``) against
torch's conv3d (oneDNN), forward and backward of the encoder's 3-layer CNN, one thread, per grid size;
the ratio says where ``IM2COL_MAX_NODES`` should sit.

    python benchmarks/bench_conv.py [--repeats 15] [--threads 1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
import torch.nn.functional as F

from lorentz.field.encoders import IM2COL_MAX_NODES, _Im2colConv

# (input channels, grid side, output features): the 3D regimes' latent grid (4 channels, 12³, 20
# features), larger latent grids, and the 6D regime's scene (1 channel, 32³, 16 features)
SIZES = [(4, 8, 20), (4, 12, 20), (4, 16, 20), (4, 24, 20), (1, 32, 16)]


def cnn_step(x, weights, biases, product: bool) -> None:
    h = x
    for i, (w, b) in enumerate(zip(weights, biases)):
        h = _Im2colConv.apply(h, w, b) if product else F.conv3d(h[None], w, b, padding=1)[0]
        if i < len(weights) - 1:
            h = F.silu(h)
    h.square().sum().backward()


def median_ms(fn, repeats: int) -> float:
    for _ in range(2):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} thread(s), median of {args.repeats}; "
          f"IM2COL_MAX_NODES = {IM2COL_MAX_NODES} ({round(IM2COL_MAX_NODES ** (1 / 3))}³)")
    print(f"{'grid':<14} {'conv3d ms':>10} {'product ms':>11} {'speed-up':>9}  used")
    for cin, n, out in SIZES:
        g = torch.Generator().manual_seed(0)
        chans = [cin, 32, 32, out]
        ws = [(0.1 * torch.randn(chans[i + 1], chans[i], 3, 3, 3, generator=g)).requires_grad_() for i in range(3)]
        bs = [torch.zeros(chans[i + 1], requires_grad=True) for i in range(3)]
        x = torch.randn(cin, n, n, n, generator=g)
        t_conv = median_ms(lambda: cnn_step(x, ws, bs, False), args.repeats)
        t_prod = median_ms(lambda: cnn_step(x, ws, bs, True), args.repeats)
        used = "product" if n**3 <= IM2COL_MAX_NODES else "conv3d"
        print(f"{cin}×{n}³{'':<{10 - len(str(cin)) - len(str(n))}} {t_conv:>10.2f} {t_prod:>11.2f} "
              f"{t_conv / t_prod:>8.2f}×  {used}")


if __name__ == "__main__":
    main()
