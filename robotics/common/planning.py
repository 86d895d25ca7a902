"""Planning on a metric, in any dimension d: A* over a regular grid with a pluggable edge cost
and neighbour set, and geodesic refinement of a polyline with fixed endpoints.

Grid: ``shape`` nodes per axis over the box [lo, hi] (nodes at both ends), flat index in C
order.  Neighbours are integer offsets (M, d); ``primitive_offsets(d, r)`` gives every
offset in {−r … r}^d whose components have gcd 1 (r = 1: the 3^d − 1 box neighbours; d = 2,
r = 2: the 16-connected set with knight moves), so no edge is a repeat of a shorter one.

Edge cost of the move p → q under a metric G (``metric``: x (..., d) → G (..., d, d)):

    c(p, q) = sqrt(δᵀ G(m) δ),   δ = q − p,  m = (p + q)/2          (midpoint rule)

A* uses h(v) = κ·‖x_v − x_goal‖ with κ ≤ c(p, q)/‖q − p‖ for every edge (the smallest cost
per unit length, or √λ_floor for a metric with G ⪰ λ_floor·I), which is admissible and
consistent, so A* returns a shortest path of the graph.

Geodesic refinement minimises, over the interior points of a polyline p_0 … p_K with p_0 and
p_K fixed, the discrete energy  𝓔 = K Σ_i δ_iᵀ G(m_i) δ_i  (default) or the length
𝓛 = Σ_i sqrt(δ_iᵀ G(m_i) δ_i).  By Cauchy–Schwarz 𝓛² ≤ 𝓔 with equality iff every segment
has the same metric length, so energy minimisers are constant-speed geodesics: the points
cannot bunch up and leave one long segment that jumps over an expensive region, which the
length objective (invariant under sliding points along the curve) permits.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch

Metric = Callable[[torch.Tensor], torch.Tensor]  # x (..., d) float64 → G (..., d, d) float64
CostFn = Callable[[np.ndarray, np.ndarray], np.ndarray]  # p (E, d), q (E, d) → (E,), inf = blocked
Expander = Callable[[int], tuple[np.ndarray, np.ndarray]]  # node → (neighbour nodes (k,), costs (k,))


@dataclass(frozen=True)
class Grid:
    shape: tuple[int, ...]
    lo: tuple[float, ...]
    hi: tuple[float, ...]

    def __post_init__(self):
        if not (len(self.shape) == len(self.lo) == len(self.hi)):
            raise ValueError("shape, lo and hi need one entry per axis")
        if any(s < 2 for s in self.shape) or any(not a < b for a, b in zip(self.lo, self.hi)):
            raise ValueError("every axis needs >= 2 nodes and lo < hi")

    @classmethod
    def cube(cls, n: int, d: int, lo: float, hi: float) -> "Grid":
        return cls((n,) * d, (lo,) * d, (hi,) * d)

    @property
    def d(self) -> int:
        return len(self.shape)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    @property
    def spacing(self) -> np.ndarray:
        return (np.asarray(self.hi) - np.asarray(self.lo)) / (np.asarray(self.shape) - 1)

    def coords(self, flat: np.ndarray | int) -> np.ndarray:
        """Node coordinates (..., d) of flat indices (...)."""
        idx = np.stack(np.unravel_index(np.asarray(flat), self.shape), axis=-1)
        return np.asarray(self.lo) + idx * self.spacing

    def nodes(self) -> np.ndarray:
        """All node coordinates (size, d) in flat order."""
        return self.coords(np.arange(self.size))

    def nearest(self, x: np.ndarray) -> np.ndarray:
        """Flat index of the node nearest to x (..., d) (clamped into the grid)."""
        u = np.rint((np.asarray(x, dtype=np.float64) - np.asarray(self.lo)) / self.spacing).astype(np.int64)
        u = np.clip(u, 0, np.asarray(self.shape) - 1)
        return np.ravel_multi_index(tuple(np.moveaxis(u, -1, 0)), self.shape)


def primitive_offsets(d: int, radius: int = 1) -> np.ndarray:
    """Offsets (M, d) in {−r … r}^d, non-zero, gcd of |components| = 1; sorted by length."""
    rng = range(-radius, radius + 1)
    out = [o for o in itertools.product(rng, repeat=d) if any(o) and math.gcd(*map(abs, o)) == 1]
    out.sort(key=lambda o: (sum(v * v for v in o), o))
    return np.asarray(out, dtype=np.int64)


def neighbour_table(grid: Grid, offsets: np.ndarray) -> np.ndarray:
    """nbr: (size, M) flat neighbour indices, −1 where the move leaves the grid."""
    idx = np.stack(np.unravel_index(np.arange(grid.size), grid.shape), axis=-1)  # (N, d)
    tgt = idx[:, None, :] + offsets[None]  # (N, M, d)
    ok = np.all((tgt >= 0) & (tgt < np.asarray(grid.shape)), axis=-1)
    flat = np.ravel_multi_index(tuple(np.moveaxis(np.where(ok[..., None], tgt, 0), -1, 0)), grid.shape)
    return np.where(ok, flat, -1)


def reverse_slots(offsets: np.ndarray) -> np.ndarray | None:
    """rev[k] = the slot of −offsets[k], or None if the set is not closed under negation."""
    pos = {tuple(o): k for k, o in enumerate(offsets.tolist())}
    rev = [pos.get(tuple(-v for v in o)) for o in offsets.tolist()]
    return None if any(r is None for r in rev) else np.asarray(rev)


def edge_table(grid: Grid, nbr: np.ndarray, cost: CostFn, batch: int = 1 << 16,
               offsets: np.ndarray | None = None) -> np.ndarray:
    """costs: (size, M) float64 of every move, inf where blocked or off the grid.
    With ``offsets`` closed under negation the cost is taken as symmetric, c(p, q) = c(q, p)
    (true of the midpoint rule and of occupancy), and evaluated once per undirected edge."""
    rev = reverse_slots(offsets) if offsets is not None else None
    valid = nbr >= 0
    if rev is not None:
        valid &= (np.arange(nbr.shape[1]) < rev)[None, :]  # one slot of each ± pair
    src, slot = np.nonzero(valid)
    out = np.full(nbr.shape, np.inf)
    for s in range(0, len(src), batch):
        i, k = src[s:s + batch], slot[s:s + batch]
        out[i, k] = cost(grid.coords(i), grid.coords(nbr[i, k]))
    if rev is not None:
        out[nbr[src, slot], rev[slot]] = out[src, slot]
    return out


def metric_cost(metric: Metric, chunk: int = 1 << 16) -> CostFn:
    """Midpoint-rule edge cost sqrt(δᵀ G(m) δ) under ``metric``."""

    def cost(p: np.ndarray, q: np.ndarray) -> np.ndarray:
        out = np.empty(len(p))
        with torch.no_grad():
            for s in range(0, len(p), chunk):
                a = torch.from_numpy(p[s:s + chunk]).to(torch.float64)
                b = torch.from_numpy(q[s:s + chunk]).to(torch.float64)
                delta = b - a
                G = metric(0.5 * (a + b))
                qf = torch.einsum("ei,eij,ej->e", delta, G.to(torch.float64), delta)
                out[s:s + chunk] = torch.sqrt(qf.clamp_min(0.0)).cpu().numpy()
        return out

    return cost


def lattice_metric_cost(metric: Metric, grid: Grid, chunk: int = 1 << 16) -> CostFn:
    """``metric_cost`` for moves between nodes of ``grid``, with G evaluated once per distinct
    midpoint: every midpoint is a node of the doubled grid (spacing h/2), which many moves share."""
    lo, half = np.asarray(grid.lo), 0.5 * grid.spacing
    dshape = tuple(2 * np.asarray(grid.shape) - 1)

    def cost(p: np.ndarray, q: np.ndarray) -> np.ndarray:
        k = np.rint((0.5 * (p + q) - lo) / half).astype(np.int64)  # exact: midpoints sit on the doubled grid
        mids, where = np.unique(np.ravel_multi_index(tuple(k.T), dshape), return_inverse=True)
        x = lo + np.stack(np.unravel_index(mids, dshape), axis=-1) * half
        G = np.empty((len(mids), grid.d, grid.d))
        with torch.no_grad():
            for s in range(0, len(mids), chunk):
                G[s:s + chunk] = metric(torch.from_numpy(x[s:s + chunk])).to(torch.float64).cpu().numpy()
        delta = q - p
        return np.sqrt(np.maximum(np.einsum("ei,eij,ej->e", delta, G[where], delta), 0.0))

    return cost


def lattice_metric_costs(grid: Grid, nbr: np.ndarray, offsets: np.ndarray, metric: Metric) -> np.ndarray:
    """costs: (size, M) midpoint-rule costs sqrt(δᵀ G(m) δ) of every move, inf off the grid: the
    numbers of ``edge_table(grid, nbr, metric_cost(metric), offsets=offsets)``, each undirected
    move priced once (offsets closed under negation) and G once per distinct midpoint (on the
    16-connected 64² roadmap 16 K midpoints serve 32 K undirected moves)."""
    if reverse_slots(offsets) is None:
        raise ValueError("lattice_metric_costs needs offsets closed under negation")
    return edge_table(grid, nbr, lattice_metric_cost(metric, grid), offsets=offsets)


def cost_graph(nbr: np.ndarray, costs: np.ndarray):
    """The directed graph of tabulated moves as a scipy CSR matrix (size, size): entry (v, nbr[v, k])
    = costs[v, k] wherever the cost is finite (inf: no move)."""
    from scipy.sparse import csr_matrix

    i, k = np.nonzero(np.isfinite(costs))
    return csr_matrix((costs[i, k], (i, nbr[i, k])), shape=(len(nbr), len(nbr)))


def predecessor_path(pred: np.ndarray, goal: int) -> list[int]:
    """Nodes source … goal from one row of scipy's shortest-path predecessors (the source's
    entry is negative)."""
    path = [int(goal)]
    while pred[path[-1]] >= 0:
        path.append(int(pred[path[-1]]))
    return path[::-1]


def table_path(grid: Grid, nbr: np.ndarray, costs: np.ndarray, start: np.ndarray, goal: np.ndarray):
    """A shortest path between the nodes nearest to start and goal on tabulated costs (size, M)
    (inf: no move), by scipy's compiled Dijkstra: the same cost as ``grid_path``'s A* (ties may
    pick another path of equal cost).  Returns (points (K+1, d) with the exact start and goal at
    the ends, or None; SearchResult with ``expanded`` = nodes reached)."""
    from scipy.sparse.csgraph import dijkstra

    t0 = time.perf_counter()
    s, g = int(grid.nearest(start)), int(grid.nearest(goal))
    dist, pred = dijkstra(cost_graph(nbr, costs), directed=True, indices=s, return_predecessors=True)
    reached = int(np.isfinite(dist).sum())
    if not np.isfinite(dist[g]):
        return None, SearchResult(None, math.inf, reached, time.perf_counter() - t0)
    nodes = predecessor_path(pred, g)
    res = SearchResult(nodes, float(dist[g]), reached, time.perf_counter() - t0)
    return _with_ends(grid.coords(np.asarray(nodes)), start, goal), res


def euclidean_cost(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.linalg.norm(q - p, axis=-1)


def table_expander(nbr: np.ndarray, costs: np.ndarray) -> Expander:
    def expand(v: int):
        c = costs[v]
        ok = np.isfinite(c)
        return nbr[v][ok], c[ok]

    return expand


def lazy_expander(grid: Grid, offsets: np.ndarray, cost: CostFn) -> Expander:
    """Costs of a node's moves computed on first expansion, in one batch (for grids too large
    to tabulate, e.g. 9⁶ joint grids)."""
    shape = np.asarray(grid.shape)

    def expand(v: int):
        idx = np.asarray(np.unravel_index(v, grid.shape))
        tgt = idx[None] + offsets
        ok = np.all((tgt >= 0) & (tgt < shape), axis=-1)
        tgt = tgt[ok]
        flat = np.ravel_multi_index(tuple(tgt.T), grid.shape)
        c = cost(np.broadcast_to(grid.coords(v), tgt.shape).copy(), grid.coords(flat))
        fin = np.isfinite(c)
        return flat[fin], c[fin]

    return expand


class LazyEdgeCosts:
    """Edge costs of grid nodes computed on demand and cached, many nodes per cost call.

    ``prefetch(nodes)`` evaluates the moves of every uncached node in ``nodes`` in one batch
    (one field call for k·M edges instead of k calls of M); ``expand(v)`` is an ``Expander``
    that reads the cache (prefetching v alone on a miss).  ``evaluated`` counts the nodes whose
    moves were priced, ``calls`` the cost calls."""

    def __init__(self, grid: Grid, offsets: np.ndarray, cost: CostFn):
        self.grid, self.offsets, self.cost = grid, np.asarray(offsets, dtype=np.int64), cost
        self.cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.evaluated, self.calls = 0, 0

    def __contains__(self, v: int) -> bool:
        return v in self.cache

    def prefetch(self, nodes) -> None:
        todo = [int(v) for v in dict.fromkeys(nodes) if int(v) not in self.cache]
        if not todo:
            return
        shape = np.asarray(self.grid.shape)
        idx = np.stack(np.unravel_index(np.asarray(todo), self.grid.shape), axis=-1)  # (k, d)
        tgt = idx[:, None, :] + self.offsets[None]  # (k, M, d)
        ok = np.all((tgt >= 0) & (tgt < shape), axis=-1)  # (k, M)
        src, slot = np.nonzero(ok)
        flat = np.ravel_multi_index(tuple(tgt[src, slot].T), self.grid.shape)
        c = self.cost(self.grid.coords(np.asarray(todo)[src]), self.grid.coords(flat))
        self.calls += 1
        self.evaluated += len(todo)
        bounds = np.searchsorted(src, np.arange(len(todo) + 1))
        for i, v in enumerate(todo):
            f, cc = flat[bounds[i]:bounds[i + 1]], c[bounds[i]:bounds[i + 1]]
            fin = np.isfinite(cc)
            self.cache[v] = (f[fin], cc[fin])

    def expand(self, v: int) -> tuple[np.ndarray, np.ndarray]:
        if v not in self.cache:
            self.prefetch([v])
        return self.cache[v]


def cost_per_length(grid: Grid, nbr: np.ndarray, costs: np.ndarray, offsets: np.ndarray) -> float:
    """κ = min over finite edges of cost / Euclidean length (the admissible heuristic slope)."""
    length = np.linalg.norm(offsets * grid.spacing, axis=-1)[None, :]
    ratio = np.where(np.isfinite(costs), costs / length, np.inf)
    k = float(ratio.min()) if ratio.size else 0.0
    return k if np.isfinite(k) else 0.0


@dataclass
class SearchResult:
    nodes: list[int] | None  # flat indices start … goal, None if unreachable
    cost: float
    expanded: int
    seconds: float


def astar(expand: Expander, start: int, goal: int, heuristic: Callable[[int], float] | None = None,
          heuristic_many: Callable[[np.ndarray], np.ndarray] | None = None,
          prefetch: LazyEdgeCosts | None = None, batch: int = 1) -> SearchResult:
    """Shortest path from start to goal on the graph given by ``expand`` (non-negative costs).

    ``heuristic_many`` (nodes (k,) → h (k,)) replaces ``heuristic`` by one vectorised call per
    expansion.  With ``prefetch`` and ``batch`` = k > 1, whenever the node about to be expanded
    has no cached costs, the next k − 1 distinct open nodes in (f, tie) order are priced with
    it in one batch (speculatively: they are expanded later only if A* reaches them).  The heap
    is restored exactly, so the search (order, path, cost, expansions) is the same as with
    k = 1; only the number of cost calls changes."""
    t0 = time.perf_counter()
    if heuristic_many is not None:
        hm = heuristic_many
    else:
        h1 = heuristic or (lambda v: 0.0)
        hm = lambda vs: np.fromiter((h1(int(v)) for v in vs), dtype=np.float64, count=len(vs))  # noqa: E731
    g = {start: 0.0}
    parent = {start: -1}
    closed = set()
    tie = itertools.count()
    heap = [(float(hm(np.asarray([start]))[0]), next(tie), start)]
    while heap:
        _, _, v = heapq.heappop(heap)
        if v in closed:
            continue
        if v == goal:
            path = [v]
            while parent[path[-1]] != -1:
                path.append(parent[path[-1]])
            return SearchResult(path[::-1], g[v], len(closed), time.perf_counter() - t0)
        if prefetch is not None and batch > 1 and v not in prefetch:
            popped, ahead = [], [v]
            while heap and len(ahead) < batch:
                item = heapq.heappop(heap)
                popped.append(item)
                if item[2] not in closed and item[2] not in ahead:
                    ahead.append(item[2])
            for item in popped:
                heapq.heappush(heap, item)
            prefetch.prefetch(ahead)
        closed.add(v)
        gv = g[v]
        nbrs, costs = expand(v)
        ng = gv + costs
        better = [(i, w) for i, w in enumerate(nbrs.tolist()) if ng[i] < g.get(w, math.inf)]
        if better:
            sel = np.asarray([i for i, _ in better])
            hv = hm(nbrs[sel])
            for (i, w), hw in zip(better, hv.tolist()):
                g[w] = float(ng[i])
                parent[w] = v
                heapq.heappush(heap, (g[w] + hw, next(tie), w))
    return SearchResult(None, math.inf, len(closed), time.perf_counter() - t0)


def distance_heuristic(grid: Grid, goal: int, kappa: float) -> Callable[[int], float]:
    """h(v) = κ‖x_v − x_goal‖ (a callable on one node; ``.many`` takes an array of nodes)."""
    xg = grid.coords(goal)
    lo, sp, shape = np.asarray(grid.lo), grid.spacing, grid.shape

    def h(v: int) -> float:
        x = lo + np.asarray(np.unravel_index(v, shape)) * sp
        return kappa * float(np.linalg.norm(x - xg))

    def many(vs: np.ndarray) -> np.ndarray:
        x = lo + np.stack(np.unravel_index(np.asarray(vs), shape), axis=-1) * sp
        return kappa * np.linalg.norm(x - xg, axis=-1)

    h.many = many
    return h


def grid_path(grid: Grid, expand: Expander, kappa: float, start: np.ndarray, goal: np.ndarray):
    """A* between the nodes nearest to start and goal; returns (points (K+1, d) with the exact
    start and goal at the ends, SearchResult).  points is None if no path exists."""
    s, g = int(grid.nearest(start)), int(grid.nearest(goal))
    res = astar(expand, s, g, distance_heuristic(grid, g, kappa))
    if res.nodes is None:
        return None, res
    return _with_ends(grid.coords(np.asarray(res.nodes)), start, goal), res


def _with_ends(pts: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Node points (K+1, d) of a path with the exact start and goal prepended / appended."""
    start, goal = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    if not np.allclose(pts[0], start, rtol=0, atol=1e-12):
        pts = np.vstack([start, pts])
    if not np.allclose(pts[-1], goal, rtol=0, atol=1e-12):
        pts = np.vstack([pts, goal])
    return pts


def polyline_length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(np.asarray(points, dtype=np.float64), axis=0), axis=-1).sum())


def polyline_cost(metric: Metric, points: np.ndarray | torch.Tensor) -> float:
    """Σ sqrt(δᵀ G(m) δ) of one polyline (K+1, d), float64."""
    return float(polyline_costs(metric, torch.as_tensor(np.asarray(points), dtype=torch.float64)[None])[0])


def polyline_costs(metric: Metric, paths: torch.Tensor) -> torch.Tensor:
    """The metric lengths Σ sqrt(δᵀ G(m) δ) (P,) of polylines (P, K+1, d), float64, without
    gradient.  Unlike the training cost (``lorentz.geometry.cost.path_costs``) no ε enters: the
    planners compare these with exact lengths."""
    with torch.no_grad():
        return _segment_q(metric, paths.to(torch.float64)).clamp_min(0).sqrt().sum(-1)


def cheapest_polylines(metric: Metric, paths: torch.Tensor, keep: int, stages: int = 4) -> torch.Tensor:
    """The metric lengths (P,) float64 of polylines (P, K+1, d) as ``polyline_costs`` gives them for (at least)
    the ``keep`` cheapest, +inf for polylines shown not to be among them, with fewer field calls' points.

    Lower bounds: the segments are split into ``stages`` interleaved groups (segment i in group i mod
    stages), and a polyline's length after some groups is a lower bound of its whole length (every term
    sqrt(δᵀGδ) ≥ 0).  All polylines are priced on the first group; the 2·keep with the least bound are
    completed, and τ, the keep-th least whole length among the completed, bounds the keep-th least of all
    from above; each further group prices only the polylines whose bound is still below τ (τ tightens as
    more complete).  So a polyline left at +inf has a length ≥ τ and the ``keep`` cheapest are exact: the
    same choice as pricing everything, up to ties within rounding (a length here is summed group by group,
    a few ulps from ``polyline_costs``' order).  On the 6D planner's via candidates (1,025 polylines of 16 or
    24 segments, 15 dev queries) the ``keep`` = 4 cheapest are within a median 1.33× τ for 7% of the
    candidates, 2× for 23% and 4× for 69%, so four groups price about half the segments."""
    if paths.dim() != 3 or keep < 1 or stages < 1:
        raise ValueError("paths must be (P, K+1, d), keep >= 1 and stages >= 1")
    paths = paths.to(torch.float64)
    count, K = paths.shape[0], paths.shape[1] - 1
    if keep >= count or stages == 1 or K < 2:
        return polyline_costs(metric, paths)
    mid, delta = 0.5 * (paths[:, 1:] + paths[:, :-1]), paths[:, 1:] - paths[:, :-1]  # (P, K, d)
    groups = [(mid[:, j::stages].contiguous(), delta[:, j::stages].contiguous()) for j in range(min(stages, K))]

    def price(rows: torch.Tensor, group: int) -> torch.Tensor:
        m, d = groups[group]
        return quadratic_form(metric, m[rows], d[rows]).clamp_min(0).sqrt().sum(-1)

    with torch.no_grad():
        bound = price(torch.arange(count), 0)
        priced = torch.ones(count, dtype=torch.long)  # groups priced, in order
        first = torch.argsort(bound, stable=True)[:2 * keep]
        for j in range(1, len(groups)):
            bound[first] += price(first, j)
        priced[first] = len(groups)
        for j in range(1, len(groups)):
            complete = priced == len(groups)
            tau = torch.kthvalue(bound[complete], keep).values
            rows = torch.nonzero((priced == j) & (bound < tau)).flatten()
            if len(rows):
                bound[rows] += price(rows, j)
                priced[rows] += 1
    return torch.where(priced == len(groups), bound, torch.full_like(bound, math.inf))


def quadratic_form(metric: Metric, x: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """vᵀ G(x) v: (...,) float64 of x, v (..., d): the metric's own ``quadratic_form(x, v)`` where it
    has one (a metric that prices a velocity without forming G), else through G."""
    own = getattr(metric, "quadratic_form", None)
    if own is not None:
        return own(x, v)
    return torch.einsum("...i,...ij,...j->...", v, metric(x).to(torch.float64), v)


def _segment_q(metric: Metric, p: torch.Tensor) -> torch.Tensor:
    """δᵀ G(m) δ per segment of polylines (..., K+1, d) → (..., K)."""
    return quadratic_form(metric, 0.5 * (p[..., 1:, :] + p[..., :-1, :]), p[..., 1:, :] - p[..., :-1, :])


def resample_polyline(points, count: int):
    """``count`` ≥ 2 points at equal arc-length spacing along a polyline (K+1, d), ends kept: a
    tensor for a tensor (its dtype and device), else a float64 numpy array."""
    p = points if isinstance(points, torch.Tensor) else torch.as_tensor(np.asarray(points, dtype=np.float64))
    seg = (p[1:] - p[:-1]).norm(dim=-1)
    s = torch.cat([seg.new_zeros(1), seg.cumsum(0)])
    if s[-1] <= 0:
        out = p[:1].expand(count, -1).clone()
    else:
        u = torch.linspace(0.0, float(s[-1]), count, dtype=p.dtype, device=p.device)
        k = torch.searchsorted(s, u, right=True).clamp(1, len(p) - 1) - 1
        frac = ((u - s[k]) / torch.where(seg[k] > 0, seg[k], torch.ones_like(seg[k]))).clamp(0, 1)
        out = p[k] + frac.unsqueeze(-1) * (p[k + 1] - p[k])
    return out if isinstance(points, torch.Tensor) else out.numpy()


@dataclass
class Refinement:
    points: np.ndarray  # (K+1, d)
    cost: float  # metric length Σ sqrt(δᵀGδ) after
    initial_cost: float  # metric length of the resampled input
    iterations: int
    seconds: float


class _LBFGS(torch.optim.LBFGS):
    """``torch.optim.LBFGS`` itself, constructed without importing ``torch._dynamo``: ``Optimizer.__init__`` adds
    the parameters through ``add_param_group``, which ``torch._disable_dynamo`` wraps, and that wrapper imports
    ``torch._dynamo`` on its first call — 2.0–2.2 s here (``python -c "import torch; import torch._dynamo"``), the
    first refinement of every process (a planar suite, a ``plan2d`` call).  The refinement never runs under
    torch.compile, where the wrapper matters, so the wrapped function is called directly (``__wrapped__``, kept by
    its ``functools.wraps``); where a torch version does not keep it, the wrapper runs as before."""

    def add_param_group(self, param_group: dict) -> None:
        add = getattr(torch.optim.Optimizer.add_param_group, "__wrapped__", None)
        if add is None:
            return super().add_param_group(param_group)
        return add(self, param_group)


def refine_geodesic(metric: Metric, points: np.ndarray, lo: np.ndarray | float, hi: np.ndarray | float,
                    segments: int = 128, iterations: int = 10, objective: str = "energy",
                    tol: float = 1e-12, levels: int = 4) -> Refinement:
    """Minimise the discrete energy (or length) of a polyline with fixed ends by L-BFGS over the
    interior points, coarse to fine: the path is resampled to segments/2^(levels−1), …,
    segments/2, segments equal arc-length pieces, each level starting from the previous one
    (the energy's Hessian is a path Laplacian with condition ~K², so the coarse levels carry
    the long-wavelength correction).  Points are clamped into the box [lo, hi], where the
    metric is known.  ``iterations`` bounds L-BFGS per level: on 35 L4/L5 planar suite queries
    (one trained field), 10 iterations left the median refined cost within 0.06% of 100
    iterations' (cost ratio to the lattice path 0.9700 against 0.9694) and the same pass rate,
    in 108 ms against 919 ms, so 10 is the default."""
    if objective not in ("energy", "length"):
        raise ValueError("objective must be 'energy' or 'length'")
    t0 = time.perf_counter()
    lo_t = torch.as_tensor(lo, dtype=torch.float64)
    hi_t = torch.as_tensor(hi, dtype=torch.float64)
    initial = polyline_cost(metric, resample_polyline(points, segments + 1))
    current = np.asarray(points, dtype=np.float64)
    count = 0
    for K in refinement_levels(segments, levels):
        P = torch.from_numpy(resample_polyline(current, K + 1))
        a, b = P[:1], P[-1:]
        inner = P[1:-1].clone().requires_grad_(True)

        def full() -> torch.Tensor:
            return torch.cat([a, torch.maximum(torch.minimum(inner, hi_t), lo_t), b])

        opt = _LBFGS([inner], lr=1.0, max_iter=iterations, tolerance_grad=tol, tolerance_change=tol,
                     history_size=20, line_search_fn="strong_wolfe")

        def closure():
            nonlocal count
            q = _segment_q(metric, full())
            loss = K * q.sum() if objective == "energy" else torch.sqrt(q.clamp_min(0) + 1e-18).sum()
            (inner.grad,) = torch.autograd.grad(loss, inner)  # only the path, never the metric's weights
            count += 1
            return loss

        opt.step(closure)
        with torch.no_grad():
            current = full().numpy().copy()
    return Refinement(current, polyline_cost(metric, current), initial, count, time.perf_counter() - t0)


def laplacian_inverse(K: int, dtype=torch.float64) -> torch.Tensor:
    """The inverse (K−1, K−1) of the Dirichlet path Laplacian L (L_ii = 2, L_i,i±1 = −1) on the K−1 interior
    points of a K-segment path: (L⁻¹)_ij = min(i, j)·(K − max(i, j)) / K, i, j = 1 … K−1."""
    i = torch.arange(1, K, dtype=dtype)
    return torch.minimum(i[:, None], i[None]) * (K - torch.maximum(i[:, None], i[None])) / K


def refinement_levels(segments: int, levels: int) -> list[int]:
    """The coarse-to-fine segment counts segments/2^(levels−1), …, segments (at least 2)."""
    return sorted({max(2, segments >> k) for k in range(levels)})


def refine_geodesics(metric: Metric, paths: list[np.ndarray], lo: np.ndarray | float, hi: np.ndarray | float,
                     segments: int = 128, iterations: int = 10, tol: float = 1e-12,
                     levels: int = 4, precondition: bool = False) -> list[Refinement]:
    """``refine_geodesic`` (energy) of several polylines at once: the same coarse-to-fine levels and box
    clamp, each path its own L-BFGS problem with its own memory and step length, all of them priced in one
    field call per step (``robotics.common.lbfgs.batched_lbfgs``), so a call sees B·K midpoints where one
    path at a time calls the field B times as often.  The line search is backtracking Armijo rather
    than torch's strong Wolfe, so a path ends near but not exactly where ``refine_geodesic`` ends it.
    paths: each (K_b+1, d) with its own ends; returns one Refinement per path (``seconds``: the whole
    batch's, on each).

    ``precondition``: L-BFGS's H₀ is the inverse of the energy's Hessian for a constant metric c̄·I,
    2K c̄ (L ⊗ I_d), L the path Laplacian of the interior points (2 on the diagonal, −1 beside it; its
    inverse in closed form, ``laplacian_inverse``), c̄ = Σ δᵀGδ / Σ |δ|² of each path at the level's start
    (CHOMP's covariant gradient, Ratliff et al. 2009): the path Laplacian's condition ~K² no longer slows
    the long-wavelength correction, and the first step is a Newton step of that model."""
    from robotics.common.lbfgs import batched_lbfgs

    t0 = time.perf_counter()
    lo_t = torch.as_tensor(lo, dtype=torch.float64)
    hi_t = torch.as_tensor(hi, dtype=torch.float64)
    initial = polyline_costs(metric, torch.from_numpy(np.stack([resample_polyline(p, segments + 1) for p in paths])))
    current = [np.asarray(p, dtype=np.float64) for p in paths]
    count = 0
    for K in refinement_levels(segments, levels):
        P = torch.from_numpy(np.stack([resample_polyline(c, K + 1) for c in current]))  # (B, K+1, d)
        a, b, shape = P[:, :1], P[:, -1:], P[:, 1:-1].shape

        def full(z: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
            inner = torch.maximum(torch.minimum(z.reshape(len(rows), *shape[1:]), hi_t), lo_t)
            return torch.cat([a[rows], inner, b[rows]], dim=1)

        start_energy: list[torch.Tensor] = []  # E of every path at the level's start (batched_lbfgs' first call)

        def energy(z: torch.Tensor, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            with torch.enable_grad():
                z = z.detach().requires_grad_(True)
                E = K * _segment_q(metric, full(z, rows)).sum(-1)
                (grad,) = torch.autograd.grad(E.sum(), z)  # separable: row b's gradient is ∂E_b/∂z_b
            if not start_energy:
                start_energy.append(E.detach())
            return E.detach(), grad

        h0 = None
        if precondition:
            delta = P[:, 1:] - P[:, :-1]
            length2 = (delta * delta).sum((-1, -2)).clamp_min(1e-300)  # (B,) Σ|δ|²
            Linv = laplacian_inverse(K, P.dtype) / (2 * K)

            def h0(g: torch.Tensor) -> torch.Tensor:  # c̄ = Σ δᵀGδ / Σ|δ|² = E / (K Σ|δ|²)
                c = (start_energy[0] / (K * length2)).clamp_min(1e-300)
                return (Linv @ g.reshape(shape)).reshape(g.shape) / c[:, None]

        res = batched_lbfgs(energy, P[:, 1:-1].reshape(len(P), -1), iterations=iterations, tol=tol, h0=h0)
        count += res.evaluations
        with torch.no_grad():
            current = list(full(res.x, torch.arange(len(P))).numpy().copy())
    final = polyline_costs(metric, torch.from_numpy(np.stack(current)))
    seconds = time.perf_counter() - t0
    return [Refinement(c, float(f), float(i), count, seconds) for c, f, i in zip(current, final, initial)]
