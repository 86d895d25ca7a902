"""The planar zero-shot suite: L1–L5 scenes from seeds, the learned planner, and the
Euclidean and occupancy-oracle baselines on the same queries.

Levels (paper, section 2D):
  L1 start/goal  T1's obstacles, new start and goal                               10
  L2 position    two circles of radius 0.3 at new places                          10
  L3 count       1–7 circles of radius 0.3                                        10
  L4 shape       1–4 of: rectangle, rotated rectangle, L-shape, corridor          10
  L5 random      1–7 of any type (circle, rectangles, L, corridor, triangle,      50
                 polygon), random sizes and poses

A query (start, goal) has both ends ≥ ``query_clearance`` from every obstacle, ‖goal −
start‖ ≥ ``min_distance``, a straight segment that meets an obstacle, and a collision-free
oracle path; scene and query are redrawn until all hold.

Per scene:
  pass          the path A* extracts from the learned metric alone is exactly collision-free
  pass_refined  the same after geodesic refinement (kept only where it lowers the cost)
  separation    mean learned cost of penetrating straight lines / mean learned cost of
                collision-free roadmap paths, on that scene's own test paths
  euclid_pass   A* with the Euclidean metric (≈ the straight line) is collision-free
  length_ratio  Euclidean length of the learned path / that of the oracle path
  times         learned: edge costs from the field (incl. encoding) and search; oracle:
                exact occupancy table and search
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
import torch

from lorentz.field.metric_field import MetricField
from lorentz.geometry.cost import path_costs, separation

from robotics.planar2d.collision import path_clearance, path_collides, point_distance, segment_distance
from robotics.planar2d.paths import (Roadmap, euclidean_costs, free_paths, occupancy_costs, penetrating_lines, plan_baseline,
                      plan_metric)
from robotics.common.planning import refine_geodesic, polyline_cost
from robotics.planar2d.raster import scene_tensor
from robotics.planar2d.scene import (WORLD, Circle, Corridor, LShape, Polygon, Rectangle, Scene, Triangle, t1)
from robotics.common.suites import Level, Stat, TABLE1, level_seed, select_levels
from robotics.planar2d import suite_defaults as defaults

LEVELS = (Level("L1", "start/goal", 10), Level("L2", "position", 10), Level("L3", "count", 10),
          Level("L4", "shape", 10), Level("L5", "random", 50))

STATS = TABLE1 + (
    Stat("Pass after refinement (%)", "pass_refined", "percent", 0),
    Stat("Euclidean A* pass (%)", "euclid_pass", "percent", 0),
    Stat("Oracle A* pass (%)", "oracle_pass", "percent", 0),
    Stat("Length / oracle (median)", "length_ratio", "median", 3),
    Stat("Min clearance (median)", "clearance", "median", 3),
    Stat("Raster ms (median)", "raster_ms", "median", 1),
    Stat("Learned: field ms (median)", "learned_costs_ms", "median", 1),
    Stat("Learned: search ms (median)", "learned_search_ms", "median", 1),
    Stat("Oracle: occupancy ms (median)", "oracle_costs_ms", "median", 1),
    Stat("Oracle: search ms (median)", "oracle_search_ms", "median", 1),
)

@dataclass(frozen=True)
class SuiteOptions:
    seed: int = 0
    levels: tuple[str, ...] = defaults.LEVEL_NAMES
    counts: tuple[int, ...] = defaults.COUNTS
    test_pos: int = defaults.TEST_POS
    test_neg: int = defaults.TEST_NEG
    segments: int = 64
    path_clearance: float | None = None  # of the test positives; None: the training pool's
    query_clearance: float = 0.1
    min_distance: float = 1.0
    refine: bool = True
    roadmap_nodes: int = 64
    roadmap_radius: int = 2

    def levels_used(self) -> list[Level]:
        return select_levels(LEVELS, self.levels, self.counts)


# --- scene generators -------------------------------------------------------------------

def _xy(rng, lim=1.1):
    return tuple(float(v) for v in rng.uniform(-lim, lim, 2))


def random_rectangle(rng, rotated: bool) -> Rectangle:
    c, (w, h) = _xy(rng), rng.uniform(0.2, 0.8, 2)
    ang = float(rng.uniform(0, 180)) if rotated else 0.0
    return Rectangle((c[0] - w / 2, c[1] - h / 2), (c[0] + w / 2, c[1] + h / 2), ang)


def random_lshape(rng) -> LShape:
    return LShape(_xy(rng, 0.9), tuple(float(v) for v in rng.uniform(0.5, 1.0, 2)),
                  float(rng.uniform(0.15, 0.25)), float(rng.uniform(0, 360)))


def random_corridor(rng) -> Corridor:
    return Corridor(_xy(rng, 0.9), float(rng.uniform(0.8, 1.6)), float(rng.uniform(0.25, 0.45)),
                    float(rng.uniform(0.12, 0.2)), float(rng.uniform(0, 180)))


def random_triangle(rng) -> Triangle:
    c = np.asarray(_xy(rng))
    for _ in range(100):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
        r = rng.uniform(0.3, 0.6, 3)
        V = c + np.stack([r * np.cos(ang), r * np.sin(ang)], -1)
        area = 0.5 * abs(np.cross(V[1] - V[0], V[2] - V[0]))
        if area > 0.08:
            return Triangle(tuple(map(tuple, V.tolist())))
    raise RuntimeError("triangle sampling failed")


def random_polygon(rng) -> Polygon:
    """A star-shaped polygon about a centre: simple by construction."""
    c = np.asarray(_xy(rng))
    k = int(rng.integers(5, 9))
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    while np.max(np.diff(np.concatenate([ang, ang[:1] + 2 * np.pi]))) > 2.0:
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.2, 0.55, k)
    return Polygon(tuple(map(tuple, (c + np.stack([r * np.cos(ang), r * np.sin(ang)], -1)).tolist())))


def random_circle(rng, radius: float | None = None) -> Circle:
    return Circle(_xy(rng), float(radius if radius is not None else rng.uniform(0.15, 0.4)))


SHAPES_L4 = ("rectangle", "rotated_rectangle", "l_shape", "corridor")
SHAPES_L5 = ("circle", "rectangle", "rotated_rectangle", "l_shape", "corridor", "triangle", "polygon")


def random_obstacle(rng, kind: str):
    return {"circle": lambda: random_circle(rng), "rectangle": lambda: random_rectangle(rng, False),
            "rotated_rectangle": lambda: random_rectangle(rng, True), "l_shape": lambda: random_lshape(rng),
            "corridor": lambda: random_corridor(rng), "triangle": lambda: random_triangle(rng),
            "polygon": lambda: random_polygon(rng)}[kind]()


def level_scene(level: str, rng: np.random.Generator) -> Scene:
    if level == "L1":
        return t1()
    if level == "L2":
        return Scene((random_circle(rng, 0.3), random_circle(rng, 0.3)))
    if level == "L3":
        return Scene(tuple(random_circle(rng, 0.3) for _ in range(int(rng.integers(1, 8)))))
    if level == "L4":
        return Scene(tuple(random_obstacle(rng, SHAPES_L4[int(rng.integers(len(SHAPES_L4)))])
                           for _ in range(int(rng.integers(1, 5)))))
    if level == "L5":
        return Scene(tuple(random_obstacle(rng, SHAPES_L5[int(rng.integers(len(SHAPES_L5)))])
                           for _ in range(int(rng.integers(1, 8)))))
    raise ValueError(f"unknown level {level!r}")


@dataclass
class Case2D:
    level: str
    index: int
    seed: int
    scene: Scene
    start: np.ndarray
    goal: np.ndarray
    oracle_costs: np.ndarray  # exact occupancy (clearance 0) of the roadmap
    oracle_seconds: float


def make_case(level: Level, index: int, opts: SuiteOptions, rm: Roadmap) -> Case2D:
    """The case of (suite seed, level, index): scene and query redrawn until valid."""
    li = [lv.name for lv in LEVELS].index(level.name)
    seed = level_seed(opts.seed, li, index)
    rng = np.random.default_rng(seed)
    for _ in range(200):
        scene = level_scene(level.name, rng)
        for _ in range(50):
            s, g = rng.uniform(WORLD[0], WORLD[1], (2, 2))
            if np.linalg.norm(g - s) < opts.min_distance:
                continue
            if point_distance(scene, np.stack([s, g])).min() < opts.query_clearance:
                continue
            if segment_distance(scene, s, g) > 0:
                continue
            t0 = time.perf_counter()
            occ = occupancy_costs(scene, rm, 0.0)
            secs = time.perf_counter() - t0
            if plan_baseline(rm, occ, s, g).points is None:
                break  # goal unreachable: new scene
            return Case2D(level.name, index, seed, scene, s, g, occ, secs)
    raise RuntimeError(f"could not draw a valid {level.name} case (seed {seed})")


# --- evaluation ---------------------------------------------------------------------------

def test_paths(case: Case2D, opts: SuiteOptions, rm: Roadmap) -> tuple[torch.Tensor, torch.Tensor]:
    rng = np.random.default_rng(case.seed + 1)
    pos = free_paths(case.scene, rm, opts.test_pos, opts.segments, rng, opts.path_clearance or 0.0)
    neg = penetrating_lines(case.scene, opts.test_neg, opts.segments, rng)
    return torch.from_numpy(pos), torch.from_numpy(neg)


class Evaluator2D:
    """Evaluates suite cases with one trained field; keeps the plans for the figures."""

    def __init__(self, field: MetricField, opts: SuiteOptions, pool_clearance: float = 0.1):
        if opts.path_clearance is None:
            opts = dataclasses.replace(opts, path_clearance=pool_clearance)
        self.field, self.opts = field, opts
        self.rm = Roadmap.build(opts.roadmap_nodes, opts.roadmap_radius)
        self.euclid = euclidean_costs(self.rm)
        self.plans: dict[tuple[str, int], dict] = {}

    def case(self, level: Level, index: int) -> Case2D:
        return make_case(level, index, self.opts, self.rm)

    def metric_of(self, scene: Scene):
        fmap = self.field.encode(scene_tensor(scene, self.field.cfg.grid_shape[0], world=self.field.cfg.box))
        return (lambda x: self.field(x, fmap)), fmap

    @torch.no_grad()
    def __call__(self, case: Case2D) -> dict:
        t0 = time.perf_counter()
        grid = scene_tensor(case.scene, self.field.cfg.grid_shape[0], world=self.field.cfg.box)
        t1 = time.perf_counter()
        fmap = self.field.encode(grid)
        metric = lambda x: self.field(x, fmap)
        t_enc = time.perf_counter() - t1
        learned = plan_metric(metric, self.rm, case.start, case.goal)
        row: dict = {"seed": case.seed, "scene": case.scene.to_json(), "kinds": case.scene.kinds(),
                     "obstacles": len(case.scene.obstacles),
                     "start": case.start.tolist(), "goal": case.goal.tolist()}
        ok = learned.points is not None
        row["pass"] = bool(ok and not path_collides(case.scene, learned.points))
        row["clearance"] = float(path_clearance(case.scene, learned.points)) if ok else float("nan")
        row["learned_cost"] = learned.cost
        row["learned_length"] = learned.length
        row["raster_ms"] = 1e3 * (t1 - t0)
        row["learned_costs_ms"] = 1e3 * (learned.seconds["costs"] + t_enc)
        row["learned_search_ms"] = 1e3 * learned.seconds["search"]
        row["learned_expanded"] = learned.search.expanded
        refined_pts = None
        if self.opts.refine and ok:
            with torch.enable_grad():
                ref = refine_geodesic(metric, learned.points, self.rm.lo, self.rm.hi)
            use = ref.cost < learned.cost
            refined_pts = ref.points if use else learned.points
            row["pass_refined"] = bool(not path_collides(case.scene, refined_pts))
            row["refined_cost"] = min(ref.cost, learned.cost)
            row["refine_ms"] = 1e3 * ref.seconds
        eu = plan_baseline(self.rm, self.euclid, case.start, case.goal)
        row["euclid_pass"] = bool(eu.points is not None and not path_collides(case.scene, eu.points))
        oracle = plan_baseline(self.rm, case.oracle_costs, case.start, case.goal, case.oracle_seconds)
        row["oracle_pass"] = bool(oracle.points is not None and not path_collides(case.scene, oracle.points))
        row["oracle_length"] = oracle.length
        row["oracle_costs_ms"] = 1e3 * case.oracle_seconds
        row["oracle_search_ms"] = 1e3 * oracle.search.seconds
        row["oracle_learned_cost"] = polyline_cost(metric, oracle.points) if oracle.points is not None else math.nan
        row["straight_length"] = float(np.linalg.norm(case.goal - case.start))
        row["length_ratio"] = learned.length / oracle.length if ok else float("nan")
        pos, neg = test_paths(case, self.opts, self.rm)
        cp = path_costs(metric, pos)
        cn = path_costs(metric, neg)
        row["pos_cost"], row["neg_cost"] = float(cp.mean()), float(cn.mean())
        row["separation"] = separation(cp, cn)
        self.plans[(case.level, case.index)] = {
            "scene": case.scene, "start": case.start, "goal": case.goal, "learned": learned.points,
            "refined": refined_pts, "oracle": oracle.points, "euclid": eu.points}
        return row


def hard_cases(rows: list[dict], count: int = 4) -> list[tuple[str, int]]:
    """Four hard L4/L5 scenes for the figure, in the spirit of the paper's panels (an L-shape, a
    corridor, a triangle, a crowded random scene): within each category the one with the
    largest detour (oracle length / straight distance); remaining slots by detour."""
    pool = [r for r in rows if r["level"] in ("L4", "L5")]
    detour = lambda r: r["oracle_length"] / r["straight_length"]
    wants = [("L4", "l_shape"), ("L4", "corridor"), ("L5", "triangle"), ("L5", None)]
    chosen: list[tuple[str, int]] = []
    for level, kind in wants:
        cands = [r for r in pool if r["level"] == level and (kind is None or kind in r["kinds"])
                 and (r["level"], r["index"]) not in chosen]
        if kind is None:
            cands.sort(key=lambda r: (-r["obstacles"], -detour(r)))
        else:
            cands.sort(key=lambda r: -detour(r))
        if cands:
            chosen.append((cands[0]["level"], cands[0]["index"]))
    rest = sorted((r for r in pool if (r["level"], r["index"]) not in chosen), key=lambda r: -detour(r))
    chosen += [(r["level"], r["index"]) for r in rest[: max(0, count - len(chosen))]]
    return chosen[:count]
