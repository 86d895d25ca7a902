"""Joint-space planning on a learned 6D metric: A* on a discrete joint grid, then geodesic
refinement, with no collision information (the generic machinery is ``planning``).

Grid.  N nodes per axis at spacing h = 2π/(N − 1), shifted per query so that the start is a
node (axis a runs from the first node ≥ −π to the last ≤ π); the goal is joined to its
nearest node.  Edge cost of p → q is the midpoint rule c = sqrt(δᵀ G(m) δ), evaluated lazily
when A* expands p (one batched field call per expansion).

Neighbour sets (offsets in units of h):
  axis    ±e_i                        12 moves: δᵀGδ = h² G_ii sees only the diagonal of G
  pairs   ±e_i, ±e_i ± e_j            72 moves: adds δᵀGδ = h²(G_ii + G_jj ± 2 G_ij), so every
                                      off-diagonal entry of G prices some move
  full    {−1, 0, 1}⁶ \\ 0            728 moves: every sign pattern, all of G in every move
Heuristic h(v) = w·√λ_floor·‖x_v − x_goal‖ with λ_floor = 0.05, the metric's eigenvalue floor
(G ⪰ 0.05·I, so w = 1 is admissible and A* is optimal on the graph; w > 1 is weighted A*,
cost ≤ w·optimal, far fewer expansions).

Refinement.  The A* polyline is resampled to ``segments`` equal pieces and its discrete
energy K Σ δᵢᵀ G(mᵢ) δᵢ is minimised over the interior points by L-BFGS (``refine_geodesic``),
using the full G and ∂G/∂q through the forward kinematics; the refined path is kept only if
its metric length is lower than the A* path's (resampled to the same count).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field as dc_field

import numpy as np
import torch

from lorentz.metric import MIN_EIGENVALUE

from .planning import Grid, astar, distance_heuristic, lazy_expander, metric_cost, polyline_cost, refine_geodesic

LIMIT = math.pi


def neighbour_offsets(kind: str, d: int = 6) -> np.ndarray:
    """Offsets (M, d) of a neighbour set: 'axis', 'pairs' or 'full' (see module doc)."""
    eye = np.eye(d, dtype=np.int64)
    axis = np.concatenate([eye, -eye])
    if kind == "axis":
        return axis
    if kind == "pairs":
        pairs = [s * eye[i] + t * eye[j] for i, j in itertools.combinations(range(d), 2) for s in (1, -1)
                 for t in (1, -1)]
        return np.concatenate([axis, np.asarray(pairs)])
    if kind == "full":
        out = [o for o in itertools.product((-1, 0, 1), repeat=d) if any(o)]
        return np.asarray(sorted(out, key=lambda o: (sum(abs(v) for v in o), o)), dtype=np.int64)
    raise ValueError(f"unknown neighbour set {kind!r}; known: axis, pairs, full")


@dataclass(frozen=True)
class PlanConfig:
    nodes: int = 9  # per axis over [−π, π]
    neighbours: str = "pairs"
    heuristic: str = "local"  # floor: w·√0.05 (admissible for w ≤ 1); local: w·κ measured at start and goal
    heuristic_weight: float = 1.5
    max_expansions: int = 5_000
    refine: bool = True
    segments: int = 64
    iterations: int = 30

    def __post_init__(self):
        if self.nodes < 3:
            raise ValueError("the joint grid needs at least 3 nodes per axis")
        neighbour_offsets(self.neighbours)
        if self.heuristic not in ("floor", "local"):
            raise ValueError("heuristic must be 'floor' or 'local'")
        if self.heuristic_weight < 0:
            raise ValueError("heuristic_weight must be >= 0")
        if self.segments < 2 or self.iterations < 1 or self.max_expansions < 1:
            raise ValueError("segments >= 2, iterations >= 1, max_expansions >= 1")


def query_grid(start: np.ndarray, nodes: int, limit: float = LIMIT) -> Grid:
    """The joint grid of spacing 2·limit/(nodes − 1) that has ``start`` as a node."""
    h = 2 * limit / (nodes - 1)
    lo = start - np.floor((start + limit) / h + 1e-9) * h
    count = np.floor((limit - lo) / h + 1e-9).astype(int) + 1
    count = np.maximum(count, 2)
    hi = lo + (count - 1) * h
    return Grid(tuple(int(c) for c in count), tuple(lo.tolist()), tuple(hi.tolist()))


@dataclass
class Plan6D:
    points: np.ndarray | None  # (K+1, 6) final path, start → goal
    cost: float  # metric length of the final path
    astar_points: np.ndarray | None
    astar_cost: float  # metric length (midpoint rule) of the A* polyline
    refined: bool  # the refined path was kept
    expanded: int
    seconds: dict = dc_field(default_factory=dict)  # field, search, refine, total
    reason: str = ""


class TimedMetric:
    """A metric callable that adds up its own wall time (for the time split)."""

    def __init__(self, metric):
        self.metric, self.seconds, self.calls, self.points = metric, 0.0, 0, 0

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        t0 = time.perf_counter()
        G = self.metric(x)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        self.points += int(np.prod(x.shape[:-1]))
        return G


def local_slope(metric, start: np.ndarray, goal: np.ndarray, spacing: np.ndarray) -> float:
    """κ = the median of sqrt(uᵀ G u) over unit axis and pair directions u at the start and the
    goal: the metric's cost per radian where the query begins and ends.  With it the heuristic
    is near-tight in free space (A* heads for the goal and searches only around expensive
    regions) but not admissible where G is cheaper than at the ends."""
    u = neighbour_offsets("pairs").astype(np.float64) * spacing
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    x = torch.from_numpy(np.stack([start, goal]))
    with torch.no_grad():
        G = metric(x)
    q = torch.einsum("ui,pij,uj->pu", torch.from_numpy(u), G, torch.from_numpy(u))
    return float(q.clamp_min(0).sqrt().median())


class ExpansionLimit(Exception):
    pass


def plan_joint_path(metric, start: np.ndarray, goal: np.ndarray, cfg: PlanConfig = PlanConfig()) -> Plan6D:
    """A* on the query's joint grid under ``metric`` (x (..., 6) → G (..., 6, 6)), then refinement."""
    t_all = time.perf_counter()
    start, goal = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    grid = query_grid(start, cfg.nodes)
    tm = TimedMetric(metric)
    base = lazy_expander(grid, neighbour_offsets(cfg.neighbours), metric_cost(tm))
    count = [0]

    def expand(v):
        count[0] += 1
        if count[0] > cfg.max_expansions:
            raise ExpansionLimit
        return base(v)

    s, g = int(grid.nearest(start)), int(grid.nearest(goal))
    t0 = time.perf_counter()
    kappa = cfg.heuristic_weight * (math.sqrt(MIN_EIGENVALUE) if cfg.heuristic == "floor"
                                    else local_slope(tm, start, goal, grid.spacing))
    try:
        res = astar(expand, s, g, distance_heuristic(grid, g, kappa))
        nodes = res.nodes
    except ExpansionLimit:
        nodes = None
    t_search = time.perf_counter() - t0
    field_search = tm.seconds
    if nodes is None:
        reason = "expansion limit" if count[0] > cfg.max_expansions else "unreachable"
        return Plan6D(None, math.inf, None, math.inf, False, count[0],
                      {"field": field_search, "search": t_search - field_search, "refine": 0.0,
                       "total": time.perf_counter() - t_all}, reason)
    pts = grid.coords(np.asarray(nodes))
    if not np.allclose(pts[-1], goal, rtol=0, atol=1e-12):
        pts = np.vstack([pts, goal])
    pts[0] = start
    astar_cost = polyline_cost(tm, pts)
    final, cost, refined, t_ref = pts, astar_cost, False, 0.0
    if cfg.refine:
        t1 = time.perf_counter()
        f0 = tm.seconds
        with torch.enable_grad():
            ref = refine_geodesic(tm, pts, -LIMIT, LIMIT, segments=cfg.segments, iterations=cfg.iterations)
        if ref.cost < min(ref.initial_cost, astar_cost):
            final, cost, refined = ref.points, ref.cost, True
        t_ref = time.perf_counter() - t1
        field_refine = tm.seconds - f0
    else:
        field_refine = 0.0
    secs = {"field": field_search, "search": t_search - field_search, "refine": t_ref,
            "refine_field": field_refine, "total": time.perf_counter() - t_all}
    return Plan6D(final, cost, pts, astar_cost, refined, count[0], secs)
