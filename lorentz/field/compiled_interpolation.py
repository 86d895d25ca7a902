"""The readout's n-linear interpolation for training, forward and backward to the feature map, as compiled
loops (numba).

For points x_p (P, d) that need no gradient (training paths are data) and a feature map F (C, N_0, …, N_{d−1})
that does, with u = (x − lo)/(hi − lo)·(N − 1) clamped to [0, N − 1], i0 = min(⌊u⌋, N − 2), f = u − i0:

    v_pc = Σ_k w_pk F[c, idx_pk],     w_pk = Π_a (f_a if bit_a(k) else 1 − f_a),   k over the 2^d corners,

and the backward to the map is the scatter ∂L/∂F[c, idx_pk] += w_pk ∂L/∂v_pc (the transpose of the same sparse
matrix).  These are the corner indices and weights of ``encoders.multilinear_interpolate``'s gathers and CSR
product, which this replaces where it would take them in training; why: there the CSR product is rebuilt every
step from tens of small tensor operations (indices, weights, row pointers) and its backward is a second sparse
product, which at the training batches (9,600 points on a 12³ or 12⁴ grid, 20 features) cost 3–5× this loop's
time (``benchmarks/bench_interpolation.py``).

Arithmetic: the map's dtype throughout, the weights formed as the tensor path forms them and the sums run corner
by corner as the gathers' do, so the forward is theirs to rounding; the backward's scatter adds in another order.

Shapes: F (C, N_0, …) float32 or float64, x (P, d) → (P, C) in F's dtype.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import torch


class CompiledInterpolation(torch.autograd.Function):
    """(fmap (C, N_0, …), x (P, d) without gradient, lo, hi) → (P, C): the interpolation, differentiable in fmap."""

    @staticmethod
    def forward(ctx, fmap: torch.Tensor, x: torch.Tensor, lo: float, hi: float) -> torch.Tensor:
        C, *N = fmap.shape
        d = len(N)
        strides = np.ones(d, dtype=np.int64)
        for a in range(d - 2, -1, -1):
            strides[a] = strides[a + 1] * N[a + 1]
        xn = np.ascontiguousarray(x.detach().to(fmap.dtype).numpy())
        P, dtype = xn.shape[0], xn.dtype
        idx = np.empty((P, 1 << d), dtype=np.int64)
        w = np.empty((P, 1 << d), dtype=dtype)
        # the box and the node counts in the map's dtype, as the tensor path's arithmetic has them
        box = np.asarray([lo, hi - lo], dtype=dtype)
        last = np.asarray(N, dtype=dtype) - 1
        _corners(xn, box, last, np.maximum(last - 1, 0), np.asarray(N, dtype=np.int64) - 1, strides, idx, w)
        nodes = np.ascontiguousarray(fmap.detach().reshape(C, -1).T.numpy())  # (ΠN, C)
        out = np.empty((P, C), dtype=dtype)
        _gather(nodes, idx, w, out)
        ctx.save_for_backward(torch.from_numpy(idx), torch.from_numpy(w))
        ctx.map_shape = fmap.shape
        return torch.from_numpy(out)

    @staticmethod
    def backward(ctx, grad_out: torch.Tensor):
        idx, w = ctx.saved_tensors
        C, nodes = ctx.map_shape[0], math.prod(ctx.map_shape[1:])
        grad = np.zeros((nodes, C), dtype=w.numpy().dtype)
        _scatter(np.ascontiguousarray(grad_out.detach().to(w.dtype).numpy()), idx.numpy(), w.numpy(), grad)
        return torch.from_numpy(np.ascontiguousarray(grad.T)).reshape(ctx.map_shape), None, None, None


@numba.njit(cache=True)
def _corners(x, box, last, below_last, last_index, strides, idx, w):
    """Each point's 2^d corner indices (P, 2^d) and weights, corner k's bit for axis a = (k >> (d − 1 − a)) & 1,
    in x's dtype throughout (box = (lo, hi − lo), last = N − 1, below_last = max(N − 2, 0) in it), as the tensor
    path computes them: u = (x − lo)/(hi − lo)·(N − 1) clamped to [0, N − 1], i0 = min(⌊u⌋, N − 2),
    f = u − i0."""
    P, d = x.shape
    K = 1 << d
    one = box[1] / box[1]
    for p in range(P):
        for k in range(K):
            idx[p, k] = 0
            w[p, k] = one
        for a in range(d):
            u = (x[p, a] - box[0]) / box[1] * last[a]
            if u < 0:
                u = u - u
            if u > last[a]:
                u = last[a]
            i0 = min(np.floor(u), below_last[a])
            f = u - i0
            lower = int(i0)
            upper = min(lower + 1, last_index[a])
            for k in range(K):
                if (k >> (d - 1 - a)) & 1:
                    idx[p, k] += upper * strides[a]
                    w[p, k] *= f
                else:
                    idx[p, k] += lower * strides[a]
                    w[p, k] *= one - f


@numba.njit(cache=True)
def _gather(nodes, idx, w, out):
    """out (P, C) = Σ_k w[p, k] nodes[idx[p, k]]."""
    P, K = idx.shape
    C = nodes.shape[1]
    for p in range(P):
        for c in range(C):
            out[p, c] = 0.0
        for k in range(K):
            wk, r = w[p, k], idx[p, k]
            for c in range(C):
                out[p, c] += wk * nodes[r, c]


@numba.njit(cache=True)
def _scatter(grad_out, idx, w, grad):
    """grad[idx[p, k]] += w[p, k] grad_out[p]: the gather's transpose."""
    P, K = idx.shape
    C = grad_out.shape[1]
    for p in range(P):
        for k in range(K):
            wk, r = w[p, k], idx[p, k]
            for c in range(C):
                grad[r, c] += wk * grad_out[p, c]
