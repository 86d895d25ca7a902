"""Scene encoders: a CNN over a d-dimensional grid (d = 2, 3, 4), n-linear interpolation of
its feature map at query points, and a Fourier positional encoding.

Grids are channel-first without a batch axis: a scene is (C, N_0, …, N_{d−1}) and covers the
box [lo, hi]^d with nodes at both ends (node i of axis a sits at lo + i·(hi − lo)/(N_a − 1)).
PyTorch has no 4D convolution; ``Conv4d`` builds one from a 3D convolution whose output
channels hold the k taps along the first axis, shifted and summed.  Small 3D grids convolve by one
matrix product over the shifted copies of the grid (``Conv3d``), about twice as fast on one CPU
thread as oneDNN's kernels at these sizes.
"""

from __future__ import annotations

import itertools
import math
import warnings

import torch
import torch.nn as nn
import torch.nn.functional as F


class Conv4d(nn.Module):
    """4D convolution, stride 1, zero 'same' padding, odd kernel size k.

    x: (B, C_in, N_0, N_1, N_2, N_3) → (B, C_out, N_0, N_1, N_2, N_3), with
    y[:, o, i] = b_o + Σ_j Σ_c W[o, c, j] ⋆₃ x[:, c, i + j − k//2]  (⋆₃: 3D correlation).
    """

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int = 3, bias: bool = True):
        super().__init__()
        if kernel_size % 2 != 1:
            raise ValueError("Conv4d needs an odd kernel size")
        self.k = kernel_size
        self.in_channels, self.out_channels = in_channels, out_channels
        self.weight = nn.Parameter(torch.empty(out_channels, in_channels, *(kernel_size,) * 4))
        self.bias = nn.Parameter(torch.zeros(out_channels)) if bias else None
        fan_in = in_channels * kernel_size**4
        nn.init.uniform_(self.weight, -1 / math.sqrt(fan_in), 1 / math.sqrt(fan_in))
        if self.bias is not None:
            nn.init.uniform_(self.bias, -1 / math.sqrt(fan_in), 1 / math.sqrt(fan_in))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, C, N0, N1, N2, N3 = x.shape
        k, p, O = self.k, self.k // 2, self.out_channels
        # taps along axis 0 become extra output channels of one 3D convolution
        w3 = self.weight.permute(2, 0, 1, 3, 4, 5).reshape(k * O, C, k, k, k)
        slices = x.permute(0, 2, 1, 3, 4, 5).reshape(B * N0, C, N1, N2, N3)
        y = F.conv3d(slices, w3, padding=p).reshape(B, N0, k, O, N1, N2, N3)
        y = F.pad(y, (0, 0, 0, 0, 0, 0, 0, 0, 0, 0, p, p))  # pad axis N0
        out = sum(y[:, j : j + N0, j] for j in range(k))  # tap j reads slice i + j − p
        out = out.permute(0, 2, 1, 3, 4, 5)
        if self.bias is not None:
            out = out + self.bias.view(1, O, 1, 1, 1, 1)
        return out


# grids of at most this many nodes convolve by one matrix product (``_Im2colConv``); larger ones by
# torch's (oneDNN's) conv3d.  Measured (benchmarks/bench_conv.py, one thread, a 3-layer 32-channel
# CNN, forward and backward, two runs): 12³ 1.6–2.2×, 16³ 1.9–3.0×, 24³ 1.5–1.7× faster by the
# product, 8³ even; 32³ with one input channel (the 6D scene) 4–5× slower.
IM2COL_MAX_NODES = 24**3


class _Im2colConv(torch.autograd.Function):
    """Same-padded, stride-1 convolution of one grid x: (C, N_0, …) with w: (O, C, k, …, k) and
    b: (O,) as one matrix product: y = W·cols + b, cols: (k^d·C, ΠN) the k^d shifted copies of the
    zero-padded grid, W: (O, k^d·C).  Backward: W̄ = ȳ·colsᵀ, b̄ = Σ ȳ, and x̄ the k^d shifted
    slices of Wᵀ·ȳ added into one padded grid (in place, where autograd's own backward of the
    slices would build k^d zero grids)."""

    @staticmethod
    def forward(ctx, x, w, b):
        C, *N = x.shape
        d, O, k = len(N), w.shape[0], w.shape[-1]
        p = k // 2
        xp = F.pad(x, (p,) * (2 * d)).contiguous()
        taps = list(itertools.product(range(k), repeat=d))
        s = xp.stride()  # cols[(j_0 … j_{d−1}), c, i] = xp[c, i + j]: a strided view, copied once
        cols = xp.as_strided((k,) * d + (C, *N), s[1:] + s[:1] + s[1:]).reshape(len(taps) * C, -1)
        W = w.permute(0, *range(2, 2 + d), 1).reshape(O, -1)  # (O, taps·C): tap-major, as cols
        ctx.save_for_backward(cols, W)
        ctx.geometry = (C, N, k, p, taps)
        return torch.addmm(b[:, None], W, cols).view(O, *N)

    @staticmethod
    def backward(ctx, g):
        cols, W = ctx.saved_tensors
        C, N, k, p, taps = ctx.geometry
        d, O = len(N), g.shape[0]
        g2 = g.reshape(O, -1)
        gx = gw = gb = None
        if ctx.needs_input_grad[1]:
            gw = (g2 @ cols.T).view(O, *([k] * d), C).permute(0, d + 1, *range(1, d + 1))
        if ctx.needs_input_grad[2]:
            gb = g2.sum(1)
        if ctx.needs_input_grad[0]:
            gc = (W.T @ g2).view(len(taps), C, *N)
            gxp = g.new_zeros(C, *(n + 2 * p for n in N))
            for t, off in enumerate(taps):
                gxp[(slice(None),) + tuple(slice(o, o + n) for o, n in zip(off, N))] += gc[t]
            gx = gxp[(slice(None),) + tuple(slice(p, p + n) for n in N)]
        return gx, gw, gb


class Conv3d(nn.Conv3d):
    """``nn.Conv3d`` (same parameters, same state dict), same-padded with an odd kernel; one grid
    of at most ``IM2COL_MAX_NODES`` nodes convolves by ``_Im2colConv``, anything else by conv3d."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if (x.dim() == 5 and x.shape[0] == 1 and math.prod(x.shape[2:]) <= IM2COL_MAX_NODES
                and x.device.type == "cpu" and self.bias is not None):
            return _Im2colConv.apply(x[0], self.weight, self.bias).unsqueeze(0)
        return super().forward(x)


def conv_nd(d: int, in_ch: int, out_ch: int, k: int = 3) -> nn.Module:
    if d == 2:
        return nn.Conv2d(in_ch, out_ch, k, padding=k // 2)
    if d == 3:
        return Conv3d(in_ch, out_ch, k, padding=k // 2)
    if d == 4:
        return Conv4d(in_ch, out_ch, k)
    raise ValueError(f"no CNN for grids of dimension {d} (2, 3 or 4)")


class GridCNN(nn.Module):
    """A small CNN: (C_in, N_0, …) → feature map (feature_dim, N_0, …), same resolution."""

    def __init__(self, d: int, in_channels: int, hidden: int, feature_dim: int, layers: int = 3):
        super().__init__()
        if layers < 1:
            raise ValueError("GridCNN needs at least one layer")
        self.d = d
        chans = [in_channels] + [hidden] * (layers - 1) + [feature_dim]
        mods: list[nn.Module] = []
        for i in range(layers):
            mods.append(conv_nd(d, chans[i], chans[i + 1]))
            if i < layers - 1:
                mods.append(nn.SiLU())
        self.net = nn.Sequential(*mods)

    def forward(self, grid: torch.Tensor) -> torch.Tensor:
        if grid.dim() != self.d + 1:
            raise ValueError(f"expected a grid (C, N_0..N_{self.d - 1}), got shape {tuple(grid.shape)}")
        return self.net(grid.unsqueeze(0)).squeeze(0)


# points without gradient: on 2D grids one torch grid_sample kernel (``_grid_sample``); on 3D grids
# the same where no gradient reaches the feature map (validation, planning, recording), the CSR
# product when one does (training); on other grids one CSR product on the CPU (``_sparse_interpolate``).
# Points with a gradient (refinement's ∂G/∂x) on 2- and 3-axis grids: grid_sample unless a point is on
# a face of the box (``_takes_grid_sample``); otherwise the corner gathers.
# ``benchmarks/bench_interpolation.py``, one thread: forward and backward at the training batches,
# 2D grid_sample 0.29× the corner gathers' time, CSR 0.32×; 3D CSR 0.58×, grid_sample 0.51× (0.64–0.68×
# in two earlier runs, against CSR's 0.59–0.65×); 4D CSR 0.59×.  Forward alone in 3D: grid_sample
# 0.26× at 9,600 points and 0.11× at 448 (one horizon-finder call), CSR 0.31× and 0.47×.
# SPARSE_PRODUCT = False: the 2^d corner gathers for d ≥ 3 always (a benchmark that must time what a
# dispatch mode counts sets it).
# Training (the feature map needs a gradient, the points none) on the CPU: the compiled loops of
# ``lorentz.field.compiled_interpolation`` (numba), forward and backward 0.19× the CSR product's time at the 3D
# training batch, 0.32× in 4D, 0.65× grid_sample's in 2D (``benchmarks/bench_interpolation.py``; the training step
# 0.90×, 0.95× and 0.97×, ``benchmarks/bench_compiled_step.py``, ``reports/bench_readout_step.txt``).
# COMPILED = False: the paths above (the FLOP benchmark counts the gathers, which a dispatch mode sees and a
# compiled loop it does not).
GRID_SAMPLE = True
SPARSE_PRODUCT = True
COMPILED = True


def multilinear_interpolate(fmap: torch.Tensor, x: torch.Tensor, lo: float, hi: float) -> torch.Tensor:
    """n-linear interpolation (bi-, tri-, quadrilinear, …) of fmap: (C, N_0, …, N_{d−1}) at
    points x: (..., d) in [lo, hi]^d (clamped to the box) → features (..., C) in fmap's dtype.
    Differentiable in both fmap and x."""
    C, *N = fmap.shape
    d = len(N)
    if x.shape[-1] != d:
        raise ValueError(f"points have {x.shape[-1]} coordinates, the grid has {d} axes")
    batch = x.shape[:-1]
    xf = x.reshape(-1, d).to(fmap.dtype)
    if COMPILED and _takes_compiled(fmap, xf):
        from lorentz.field.compiled_interpolation import CompiledInterpolation
        try:
            return CompiledInterpolation.apply(fmap, xf, lo, hi).reshape(*batch, C)
        except (RuntimeError, TypeError):  # a tensor a transform wraps (torch.func), which has no numpy view
            pass
    if GRID_SAMPLE and d in (2, 3) and _takes_grid_sample(fmap, xf, lo, hi):
        return _grid_sample(fmap, xf, lo, hi).reshape(*batch, C)
    sizes = torch.tensor(N, device=x.device, dtype=fmap.dtype)
    u = ((xf - lo) / (hi - lo)) * (sizes - 1)
    u = torch.clamp(u.clamp_min(0.0), max=sizes - 1)  # clamp passes the full gradient on the faces
    i0 = torch.minimum(u.detach().floor(), (sizes - 2).clamp_min(0)).long()
    frac = u - i0.to(u.dtype)
    strides = [1] * d
    for a in range(d - 2, -1, -1):
        strides[a] = strides[a + 1] * N[a + 1]
    if SPARSE_PRODUCT and not frac.requires_grad and fmap.device.type == "cpu":
        try:
            return _sparse_interpolate(fmap, i0, frac, N, strides).reshape(*batch, C)
        except (RuntimeError, NotImplementedError):  # a tensor subclass or dispatch mode without CSR
            pass  # support (FlopCounterMode, torch.func transforms): the gathers below
    flat = fmap.reshape(C, -1)
    out = torch.zeros(xf.shape[0], C, dtype=fmap.dtype, device=fmap.device)
    for corner in range(2**d):
        idx = torch.zeros(xf.shape[0], dtype=torch.long, device=x.device)
        wgt = torch.ones(xf.shape[0], dtype=fmap.dtype, device=fmap.device)
        for a in range(d):
            bit = (corner >> (d - 1 - a)) & 1
            idx = idx + (i0[:, a] + bit).clamp(max=N[a] - 1) * strides[a]
            wgt = wgt * (frac[:, a] if bit else 1.0 - frac[:, a])
        out = out + wgt.unsqueeze(-1) * flat[:, idx].T
    return out.reshape(*batch, C)


def _takes_compiled(fmap: torch.Tensor, x: torch.Tensor) -> bool:
    """Whether the compiled loops serve a call: training's (a gradient to the feature map, none to the points)
    on plain CPU tensors, with no dispatch mode active (one that counts or transforms operations must see them)."""
    if not (fmap.requires_grad and torch.is_grad_enabled()) or x.requires_grad:
        return False
    if fmap.device.type != "cpu" or type(fmap) is not torch.Tensor or type(x) is not torch.Tensor:
        return False
    return fmap.dtype in (torch.float32, torch.float64) and torch._C._len_torch_dispatch_stack() == 0


def _takes_grid_sample(fmap: torch.Tensor, x: torch.Tensor, lo: float, hi: float) -> bool:
    """Whether ``_grid_sample`` serves a 2- or 3-axis call: without a point gradient, in 2D always
    and in 3D where no gradient reaches the feature map (3D training keeps the CSR product, within
    15% of grid_sample's forward and backward in every run measured); with a point gradient
    (planning's refinement: ∂G/∂x) where none reaches the feature map and no point lies on a face
    of the box.  On a face (a coordinate exactly lo or hi)
    grid_sample's border clamp stops the gradient that the gathers pass in full, one-sided; inside
    and outside the box the two agree to rounding (``tests/test_interpolation.py``)."""
    fmap_grad = fmap.requires_grad and torch.is_grad_enabled()
    if x.requires_grad:
        return not fmap_grad and not bool(((x == lo) | (x == hi)).any())
    return x.shape[-1] == 2 or not fmap_grad


def _grid_sample(fmap: torch.Tensor, x: torch.Tensor, lo: float, hi: float) -> torch.Tensor:
    """The same n-linear interpolation (d = 2 or 3) by torch.nn.functional.grid_sample: nodes at both
    ends of the box (align_corners=True), points outside clamped to it (padding_mode="border", so a
    point on a face reads the face, as the gathers do).  x: (P, d) in axis order 0 … d−1, which
    grid_sample reads last axis first.  Returns (P, C)."""
    C, *N = fmap.shape
    d = len(N)
    g = (2.0 * (x - lo) / (hi - lo) - 1.0).flip(-1).reshape(1, -1, *([1] * (d - 1)), d)
    out = F.grid_sample(fmap.unsqueeze(0), g, mode="bilinear", padding_mode="border", align_corners=True)
    return out.reshape(C, -1).T


def _sparse_interpolate(fmap: torch.Tensor, i0: torch.Tensor, frac: torch.Tensor, N: list[int],
                        strides: list[int]) -> torch.Tensor:
    """The same n-linear interpolation as one sparse product W @ F, for points that need no
    gradient: W (P, ΠN) holds each point's 2^d corner weights in CSR form, F = fmap (ΠN, C); its
    backward to fmap is Wᵀ @ Ḡ.  About 2× faster than 2^d gathers on the CPU (2–6D, 10⁴ points)."""
    P, d = i0.shape
    idx = torch.zeros(P, 1, dtype=torch.long, device=i0.device)
    w = torch.ones(P, 1, dtype=frac.dtype, device=frac.device)
    for a in range(d):  # corner c = (b_0 … b_{d−1}), bit b_a for axis a, axis 0 the most significant
        hi = torch.clamp(i0[:, a] + 1, max=N[a] - 1)
        idx = (idx.unsqueeze(-1) + (torch.stack([i0[:, a], hi], -1) * strides[a]).unsqueeze(1)).flatten(1)
        f = frac[:, a:a + 1]
        w = (w.unsqueeze(-1) * torch.stack([1.0 - f, f], -1)).flatten(1)
    K = idx.shape[1]
    crow = torch.arange(0, P * K + 1, K, device=i0.device)
    with warnings.catch_warnings():  # torch calls CSR tensors beta (once); this product is tested
        warnings.filterwarnings("ignore", message="Sparse CSR tensor support is in beta", category=UserWarning)
        W = torch.sparse_csr_tensor(crow, idx.reshape(-1), w.reshape(-1), (P, int(math.prod(N))),
                                    check_invariants=False)
    return W @ fmap.reshape(fmap.shape[0], -1).T


class FourierEncoding(nn.Module):
    """PE(x) = [x, sin(2^k π x), cos(2^k π x)]_{k<F}: (..., d) → (..., d(1 + 2F))."""

    def __init__(self, d: int, frequencies: int):
        super().__init__()
        self.d, self.frequencies = d, frequencies
        self.register_buffer("scales", (2.0 ** torch.arange(frequencies)) * math.pi, persistent=False)

    @property
    def out_dim(self) -> int:
        return self.d * (1 + 2 * self.frequencies)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.frequencies == 0:
            return x
        ang = x.unsqueeze(-1) * self.scales.to(x.dtype)
        return torch.cat([x, torch.sin(ang).flatten(-2), torch.cos(ang).flatten(-2)], dim=-1)


def mlp(in_dim: int, hidden: int, out_dim: int, layers: int = 3) -> nn.Sequential:
    dims = [in_dim] + [hidden] * (layers - 1) + [out_dim]
    mods: list[nn.Module] = []
    for i in range(layers):
        mods.append(nn.Linear(dims[i], dims[i + 1]))
        if i < layers - 1:
            mods.append(nn.SiLU())
    return nn.Sequential(*mods)
