"""Planar paths: the roadmap grid, the occupancy oracle, the training/test path pools, and
the three planners compared in the suite (learned metric, Euclidean, occupancy oracle).

Roadmap: N × N nodes over the world (default N = 64, the raster's nodes) with the
16-connected primitive moves (radius 2: the 8 king moves and the 8 knight moves).

Occupancy oracle: a move p → q is allowed iff the exact clearance of the segment [p, q] to
the obstacles exceeds ``clearance`` (0 for the oracle baseline); its cost is ‖q − p‖.

Pools (all paths (P, K+1, 2) float64, K = ``segments``):
  positives  shortest collision-free roadmap paths between random free nodes (occupancy with
             the pool clearance; scipy's Dijkstra, which returns the same shortest paths A*
             does), resampled to K equal arc-length pieces and kept only if the resampled
             polyline is still exactly collision-free;
  negatives  straight lines between random free points that pass through an obstacle.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field as dc_field

import numpy as np
from scipy.sparse.csgraph import dijkstra

from lorentz.geometry.cost import straight_paths

from robotics.planar2d.collision import path_collides, point_distance, segments_within
from robotics.common.planning import (Grid, Metric, SearchResult, cost_graph, edge_table, euclidean_cost,
                                      lattice_metric_costs, neighbour_table, polyline_cost, polyline_length,
                                      predecessor_path, primitive_offsets, refine_geodesic, resample_polyline,
                                      table_path)
from robotics.planar2d.scene import WORLD, Scene


@dataclass(frozen=True)
class Roadmap:
    grid: Grid
    offsets: np.ndarray
    nbr: np.ndarray  # (N, M)

    @classmethod
    def build(cls, n: int = 64, radius: int = 2, world: tuple[float, float] = WORLD) -> "Roadmap":
        grid = Grid.cube(n, 2, *world)
        offsets = primitive_offsets(2, radius)
        return cls(grid, offsets, neighbour_table(grid, offsets))

    @property
    def lo(self) -> np.ndarray:
        return np.asarray(self.grid.lo)

    @property
    def hi(self) -> np.ndarray:
        return np.asarray(self.grid.hi)


def occupancy_costs(scene: Scene, rm: Roadmap, clearance: float = 0.0) -> np.ndarray:
    """(N, M) Euclidean move lengths, inf where the move comes within ``clearance`` of an obstacle."""

    def cost(p, q):
        free = ~segments_within(scene, p, q, clearance)
        return np.where(free, euclidean_cost(p, q), np.inf)

    return edge_table(rm.grid, rm.nbr, cost, offsets=rm.offsets)


def euclidean_costs(rm: Roadmap) -> np.ndarray:
    return edge_table(rm.grid, rm.nbr, euclidean_cost, offsets=rm.offsets)


def metric_costs(metric: Metric, rm: Roadmap) -> np.ndarray:
    """(N, M) midpoint-rule costs sqrt(δᵀ G(m) δ): all the learned planner knows (G evaluated
    once per distinct midpoint)."""
    return lattice_metric_costs(rm.grid, rm.nbr, rm.offsets, metric)


def sample_free_points(scene: Scene, n: int, rng: np.random.Generator, clearance: float = 0.0,
                       world: tuple[float, float] = WORLD) -> np.ndarray:
    """n uniform points of the world farther than ``clearance`` from every obstacle: (n, 2)."""
    out = np.empty((0, 2))
    for _ in range(1000):
        p = rng.uniform(world[0], world[1], size=(max(2 * n, 64), 2))
        out = np.vstack([out, p[point_distance(scene, p) > clearance]])
        if len(out) >= n:
            return out[:n]
    raise ValueError("the scene leaves (almost) no free space to sample from")


def penetrating_lines(scene: Scene, n: int, segments: int, rng: np.random.Generator,
                      endpoint_clearance: float = 0.0) -> np.ndarray:
    """n straight lines between free points that meet an obstacle: (n, K+1, 2)."""
    if not scene.obstacles:
        raise ValueError("a scene without obstacles has no penetrating paths")
    got = []
    total = 0
    for _ in range(2000):
        a = sample_free_points(scene, 256, rng, endpoint_clearance)
        b = sample_free_points(scene, 256, rng, endpoint_clearance)
        hit = segments_within(scene, a, b, 0.0)
        got.append(straight_paths(a[hit], b[hit], segments + 1))
        total += int(hit.sum())
        if total >= n:
            return np.concatenate(got)[:n]
    raise ValueError("could not find enough obstacle-penetrating straight lines")


def free_paths(scene: Scene, rm: Roadmap, n: int, segments: int, rng: np.random.Generator,
               clearance: float = 0.05, min_length: float = 0.5, costs: np.ndarray | None = None) -> np.ndarray:
    """n shortest collision-free roadmap paths between random free nodes: (n, K+1, 2)."""
    costs = occupancy_costs(scene, rm, clearance) if costs is None else costs
    graph = cost_graph(rm.nbr, costs)
    nodes = rm.grid.nodes()
    free = np.nonzero(point_distance(scene, nodes) > clearance)[0]
    if len(free) < 2:
        raise ValueError("the scene leaves no free roadmap nodes")
    got: list[np.ndarray] = []
    for _ in range(100):
        need = n - len(got)
        if need <= 0:
            break
        m = 2 * need + 16
        s, g = rng.choice(free, m), rng.choice(free, m)
        keep = np.linalg.norm(nodes[s] - nodes[g], axis=-1) >= min_length
        s, g = s[keep], g[keep]
        if not len(s):
            continue
        # the pairs in draw order, a chunk at a time (as many pairs as paths still needed): shortest
        # paths only from the sources a chunk uses, its reachable pairs' resampled paths checked in
        # one batch, the first collision-free ones kept.  Every pair is considered in draw order
        # until n are kept, whatever the chunk size, so the chunks only set how many shortest-path
        # trees are grown that no kept path needs (none once a chunk's paths are all free)
        start = 0
        while start < len(s) and len(got) < n:
            need = n - len(got)
            stop = min(len(s), start + need)
            cs, cg = s[start:stop], g[start:stop]
            start = stop
            us, inv = np.unique(cs, return_inverse=True)
            dist, pred = dijkstra(graph, directed=True, indices=us, return_predecessors=True)
            reach = np.isfinite(dist[inv, cg])
            if not reach.any():
                continue
            paths = np.stack([resample_polyline(nodes[predecessor_path(pred[row], goal)], segments + 1)
                              for row, goal in zip(inv[reach], cg[reach])])
            got.extend(paths[~path_collides(scene, paths)][:need])
    if len(got) < n:
        raise ValueError(f"found only {len(got)} of {n} collision-free paths in this scene")
    return np.stack(got[:n])


@dataclass
class Plan:
    points: np.ndarray | None  # (K+1, 2), start … goal; None if no path was found
    cost: float  # metric cost of the polyline (nan for baselines without a metric)
    length: float  # Euclidean length
    search: SearchResult
    seconds: dict = dc_field(default_factory=dict)  # {"costs": …, "search": …, "refine": …}
    refined: bool = False


def plan_on_costs(rm: Roadmap, costs: np.ndarray, start: np.ndarray, goal: np.ndarray
                  ) -> tuple[np.ndarray | None, SearchResult]:
    """A shortest roadmap path on tabulated costs (compiled Dijkstra; the cost A* would find)."""
    return table_path(rm.grid, rm.nbr, costs, start, goal)


def plan_metric(metric: Metric, rm: Roadmap, start: np.ndarray, goal: np.ndarray, refine: bool = False,
                refine_segments: int = 128, refine_iterations: int = 10) -> Plan:
    """A* on the roadmap with edge costs from the metric alone; optional geodesic refinement
    (kept only if it lowers the metric cost)."""
    t0 = time.perf_counter()
    costs = metric_costs(metric, rm)
    t1 = time.perf_counter()
    pts, res = plan_on_costs(rm, costs, start, goal)
    t2 = time.perf_counter()
    secs = {"costs": t1 - t0, "search": t2 - t1}
    if pts is None:
        return Plan(None, float("inf"), float("inf"), res, secs)
    cost = polyline_cost(metric, pts)
    plan = Plan(pts, cost, polyline_length(pts), res, secs)
    if refine:
        ref = refine_geodesic(metric, pts, rm.lo, rm.hi, refine_segments, refine_iterations)
        secs["refine"] = ref.seconds
        if ref.cost < cost:
            plan = Plan(ref.points, ref.cost, polyline_length(ref.points), res, secs, refined=True)
    return plan


def plan_baseline(rm: Roadmap, costs: np.ndarray, start: np.ndarray, goal: np.ndarray,
                  table_seconds: float = 0.0) -> Plan:
    """A* on fixed (Euclidean or occupancy) costs; cost = Euclidean length."""
    pts, res = plan_on_costs(rm, costs, start, goal)
    secs = {"costs": table_seconds, "search": res.seconds}
    if pts is None:
        return Plan(None, float("nan"), float("inf"), res, secs)
    return Plan(pts, float("nan"), polyline_length(pts), res, secs)
