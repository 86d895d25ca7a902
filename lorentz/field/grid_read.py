"""Multilinear reads of channels on a regular node grid, with their gradient in the point.

Nodes x_i = lo + i·h on each axis (h = (hi − lo)/(N − 1)); a point x reads the 2ᵈ corners of its cell,

    v(x) = Σ_c Π_a (f_a if c_a = 1 else 1 − f_a) V_c,      f = u − ⌊u⌋,  u = (x − lo)/h,

as d successive linear interpolations (the last axis first).  Points outside the box read its faces
(u clamped to [0, N − 1], as torch's ``grid_sample`` with border padding), with no gradient along a
clamped axis.  The gradient ∂v/∂x_a = (1/h_a)·∂v/∂f_a is carried through the same interpolations
(dual-number style: merging two nodes along axis a gives ∂/∂f_a = V_1 − V_0 and interpolates the
other axes' derivatives), so the backward is one product and one sum per axis.

Why not ``grid_sample``: torch's CPU kernel for 3D reads 140–160 ns a point here (6 channels, float32)
and its backward more; 2ᵈ row gathers of a channel-first table and the interpolations as whole-row
operations read the planner's 135,432 points in 0.54× the time, and at the refinement's 2,816 points
forward and backward cost a handful of operations each.

Shapes: values (C, N_0·…·N_{d−1}) channel-first, axis 0 the slowest; x (M, d) float64 → (C, M) in the
values' dtype, differentiable in x (not in the values).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch


def read(values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor, shape: Sequence[int],
         gradient: bool = False) -> tuple[torch.Tensor, torch.Tensor | None]:
    """(v (C, M) in the values' dtype, ∂v/∂x (d, C, M) float64 or None): the read and, with ``gradient``,
    its derivative along each axis (0 along a clamped one).  x (M, d) float64; no autograd."""
    d = len(shape)
    sizes = torch.tensor(shape, dtype=x.dtype, device=x.device)
    per_h = (sizes - 1) / (hi - lo)  # (d,) du/dx
    u = (x - lo) * per_h
    inside = (u >= 0) & (u <= sizes - 1)
    u = torch.minimum(u.clamp_min(0.0), sizes - 1)
    i0 = torch.minimum(u.floor(), (sizes - 2).clamp_min(0))
    f = (u - i0).to(values.dtype).T.contiguous()  # (d, M) fractions, row per axis
    strides = [1] * d
    for a in range(d - 2, -1, -1):
        strides[a] = strides[a + 1] * int(shape[a + 1])
    # the cell's first node, Σ_a i0_a·stride_a, as a product (exact in float64 below 2^53 nodes)
    base = (i0 @ torch.tensor(strides, dtype=i0.dtype, device=x.device)).long()
    # leaves: the 2ᵈ corners in binary order (axis 0 the highest bit); each node (value, {axis: ∂/∂f})
    nodes = [(values.index_select(1, base + sum(s for a, s in enumerate(strides) if (c >> (d - 1 - a)) & 1)), {})
             for c in range(2 ** d)]
    for a in range(d - 1, -1, -1):  # merge pairs along axis a, the last axis first
        fa = f[a]
        merged = []
        for (v0, g0), (v1, g1) in zip(nodes[0::2], nodes[1::2]):
            diff = v1 - v0
            grads = {}
            if gradient:
                grads = {b: torch.lerp(g0[b], g1[b], fa) for b in g0}
                grads[a] = diff
            merged.append((torch.addcmul(v0, diff, fa), grads))
        nodes = merged
    value, grads = nodes[0]
    if not gradient:
        return value, None
    scale = (per_h * inside).T  # (d, M): 0 along a clamped axis
    return value, torch.stack([grads[a] for a in range(d)]).to(scale.dtype) * scale.unsqueeze(1)


class GridRead(torch.autograd.Function):
    """(values (C, ΠN), x (M, d) float64, lo (d,), hi (d,), shape) → (C, M): the multilinear read."""

    @staticmethod
    def forward(ctx, values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
                shape: Sequence[int]) -> torch.Tensor:
        value, dv = read(values, x, lo, hi, shape, gradient=ctx.needs_input_grad[1])
        if dv is not None:
            ctx.save_for_backward(dv)
        return value

    @staticmethod
    def backward(ctx, grad_out: torch.Tensor):
        (dv,) = ctx.saved_tensors  # (d, C, M)
        return None, (dv * grad_out.to(dv.dtype)).sum(1).T, None, None, None


def _checked(values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor, shape: Sequence[int]):
    if values.dim() != 2 or values.shape[1] != int(torch.tensor(list(shape)).prod()):
        raise ValueError(f"values must be (C, {'·'.join(map(str, shape))}), got {tuple(values.shape)}")
    if x.dim() != 2 or x.shape[1] != len(shape):
        raise ValueError(f"points must be (M, {len(shape)}), got {tuple(x.shape)}")
    if min(shape) < 2:
        raise ValueError(f"every axis needs 2 or more nodes, got {tuple(shape)}")
    return (values, x.to(torch.float64), lo.to(device=x.device, dtype=torch.float64),
            hi.to(device=x.device, dtype=torch.float64), tuple(int(n) for n in shape))


def read_with_gradient(values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
                       shape: Sequence[int]) -> tuple[torch.Tensor, torch.Tensor]:
    """(v (C, M), ∂v/∂x (d, C, M) float64) of ``grid_read``'s arguments, without autograd: for callers that
    write their own backward (the pull-back's quadratic form)."""
    return read(*_checked(values, x, lo, hi, shape), gradient=True)


def grid_read(values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
              shape: Sequence[int]) -> torch.Tensor:
    """The multilinear read (C, M) of ``values`` (C, ΠN) on the nodes of ``shape`` over [lo, hi] at
    x (M, d), differentiable in x (module doc)."""
    return GridRead.apply(*_checked(values, x, lo, hi, shape))
