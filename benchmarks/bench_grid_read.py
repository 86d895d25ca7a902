"""The table read of the 6D planner: node-major successor rows (``lorentz.field.grid_read``) against the
channel-first table read corner by corner that it replaced, interleaved in one run.

    python benchmarks/bench_grid_read.py [CKPT] [--nodes 63] [--spacing 0.05] [--candidates 1281]
                                       [--refine 256] [--repeats 15]

CKPT is a ``field.readout=pullback`` checkpoint (default: an untrained pull-back field of the regime's
configuration: the timing does not depend on the weights); its scene (T1) is tabulated as the planner's table rows do
(``--plan table_nodes=N --plan table_spacing=S``).  The points are those the planner reads: the 11 readout
points of the midpoints of ``--candidates`` random two-leg joint polylines of 16 pieces (the via candidates'
pricing: 1281 × 16 = 20,496 configurations, 225,456 points), and of ``--refine`` midpoints with the
gradient (a refinement call: 4 paths × 64 segments).  Each read runs once a round, in turn, for
``--repeats`` rounds; printed: the median ms of each and the median over rounds of new / old.  Both reads
are checked to agree (float32 tables: 1e-6 relative to the largest channel).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lorentz.field.grid_read import read_grids  # noqa: E402

from bench_field6d import load_pullback  # noqa: E402  (the checkpoint, eval, no weight gradients)


def channel_first_read(values: torch.Tensor, x: torch.Tensor, grids, which, gradient: bool = False):
    """The read before the successor rows: values (C, ΣN) channel-first, its 2ᵈ corners gathered one by one
    (C entries each), merged by sub and addcmul; (v (C, M), ∂v/∂x (d, C, M) or None)."""
    d = x.shape[-1]
    lo, per_h, sizes, strides, offset = (t.index_select(0, which) for t in grids)
    step = list(strides.long().T)
    u = (x - lo) * per_h
    inside = (u >= 0) & (u <= sizes - 1)
    u = torch.minimum(u.clamp_min(0.0), sizes - 1)
    i0 = torch.minimum(u.floor(), (sizes - 2).clamp_min(0))
    f = (u - i0).to(values.dtype).T.contiguous()
    base = ((i0 * strides) @ torch.ones(d, dtype=torch.float64) + offset).long()
    index = [base]
    for a in range(d):
        index = [j for i in index for j in (i, i + step[a])]
    nodes = [(values.index_select(1, i), {}) for i in index]
    for a in range(d - 1, -1, -1):
        merged = []
        for (v0, g0), (v1, g1) in zip(nodes[0::2], nodes[1::2]):
            diff = v1 - v0
            grads = {b: torch.lerp(g0[b], g1[b], f[a]) for b in g0} if gradient else {}
            if gradient:
                grads[a] = diff
            merged.append((torch.addcmul(v0, diff, f[a]), grads))
        nodes = merged
    value, grads = nodes[0]
    if not gradient:
        return value, None
    return value, torch.stack([grads[a] for a in range(d)]).to(torch.float64) * (per_h * inside).T.unsqueeze(1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ckpt", nargs="?", default=None,
                    help="manipulator6d checkpoint with field.readout=pullback (default: an untrained one)")
    ap.add_argument("--nodes", type=int, default=63, help="table nodes per axis over the voxel box (default 63)")
    ap.add_argument("--spacing", type=float, default=0.05, help="table spacing over the arm's reach, m (default 0.05)")
    ap.add_argument("--candidates", type=int, default=1281, help="two-leg polylines of 16 pieces priced (default 1281)")
    ap.add_argument("--refine", type=int, default=256, help="midpoints read with the gradient (default 256)")
    ap.add_argument("--repeats", type=int, default=15, help="rounds (default 15)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    loaded = load_pullback(args.ckpt)
    if loaded is None:
        return 2
    field, cfg = loaded
    from robotics.manipulator6d.regime import run_scene
    from robotics.manipulator6d.scene import scene_grid

    with torch.no_grad():
        table = field.tabulated(field.encode(scene_grid(run_scene(cfg), cfg.field)), args.nodes, args.spacing).table
    gen = torch.Generator().manual_seed(0)
    ends = (torch.rand(args.candidates, 3, 6, generator=gen, dtype=torch.float64) * 2 - 1) * math.pi
    t = ((torch.arange(8, dtype=torch.float64) + 0.5) / 8)[None, :, None]
    legs = [ends[:, k:k + 1] + (ends[:, k + 1:k + 2] - ends[:, k:k + 1]) * t for k in (0, 1)]
    q = torch.cat(legs, 1).reshape(-1, 6)  # the pieces' midpoints, path by path
    motion = field.motion
    points = {"pricing": motion.frames(q).points.reshape(-1, 3),
              "refinement": motion.frames(q[:args.refine]).points.reshape(-1, 3)}
    channel_first = torch.cat([tb.values.reshape(tb.values.shape[0], -1) for tb in table.tables], dim=1)
    reads = {}
    for name, p in points.items():
        which, grad = table.which(p), name == "refinement"
        old = channel_first_read(channel_first, p, table._grids, which, grad)
        new = read_grids(table._rows, p, table._grids, which, grad)
        scale = float(old[0].abs().max())
        assert float((old[0].T - new[0]).abs().max()) <= 1e-6 * scale, "the two reads disagree"
        reads[f"{name}, channel-first corners"] = lambda p=p, g=grad: channel_first_read(
            channel_first, p, table._grids, table.which(p), g)
        reads[f"{name}, successor rows"] = lambda p=p, g=grad: read_grids(table._rows, p, table._grids,
                                                                          table.which(p), g)
    times = {k: [] for k in reads}
    for _ in range(args.repeats):
        for k, fn in reads.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    print(f"table {' + '.join('×'.join(map(str, tb.shape)) for tb in table.tables)} nodes, "
          f"{tuple(channel_first.shape)[0]} channels {channel_first.dtype}; torch {torch.__version__}, 1 thread, "
          f"median of {args.repeats} interleaved rounds")
    for name, p in points.items():
        old, new = times[f"{name}, channel-first corners"], times[f"{name}, successor rows"]
        ratio = statistics.median(b / a for a, b in zip(old, new))
        print(f"{name:10s} ({len(p):,} points{', with gradient' if name == 'refinement' else ''}): "
              f"channel-first {1e3 * statistics.median(old):.2f} ms, successor rows {1e3 * statistics.median(new):.2f} ms, "
              f"new / old {ratio:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
