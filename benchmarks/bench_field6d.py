"""Where a 6D metric-field call spends its time, at the planner's two batch shapes, against this machine's
matrix-product rate measured in the same run.

    python benchmarks/bench_field6d.py [CKPT] [--readout arm_dense] [--pricing 20520] [--refine 512]
                                       [--repeats 7]

The planner of issue 15 calls the field in two ways: pricing its via candidates (no gradient; with 512
candidates of two and of three legs at 8 pieces a leg, 20,520 configurations in a query) and refining its
four starts (∂G/∂q by autograd; 4 × 128 midpoints = 512 configurations a call, some 50 calls a query).
Without CKPT the field is untrained (``make_field`` of the default run with ``field.readout`` set): the
time of a call does not depend on the weights.  The scene is T1, encoded once (its time printed apart).

Printed, per batch: the call whole (G, then G² as ``--plan metric_power=2`` prices), and its parts run
alone on the same inputs: the readout (forward kinematics of the readout points, their trilinear
interpolation in the feature volume, the concatenation), the MLP head, the Cartan exponential (and the
LAPACK eigendecomposition inside it) and the metric's assembly; per part its share of the call and µs
per configuration.  The head's rate in GFLOP/s stands beside a dense float32 matrix product of the same
inner sizes (the rate this machine gives such a product): a head near that rate has no slack to win.
The medians of ``--repeats`` runs, one torch thread.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lorentz.field.encoders import multilinear_interpolate  # noqa: E402
from lorentz.geometry.basis import assemble  # noqa: E402
from lorentz.geometry.metric import assemble_metric  # noqa: E402
from lorentz.geometry.symexp import cartan_exp  # noqa: E402
from lorentz.train.config import apply_overrides  # noqa: E402
from lorentz.train.files import CheckpointError  # noqa: E402

from bench_conv import median_ms  # noqa: E402  (this directory: the median of timed runs after warm-up)


def load_field(ckpt: str | None, readout: str):
    from robotics.manipulator6d.regime import make_field, manipulator6d

    if ckpt is None:
        cfg = apply_overrides(manipulator6d(), [f"field.readout={readout}"])
        field = make_field(cfg)
    else:
        from robotics.common.suite_report import load_regime_field

        field, cfg, _ = load_regime_field(ckpt, "manipulator6d")
    field.eval()
    for p in field.parameters():
        p.requires_grad_(False)
    return field, cfg


def load_pullback(ckpt: str | None):
    """(field, cfg) of a ``field.readout=pullback`` checkpoint (None: an untrained one), or None after one line
    of error on stderr (a missing or wrong checkpoint)."""
    try:
        field, cfg = load_field(ckpt, "pullback")
        if not hasattr(field, "tabulated"):
            raise ValueError("this benchmark needs a pull-back checkpoint (field.readout=pullback)")
    except (CheckpointError, OSError, ValueError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return None
    return field, cfg


def head_flops(head: torch.nn.Sequential, rows: int) -> int:
    """2·Σ in·out over the head's linear layers, for ``rows`` configurations."""
    return 2 * rows * sum(m.in_features * m.out_features for m in head if isinstance(m, torch.nn.Linear))


def matmul_rate(rows: int, inner: int, out: int, repeats: int) -> float:
    """GFLOP/s of a float32 (rows × inner) @ (inner × out) product."""
    a, b = torch.randn(rows, inner), torch.randn(inner, out)
    return 2 * rows * inner * out / (median_ms(lambda: a @ b, repeats) * 1e6)


def parts(field, fmap: torch.Tensor, x: torch.Tensor, repeats: int) -> list[tuple[str, float]]:
    """(name, ms) of the call and of its parts, no gradient."""
    from robotics.manipulator6d.regime import arm_points

    ro = field.readout
    with torch.no_grad():
        pts = arm_points(x, ro.links).to(fmap.dtype)
        feats = ro(fmap, x)
        H = assemble(field.coefficients(x, fmap), field.cfg.n)
        L = field.cfg.clamp.scale(field.spatial_radius(x))
        E, mu, _ = cartan_exp(H, L)
        return [
            ("call: G", median_ms(lambda: field(x, fmap), repeats)),
            ("call: G² (metric_power=2)", median_ms(lambda: torch.linalg.matrix_power(field(x, fmap), 2), repeats)),
            ("readout", median_ms(lambda: ro(fmap, x), repeats)),
            ("  kinematics (readout points)", median_ms(lambda: arm_points(x, ro.links), repeats)),
            ("  trilinear interpolation", median_ms(lambda: multilinear_interpolate(fmap, pts, ro.lo, ro.hi), repeats)),
            ("head (MLP)", median_ms(lambda: field.head(feats), repeats)),
            ("Cartan exponential", median_ms(lambda: cartan_exp(H, L), repeats)),
            ("  of which eigh (LAPACK)", median_ms(lambda: torch.linalg.eigh(H), repeats)),
            ("assembly G = E η E", median_ms(lambda: assemble_metric(E, mu, field.sig), repeats)),
        ]


def with_gradient(field, fmap: torch.Tensor, x0: torch.Tensor, repeats: int) -> float:
    """ms of one refinement-like call: G² at x, a quadratic form, its gradient in x."""
    d = torch.randn_like(x0)

    def step():
        x = x0.clone().requires_grad_(True)
        G = torch.linalg.matrix_power(field(x, fmap), 2)
        torch.autograd.grad(torch.einsum("bi,bij,bj->b", d, G, d).sum(), x)

    return median_ms(step, repeats)


def add_batch_arguments(ap: argparse.ArgumentParser, repeats: int) -> None:
    """--pricing, --refine, --repeats: the planner's two batch shapes and the timed runs (this and bench_table6d)."""
    ap.add_argument("--pricing", type=int, default=20520, help="configurations of a pricing call (default 20520)")
    ap.add_argument("--refine", type=int, default=512, help="configurations of a refinement call (default 512)")
    ap.add_argument("--repeats", type=int, default=repeats, help=f"timed runs per figure (median; default {repeats})")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ckpt", nargs="?", default=None, help="manipulator6d checkpoint (default: an untrained field)")
    ap.add_argument("--readout", default="arm_dense", help="field.readout of the untrained field (default arm_dense)")
    add_batch_arguments(ap, repeats=7)
    args = ap.parse_args()
    torch.set_num_threads(1)
    try:
        field, cfg = load_field(args.ckpt, args.readout)
    except (CheckpointError, OSError, ValueError, KeyError) as e:  # a missing or wrong checkpoint, an unknown readout: one line
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not hasattr(field, "readout") or not hasattr(field.readout, "links"):
        print("error: this benchmark times the arm readouts (arm, arm_dense), not the pull-back", file=sys.stderr)
        return 2
    from robotics.manipulator6d.regime import run_scene
    from robotics.manipulator6d.scene import scene_grid

    grid = scene_grid(run_scene(cfg), cfg.field)
    with torch.no_grad():
        fmap = field.encode(grid)
        t_enc = median_ms(lambda: field.encode(grid), args.repeats)
    gen = torch.Generator().manual_seed(0)
    print(f"6D field, readout {cfg.field.readout} ({sum(len(f) for _, f in field.readout.links)} points), "
          f"torch {torch.__version__}, 1 thread, median of {args.repeats}; scene encoding {t_enc:.1f} ms (once a scene)")
    for label, B in (("pricing", args.pricing), ("refinement batch", args.refine)):
        x = (torch.rand(B, 6, generator=gen, dtype=torch.float64) * 2 - 1) * math.pi
        rows = parts(field, fmap, x, args.repeats)
        call = rows[0][1]
        print(f"\n{label}: {B} configurations, no gradient")
        print(f"{'part':34s} {'ms':>9s} {'× call':>7s} {'µs/config':>10s}")
        for name, ms in rows:
            print(f"{name:34s} {ms:9.2f} {ms / call:7.2f} {1e3 * ms / B:10.2f}")
        lin = [m for m in field.head if isinstance(m, torch.nn.Linear)]
        head_ms = dict(rows)["head (MLP)"]
        rate = head_flops(field.head, B) / (head_ms * 1e6)
        ref = matmul_rate(B, lin[1].in_features, lin[1].out_features, args.repeats)
        print(f"head: {rate:.1f} GFLOP/s; a {B}×{lin[1].in_features} @ {lin[1].in_features}×{lin[1].out_features} "
              f"float32 product here: {ref:.1f} GFLOP/s ({rate / ref:.2f}×)")
        print(f"with gradient (G², a quadratic form, ∂/∂q): {with_gradient(field, fmap, x, args.repeats):.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
