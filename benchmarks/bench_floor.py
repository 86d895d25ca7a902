"""The FLOP floor of one training step, per regime and component, against this machine's rates
measured in the same run.

    python benchmarks/bench_floor.py [--regimes btz3d,schwarzschild4d,planar2d,manipulator6d]
                                     [--repeats 15] [--threads 1] [--out FILE.md] [--json FILE]
                                     [--m6-pools small|paper] [--rounds 5]

The step is built exactly as training builds it (``get_regime(name)``, ``reg.default()``,
``reg.make_task(cfg)``, ``reg.make_field(cfg)``, ``task.batch(epoch_generator(seed, e))``,
``field.encode(task.scene())``, ``batch_costs``, ``causal_contrastive_loss``, backward, gradient
clipping as ``lorentz.train.loop.train`` does it, Adam step).  The batch draw and the metrics dict
are not part of the step.

Components (each timed forward and backward separately by cutting the graph at its inputs with
``detach().requires_grad_()`` and running ``torch.autograd.backward`` piece by piece; the cut step
is checked against the real one: same loss, same gradients):

  encoder   the CNN over the scene grid (Conv2d / Conv3d / the Conv3d-based Conv4d)
  readout   interpolation of the feature map at the points (+ positional encoding, + the arm's
            forward kinematics for manipulator6d)
  head      the MLP
  assembly  t ↦ H (positive trace, basis), the clamp scale L(x), the Cartan exp (one eigh,
            Daleckii–Krein backward) and G = E η E (``clamped_metric``: for 3×3 under a gradient,
            one compiled loop, counted as the tensor path it replaces)
  cost      midpoints and steps of the paths, segment and path costs, the loss
  optimizer zero_grad, clip_grad_norm_, Adam step

FLOPs.  ``torch.utils.flop_counter.FlopCounterMode`` counts matmul (mm, addmm, bmm, baddbmm) and
convolutions (forward and backward); a second dispatch mode sees the same ops and adds what it
does not count, analytically:
  * eigh of k×k matrices: 9k³ flops per matrix (the usual symmetric-QR estimate with
    eigenvectors, Golub & Van Loan; 4k³/3 without), but its *floor time* is the machine's measured
    batched per-matrix eigh rate for that k, since LAPACK on a 3×3 matrix is per-call overhead,
    not flops;
  * every other aten op (pointwise, reductions, copies, gathers, casts, cat, Adam's updates):
    one flop per element per op (per output element; per input element for reductions),
    at the measured elementwise rate.  Views and allocations count as nothing.
The two modes' matmul/conv totals are cross-checked.

Floor time of a component = Σ over its ops of FLOPs / the matching measured peak rate (dense
matmul at 512³ in the op's dtype, the best conv2d/conv3d forward or backward rate over a few large
grids, eigh per matrix, the best elementwise-add rate over 2^14 … 2^20 elements).  ``kernel`` is
the sum of the times of the step's ops each replayed alone at the step's own shapes on random data
(integer tensors zero): what the kernels cost at those shapes, without autograd, Python and the
cache effects of the real step.  ``ops·t_op`` is the number of dispatched aten ops times the
measured cost of one tiny op: the pure launch-overhead estimate.  Verdicts: "within 2× of floor";
"above floor" (2–3×); "overhead-bound" (> 3×), with the excess over the floor split into
"small-shape kernels" (kernel − floor: the kernels themselves run far below peak at these shapes,
e.g. bmm of 3×3 matrices, gathers, conv on a 12³ grid) and "outside them" (measured − kernel:
autograd, Python, allocation, caches); and "LAPACK per-matrix overhead-bound" where eigh, at its
measured per-matrix rate, takes most of the time while its 9k³ FLOPs at the float64 matmul rate
would take a few hundredths of it.

The verdict on the whole step comes from ``--rounds`` interleaved rounds: each re-measures the rates the
step's ops use and then times the step, and the median of the rounds' ratios is reported with its range.
On a shared host the rates measured once at the start and steps timed minutes later drift apart (the
same btz3d step read 2.0× and 4.2× its floor in two runs two minutes apart; interleaved, five rounds
read 2.72–2.90×).

manipulator6d: its training pools (4 800 RRTConnect paths by default) take about half an hour to
plan here, so by default (``--m6-pools small``) the pools are shrunk with ``apply_overrides`` to the
batch size (n_pos=80, n_neg=160, eval_pos=8, eval_neg=8); the batch drawn per epoch (80 + 160
paths of 20 points) and so the step are the paper's.  ``--m6-pools paper`` builds the default pools.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import math
import statistics
import sys
import time
from collections import defaultdict
from contextlib import contextmanager
from dataclasses import dataclass, field as dc_field

import torch
import torch.nn.functional as F
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils._pytree import tree_flatten, tree_map
from torch.utils.flop_counter import FlopCounterMode, flop_registry

from lorentz.train.loop import adam

aten = torch.ops.aten

COMPONENTS = ("encoder", "readout", "head", "assembly", "cost", "optimizer")
ALL_REGIMES = ("btz3d", "schwarzschild4d", "planar2d", "manipulator6d")
M6_SMALL_POOLS = ["paths.n_pos=80", "paths.n_neg=160", "paths.eval_pos=8", "paths.eval_neg=8"]

MATMUL_OPS = {aten.mm, aten.addmm, aten.bmm, aten.baddbmm}
CONV_OPS = {aten.convolution, aten._convolution, aten.convolution_backward}
EIGH_OPS = {aten._linalg_eigh, aten.linalg_eigh}
# torch's fused Adam (``lorentz.train.loop.adam``) is one op over all weights; it counts as the ops of
# the unfused update per element: lerp (m), mul + addcmul (v), sqrt, div, add (denominator), addcdiv
FUSED_ADAM_OPS = {aten._fused_adam_, aten._fused_adamw_}
ADAM_OPS = 7
REDUCTIONS = {aten.sum, aten.mean, aten.amax, aten.amin, aten.max, aten.min, aten.norm, aten.linalg_vector_norm,
              aten._foreach_norm, aten.prod, aten.any, aten.all, aten.logsumexp, aten.std, aten.var}
FREE_OPS = {aten.empty, aten.empty_like, aten.empty_strided, aten.new_empty, aten.new_empty_strided, aten.detach,
            aten.alias, aten.lift_fresh, aten._unsafe_view, aten._reshape_alias, aten.size, aten.sym_size,
            aten.stride, aten.sym_stride, aten.numel, aten.sym_numel, aten.dim, aten.is_contiguous,
            aten.storage_offset, aten.sym_storage_offset, aten.is_non_overlapping_and_dense,
            aten.is_strides_like_format, aten.sym_is_contiguous}


def eigh_flops(k: int, compute_v: bool = True) -> float:
    """Flops of one symmetric k×k eigendecomposition: 9k³ with eigenvectors, 4k³/3 without."""
    return 9.0 * k**3 if compute_v else 4.0 * k**3 / 3.0


# ---------------------------------------------------------------- counting


class TensorMeta:
    """Shape, strides and dtype of a tensor argument, to replay an op on random data."""

    def __init__(self, t: torch.Tensor):
        self.shape, self.stride, self.dtype = tuple(t.shape), tuple(t.stride()), t.dtype

    def __repr__(self) -> str:
        return f"T{self.shape}{self.stride}{self.dtype}"

    def make(self) -> torch.Tensor:
        if not self.dtype.is_floating_point:
            return torch.zeros(self.shape, dtype=self.dtype)
        if 0 not in self.stride and len(self.shape) > 0:
            try:
                return torch.empty_strided(self.shape, self.stride, dtype=self.dtype).normal_()
            except RuntimeError:
                pass
        return torch.randn(self.shape, dtype=self.dtype)


@dataclass
class OpEvent:
    region: tuple[str, str]  # (component, direction)
    op: str
    kind: str  # mm, conv, eigh, elementwise
    rate_key: tuple
    flops: float
    units: float  # flops, or matrices for eigh
    replay: tuple | None = None  # (func, meta args, meta kwargs): to time the op alone


def _first_float_dtype(*trees) -> torch.dtype:
    for tree in trees:
        for x in tree_flatten(tree)[0]:
            if isinstance(x, torch.Tensor) and x.dtype.is_floating_point:
                return x.dtype
    return torch.float64  # integer / bool work: 8-byte elements, the float64 rate


def _dname(dtype: torch.dtype) -> str:
    return str(dtype).removeprefix("torch.")


def _numel(tree) -> int:
    return sum(x.numel() for x in tree_flatten(tree)[0] if isinstance(x, torch.Tensor))


class OpCounter(TorchDispatchMode):
    """Sees every aten op (forward, backward, optimizer) and records what it costs: matmul/conv
    FLOPs by the same formulas FlopCounterMode uses, eigh analytically, one flop per element
    for everything else."""

    def __init__(self):
        super().__init__()
        self.region: tuple[str, str] = ("?", "?")
        self.events: list[OpEvent] = []

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        out = func(*args, **kwargs)
        self.record(func, args, kwargs, out)
        return out

    def record(self, func, args, kwargs, out) -> None:
        packet = func.overloadpacket
        if packet in FREE_OPS or func.is_view:
            return
        dtype = _first_float_dtype(out, args)
        meta = lambda: tree_map(lambda x: TensorMeta(x) if isinstance(x, torch.Tensor) else x, (args, kwargs))
        if packet in MATMUL_OPS or packet in CONV_OPS:
            flops = float(flop_registry[packet](*args, **kwargs, out_val=out))
            if packet in MATMUL_OPS:
                kind, key = "mm", ("mm", _dname(dtype))
            else:
                w = args[2] if packet is aten.convolution_backward else args[1]
                d = w.dim() - 2
                kind = "conv"
                key = ("conv", d, "bwd" if packet is aten.convolution_backward else "fwd", _dname(dtype))
            ev = OpEvent(self.region, str(packet), kind, key, flops, flops, (func, *meta()))
        elif packet in EIGH_OPS:
            A = args[0]
            k = A.shape[-1]
            batch = A.numel() // (k * k)
            compute_v = kwargs.get("compute_v", args[2] if len(args) > 2 else True)
            ev = OpEvent(self.region, str(packet), "eigh", ("eigh", k), batch * eigh_flops(k, compute_v), batch,
                         (func, *meta()))
        else:
            ew = "float32" if dtype == torch.float32 else "float64"
            if packet in FUSED_ADAM_OPS:  # one kernel doing Adam's ADAM_OPS elementwise ops on every weight
                n = ADAM_OPS * _numel(args[0])
            else:
                n = _numel(args) if packet in REDUCTIONS else _numel(out)
            if n == 0:  # in-place foreach ops return nothing: count the tensors they update
                n = _numel(args[0]) if args else 0
            ev = OpEvent(self.region, str(packet), "elementwise", ("ew", ew), float(n), float(n), (func, *meta()))
        self.events.append(ev)


class Counting:
    """probe(component, direction) for counting: OpCounter for everything, and a fresh
    FlopCounterMode around each piece (its matmul/conv totals are compared with OpCounter's)."""

    def __init__(self):
        self.counter = OpCounter()
        self.flopcounter_totals: dict[tuple[str, str], int] = defaultdict(int)

    @contextmanager
    def probe(self, comp: str, direction: str):
        self.counter.region = (comp, direction)
        fc = FlopCounterMode(display=False)
        with fc:
            yield
        self.flopcounter_totals[(comp, direction)] += fc.get_total_flops()


class Timing:
    """probe(component, direction) for timing: wall time of each piece, summed per step."""

    def __init__(self):
        self.current: dict[tuple[str, str], float] = defaultdict(float)

    @contextmanager
    def probe(self, comp: str, direction: str):
        t0 = time.perf_counter()
        yield
        self.current[(comp, direction)] += time.perf_counter() - t0


# ---------------------------------------------------------------- the step


def real_step(field, opt, scene, pos, neg, clip: float):
    """One training step as lorentz.train.loop.train takes it (without the metrics dict)."""
    from lorentz.train.loop import batch_costs
    from lorentz.train.loss import causal_contrastive_loss

    fmap = field.encode(scene)
    cp, cn = batch_costs(field, fmap, pos, neg)
    loss = causal_contrastive_loss(cp, cn)
    opt.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(field.parameters(), clip)
    opt.step()
    return loss.detach()


def segmented_step(field, opt, scene, pos, neg, clip: float, probe):
    """The same step cut into components, each forward and backward under probe(comp, dir)."""
    from lorentz.geometry.basis import assemble, positive_trace
    from lorentz.geometry.cost import midpoints_and_steps, segment_costs
    from lorentz.geometry.metric import clamped_metric
    from lorentz.train.loss import causal_contrastive_loss

    with probe("optimizer", "step"):
        opt.zero_grad(set_to_none=True)
    with probe("encoder", "fwd"):
        fmap = field.encode(scene)
    with probe("cost", "fwd"):  # batch_costs: midpoints and steps of all paths, one field evaluation
        mp, sp = midpoints_and_steps(pos)  # (P, K, n), the negatives' K may differ
        mn, sn = midpoints_and_steps(neg)
        n = mp.shape[-1]
        x = torch.cat([mp.reshape(-1, n), mn.reshape(-1, n)]).to(torch.float64)
    fmap_d = fmap.detach().requires_grad_()
    with probe("readout", "fwd"):
        feat = field.readout(fmap_d, x)
    feat_d = feat.detach().requires_grad_()
    with probe("head", "fwd"):
        raw = field.head(feat_d)
    raw_d = raw.detach().requires_grad_()
    with probe("assembly", "fwd"):
        H = assemble(positive_trace(raw_d.to(torch.float64)), field.cfg.n)
        L = field.cfg.clamp.scale(field.spatial_radius(x))
        G = clamped_metric(H, L, field.sig)[0]
    G_d = G.detach().requires_grad_()
    with probe("cost", "fwd"):
        split = mp.shape[0] * mp.shape[1]
        cp = segment_costs(G_d[:split].reshape(mp.shape + (n,)), sp).sum(-1)
        cn = segment_costs(G_d[split:].reshape(mn.shape + (n,)), sn).sum(-1)
        loss = causal_contrastive_loss(cp, cn)
    with probe("cost", "bwd"):
        loss.backward()
    with probe("assembly", "bwd"):
        torch.autograd.backward(G, G_d.grad)
    with probe("head", "bwd"):
        torch.autograd.backward(raw, raw_d.grad)
    with probe("readout", "bwd"):
        torch.autograd.backward(feat, feat_d.grad)
    with probe("encoder", "bwd"):
        torch.autograd.backward(fmap, fmap_d.grad)
    with probe("optimizer", "step"):
        torch.nn.utils.clip_grad_norm_(field.parameters(), clip)
        opt.step()
    return loss.detach()


@contextmanager
def _no_probe(*_):
    yield


def _rel(a: torch.Tensor, b: torch.Tensor) -> float:
    """max|a − b| / max|b|, in float64 (1e-300 underflows to 0 in float32, and a zero gradient gave 0/0)."""
    a, b = a.double(), b.double()
    return float((a - b).abs().max() / b.abs().max().clamp_min(1e-300))


def check_segmentation(field, lr, scene, pos, neg, clip) -> dict:
    """The cut step against the real one from the same weights and batch: loss, gradients and
    updated weights."""
    fa, fb = copy.deepcopy(field), copy.deepcopy(field)
    la = real_step(fa, adam(fa.parameters(), lr), scene, pos, neg, clip)
    lb = segmented_step(fb, adam(fb.parameters(), lr), scene, pos, neg, clip, _no_probe)

    grad = max(_rel(pa.grad, pb.grad) for pa, pb in zip(fa.parameters(), fb.parameters()))
    weight = max(_rel(pa.detach(), pb.detach()) for pa, pb in zip(fa.parameters(), fb.parameters()))
    return {"loss_rel_diff": _rel(lb, la), "grad_max_rel_diff": grad, "weight_max_rel_diff": weight}


# ---------------------------------------------------------------- machine rates


def _median_time(fn, repeats: int = 7, budget: float = 0.02) -> float:
    """Median seconds per call of fn, each sample looping fn enough times to last ~budget s."""
    fn()
    t0 = time.perf_counter()
    fn()
    single = max(time.perf_counter() - t0, 1e-7)
    inner = max(1, int(budget / single))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter() - t0) / inner)
    return statistics.median(samples)


def _count_flops(fn) -> int:
    with FlopCounterMode(display=False) as fc:
        fn()
    return fc.get_total_flops()


DTYPE_NAMES = {"float32": torch.float32, "float64": torch.float64}


class Rates:
    """This machine's rates, measured on first use (all in the same run).  ``value`` is GFLOP/s
    for mm, conv and ew, matrices per second for eigh, seconds per op for op."""

    def __init__(self):
        self.table: dict[tuple, dict] = {}

    def get(self, key: tuple) -> float:
        if key not in self.table:
            self.table[key] = self._measure(key)
        return self.table[key]["value"]

    def _measure(self, key: tuple) -> dict:
        kind = key[0]
        g = torch.Generator().manual_seed(0)
        if kind == "mm":  # dense square matmul, N = 512 (or key[2])
            dt = DTYPE_NAMES[key[1]]
            N = key[2] if len(key) > 2 else 512
            a, b = torch.randn(N, N, generator=g, dtype=dt), torch.randn(N, N, generator=g, dtype=dt)
            fl = _count_flops(lambda: a @ b)
            t = _median_time(lambda: a @ b)
            return {"what": f"matmul {N}×{N}·{N}×{N} {key[1]}", "flops": fl, "seconds": t, "value": fl / t / 1e9,
                    "unit": "GFLOP/s"}
        if kind == "conv":  # best of a few large grids: CPU conv kernels vary a lot with the shape
            _, d, direction, dname = key
            dt = DTYPE_NAMES[dname]
            conv = F.conv2d if d == 2 else F.conv3d
            shapes = {2: [(1, 32, 192, 192), (1, 64, 128, 128)],
                      3: [(1, 32, 32, 32, 32), (1, 64, 24, 24, 24), (1, 32, 16, 16, 16)]}[d]
            best = None
            for shape in shapes:
                C = shape[1]
                x = torch.randn(shape, generator=g, dtype=dt, requires_grad=True)
                w = (0.1 * torch.randn((C, C) + (3,) * d, generator=g, dtype=dt)).requires_grad_()
                if direction == "fwd":
                    fn = lambda: conv(x.detach(), w.detach(), padding=1)
                else:
                    y = conv(x, w, padding=1)
                    gy = torch.randn_like(y)
                    fn = lambda: torch.autograd.grad(y, (x, w), gy, retain_graph=True)
                fl = _count_flops(fn)
                t = _median_time(fn, repeats=5)
                what = (f"conv{d}d {direction} {C}→{C} k3 on {'×'.join(map(str, shape[2:]))} {dname}"
                        + (" (grad input + weight)" if direction == "bwd" else ""))
                r = {"what": "best of " + ", ".join(f"{s[1]}ch {'×'.join(map(str, s[2:]))}" for s in shapes)
                             + ": " + what, "flops": fl, "seconds": t, "value": fl / t / 1e9, "unit": "GFLOP/s"}
                if best is None or r["value"] > best["value"]:
                    best = r
            return best
        if kind == "eigh":  # batched symmetric eigh of small matrices, per matrix
            k = key[1]
            B = 8192
            A = torch.randn(B, k, k, generator=g, dtype=torch.float64)
            A = A + A.mT
            t = _median_time(lambda: torch.linalg.eigh(A), repeats=5)
            per = t / B
            return {"what": f"eigh batch {B} of {k}×{k} float64", "seconds": t, "value": B / t,
                    "unit": "matrices/s", "us_per_matrix": per * 1e6,
                    "gflops_at_9k3": eigh_flops(k) / per / 1e9}
        if kind == "ew":  # c = a + b, one flop per element: best of 2^14 … 2^20 elements (in cache or not)
            dt = DTYPE_NAMES[key[1]]
            best = None
            for e in (14, 16, 18, 20):
                a, b = torch.randn(1 << e, generator=g, dtype=dt), torch.randn(1 << e, generator=g, dtype=dt)
                c = torch.empty_like(a)
                t = _median_time(lambda: torch.add(a, b, out=c))
                r = {"what": f"elementwise add, best of 2^14…2^20 {key[1]} elements: 2^{e}", "flops": 1 << e,
                     "seconds": t, "value": (1 << e) / t / 1e9, "unit": "GFLOP/s"}
                if best is None or r["value"] > best["value"]:
                    best = r
            return best
        if kind == "op":  # one tiny op: dispatch + kernel launch
            a = torch.ones(1)
            t = _median_time(lambda: torch.add(a, a))
            return {"what": "one tiny op (torch.add of 1-element tensors)", "seconds": t, "value": t, "unit": "s/op"}
        raise KeyError(key)


class Replayer:
    """Time one op alone at the shapes the step used, on random data (integer tensors: zeros, so
    indices stay valid).  An op that cannot be replayed so counts at its floor."""

    def __init__(self):
        self.cache: dict[str, float | None] = {}
        self.failed: set[str] = set()

    def seconds(self, replay: tuple, heavy: bool) -> float | None:
        func, margs, mkwargs = replay
        sig = f"{func}{margs!r}{mkwargs!r}"
        if sig not in self.cache:
            try:
                args, kwargs = tree_map(lambda m: m.make() if isinstance(m, TensorMeta) else m, (margs, mkwargs))
                with torch.no_grad():
                    self.cache[sig] = _median_time(lambda: func(*args, **kwargs), repeats=5 if heavy else 3,
                                                   budget=0.01 if heavy else 0.002)
            except Exception:  # data-dependent ops
                self.cache[sig] = None
                self.failed.add(str(func))
        return self.cache[sig]


# ---------------------------------------------------------------- one regime


def build(name: str, m6_pools: str):
    from lorentz.train.config import apply_overrides
    from lorentz.train.regime import get_regime

    reg = get_regime(name)
    cfg = reg.default()
    overrides: list[str] = []
    if name == "manipulator6d" and m6_pools == "small":
        overrides = list(M6_SMALL_POOLS)
        cfg = apply_overrides(cfg, overrides)
    t0 = time.perf_counter()
    task = reg.make_task(cfg)
    t_task = time.perf_counter() - t0
    field = reg.make_field(cfg)
    return cfg, task, field, overrides, t_task


def describe(cfg, field, pos, neg) -> str:
    fc = cfg.field
    pts = (len(pos) + len(neg)) * (pos.shape[1] - 1)
    grid = "×".join(map(str, fc.grid_shape))
    return (f"n={fc.n} {fc.signature}, grid {fc.grid_channels}×{grid}, CNN {fc.cnn_layers}×{fc.cnn_hidden} → "
            f"{fc.feature_dim}, readout {fc.readout}, MLP {fc.mlp_layers}×{fc.mlp_hidden} → {fc.m}, "
            f"batch {len(pos)}+{len(neg)} paths × {pos.shape[1] - 1} segments = {pts} points, "
            f"{sum(p.numel() for p in field.parameters())} parameters, network {fc.network_dtype}")


def floor_seconds(ev: OpEvent, rates: Rates) -> float:
    if ev.kind == "eigh":
        return ev.units / rates.get(ev.rate_key)
    if ev.kind == "mm":
        return ev.flops / (rates.get(ev.rate_key) * 1e9)
    return ev.flops / (rates.get(ev.rate_key) * 1e9)


def kernel_seconds(ev: OpEvent, rates: Rates, replayer: Replayer) -> float:
    t = replayer.seconds(ev.replay, ev.kind != "elementwise") if ev.replay is not None else None
    return floor_seconds(ev, rates) if t is None else t


def summarize(events: list[OpEvent], rates: Rates, replayer: Replayer) -> dict:
    s = {"ops": len(events), "mm_conv_flops": 0.0, "eigh_flops": 0.0, "elementwise_flops": 0.0, "eigh_matrices": 0.0,
         "floor_s": 0.0, "kernel_s": 0.0, "eigh_floor_s": 0.0, "eigh_flop_floor_s": 0.0}
    for ev in events:
        if ev.kind in ("mm", "conv"):
            s["mm_conv_flops"] += ev.flops
        elif ev.kind == "eigh":
            s["eigh_flops"] += ev.flops
            s["eigh_matrices"] += ev.units
            s["eigh_floor_s"] += floor_seconds(ev, rates)
            s["eigh_flop_floor_s"] += ev.flops / (rates.get(("mm", "float64")) * 1e9)
        else:
            s["elementwise_flops"] += ev.flops
        s["floor_s"] += floor_seconds(ev, rates)
        s["kernel_s"] += kernel_seconds(ev, rates, replayer)
    s["flops"] = s["mm_conv_flops"] + s["eigh_flops"] + s["elementwise_flops"]
    return s


def verdict(measured: float, floor: float, kernel: float, launch: float, eigh_floor: float = 0.0,
            eigh_flop_floor: float = 0.0) -> str:
    """Where the time above the floor goes.  overhead-bound: more than 3× the floor (per-op launch,
    Python/autograd, small-shape kernels) or dominated by eigh's per-matrix LAPACK cost."""
    ratio = measured / floor if floor > 0 else math.inf
    parts = []
    if eigh_floor > 0.3 * measured and eigh_flop_floor > 0:
        parts.append(f"LAPACK per-matrix overhead-bound: eigh takes {eigh_floor / eigh_flop_floor:.0f}× its 9k³ "
                     f"FLOPs at the float64 matmul rate ({100 * eigh_floor / measured:.0f}% of the time)")
    if ratio <= 2.0:
        parts.insert(0, "within 2× of floor")
    else:
        excess = measured - floor
        shape = min(max(kernel - floor, 0.0), excess)
        parts.insert(0, f"{'overhead-bound' if ratio > 3.0 else 'above floor'} ({ratio:.1f}×): of the excess "
                        f"{100 * shape / excess:.0f}% small-shape kernels, {100 * (excess - shape) / excess:.0f}% "
                        f"outside them (ops·t_op alone {100 * min(launch, excess) / excess:.0f}%)")
    return "; ".join(parts)


def bench_regime(name: str, args, rates: Rates, replayer: Replayer) -> dict:
    from lorentz.train.loop import epoch_generator

    cfg, task, field, overrides, t_task = build(name, args.m6_pools)
    seed, lr = cfg.train.seed, cfg.train.lr
    clip = cfg.train.grad_clip if cfg.train.grad_clip > 0 else float("inf")
    scene = task.scene()
    batches = [task.batch(epoch_generator(seed, e)) for e in range(1, args.repeats + 3)]
    pos0, neg0 = batches[0]
    check = check_segmentation(field, lr, scene, pos0, neg0, clip)

    # count: one segmented step and one real step under the counting modes
    fcount = copy.deepcopy(field)
    ocount = adam(fcount.parameters(), lr)
    counting = Counting()
    with corner_gathers(), counting.counter:
        segmented_step(fcount, ocount, scene, pos0, neg0, clip, counting.probe)
    seg_events = counting.counter.events
    whole = Counting()
    with corner_gathers(), whole.counter:
        with whole.probe("step", "all"):
            real_step(fcount, ocount, scene, pos0, neg0, clip)
    interp = interpolation_check(field, lr, scene, pos0, neg0, clip, min(args.repeats, 7))

    # time: alternate real and segmented steps on the training batches (2 warm-up steps each)
    opt = adam(field.parameters(), lr)
    timing = Timing()
    t_real, t_seg = [], []
    comp_times: dict[tuple[str, str], list[float]] = defaultdict(list)
    for i, (pos, neg) in enumerate(batches):
        t0 = time.perf_counter()
        real_step(field, opt, scene, pos, neg, clip)
        dt = time.perf_counter() - t0
        timing.current = defaultdict(float)
        t0 = time.perf_counter()
        segmented_step(field, opt, scene, pos, neg, clip, timing.probe)
        ds = time.perf_counter() - t0
        if i >= 2:
            t_real.append(dt)
            t_seg.append(ds)
            for k, v in timing.current.items():
                comp_times[k].append(v)

    t_op = rates.get(("op",))
    rows = []
    for comp in COMPONENTS:
        for direction in (("step",) if comp == "optimizer" else ("fwd", "bwd")):
            evs = [e for e in seg_events if e.region == (comp, direction)]
            s = summarize(evs, rates, replayer)
            fc_total = counting.flopcounter_totals.get((comp, direction), 0)
            measured = statistics.median(comp_times[(comp, direction)])
            launch = s["ops"] * t_op
            rows.append({"component": comp, "direction": direction, **s, "flopcounter_flops": fc_total,
                         "measured_s": measured, "ratio": measured / s["floor_s"] if s["floor_s"] > 0 else None,
                         "launch_est_s": launch, "verdict": verdict(measured, s["floor_s"], s["kernel_s"], launch,
                                                                    s["eigh_floor_s"], s["eigh_flop_floor_s"]),
                         "rate_keys": sorted({"/".join(map(str, e.rate_key)) for e in evs if e.kind != "elementwise"})})
    seg_total = summarize(seg_events, rates, replayer)
    real_total = summarize(whole.counter.events, rates, replayer)
    rounds = interleaved_rounds(whole.counter.events, field, opt, scene, batches, clip, args.rounds)
    step_real = statistics.median(t_real)
    step_seg = statistics.median(t_seg)
    fc_seg = sum(counting.flopcounter_totals.values())
    fc_real = whole.flopcounter_totals[("step", "all")]
    mismatch = [f"{r['component']}/{r['direction']}" for r in rows if r["flopcounter_flops"] != r["mm_conv_flops"]]
    return {
        "regime": name, "overrides": overrides, "task_build_s": t_task,
        "description": describe(cfg, field, pos0, neg0), "check": check, "interpolation": interp,
        "rows": rows,
        "step": {"measured_real_s": step_real, "measured_segmented_s": step_seg,
                 "floor_s": real_total["floor_s"], "kernel_s": real_total["kernel_s"],
                 "ratio": step_real / real_total["floor_s"], "flops": real_total["flops"],
                 "eigh_floor_s": real_total["eigh_floor_s"], "eigh_flop_floor_s": real_total["eigh_flop_floor_s"],
                 "flop_only_floor_s": real_total["floor_s"] - real_total["eigh_floor_s"]
                 + real_total["eigh_flop_floor_s"],
                 "mm_conv_flops": real_total["mm_conv_flops"], "eigh_flops": real_total["eigh_flops"],
                 "elementwise_flops": real_total["elementwise_flops"], "ops": real_total["ops"],
                 "launch_est_s": real_total["ops"] * t_op,
                 "flopcounter_flops_real": fc_real, "flopcounter_flops_segmented": fc_seg,
                 "segmented_flops": seg_total["flops"], "segmented_ops": seg_total["ops"],
                 "segmented_mm_conv_flops": seg_total["mm_conv_flops"], "segmented_eigh_flops": seg_total["eigh_flops"],
                 "segmented_elementwise_flops": seg_total["elementwise_flops"],
                 "flop_counter_mismatch": mismatch,
                 "rounds": rounds, **round_summary(rounds)},
    }


def interleaved_rounds(events: list[OpEvent], field, opt, scene, batches, clip: float, rounds: int) -> list[dict]:
    """The whole step's ratio to its floor, measured ``rounds`` times: each round re-measures the
    rates this step's ops use (a fresh ``Rates``) and then times the real step (median of five after
    two warm-up steps: the first steps after the rates' large buffers ran up to 1.5× slower), so that
    each ratio's two sides come from the same minute of a shared, noisy host.
    The rates measured once at the start and the steps timed minutes later moved by up to 2× apart
    on this project's machines (2.0× and 4.2× for the same btz3d step within two minutes)."""
    keys = sorted({ev.rate_key for ev in events}, key=lambda k: tuple(map(str, k)))
    out = []
    for r in range(rounds):
        fresh = Rates()
        for key in keys:
            fresh.get(key)
        floor = sum(floor_seconds(ev, fresh) for ev in events)
        times = []
        for i in range(7):
            pos, neg = batches[(r * 7 + i) % len(batches)]
            t0 = time.perf_counter()
            real_step(field, opt, scene, pos, neg, clip)
            if i >= 2:
                times.append(time.perf_counter() - t0)
        measured = statistics.median(times)
        out.append({"floor_s": floor, "measured_s": measured, "ratio": measured / floor})
    return out


def round_summary(rounds: list[dict]) -> dict:
    """Median, least and largest of the rounds' ratios (None without rounds)."""
    if not rounds:
        return {"ratio_rounds_median": None, "ratio_rounds_min": None, "ratio_rounds_max": None}
    ratios = [r["ratio"] for r in rounds]
    return {"ratio_rounds_median": statistics.median(ratios), "ratio_rounds_min": min(ratios),
            "ratio_rounds_max": max(ratios)}


# ---------------------------------------------------------------- output


def _mf(x: float) -> str:
    return f"{x / 1e6:.2f}"


def _ms(x: float) -> str:
    return f"{x * 1e3:.3f}"


HEAD = ("component", "dir", "ops", "mm/conv MFLOP", "eigh MFLOP", "elem MFLOP", "measured ms", "floor ms",
        "ratio", "kernel ms", "ops·t_op ms", "verdict")


def regime_table(res: dict) -> list[list[str]]:
    out = []
    for r in res["rows"]:
        out.append([r["component"], r["direction"], str(r["ops"]), _mf(r["mm_conv_flops"]), _mf(r["eigh_flops"]),
                    _mf(r["elementwise_flops"]), _ms(r["measured_s"]), _ms(r["floor_s"]),
                    f"{r['ratio']:.1f}" if r["ratio"] is not None else "-", _ms(r["kernel_s"]),
                    _ms(r["launch_est_s"]), r["verdict"]])
    s = res["step"]
    out.append(["step (real)", "all", str(s["ops"]), _mf(s["mm_conv_flops"]), _mf(s["eigh_flops"]),
                _mf(s["elementwise_flops"]), _ms(s["measured_real_s"]), _ms(s["floor_s"]), f"{s['ratio']:.1f}",
                _ms(s["kernel_s"]), _ms(s["launch_est_s"]),
                verdict(s["measured_real_s"], s["floor_s"], s["kernel_s"], s["launch_est_s"], s["eigh_floor_s"],
                        s["eigh_flop_floor_s"])])
    out.append(["(cut step)", "all", str(s["segmented_ops"]), _mf(s["segmented_mm_conv_flops"]),
                _mf(s["segmented_eigh_flops"]), _mf(s["segmented_elementwise_flops"]), _ms(s["measured_segmented_s"]),
                "", "", "", "", "the pieces above in one step (cut into components), timed whole"])
    return out


def rates_rows(rates: Rates) -> list[list[str]]:
    rows = []
    for key, r in sorted(rates.table.items(), key=lambda kv: tuple(map(str, kv[0]))):
        if key[0] == "eigh":
            val = f"{r['value']:.3g} matrices/s ({r['us_per_matrix']:.2f} µs/matrix; {r['gflops_at_9k3']:.3f} GFLOP/s at 9k³)"
        elif key[0] == "op":
            val = f"{r['value'] * 1e6:.2f} µs/op"
        else:
            val = f"{r['value']:.2f} GFLOP/s"
        rows.append(["/".join(map(str, key)), r["what"], val])
    return rows


def fmt_text(rows: list[list[str]], head) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]
    lines = ["  ".join(str(x).ljust(w) if i in (0, 1, len(head) - 1) else str(x).rjust(w)
                       for i, (x, w) in enumerate(zip(r, widths))) for r in [list(head)] + rows]
    return "\n".join(lines)


def fmt_md(rows: list[list[str]], head) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(str(x).replace("|", "\\|") for x in r) + " |" for r in rows]
    return "\n".join(lines)


def regime_header(res: dict) -> list[str]:
    c = res["check"]
    s = res["step"]
    lines = [res["description"],
             "settings: " + ("defaults" if not res["overrides"] else "defaults + " + " ".join(res["overrides"])
                             + " (pools only; the batch and step are the default ones)")
             + f"; task built in {res['task_build_s']:.1f} s",
             f"cut step vs real step: loss rel diff {c['loss_rel_diff']:.1e}, grads {c['grad_max_rel_diff']:.1e}, "
             f"weights after Adam {c['weight_max_rel_diff']:.1e}",
             f"FlopCounterMode mm/conv FLOPs: real step {s['flopcounter_flops_real']:,}, cut step "
             f"{s['flopcounter_flops_segmented']:,}; OpCounter agrees per piece: "
             + ("yes" if not s["flop_counter_mismatch"] else "NO: " + ", ".join(s["flop_counter_mismatch"]))]
    i = res["interpolation"]
    lines.append(f"library step vs the counted one (corner gathers): loss rel diff {i['loss_rel_diff']:.1e}, grads "
                 f"{i['grad_max_rel_diff']:.1e}; {_ms(i['library_s'])} ms against {_ms(i['gathers_s'])} ms "
                 f"({i['library_s'] / i['gathers_s']:.2f}×, interleaved)")
    if s["rounds"]:
        lines.append(f"step against its floor in {len(s['rounds'])} interleaved rounds (rates re-measured each round): "
                     f"median {s['ratio_rounds_median']:.2f}× [{s['ratio_rounds_min']:.2f}, {s['ratio_rounds_max']:.2f}]; "
                     + ", ".join(f"{_ms(r['measured_s'])}/{_ms(r['floor_s'])} ms" for r in s["rounds"]))
    return lines


def overhead_summary(res: dict) -> list[str]:
    rows = sorted(res["rows"], key=lambda r: r["measured_s"] - r["floor_s"], reverse=True)
    total = res["step"]["measured_segmented_s"]
    out = []
    for r in rows:
        if r["ratio"] is not None and r["ratio"] > 2.0:
            out.append(f"{r['component']}/{r['direction']}: {_ms(r['measured_s'])} ms = {r['ratio']:.0f}× its floor "
                       f"({100 * r['measured_s'] / total:.0f}% of the cut step); {r['verdict']}")
    return out


def strict(obj):
    """JSON-safe: non-finite floats become null, tuples lists."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict(v) for v in obj]
    return obj


@contextmanager
def corner_gathers():
    """Within it, the readout interpolates by the 2^d corner gathers.  The library's compiled loops (training) and
    its CSR product (points without gradient on 3-, 4- and 6-axis grids) are not seen or cannot run under a dispatch mode
    (FlopCounterMode, OpCounter): the steps are *counted* by the gathers, which do the same 2^d·C
    multiply-adds per point from the same corner indices and weights, and *timed* as the library
    runs them.  ``interpolation_check`` compares the two."""
    import lorentz.field.encoders as enc

    saved = enc.SPARSE_PRODUCT, enc.COMPILED
    enc.SPARSE_PRODUCT = enc.COMPILED = False
    try:
        yield
    finally:
        enc.SPARSE_PRODUCT, enc.COMPILED = saved


def interpolation_check(field, lr, scene, pos, neg, clip, repeats: int) -> dict:
    """The real step with the library's interpolation against the same step by corner gathers (what
    is counted): loss and gradients from the same weights and batch, and the two steps' median times."""
    fa, fb = copy.deepcopy(field), copy.deepcopy(field)
    oa, ob = adam(fa.parameters(), lr), adam(fb.parameters(), lr)
    la = real_step(fa, oa, scene, pos, neg, clip)
    with corner_gathers():
        lb = real_step(fb, ob, scene, pos, neg, clip)

    grad = max(_rel(pa.grad, pb.grad) for pa, pb in zip(fa.parameters(), fb.parameters()))
    times = {"library": [], "gathers": []}
    for i in range(repeats + 2):  # interleaved, two warm-up steps each
        for key, f, o in (("library", fa, oa), ("gathers", fb, ob)):
            with corner_gathers() if key == "gathers" else contextlib.nullcontext():
                t0 = time.perf_counter()
                real_step(f, o, scene, pos, neg, clip)
                dt = time.perf_counter() - t0
            if i >= 2:
                times[key].append(dt)
    return {"loss_rel_diff": _rel(la, lb), "grad_max_rel_diff": grad,
            "library_s": statistics.median(times["library"]), "gathers_s": statistics.median(times["gathers"])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--regimes", default=",".join(ALL_REGIMES), help="comma-separated regimes (default: all four)")
    ap.add_argument("--repeats", type=int, default=15, help="timed steps per regime (median; default 15)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    ap.add_argument("--m6-pools", choices=("small", "paper"), default="small",
                    help="manipulator6d pools: 'small' (pool = batch size, seconds) or 'paper' (default pools, "
                         "about half an hour of RRTConnect planning)")
    ap.add_argument("--rounds", type=int, default=5,
                    help="interleaved rounds of (rates, step) per regime for the step's ratio (median; default 5, 0: none)")
    ap.add_argument("--out", help="write the tables as markdown to this file")
    ap.add_argument("--json", help="write the results as strict JSON to this file")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be >= 1")
    if args.rounds < 0:
        ap.error("--rounds must be >= 0")
    names = [n.strip() for n in args.regimes.split(",") if n.strip()]
    unknown = [n for n in names if n not in ALL_REGIMES]
    if unknown:
        ap.error(f"unknown regime(s) {unknown}; known: {', '.join(ALL_REGIMES)}")
    torch.set_num_threads(args.threads)
    rates, replayer = Rates(), Replayer()
    for key in [("mm", "float32"), ("mm", "float64"), ("conv", 2, "fwd", "float32"), ("conv", 2, "bwd", "float32"),
                ("conv", 3, "fwd", "float32"), ("conv", 3, "bwd", "float32"), ("ew", "float32"), ("ew", "float64"),
                ("op",)] + [("eigh", k) for k in (2, 3, 4, 6)]:
        rates.get(key)
    header = (f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), median of {args.repeats} steps; "
              "timed: the library's step (interpolation by its CSR product, 2D by grid_sample); counted: the "
              "same step with the CSR product's corner gathers (corner_gathers)")
    print(header, flush=True)
    results, md = [], [f"# FLOP floor of one training step\n\n`python benchmarks/bench_floor.py "
                       f"{' '.join(sys.argv[1:] if argv is None else argv)}`\n\n{header}\n"]
    for name in names:
        print(f"\n== {name}", flush=True)
        res = bench_regime(name, args, rates, replayer)
        results.append(res)
        for line in regime_header(res):
            print("  " + line)
        print(fmt_text(regime_table(res), HEAD))
        print("overhead-bound (measured − floor, largest first):")
        for line in overhead_summary(res) or ["(none)"]:
            print("  " + line)
        md.append(f"\n## {name}\n\n" + "\n".join(f"- {l}" for l in regime_header(res)) + "\n\n"
                  + fmt_md(regime_table(res), HEAD) + "\n\nOverhead-bound:\n\n"
                  + "\n".join(f"- {l}" for l in overhead_summary(res) or ["(none)"]) + "\n")
    if replayer.failed:
        print(f"\nops not replayable on random data (counted at their floor in 'kernel'): {sorted(replayer.failed)}")
    print("\nmachine rates (same run):")
    print(fmt_text(rates_rows(rates), ("key", "measured on", "rate")))
    summary = ("summary (whole real step): " + "; ".join(
        f"{r['regime']} {_ms(r['step']['measured_real_s'])} ms = {r['step']['ratio']:.1f}× floor "
        f"{_ms(r['step']['floor_s'])} ms ({r['step']['measured_real_s'] / r['step']['flop_only_floor_s']:.1f}× the "
        f"FLOP-only floor {_ms(r['step']['flop_only_floor_s'])} ms, eigh at 9k³ / float64 matmul rate)"
        + (f"; interleaved rounds median {r['step']['ratio_rounds_median']:.2f}× [{r['step']['ratio_rounds_min']:.2f}, "
           f"{r['step']['ratio_rounds_max']:.2f}]" if r["step"]["rounds"] else "") for r in results))
    print("\n" + summary)
    md.append("\n" + summary + "\n")
    md.append("\n## Machine rates (same run)\n\n" + fmt_md(rates_rows(rates), ("key", "measured on", "rate")) + "\n")
    md.append("\nFLOPs: matmul/conv from torch.utils.flop_counter.FlopCounterMode; eigh 9k³ per k×k matrix "
              "(symmetric QR with eigenvectors), floored at the measured per-matrix eigh rate; every other op one "
              "flop per element, floored at the elementwise rate. kernel: each matmul/conv/eigh op replayed alone "
              "at the step's shapes. ops·t_op: dispatched aten ops × one tiny op's time.\n")
    if args.out:
        with open(args.out, "w") as f:
            f.write("".join(md))
    if args.json:
        payload = {"torch": torch.__version__, "threads": torch.get_num_threads(), "repeats": args.repeats,
                   "rates": {"/".join(map(str, k)): v for k, v in rates.table.items()}, "regimes": results}
        with open(args.json, "w") as f:
            json.dump(strict(payload), f, indent=1, allow_nan=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
