"""The pull-back's planner call on a per-scene table of its workspace metric against the field itself,
measured in one run.

    python benchmarks/bench_table6d.py CKPT [--nodes 63] [--spacing 0.05] [--log-scale] [--pricing 20520]
                                       [--refine 512] [--repeats 9]

CKPT is a ``field.readout=pullback`` checkpoint; its scene (T1) is encoded once.  ``--plan table_nodes=N
--plan table_spacing=S`` make the planner read g from ``PullbackField.tabulated``: N³ nodes over the voxel
box and spacing S (m) over the arm's reach.  Printed: the table's build (once a scene, beside the CNN's
encoding); a pricing call (``--pricing`` configurations, no gradient, G² as the row's planner prices) and a
refinement-like call (``--refine`` configurations, G², a quadratic form and its gradient in q), each on the
field and on the table, with the ratio; the table call's parts (closed-form Jacobians of the readout
points, the table's reads, the pull-back sum); and how far the table's G is from the field's at uniform
random configurations: the relative Frobenius error and that of the speed sqrt(vᵀGv) along random v
(median, 95th and 99th percentiles).  Medians of ``--repeats`` runs, one torch thread.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


from bench_conv import median_ms  # noqa: E402  (this directory: the median of timed runs after warm-up)
from bench_field6d import add_batch_arguments, load_pullback  # noqa: E402  (the checkpoint, eval, no weight gradients)


def refine_call(metric, x0: torch.Tensor):
    """A refinement-like call: G² at x, a quadratic form, its gradient in x."""
    d = torch.randn_like(x0)

    def step():
        x = x0.clone().requires_grad_(True)
        G = torch.linalg.matrix_power(metric(x), 2)
        torch.autograd.grad(torch.einsum("bi,bij,bj->b", d, G, d).sum(), x)

    return step


def quantiles(e: torch.Tensor) -> str:
    q = torch.quantile(e, torch.tensor([0.5, 0.95, 0.99], dtype=e.dtype))
    return f"median {q[0]:.4f}, p95 {q[1]:.4f}, p99 {q[2]:.4f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ckpt", help="manipulator6d checkpoint with field.readout=pullback")
    ap.add_argument("--nodes", type=int, default=63, help="table nodes per axis over the voxel box (default 63)")
    ap.add_argument("--spacing", type=float, default=0.05, help="table spacing over the arm's reach, m (default 0.05)")
    ap.add_argument("--log-scale", action="store_true", help="read g's scale geometrically (table_log_scale)")
    add_batch_arguments(ap, repeats=9)
    args = ap.parse_args()
    torch.set_num_threads(1)
    loaded = load_pullback(args.ckpt)
    if loaded is None:
        return 2
    field, cfg = loaded
    from robotics.manipulator6d.pullback import pullback_metric
    from robotics.manipulator6d.regime import run_scene
    from robotics.manipulator6d.scene import scene_grid

    grid = scene_grid(run_scene(cfg), cfg.field)
    with torch.no_grad():
        fmap = field.encode(grid)
        t_enc = median_ms(lambda: field.encode(grid), 3)
    t0 = time.perf_counter()
    table = field.tabulated(fmap, args.nodes, args.spacing, args.log_scale)
    t_table = 1e3 * (time.perf_counter() - t0)
    shapes = " + ".join("×".join(map(str, t.shape)) for t in table.table.tables)
    print(f"pull-back field, torch {torch.__version__}, 1 thread, median of {args.repeats}")
    print(f"scene encoding (CNN) {t_enc:.1f} ms; table {shapes} nodes{' (log scale)' if args.log_scale else ''} "
          f"built in {t_table:.0f} ms (once a scene)")

    def exact(x):
        return field(x, fmap)

    gen = torch.Generator().manual_seed(0)
    print(f"\n{'call':44s} {'field ms':>9s} {'table ms':>9s} {'table/field':>11s}")
    for label, B in (("pricing, G², no gradient", args.pricing), ("refinement, G² and ∂/∂q", args.refine)):
        x = (torch.rand(B, 6, generator=gen, dtype=torch.float64) * 2 - 1) * math.pi
        if label.startswith("pricing"):
            with torch.no_grad():
                a = median_ms(lambda: torch.linalg.matrix_power(exact(x), 2), args.repeats)
                b = median_ms(lambda: torch.linalg.matrix_power(table(x), 2), args.repeats)
        else:
            a = median_ms(refine_call(exact, x), args.repeats)
            b = median_ms(refine_call(table, x), args.repeats)
        print(f"{label + f' ({B} configurations)':44s} {a:9.1f} {b:9.1f} {b / a:11.3f}")
    x = (torch.rand(args.pricing, 6, generator=gen, dtype=torch.float64) * 2 - 1) * math.pi
    with torch.no_grad():
        p, J = field.jacobians(x)
        g = table.table(p)
        parts = [("Jacobians of the readout points", median_ms(lambda: field.jacobians(x), args.repeats)),
                 ("table reads (trilinear, both tables)", median_ms(lambda: table.table(p), args.repeats)),
                 ("pull-back sum Σ JᵀgJ + εI", median_ms(lambda: pullback_metric(J, g), args.repeats))]
        print(f"\nthe table's pricing call, by part ({args.pricing} configurations, {p.shape[-2]} points each):")
        for name, ms in parts:
            print(f"  {name:40s} {ms:8.1f} ms {1e3 * ms / args.pricing:7.2f} µs/config")
        Ge, Gt = exact(x), table(x)
        v = torch.randn(args.pricing, 6, generator=gen, dtype=torch.float64)
        speed = torch.einsum("bi,bij,bj->b", v, Gt, v).sqrt() / torch.einsum("bi,bij,bj->b", v, Ge, v).sqrt()
        frob = (Gt - Ge).norm(dim=(-1, -2)) / Ge.norm(dim=(-1, -2))
    print(f"\ntable against field at {args.pricing} uniform configurations:")
    print(f"  relative error of G (Frobenius): {quantiles(frob)}")
    print(f"  relative error of the speed √(vᵀGv): {quantiles((speed - 1).abs())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
