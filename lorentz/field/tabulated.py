"""A Riemannian metric field tabulated on a regular grid and read between the nodes by d-linear
interpolation of its components.

A table holds g at the nodes x_i = lo + i·(hi − lo)/(N − 1) of a box [lo, hi] ⊂ ℝᵈ (per axis),
as its d(d+1)/2 upper-triangle components, and reads

    ĝ(x) = Σ_c w_c(x) g(x_c),      w_c ≥ 0,  Σ_c w_c = 1,

over the 2ᵈ corners x_c of the cell holding x (points outside the box read its faces).  A convex
combination of symmetric positive-definite matrices is symmetric positive-definite, with
eigenvalues in [min_c λ_min(g(x_c)), max_c λ_max(g(x_c))]: the interpolant is a metric
everywhere, with the field's own eigenvalue bounds, and it is exact at the nodes.  Its error
between them is O(h²·|∂²g|), largest where g is steep (an obstacle's wall).

With ``log_scale`` the table holds instead log s and g/s, s = det(g)^{1/d} (d(d+1)/2 + 1 channels), and
reads ĝ = exp(log ŝ)·(g/s)^: the scale geometrically, the shape linearly.  Still positive-definite (a
positive number times a convex combination of SPD matrices), and exact at the nodes and wherever log s
is affine and g/s constant.  Why: across an obstacle's wall g changes by up to e⁶ (the clamp's ceiling)
over a cell, mostly in its scale; linear reads then put half the wall's price a half cell out into free
space, which over-prices the paths that pass close, while the geometric mean puts its square root there.
Off by default: on the pull-back's tables it priced the field's own free paths of three suite queries closer
to the field's cost (over-priced by 30, 7 and 23% instead of 35, 19 and 50%), but more than tripled the 95th
percentile of the speed error at random configurations (``reports/manipulator6d_refine/table.md``); no suite
was run with it.

Why a table: a field whose metric depends only on the point and one encoded scene (the pull-back's
workspace metric) costs a network pass and an eigendecomposition per point; a table costs one
build per scene and then 2ᵈ reads per point.  ``TableStack`` reads each point from the first
(finest) of several tables whose box contains it.

Shapes: values (M, N_0, …, N_{d−1}), M = d(d+1)/2 (+ 1 with ``log_scale``), in the table's dtype; x (..., d) → ĝ (..., d, d)
float64, differentiable in x (the gradient of the interpolant, piecewise polynomial).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

import torch

from lorentz.field.grid_read import Grids, grids_read, read_grids, successor_rows


def node_coordinates(lo: torch.Tensor, hi: torch.Tensor, shape: Sequence[int]) -> torch.Tensor:
    """The grid's nodes (N_0·…·N_{d−1}, d) float64, axis 0 the slowest."""
    axes = [torch.linspace(float(a), float(b), int(n), dtype=torch.float64) for a, b, n in zip(lo, hi, shape)]
    return torch.stack(torch.meshgrid(*axes, indexing="ij"), dim=-1).reshape(-1, len(axes))


class TabulatedMetric:
    """ĝ(x): the metric at a box's grid nodes, read by d-linear interpolation (module doc)."""

    def __init__(self, values: torch.Tensor, lo, hi, log_scale: bool = False):
        self.lo = torch.as_tensor(lo, dtype=torch.float64).reshape(-1)
        self.hi = torch.as_tensor(hi, dtype=torch.float64).reshape(-1)
        d = self.lo.numel()
        if self.hi.numel() != d or not bool((self.hi > self.lo).all()):
            raise ValueError("the table's box needs lo < hi on every axis, the same number of axes")
        channels = d * (d + 1) // 2 + int(log_scale)
        if values.dim() != d + 1 or values.shape[0] != channels or min(values.shape[1:]) < 2:
            raise ValueError(f"values must be ({channels}, N_0, …) with every N ≥ 2 for d = {d}"
                             f"{' with log_scale' if log_scale else ''}, got shape {tuple(values.shape)}")
        if not bool(torch.isfinite(values).all()):
            raise ValueError("the table holds a value that is not finite")
        self.values, self.d, self.log_scale = values.contiguous(), d, bool(log_scale)
        self._grids = Grids.of([(self.lo, self.hi, self.shape)])

    @functools.cached_property
    def rows(self) -> torch.Tensor:
        """The table as ``grid_read.successor_rows`` (ΠN, 2·channels), made on the first read."""
        return successor_rows(self.values.flatten(1))

    @classmethod
    def of(cls, metric: Callable[[torch.Tensor], torch.Tensor], lo, hi, shape: Sequence[int],
           chunk: int = 100_000, dtype: torch.dtype = torch.float32, log_scale: bool = False) -> TabulatedMetric:
        """The table of ``metric`` (x (B, d) float64 → g (B, d, d), positive-definite) at the nodes of
        ``shape`` over [lo, hi], evaluated ``chunk`` nodes at a time, stored in ``dtype``."""
        lo_t = torch.as_tensor(lo, dtype=torch.float64).reshape(-1)
        hi_t = torch.as_tensor(hi, dtype=torch.float64).reshape(-1)
        if len(shape) != lo_t.numel():
            raise ValueError(f"shape {tuple(shape)} has not one entry per axis of the box")
        nodes = node_coordinates(lo_t, hi_t, shape)
        rows, cols = torch.triu_indices(len(shape), len(shape))
        d = len(shape)

        def channels(g: torch.Tensor) -> torch.Tensor:
            if not log_scale:
                return g[:, rows, cols]
            log_s = torch.linalg.slogdet(g)[1] / d
            return torch.cat([log_s[:, None], (g / log_s.exp()[:, None, None])[:, rows, cols]], dim=-1)

        with torch.no_grad():
            comps = torch.cat([channels(metric(x).to(torch.float64)) for x in nodes.split(chunk)])
        return cls(comps.T.reshape(-1, *shape).to(dtype), lo_t, hi_t, log_scale)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.values.shape[1:])

    def contains(self, x: torch.Tensor) -> torch.Tensor:
        """Whether each point of x (..., d) lies in the box (...,) bool."""
        lo, hi = self.lo.to(x.device, x.dtype), self.hi.to(x.device, x.dtype)
        return ((x >= lo) & (x <= hi)).all(dim=-1)

    def components(self, x: torch.Tensor) -> torch.Tensor:
        """The interpolated channels (..., d(d+1)/2 [+ 1]) float64 at x (..., d): g's components, or
        log s and those of g/s (``log_scale``)."""
        if x.shape[-1] != self.d:
            raise ValueError(f"points must have {self.d} coordinates, got shape {tuple(x.shape)}")
        out = grids_read(self.rows, x.reshape(-1, self.d).to(torch.float64), self._grids)  # (M, C); faces outside
        return out.to(torch.float64).reshape(*x.shape[:-1], -1)

    def metric_and_gradient(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(ĝ (M, d, d), ∂ĝ/∂x (M, d, d, d) float64, the derivative's axis first) at x (M, d), without
        autograd: the read's own derivative (``grid_read.read_grids``), through the scale's exp
        with ``log_scale`` (∂(s·ĥ) = s·ĥ·∂log s + s·∂ĥ)."""
        if x.dim() != 2 or x.shape[-1] != self.d:
            raise ValueError(f"points must be (M, {self.d}), got shape {tuple(x.shape)}")
        return metric_of_read(*read_grids(self.rows, x.to(torch.float64), self._grids, None, gradient=True),
                              self.d, self.log_scale)

    def assemble(self, c: torch.Tensor) -> torch.Tensor:
        """ĝ (..., d, d) from the interpolated channels c (..., channels)."""
        if self.log_scale:
            return c[..., :1, None].exp() * symmetric_from_components(c[..., 1:], self.d)
        return symmetric_from_components(c, self.d)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        """ĝ(x): (..., d, d) float64."""
        return self.assemble(self.components(x))


def metric_of_read(c: torch.Tensor, dc: torch.Tensor, d: int, log_scale: bool) -> tuple[torch.Tensor, torch.Tensor]:
    """(ĝ (M, d, d), ∂ĝ/∂x (M, d, d, d)) float64 of a read's channels c (M, C) and their derivative dc (M, d, C)."""
    c = c.to(torch.float64)
    if not log_scale:
        return symmetric_from_components(c, d), symmetric_from_components(dc, d)
    scale = c[:, :1, None].exp()  # (M, 1, 1)
    g = scale * symmetric_from_components(c[:, 1:], d)
    return g, dc[..., :1, None] * g.unsqueeze(1) + scale.unsqueeze(1) * symmetric_from_components(dc[..., 1:], d)


def symmetric_from_components(c: torch.Tensor, d: int) -> torch.Tensor:
    """The symmetric (..., d, d) of its upper-triangle components c (..., d(d+1)/2) in
    ``torch.triu_indices`` order (row by row)."""
    return c.index_select(-1, _entry_components(d).to(c.device)).reshape(*c.shape[:-1], d, d)


@functools.lru_cache(maxsize=None)
def _entry_components(d: int) -> torch.Tensor:
    """(d·d,) long: the component k_ij each entry (i, j) of a symmetric d×d matrix reads (row-major)."""
    rows, cols = torch.triu_indices(d, d)
    k = torch.empty(d, d, dtype=torch.long)
    k[rows, cols] = k[cols, rows] = torch.arange(rows.numel())
    return k.reshape(-1)


class TableStack:
    """Several tables, finest first: each point reads the first table whose box contains it, the
    last one (which should cover every point it is asked for) where none does."""

    def __init__(self, tables: Sequence[TabulatedMetric]):
        if not tables or len({(t.d, t.log_scale) for t in tables}) != 1:
            raise ValueError("a table stack needs one or more tables of one dimension and one kind (log_scale)")
        if len({t.values.dtype for t in tables}) != 1:
            raise ValueError("a table stack needs tables of one dtype")
        self.tables, self.d = list(tables), tables[0].d
        # the tables' rows one after the other: every point read in one pass (grid_read.read_grids)
        self._rows = torch.cat([successor_rows(t.values.flatten(1)) for t in self.tables])  # not each table's cache
        self._grids = Grids.of([(t.lo, t.hi, t.shape) for t in self.tables])

    def which(self, flat: torch.Tensor) -> torch.Tensor | None:
        """(M,) long: the table each point of flat (M, d) reads, the finest holding it; None for one table."""
        if len(self.tables) == 1:
            return None
        which = torch.full((flat.shape[0],), len(self.tables) - 1, dtype=torch.long, device=flat.device)
        for k in range(len(self.tables) - 2, -1, -1):  # finest last, so it wins
            which = torch.where(self.tables[k].contains(flat), k, which)
        return which

    def components(self, x: torch.Tensor) -> torch.Tensor:
        """The interpolated channels (..., channels) float64, each point from its table."""
        flat = x.reshape(-1, self.d).to(torch.float64)
        out = grids_read(self._rows, flat, self._grids, self.which(flat))
        return out.to(torch.float64).reshape(*x.shape[:-1], -1)

    def metric_and_gradient(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(ĝ (..., d, d), ∂ĝ/∂x (..., d, d, d)) float64, each point from its table, without autograd
        (``TabulatedMetric.metric_and_gradient``)."""
        flat, d = x.reshape(-1, self.d).to(torch.float64), self.d
        g, dg = metric_of_read(*read_grids(self._rows, flat, self._grids, self.which(flat), gradient=True), d,
                               self.tables[0].log_scale)
        return g.reshape(*x.shape[:-1], d, d), dg.reshape(*x.shape[:-1], d, d, d)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        """ĝ(x): (..., d, d) float64."""
        return self.tables[0].assemble(self.components(x))
