"""The 6D zero-shot suite: L0–L5 sphere scenes from seeds, the learned planner, and the
RRTConnect and straight-line baselines on the same queries (generic runner: ``robotics.common.suites``).

Levels (paper, section 6D; radii r ∈ [0.08, 0.18] unless stated):
  L0 baseline      T1 itself                                                        1
  L1 perturbation  T1's spheres, each center moved by U(−0.15, 0.15) per axis       10
  L2 position      two spheres at new random places                                 10
  L3 count         1–6 spheres                                                      10
  L4 size          two spheres at random places, r ∈ [0.05, 0.20]                   10
  L5 random        1–6 spheres, random places, r ∈ [0.05, 0.20]                     50
Sphere centers lie in the box with the whole sphere inside it, clear of the base column.

A query (start, goal): two collision-free configurations whose straight joint path collides
(dense check), and for which a collision-free path is known to exist: RRTConnect (seed of the
case) finds one within ``certify_checks`` = 250 000 collision-checked configurations.  A budget of work rather than time makes the suite's queries the same
on a fast or a loaded machine (a 2 s wall-clock budget, ``certify_checks`` = 0 with
``certify_seconds``, accepted another query for 1 of 91 cases in 7 of 13 runs on a loaded one).  About 12 % of T1's free configurations cannot reach an
upright pose at all (joint limits without wrap-around split the free space), so an
uncertified "hard" query is most often unsolvable by any planner; scene and query are
redrawn until certified, and the number of draws is recorded.

Per scene:
  pass            the learned planner's final path (``robotics.manipulator6d.plan``: via-point candidates or A*, then
                  refinement; no collision information) is collision-free at joint steps ≤ 0.01 rad
  pass_20pt       the final path passes the paper's check: collision-free at 20 configurations
                  equally spaced in joint arc length (the training label; reported beside the
                  dense pass, never instead of it)
  min_clearance   the least link–sphere clearance along the final path (dense samples; < 0
                  exactly when it fails), penetration = −min_clearance on failing paths only
  pass_astar      the initial path (the via polyline or A* path the final one came from) alone is
  separation      over ``test_paths`` straight joint segments between random free
                  configurations, labelled by the 20-point check: mean learned cost of the
                  colliding ones / mean learned cost of the collision-free ones
  rrt_*           a fresh RRTConnect run (another seed) within ``rrt_seconds``: success,
                  planning time, joint path length (after simplification)
  straight_pass   the straight segment passes (False by construction: it is the filter)
  times           field evaluation (incl. encoding), search, refinement
  neighbours_*    with ``compare``: grid A* (search 'astar') with each named neighbour set, to
                  measure what the off-diagonal entries of G change (cost under the full metric, pass)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field as dc_field, replace

import numpy as np
import torch

from lorentz.field.metric_field import MetricField
from lorentz.geometry.cost import path_costs, separation, straight_paths

from robotics.manipulator6d.collision import ArmCollision, joint_path_length
from robotics.manipulator6d.encoding import check_encoding_options, scene_metric
from robotics.manipulator6d.paths import random_free
from robotics.manipulator6d.plan import PlanConfig, finely_priced, plan_joint_path
from robotics.common.planning import polyline_cost
from robotics.common.suites import Level, Stat, TABLE1, level_seed, select_levels
from robotics.manipulator6d import suite_defaults as defaults
from robotics.manipulator6d.scene import SphereScene, level_scene, scene_grid

CERTIFY_CAP_SECONDS = 600.0  # only stops a runaway search when certifying by checks
FINE_POINTS = 2048  # pieces a path is cut into for the rows' *_fine_cost (its metric length)

LEVELS = (Level("L0", "baseline", 1), Level("L1", "perturbation", 10), Level("L2", "position", 10),
          Level("L3", "count", 10), Level("L4", "size", 10), Level("L5", "random", 50))

STATS = TABLE1 + (
    Stat("Pass, paper's 20-point check (%)", "pass_20pt", "percent", 0),
    Stat("Final path min clearance (median)", "min_clearance", "median", 3),
    Stat("Failing paths: depth (median)", "penetration", "median", 3),
    Stat("Initial path pass (%)", "pass_astar", "percent", 0),
    Stat("Refined kept (%)", "refined", "percent", 0),
    Stat("Straight line pass (%)", "straight_pass", "percent", 0),
    Stat("RRTConnect success (%)", "rrt_pass", "percent", 0),
    Stat("RRTConnect ms (median)", "rrt_ms", "median", 1),
    Stat("RRTConnect length (median)", "rrt_length", "median", 2),
    Stat("Learned length (median)", "learned_length", "median", 2),
    Stat("Learned / RRTConnect length (median)", "length_over_rrt", "median", 3),
    Stat("Scene encoding ms (median, once per scene)", "encode_ms", "median", 0),
    Stat("Learned: field ms (median)", "field_ms", "median", 0),
    Stat("Learned: search ms (median)", "search_ms", "median", 0),
    Stat("Learned: refine ms (median)", "refine_ms", "median", 0),
    Stat("Learned: total ms (median, encoding apart)", "plan_ms", "median", 0),
    Stat("A* expansions (median)", "expanded", "median", 0),
)


@dataclass(frozen=True)
class SuiteOptions6D:
    seed: int = 0
    levels: tuple[str, ...] = defaults.LEVEL_NAMES
    counts: tuple[int, ...] = defaults.COUNTS
    test_paths: int = defaults.TEST_PATHS
    certify_checks: int = defaults.CERTIFY_CHECKS  # the certifying RRTConnect's budget in collision checks (0: certify_seconds)
    certify_seconds: float = 2.0  # wall-clock budget, used only with certify_checks = 0
    rrt_seconds: float = defaults.RRT_SECONDS
    plan: PlanConfig = dc_field(default_factory=PlanConfig)
    compare: tuple[str, ...] = ()  # other neighbour sets to run A* with, e.g. ("axis",)

    def levels_used(self) -> list[Level]:
        return select_levels(LEVELS, self.levels, self.counts)


@dataclass
class Case6D:
    level: str
    index: int
    seed: int
    scene: SphereScene
    start: np.ndarray
    goal: np.ndarray
    draws: int  # queries drawn until one was certified
    certify_seconds: float


def make_case(level: Level, index: int, opts: SuiteOptions6D) -> Case6D:
    from robotics.manipulator6d.ompl import RRTConnectPlanner

    li = [lv.name for lv in LEVELS].index(level.name)
    seed = level_seed(opts.seed, li, index)
    rng = np.random.default_rng(seed)
    draws, spent = 0, 0.0
    for _ in range(100):
        scene = level_scene(level.name, rng)
        checker = ArmCollision(scene)
        planner = RRTConnectPlanner(checker, seed=seed % (2**31))
        for _ in range(30):
            a, b = random_free(checker, rng, 1)[0], random_free(checker, rng, 1)[0]
            if checker.dense_free(torch.from_numpy(np.stack([a, b]))):
                continue
            draws += 1
            if opts.certify_checks > 0:  # a budget of work: the same queries on any machine
                res = planner.plan(a, b, CERTIFY_CAP_SECONDS, simplify_seconds=0.0, max_checks=opts.certify_checks)
            else:
                res = planner.plan(a, b, opts.certify_seconds, simplify_seconds=0.0)
            spent += res.seconds
            if res.solved:
                return Case6D(level.name, index, seed, scene, a, b, draws, spent)
    raise RuntimeError(f"could not draw a certified {level.name} query (seed {seed})")


def baseline_seed(case_seed: int) -> int:
    """The seed of a case's RRTConnect baseline, from the case's own seed."""
    return (case_seed + 12345) % (2**31)


def rrt_baseline(checker: ArmCollision, case_seed: int, start: np.ndarray, goal: np.ndarray,
                 seconds: float = defaults.RRT_SECONDS):
    """The suite's RRTConnect baseline of a case: seeded by ``baseline_seed``, ``seconds`` to plan and
    1 s to simplify; the planner's result (``robotics.manipulator6d.ompl``)."""
    from robotics.manipulator6d.ompl import RRTConnectPlanner

    return RRTConnectPlanner(checker, seed=baseline_seed(case_seed)).plan(start, goal, seconds, simplify_seconds=1.0)


class Evaluator6D:
    """Evaluates suite cases with one trained field; keeps the plans for the figures."""

    def __init__(self, field: MetricField, opts: SuiteOptions6D):
        self.field, self.opts = field, opts
        check_encoding_options(field, opts.plan)  # before any case is certified
        self.plans: dict[tuple[str, int], dict] = {}

    def case(self, level: Level, index: int) -> Case6D:
        return make_case(level, index, self.opts)

    def metric_of(self, scene: SphereScene):
        return scene_metric(self.field, scene_grid(scene, self.field.cfg), self.opts.plan)

    def test_paths(self, case: Case6D, checker: ArmCollision) -> tuple[torch.Tensor, torch.Tensor]:
        rng = np.random.default_rng(case.seed + 1)
        n = self.opts.test_paths
        a, b = random_free(checker, rng, n), random_free(checker, rng, n)
        lines = torch.from_numpy(straight_paths(a, b, 20))
        lab = checker.label(torch.from_numpy(np.stack([a, b], axis=1)))
        return lines[~lab], lines[lab]

    def __call__(self, case: Case6D) -> dict:
        checker = ArmCollision(case.scene)
        t0 = time.perf_counter()
        metric, fmap = self.metric_of(case.scene)
        t_enc = time.perf_counter() - t0
        with torch.no_grad():
            plan = plan_joint_path(metric, case.start, case.goal, self.opts.plan)
        row: dict = {"seed": case.seed, "scene": case.scene.to_dict(), "spheres": len(case.scene.spheres),
                     "start": case.start.tolist(), "goal": case.goal.tolist(), "draws": case.draws,
                     "certify_s": case.certify_seconds}
        ok = plan.points is not None
        row["min_clearance"] = checker.min_clearance(torch.from_numpy(plan.points)) if ok else math.nan
        row["pass"] = bool(row["min_clearance"] >= 0)  # the dense check (nan, no path: False)
        if row["min_clearance"] < 0:
            row["penetration"] = -row["min_clearance"]
        row["pass_20pt"] = bool(ok and not checker.label(torch.from_numpy(plan.points)[None])[0])
        row["pass_astar"] = bool(ok and checker.dense_free(torch.from_numpy(plan.astar_points)))
        row["refined"] = bool(plan.refined)
        row["learned_cost"], row["astar_cost"] = plan.cost, plan.astar_cost
        # every *_fine_cost: the path cut into about FINE_POINTS pieces, its vertices kept (plan.finely_priced);
        # learned_cost is the planner's own price, at the segments it refined, rrt_cost RRTConnect's simplified
        # path priced at its own few segments: neither is the path's metric length where a segment is long
        with torch.no_grad():
            row["learned_fine_cost"] = float(finely_priced(metric, [plan.points], FINE_POINTS)[0]) if ok else math.nan
        row["learned_length"] = joint_path_length(torch.from_numpy(plan.points)) if ok else math.nan
        row["expanded"] = plan.expanded
        row["plan_reason"] = plan.reason
        row["plan_source"] = plan.source
        for name, (c, pts) in plan.per_search.items():  # each search's own best final path
            row[f"{name}_only_pass"] = row["pass"] if pts is plan.points else bool(
                checker.dense_free(torch.from_numpy(pts)))
            row[f"{name}_only_cost"] = c
        row["graph_ms"] = 1e3 * plan.seconds.get("graph", 0.0)
        row["priced"], row["field_calls"] = plan.priced, plan.field_calls
        row["encode_ms"] = 1e3 * t_enc  # once per scene: voxels, one CNN pass (and the table of table_nodes)
        row["field_ms"] = 1e3 * plan.seconds["field"]
        row["search_ms"] = 1e3 * plan.seconds["search"]
        row["refine_ms"] = 1e3 * plan.seconds["refine"]
        row["select_ms"] = 1e3 * plan.seconds.get("select", 0.0)  # select_points' fine pricing of the options
        row["plan_ms"] = 1e3 * plan.seconds["total"]  # the query, the scene's encoding not counted
        straight = np.stack([case.start, case.goal])
        row["straight_pass"] = bool(checker.dense_free(torch.from_numpy(straight)))
        row["straight_length"] = float(np.linalg.norm(case.goal - case.start))
        with torch.no_grad():
            row["straight_cost"] = polyline_cost(metric, straight)
            row["straight_fine_cost"] = float(finely_priced(metric, [straight], FINE_POINTS)[0])
        rrt = rrt_baseline(checker, case.seed, case.start, case.goal, self.opts.rrt_seconds)
        row["rrt_pass"] = bool(rrt.solved and checker.dense_free(torch.from_numpy(rrt.path)))
        row["rrt_ms"] = 1e3 * rrt.solve_seconds
        row["rrt_total_ms"] = 1e3 * rrt.seconds
        row["rrt_length"] = joint_path_length(torch.from_numpy(rrt.path)) if rrt.solved else math.nan
        row["length_over_rrt"] = row["learned_length"] / row["rrt_length"] if ok and rrt.solved else math.nan
        if rrt.solved:
            with torch.no_grad():
                row["rrt_cost"] = polyline_cost(metric, rrt.path)
                row["rrt_fine_cost"] = float(finely_priced(metric, [rrt.path], FINE_POINTS)[0])
        for kind in self.opts.compare:
            with torch.no_grad():
                alt = plan_joint_path(metric, case.start, case.goal,
                                      replace(self.opts.plan, neighbours=kind, search="astar"))
            aok = alt.points is not None
            row[f"{kind}_pass"] = bool(aok and checker.dense_free(torch.from_numpy(alt.points)))
            row[f"{kind}_pass_astar"] = bool(aok and checker.dense_free(torch.from_numpy(alt.astar_points)))
            row[f"{kind}_astar_cost"], row[f"{kind}_cost"] = alt.astar_cost, alt.cost
            row[f"{kind}_expanded"] = alt.expanded
            row[f"{kind}_ms"] = 1e3 * alt.seconds["total"]
        pos, neg = self.test_paths(case, checker)
        with torch.no_grad():
            cp, cn = path_costs(metric, pos), path_costs(metric, neg)
        row["test_pos"], row["test_neg"] = len(pos), len(neg)
        row["pos_cost"] = float(cp.mean()) if len(cp) else math.nan
        row["neg_cost"] = float(cn.mean()) if len(cn) else math.nan
        row["separation"] = separation(cp, cn) if len(cp) and len(cn) else math.nan
        self.plans[(case.level, case.index)] = {"scene": case.scene, "start": case.start, "goal": case.goal,
                                                "learned": plan.points, "astar": plan.astar_points,
                                                "rrt": rrt.path}
        return row


def suite_stats(compare: tuple[str, ...] = (), search: str = "via") -> tuple[Stat, ...]:
    """The table's rows: ``STATS``, then each search's own pass rate when several ran (each
    search's best final path, so the combined pass rate can be read against them), then the
    neighbour-set comparison."""
    out = list(STATS)
    searches = [m for m in search.split("+") if m]
    if "lattice" in searches:
        out.append(Stat("Learned: graph build ms (median)", "graph_ms", "median", 0))
    if len(searches) > 1:
        out += [Stat(f"{m} alone: pass (%)", f"{m}_only_pass", "percent", 0) for m in searches]
    for k in compare:
        out += [Stat(f"{k}: pass (%)", f"{k}_pass", "percent", 0),
                Stat(f"{k}: A* only pass (%)", f"{k}_pass_astar", "percent", 0),
                Stat(f"{k}: A* cost (median)", f"{k}_astar_cost", "median", 2),
                Stat(f"{k}: final cost (median)", f"{k}_cost", "median", 2),
                Stat(f"{k}: expansions (median)", f"{k}_expanded", "median", 0)]
    return tuple(out)


def figure_cases(rows: list[dict]) -> list[tuple[str, int]]:
    """Scenes with 1, 2, 3 and 4 spheres for Fig. 3 (passing ones first, then the largest
    separation); a missing count is filled from the rest."""
    chosen: list[tuple[str, int]] = []
    for k in (1, 2, 3, 4):
        cands = [r for r in rows if r["spheres"] == k and (r["level"], r["index"]) not in chosen]
        cands.sort(key=lambda r: (not r["pass"], -(r["separation"] if np.isfinite(r["separation"]) else 0)))
        if cands:
            chosen.append((cands[0]["level"], cands[0]["index"]))
    rest = [(r["level"], r["index"]) for r in rows if (r["level"], r["index"]) not in chosen]
    return (chosen + rest)[:4]
