"""Multilinear reads of channels on a regular node grid, with their gradient in the point.

Nodes x_i = lo + i·h on each axis (h = (hi − lo)/(N − 1)); a point x reads the 2ᵈ corners of its cell,

    v(x) = Σ_c Π_a (f_a if c_a = 1 else 1 − f_a) V_c,      f = u − ⌊u⌋,  u = (x − lo)/h,

as d successive linear interpolations (the last axis last, see Layout).  Points outside the box read its faces
(u clamped to [0, N − 1], as torch's ``grid_sample`` with border padding), with no gradient along a
clamped axis.  The gradient ∂v/∂x_a = (1/h_a)·∂v/∂f_a is carried through the same interpolations
(dual-number style: merging two nodes along axis a gives ∂/∂f_a = V_1 − V_0 and interpolates the
other axes' derivatives), so the backward is one product and one sum per axis.

Layout (``successor_rows``): the table is read from node-major rows (N, 2C), row i holding node i's C
channels and then its successor's along the last axis (node i + 1), so one row gather brings both ends
of a cell's last-axis edge and a point reads its 2ᵈ corners with 2ᵈ⁻¹ gathers of contiguous rows.

Why not ``grid_sample``: torch's CPU kernel for 3D reads 140–160 ns a point here (6 channels, float32)
and its backward more.  Why these rows: against a channel-first table (C, N) gathered corner by corner
(2ᵈ ``index_select`` of C scattered entries each, merged by sub and addcmul) they read the planner's 225,456
points in 0.61–0.81× the time and a refinement call's 2,816 with the gradient in 0.48–0.62×
(``benchmarks/bench_grid_read.py``, 40 interleaved rounds in one process, three runs; the smaller gains when
the host is quiet, the larger when other work contends for memory).

Several grids (``Grids``, ``read_grids``): their rows one after the other in one buffer, each point reads
the grid it is given with the same gathers, so a stack of tables (``lorentz.field.tabulated.TableStack``: a
fine one over the obstacles, a coarse one over the arm's reach) is one pass instead of one per table and
the routing of points to tables and back; on 16 planner queries 0.93× the plan time, the costs bit-identical.

Shapes: values (C, N_0·…·N_{d−1}) channel-first, axis 0 the slowest, made into rows (ΣN, 2C) once; x (M, d)
float64 → (M, C) in the values' dtype, differentiable in x (not in the values).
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


def successor_rows(values: torch.Tensor) -> torch.Tensor:
    """The rows (N, 2C) that ``read_grids`` reads of channel-first values (C, N): row i = (V[:, i], V[:, i + 1]),
    the last row's successor itself (a cell never starts at a grid's last node along its last axis)."""
    nodes = values.T  # (N, C)
    return torch.cat([nodes, torch.cat([nodes[1:], nodes[-1:]])], dim=1).contiguous()


def read_grids(rows: torch.Tensor, x: torch.Tensor, grids: Grids, which: torch.Tensor | None,
               gradient: bool = False) -> tuple[torch.Tensor, torch.Tensor | None]:
    """(v (M, C) in the rows' dtype, ∂v/∂x (M, d, C) float64 or None): the read of each point x_m (M, d)
    float64 in its grid ``which[m]`` (None: the only grid) of ``grids``, whose ``successor_rows`` lie one
    after the other in ``rows`` (ΣN, 2C), one pass of 2ᵈ⁻¹ row gathers for all the grids; with ``gradient``
    its derivative along each axis (0 along a clamped one).  No autograd (``grids_read`` has it)."""
    d, C = x.shape[-1], rows.shape[1] // 2
    if which is None:
        lo, per_h, sizes, strides, offset = (t[0].to(x.device) for t in grids)
        step = [int(v) for v in strides.tolist()]  # the corners' offsets along each axis
    else:
        lo, per_h, sizes, strides, offset = (t.to(x.device).index_select(0, which) for t in grids)
        step = list(strides.long().T)  # (M,) per axis
    u = (x - lo) * per_h
    inside = (u >= 0) & (u <= sizes - 1) if gradient else None
    u = torch.minimum(u.clamp_min(0.0), sizes - 1)
    i0 = torch.minimum(u.floor(), (sizes - 2).clamp_min(0))
    f = (u - i0).to(rows.dtype)  # (M, d) fractions
    # the cell's first node, offset + Σ_a i0_a·stride_a, as a product (exact in float64 below 2^53 nodes)
    base = (i0 @ strides + offset if which is None else last_sum(i0 * strides) + offset).long()
    index = [base]  # the 2ᵈ⁻¹ last-axis edges in binary order (axis 0 the highest bit), by doubling
    for a in range(d - 1):
        index = [j for i in index for j in (i, i + step[a])]
    # merge the edges' whole rows (both ends at once) along axes d − 2 … 0, then split the one row left along
    # the last axis: contiguous (M, 2C) operands with a weight expanded once an axis, where halves of rows
    # (strided) or a (M, 1) weight broadcast over a short last axis run several times slower
    nodes = [(rows.index_select(0, i), {}) for i in index]  # each (value row, {axis: ∂/∂f_a row})
    for a in range(d - 2, -1, -1):
        fa = f[:, a:a + 1].expand(-1, 2 * C).contiguous()
        merged = []
        for (v0, g0), (v1, g1) in zip(nodes[0::2], nodes[1::2]):
            grads = {}
            if gradient:
                grads = {b: torch.lerp(g0[b], g1[b], fa) for b in g0}
                grads[a] = v1 - v0
            merged.append((torch.lerp(v0, v1, fa), grads))
        nodes = merged
    row, grads = nodes[0]
    fa = f[:, d - 1:].expand(-1, C).contiguous()
    value = torch.lerp(row[:, :C], row[:, C:], fa)
    if not gradient:
        return value, None
    grads = {b: torch.lerp(g[:, :C], g[:, C:], fa) for b, g in grads.items()}
    grads[d - 1] = row[:, C:] - row[:, :C]
    scale = (per_h * inside).unsqueeze(-1)  # (M, d, 1): 0 along a clamped axis
    return value, torch.stack([grads[a] for a in range(d)], dim=1).to(scale.dtype) * scale


class GridRead(torch.autograd.Function):
    """(rows (ΣN, 2C), x (M, d) float64, grids, which (M,) or None) → (M, C): ``read_grids``, differentiable in x."""

    @staticmethod
    def forward(ctx, rows: torch.Tensor, x: torch.Tensor, grids: Grids, which: torch.Tensor | None) -> torch.Tensor:
        value, dv = read_grids(rows, x, grids, which, gradient=ctx.needs_input_grad[1])
        if dv is not None:
            ctx.save_for_backward(dv)
        return value

    @staticmethod
    def backward(ctx, grad_out: torch.Tensor):
        (dv,) = ctx.saved_tensors  # (M, d, C)
        return None, last_sum(dv * grad_out.to(dv.dtype).unsqueeze(1)), None, None


def grids_read(rows: torch.Tensor, x: torch.Tensor, grids: Grids, which: torch.Tensor | None = None) -> torch.Tensor:
    """``read_grids`` (M, C) with autograd in x (M, d) float64: the read of a table that keeps its rows and ``Grids``."""
    return GridRead.apply(rows, x, grids, which)


def grid_read(values: torch.Tensor, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
              shape: Sequence[int]) -> torch.Tensor:
    """The multilinear read (M, C) of ``values`` (C, ΠN) on the nodes of ``shape`` over [lo, hi] at
    x (M, d), differentiable in x (module doc; a table read many times keeps its ``successor_rows``)."""
    if values.dim() != 2 or values.shape[1] != int(torch.tensor(list(shape)).prod()):
        raise ValueError(f"values must be (C, {'·'.join(map(str, shape))}), got {tuple(values.shape)}")
    if x.dim() != 2 or x.shape[1] != len(shape):
        raise ValueError(f"points must be (M, {len(shape)}), got {tuple(x.shape)}")
    if min(shape) < 2:
        raise ValueError(f"every axis needs 2 or more nodes, got {tuple(shape)}")
    return grids_read(successor_rows(values), x.to(torch.float64), Grids.of([(lo, hi, shape)]))
