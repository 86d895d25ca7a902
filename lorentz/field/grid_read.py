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

Several grids (``Grids``, ``read_grids``): their values side by side in one buffer, each point reads the
grid it is given with the same 2ᵈ gathers, so a stack of tables (``lorentz.field.tabulated.TableStack``: a fine
one over the obstacles, a coarse one over the arm's reach) is one pass instead of one per table and the
routing of points to tables and back; on 16 planner queries 0.93× the plan time, the costs bit-identical.

Shapes: values (C, N_0·…·N_{d−1}) channel-first, axis 0 the slowest; x (M, d) float64 → (C, M) in the
values' dtype, differentiable in x (not in the values).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import torch

from lorentz.geometry.contract import last_sum


class Grids(NamedTuple):
    """T node grids of one dimension d whose channel-first values lie side by side in one (C, ΣN_t)
    buffer: grid t holds nodes ``offsets[t]`` … of the buffer, axis 0 the slowest.  Float64 rows (T, d)."""

    lo: torch.Tensor  # (T, d) each grid's lower corner
    per_h: torch.Tensor  # (T, d) its nodes per unit length, (N − 1)/(hi − lo)
    sizes: torch.Tensor  # (T, d) its node counts N
    strides: torch.Tensor  # (T, d) its axes' strides in the buffer
    offsets: torch.Tensor  # (T,) where its nodes begin

    @classmethod
    def of(cls, boxes: Sequence[tuple[torch.Tensor, torch.Tensor, Sequence[int]]]) -> "Grids":
        """The grids of (lo, hi, shape) triples, their values stored one after the other in that order."""
        rows, start = [], 0
        for lo, hi, shape in boxes:
            strides = [1] * len(shape)
            for a in range(len(shape) - 2, -1, -1):
                strides[a] = strides[a + 1] * int(shape[a + 1])
            sizes = torch.tensor([float(n) for n in shape], dtype=torch.float64)
            lo64, hi64 = lo.to(torch.float64).reshape(-1), hi.to(torch.float64).reshape(-1)
            rows.append((lo64, (sizes - 1) / (hi64 - lo64), sizes, torch.tensor(strides, dtype=torch.float64),
                         float(start)))
            start += int(torch.tensor(list(shape)).prod())
        lo, per_h, sizes, strides, offsets = zip(*rows)
        return cls(torch.stack(lo), torch.stack(per_h), torch.stack(sizes), torch.stack(strides),
                   torch.tensor(offsets, dtype=torch.float64))


def read_grids(values: torch.Tensor, x: torch.Tensor, grids: Grids, which: torch.Tensor | None,
               gradient: bool = False) -> tuple[torch.Tensor, torch.Tensor | None]:
    """(v (C, M) in the values' dtype, ∂v/∂x (d, C, M) float64 or None): the read of each point x_m (M, d)
    float64 in its grid ``which[m]`` (None: the only grid) of ``grids``, whose values lie side by side in
    ``values`` (C, ΣN), one pass of 2ᵈ gathers for all the grids; with ``gradient`` its derivative along each
    axis (0 along a clamped one).  No autograd (``grids_read`` has it)."""
    d = x.shape[-1]
    if which is None:
        lo, per_h, sizes, strides, offset = (t[0].to(x.device) for t in grids)
        step = [int(v) for v in strides.tolist()]  # the corners' offsets along each axis
    else:
        lo, per_h, sizes, strides, offset = (t.to(x.device).index_select(0, which) for t in grids)
        step = list(strides.long().T)  # (M,) per axis
    u = (x - lo) * per_h
    inside = (u >= 0) & (u <= sizes - 1)
    u = torch.minimum(u.clamp_min(0.0), sizes - 1)
    i0 = torch.minimum(u.floor(), (sizes - 2).clamp_min(0))
    f = (u - i0).to(values.dtype).T.contiguous()  # (d, M) fractions, row per axis
    # the cell's first node, offset + Σ_a i0_a·stride_a, as a product (exact in float64 below 2^53 nodes)
    base = (i0 @ strides + offset if which is None else last_sum(i0 * strides) + offset).long()
    index = [base]  # the 2ᵈ corners in binary order (axis 0 the highest bit), by doubling axis by axis
    for a in range(d):
        index = [j for i in index for j in (i, i + step[a])]
    nodes = [(values.index_select(1, i), {}) for i in index]  # each node (value, {axis: ∂/∂f})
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
    """(values (C, ΣN), x (M, d) float64, grids, which (M,) or None) → (C, M): ``read_grids``, differentiable in x."""

    @staticmethod
    def forward(ctx, values: torch.Tensor, x: torch.Tensor, grids: Grids, which: torch.Tensor | None) -> torch.Tensor:
        value, dv = read_grids(values, x, grids, which, gradient=ctx.needs_input_grad[1])
        if dv is not None:
            ctx.save_for_backward(dv)
        return value

    @staticmethod
    def backward(ctx, grad_out: torch.Tensor):
        (dv,) = ctx.saved_tensors  # (d, C, M)
        return None, (dv * grad_out.to(dv.dtype)).sum(1).T, None, None


def grids_read(values: torch.Tensor, x: torch.Tensor, grids: Grids, which: torch.Tensor | None = None) -> torch.Tensor:
    """``read_grids`` (C, M) with autograd in x (M, d) float64: the read of a table that keeps its ``Grids``."""
    return GridRead.apply(values, x, grids, which)


def grid_read(values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
              shape: Sequence[int]) -> torch.Tensor:
    """The multilinear read (C, M) of ``values`` (C, ΠN) on the nodes of ``shape`` over [lo, hi] at
    x (M, d), differentiable in x (module doc)."""
    if values.dim() != 2 or values.shape[1] != int(torch.tensor(list(shape)).prod()):
        raise ValueError(f"values must be (C, {'·'.join(map(str, shape))}), got {tuple(values.shape)}")
    if x.dim() != 2 or x.shape[1] != len(shape):
        raise ValueError(f"points must be (M, {len(shape)}), got {tuple(x.shape)}")
    if min(shape) < 2:
        raise ValueError(f"every axis needs 2 or more nodes, got {tuple(shape)}")
    return grids_read(values, x.to(torch.float64), Grids.of([(lo, hi, shape)]))
