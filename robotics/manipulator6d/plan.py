"""Joint-space planning on a learned 6D metric: initial paths priced by the metric (via-point
candidates and/or A* on a joint grid), then geodesic refinement, with no collision information
anywhere (the generic machinery is ``robotics.common.planning``); the path of least metric length wins.

Via-point search (search 'via', the default).  Candidates are the straight segment and
``via`` = 512 two-leg polylines start → v → goal (v seeded: half uniform in [−π, π]⁶, half
N(mid, 1 rad²) around the midpoint), each leg cut into ``via_pieces`` = 8 pieces and priced by
the midpoint rule Σ sqrt(δᵀ G(m) δ) in one field call (513·16 points); the ``via_refine``
cheapest are refined.  ``via_legs`` = L > 2 adds ``via`` candidates of each leg count 3 … L
(via points around the points j/L of the straight segment), priced the same way.  Why: on the
joint grid (below) the learned metric's cheap regions lure A* into expanding thousands of nodes
(the expansion limit on most suite queries), while one batched field call prices all 513 whole
paths.

Screening (``via_screen_pieces`` = s > 0, an option): every candidate is first priced with s pieces a
leg and only the ``via_screen_keep`` = 64 cheapest there with ``via_pieces``; with s = 4 the field sees
0.62× the points, and on the suite's 91 queries the planner took 0.58–0.60× the time with the same passes.

Bounded pricing (``via_stages`` = 4, the default; 1 prices every segment of every candidate).  Only the
``via_refine`` cheapest candidates of each leg count are kept, so their segments are priced in four
interleaved groups and a candidate is dropped once its partial length (a lower bound of its whole one)
reaches the ``via_refine``-th least whole length found (``cheapest_polylines``): the same candidates are
kept, with about 0.57 of the configurations priced (18 dev queries).

Lattice search (search 'lattice').  The same grid, tabulated whole: G at every node in
chunked field calls (8⁶ = 262 144 nodes when the start is off the symmetric grid, up to
9⁶), edge weights by the node-averaged rule sqrt(δᵀ ½(G_p + G_q) δ), and scipy's Dijkstra
from the start (the graph's exact shortest path, which A* with an admissible heuristic would
also return); see ``robotics.common.lattice``.  It always finishes, where lazy A* (below) hits
its expansion limit.

Searches combine: 'lattice+via' keeps the candidates of both and the path of least metric
length wins (``Plan6D.per_search`` holds each search's own best final path).

Grid.  N nodes per axis at spacing h = 2π/(N − 1), shifted per query so that the start is a
node (axis a runs from the first node ≥ −π to the last ≤ π); the goal is joined to its
nearest node.  Edge cost of p → q is the midpoint rule c = sqrt(δᵀ G(m) δ), evaluated lazily
(``LazyEdgeCosts``): when A* is about to expand an unpriced node, it and the next ``batch``−1
open nodes in (f, tie) order are priced in one field call; the search itself (order, path,
expansions) is the same as with one node per call.

Neighbour sets (offsets in units of h):
  axis    ±e_i                        12 moves: δᵀGδ = h² G_ii sees only the diagonal of G
  pairs   ±e_i, ±e_i ± e_j            72 moves: adds δᵀGδ = h²(G_ii + G_jj ± 2 G_ij), so every
                                      off-diagonal entry of G prices some move
  full    {−1, 0, 1}⁶ \\ 0            728 moves: every sign pattern, all of G in every move
Heuristic h(v) = w·κ·‖x_v − x_goal‖: 'floor' κ = √λ_floor = √0.05, the metric's eigenvalue
floor (G ⪰ 0.05·I, so w = 1 is admissible and A* is optimal on the graph); 'local' κ = the
median cost per radian at start and goal (``local_slope``, not admissible); w > 1 is weighted
A* (cost ≤ w·optimal with an admissible κ, far fewer expansions).

Refinement.  Each kept initial path is resampled to ``segments`` equal pieces and its discrete
energy K Σ δᵢᵀ G(mᵢ) δᵢ is minimised over the interior points by L-BFGS (``refine_geodesic``,
coarse to fine on ``refine_levels`` levels, ``iterations`` per level), using the full G and ∂G/∂q through the forward
kinematics; a refined path is a candidate only if its metric length is lower than its
initial path's.

Several starts (``via_refine`` = k > 1).  The metric length of an unrefined polyline ranks
candidates poorly: refinement lowers some by half and others hardly, so the k cheapest
candidates are all refined and the least final length wins.  On the suite's failures under the
24-scene hinge checkpoints, refining RRTConnect's own free path under the learned metric gave a
free path cheaper than the planner's colliding one on 4 of 6 (seed 0): those failures were the
search's, not the metric's.  On a dev set (suite seed 1, 41 queries, two checkpoints) k = 1, 4, 8
passed 77, 81 and 80 of 82; on the 91-query suite k = 4 passed 425 of 455 query runs against 418
(five checkpoints), at about 3× the time (``reports/manipulator6d_refine/``).  Screened starts
(``refine_screen`` = s > 0, with k > 1): each of the k is refined on the two coarse levels only
(s/2 and s segments) and only the cheapest there is refined in full, from its coarse path; with
s = 32 the k coarse refinements see (16 + 32)/240 of the points of full ones, but on the dev set
the coarse ranking picked worse starts (78 of 82 with k = 4).  Batched starts (``refine_batched``,
with k > 1): the k refined at once by ``refine_geodesics`` (``robotics.common.lbfgs``: each path its own
L-BFGS memory and step, all priced in one field call per step), where one path at a time calls the
field k times as often on small batches that cost mostly fixed overhead.  The line search is
backtracking Armijo, not torch's strong Wolfe, so the paths end near, not at, the sequential ones.  On
the suite's 91 queries (five checkpoints, k = 4 with three-leg candidates) the plan took 0.658× the time
(one process, interleaved), with final costs 0.997× the sequential ones (mean) and 435 against 432 of 455
query runs passing.  Priced under G² (``metric_power`` = 2, below) with batched starts, the hinge row with
half tight positives passes 440 of 455 (96.7%) against 425 under G (``reports/manipulator6d_refine/``).

A tabulated pull-back (``table_nodes`` = N > 0, for ``field.readout=pullback``; read by whoever builds the
metric from the scene, ``robotics.manipulator6d.encoding.scene_metric``): the workspace metric g is tabulated
once per scene, N³ nodes over the voxel box and ``table_spacing`` over the arm's reach, and every field call
is then the readout points' Jacobians, trilinear reads of g and Σ JᵀgJ (``PullbackField.tabulated``); the
planner itself is unchanged.  The table's build counts as the scene's encoding.

Preconditioned refinement (``refine_precondition``, by ``refine_geodesics`` alone): L-BFGS's initial inverse
Hessian is that of the energy under a constant metric c̄·I, (2K c̄ L)⁻¹ with L the path Laplacian
(``refine_geodesics``): the first step is the whole straightening of a constant-metric path, and the path
Laplacian's condition ~K², which the coarse-to-fine levels were there to work around, no longer slows the
long wavelengths.  With one level (64 segments, 5 iterations) instead of three, on the dev set (both
checkpoints, 91 queries each, interleaved) 177 of 182 query runs pass as with three levels, in 0.81× the
plan time; the refined costs end a median 4% above converged ones against 6% (16 queries).  On the test suite
under G it keeps 437 of 455 query runs (one lost) in 0.645× the three-level planner's time (interleaved, dev
queries); under G² it loses 12, so the G² rows keep three levels (``reports/manipulator6d_refine/budget.md``).

Two options of the scene's encoding, read by ``robotics.manipulator6d.encoding`` (a pull-back field only):
``workspace_power`` = k prices under the pull-back of g^k (``PullbackField.workspace_metric``), and
``readout_density`` = m (with ``table_nodes``) pulls the table back through m times as many points a link, each of
weight 1/m.  On the dev set neither gained a pass (k = 2: 162 of 182 against 177; m = 2: 177 in 1.44× the time;
``reports/manipulator6d_refine/budget.md``).

Fine selection (``select_points`` = N > 0, an option).  The refinement lowers a path's price at its own
segments (64 of about 0.1–0.3 rad on the suite's queries), and where the learned metric's walls are thinner than
a segment it can move the points off the wall while the segments between them cross it: on a failing query of
the L = 5 row (seed 3, L5#41) the final path priced 22.4 at its 64 segments and 84.5 cut into 2,048 pieces,
while RRTConnect's path, refined, costs 17.6 and is free (``reports/manipulator6d_refine/failures.py``).  With N
every option, initial or refined, is priced at about N points (``finely_priced``: vertices kept) and the finely
cheapest wins; the plan's cost is then that price.  On the dev set (three checkpoints, 91 queries each,
interleaved) N = 1,024 passed 266 of 273 query runs against 260, none lost, in 1.17–1.21× the time
(``reports/manipulator6d_refine/select.md``).

Quadratic forms.  Candidates and refinement need only δᵀ G^p(m) δ, never G itself: a metric that offers
``quadratic_form(x, v)`` (and ``power_quadratic_form(x, v, p)`` for ``metric_power``) is priced by it
(``planning.quadratic_form``), as the tabulated pull-back is, by the readout points' twist and wrench and
with its derivatives written out (``TabulatedPullback``); any other metric through G.  Against the planner
before (commit e386d49, interleaved in one process on 91 dev queries, the table rows with segments=64
iterations=5) the plans took 0.668× (G²) and 0.597× (G) the time with the same passes; the final costs differ
by a median 5e-6 relative and at most 5.7% (the arithmetic differs in rounding only, which can send the line
search elsewhere; ``reports/manipulator6d_refine/budget.md``).  The tabulated pull-back's form is by default one
compiled loop over the configurations (``compiled_form``, ``robotics.manipulator6d.compiled_form``), the same
prices to rounding without the tensor operations' per-call overhead.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field as dc_field

import numpy as np
import torch

from lorentz.geometry.cost import straight_paths
from lorentz.geometry.metric import MIN_EIGENVALUE
from lorentz.geometry.spd_power import spd_power

from robotics.common.lattice import lattice_shortest_path
from robotics.common.planning import (Grid, LazyEdgeCosts, astar, cheapest_polylines, distance_heuristic, metric_cost,
                                      polyline_cost, polyline_costs, quadratic_form, refine_geodesic, refine_geodesics)

LIMIT = math.pi
SEARCHES = ("via", "astar", "lattice")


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


def _finite_number(x) -> bool:
    """x is a finite int or float, not a bool."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class PlanConfig:
    nodes: int = 9  # per axis over [−π, π]
    neighbours: str = "pairs"
    heuristic: str = "local"  # floor: w·√0.05 (admissible for w ≤ 1); local: w·κ measured at start and goal
    heuristic_weight: float = 1.5
    max_expansions: int = 5_000
    batch: int = 64  # nodes priced per field call (speculative prefetch; the search is unchanged)
    search: str = "via"  # initial paths: via, astar, lattice, or several joined by '+' (see module doc)
    via: int = 512  # via-point candidates (search 'via')
    via_pieces: int = 8  # pieces per leg when a candidate is priced
    via_legs: int = 2  # candidates of 2 … via_legs legs (via of each); 2: one via point, the default
    via_refine: int = 1  # cheapest candidates kept (each is refined)
    via_screen_pieces: int = 0  # > 0: first price every candidate with this many pieces a leg (see via_candidates)
    via_screen_keep: int = 64  # candidates the screening keeps for pricing with via_pieces
    via_seed: int = 0
    via_stages: int = 4  # candidates priced in this many groups of segments, the dearest dropped early (1: all at once)
    refine: bool = True
    refine_screen: int = 0  # > 0 with via_refine > 1: refine each start on 2 levels up to this many segments first
    refine_batched: bool = False  # refine all starts at once (refine_geodesics: one field call per step for all)
    refine_precondition: bool = False  # L-BFGS's H₀ the path Laplacian's inverse (refine_geodesics, batched even for one)
    segments: int = 128
    iterations: int = 10  # L-BFGS iterations per level (few: a short, local correction)
    refine_levels: int = 4  # coarse-to-fine levels segments/2^(levels−1) … segments (refinement_levels)
    metric_power: float = 1  # price paths under G^p (p = 1: the learned metric itself; see ``powered_metric``)
    # > 0: plan on the pull-back's workspace metric tabulated once per scene, this many nodes per axis over
    # the voxel box and table_spacing (m) over the arm's reach (``robotics.manipulator6d.encoding``)
    table_nodes: int = 0
    table_spacing: float = 0.05
    table_log_scale: bool = False  # the table reads g's scale det(g)^{1/3} geometrically (lorentz.field.tabulated)
    # a pull-back's workspace metric raised to this power, g^k = exp(2kH̃) (PullbackField.workspace_metric), read by
    # whoever builds the metric from the scene (robotics.manipulator6d.encoding); 1: g itself
    workspace_power: float = 1
    # with table_nodes: the pull-back through this many times as many points on each link, each of weight 1/m
    # (PullbackField.tabulated's density), so that a sphere between two of the field's points is seen; 1: its own
    readout_density: int = 1
    # > 0: the final path is the option (initial or refined) of least metric length when each is cut into about this
    # many pieces, its vertices kept (``finely_priced``), not priced at its own segments; 0: at its own segments
    select_points: int = 0
    # with table_nodes: the table's quadratic form by one compiled loop (robotics.manipulator6d.compiled_form), the
    # same prices to rounding in 0.3–0.5× the time; false: by tensor operations (TabulatedPullback)
    compiled_form: bool = True

    @property
    def searches(self) -> tuple[str, ...]:
        return tuple(m for m in self.search.split("+") if m)

    def __post_init__(self):
        if self.nodes < 3:
            raise ValueError("the joint grid needs at least 3 nodes per axis")
        neighbour_offsets(self.neighbours)
        if not self.searches or any(m not in SEARCHES for m in self.searches):
            raise ValueError(f"search must be one of {', '.join(SEARCHES)} or several joined by '+', "
                             f"not {self.search!r}")
        if self.via < 0 or self.via_pieces < 1 or self.via_refine < 1 or self.via_legs < 2:
            raise ValueError("via >= 0, via_pieces >= 1, via_refine >= 1, via_legs >= 2")
        if self.via_screen_pieces < 0 or self.via_screen_keep < 1 or self.via_stages < 1:
            raise ValueError("via_screen_pieces >= 0 (0: no screening), via_screen_keep >= 1 and via_stages >= 1")
        if self.heuristic not in ("floor", "local"):
            raise ValueError("heuristic must be 'floor' or 'local'")
        if self.heuristic_weight < 0:
            raise ValueError("heuristic_weight must be >= 0")
        if not _finite_number(self.metric_power) or self.metric_power < 1:
            raise ValueError(f"metric_power must be a number >= 1, not {self.metric_power!r}")
        if not _finite_number(self.workspace_power) or self.workspace_power <= 0:
            raise ValueError(f"workspace_power must be a number > 0, not {self.workspace_power!r}")
        if isinstance(self.readout_density, bool) or not isinstance(self.readout_density, int) or self.readout_density < 1:
            raise ValueError(f"readout_density must be an integer >= 1, not {self.readout_density!r}")
        if self.readout_density > 1 and not self.table_nodes:
            raise ValueError("readout_density > 1 needs table_nodes (the pull-back on its per-scene table)")
        if self.table_nodes < 0 or self.table_nodes == 1 or not self.table_spacing > 0:
            raise ValueError("table_nodes must be 0 (the field itself) or >= 2, table_spacing > 0")
        if self.refine_screen < 0 or (self.refine_screen and not 2 <= self.refine_screen < self.segments):
            raise ValueError("refine_screen must be 0 (off) or in [2, segments)")
        if self.segments < 2 or self.iterations < 1 or self.max_expansions < 1 or self.batch < 1:
            raise ValueError("segments >= 2, iterations >= 1, max_expansions >= 1, batch >= 1")
        if self.refine_levels < 1:
            raise ValueError("refine_levels must be >= 1")
        if self.select_points < 0 or self.select_points == 1:
            raise ValueError("select_points must be 0 (off) or >= 2")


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
    cost: float  # metric length of the final path (priced at select_points points where that is > 0)
    astar_points: np.ndarray | None  # the initial path the final one came from (A* or via polyline)
    astar_cost: float  # its metric length (midpoint rule)
    refined: bool  # the refined path was kept
    expanded: int
    # field, search (incl. graph), graph, refine, refine_field, select, total
    seconds: dict = dc_field(default_factory=dict)
    reason: str = ""
    priced: int = 0  # grid nodes whose moves were priced (≥ expanded with speculative prefetch)
    field_calls: int = 0
    source: str = "astar"  # which initial path the final one came from: lattice, astar, via, straight
    per_search: dict = dc_field(default_factory=dict)  # search → (cost, points) of its best final path


class TimedMetric:
    """A metric callable that adds up its own wall time (for the time split), G(x) and vᵀ G(x) v alike."""

    def __init__(self, metric):
        self.metric, self.seconds, self.calls, self.points = metric, 0.0, 0, 0

    def _timed(self, fn, x: torch.Tensor, *args) -> torch.Tensor:
        t0 = time.perf_counter()
        out = fn(x, *args)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        self.points += int(np.prod(x.shape[:-1]))
        return out

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return self._timed(self.metric, x)

    def quadratic_form(self, x: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
        """vᵀ G(x) v by the metric's own quadratic form where it has one (``planning.quadratic_form``)."""
        return self._timed(lambda a, b: quadratic_form(self.metric, a, b), x, v)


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


def via_candidates(metric, start: np.ndarray, goal: np.ndarray, count: int, pieces: int, seed: int,
                   limit: float = LIMIT, legs: int = 2, screen_pieces: int = 0,
                   screen_keep: int = 64, keep: int = 0, stages: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """The straight segment and ``count`` polylines of ``legs`` legs, start → v_1 → … → v_{legs−1}
    → goal, priced in one call.

    The via points are drawn (seeded) half uniformly in the box [−limit, limit]⁶ and half from
    N(p_j, 1 rad²) around the points p_j = start + (j/legs)(goal − start) of the straight segment,
    clipped into the box; the straight segment is v_j = p_j.  Each leg is cut into ``pieces`` equal
    parts and costed by the midpoint rule, so a candidate's cost is the metric length of its
    (legs·pieces)-segment polyline.  Two legs draw exactly as before this option existed.

    Screening (``screen_pieces`` = s > 0, fewer than ``pieces``): every candidate is first priced
    with s pieces a leg, and only the ``screen_keep`` cheapest there are priced with ``pieces``; the
    others get cost +inf.  The field then sees (count + 1)·legs·s + keep·legs·pieces points instead
    of (count + 1)·legs·pieces (s = 4, keep = 64 of 513 at 8 pieces: 0.62×); the choice differs
    only where the coarse pricing ranks the finely cheapest candidate below ``screen_keep``.

    Bounded pricing (``keep`` = k > 0, without screening): only the k cheapest candidates need their exact
    cost, so the segments are priced in ``stages`` groups and a candidate whose partial length already
    exceeds the k-th least whole one gets +inf (``cheapest_polylines``): the same k cheapest, about half the
    points.
    Returns paths (count + 1, legs·pieces + 1, 6) and costs (count + 1,) float64."""
    rng = np.random.default_rng(seed)
    j = np.arange(1, legs)[:, None]
    on_line = ((legs - j) * start + j * goal) / legs  # (legs − 1, 6); two legs: the midpoint, as before
    n_u = count // 2
    v = np.concatenate([on_line[None], rng.uniform(-limit, limit, (n_u, legs - 1, 6)),
                        np.clip(on_line + rng.normal(0.0, 1.0, (count - n_u, legs - 1, 6)), -limit, limit)])
    ends = np.concatenate([np.broadcast_to(start, (len(v), 1, 6)), v, np.broadcast_to(goal, (len(v), 1, 6))], axis=1)
    paths = _leg_polylines(ends, pieces)
    if not 0 < screen_pieces < pieces or screen_keep >= len(paths):
        if keep > 0:
            return paths, cheapest_polylines(metric, torch.from_numpy(paths), keep, stages).numpy()
        return paths, polyline_costs(metric, torch.from_numpy(paths)).numpy()
    coarse = polyline_costs(metric, torch.from_numpy(_leg_polylines(ends, screen_pieces))).numpy()
    keep = np.argsort(coarse, kind="stable")[:screen_keep]
    costs = np.full(len(paths), np.inf)
    costs[keep] = polyline_costs(metric, torch.from_numpy(paths[keep])).numpy()
    return paths, costs


def _leg_polylines(ends: np.ndarray, pieces: int) -> np.ndarray:
    """Polylines (P, legs·pieces + 1, 6) through the vertices ``ends`` (P, legs + 1, 6), each leg cut
    into ``pieces`` equal parts."""
    return np.concatenate([straight_paths(ends[:, 0], ends[:, 1], pieces + 1)]
                          + [straight_paths(ends[:, j], ends[:, j + 1], pieces + 1)[:, 1:]
                             for j in range(1, ends.shape[1] - 1)], axis=1)


def via_search(metric, start: np.ndarray, goal: np.ndarray, cfg: PlanConfig) -> list[tuple[float, np.ndarray, str]]:
    """The ``via_refine`` cheapest candidates of every leg count 2 … ``via_legs`` (``via`` each; the
    straight segment once), as (cost, points, source)."""
    out = []
    for legs in range(2, cfg.via_legs + 1):
        seed = cfg.via_seed if legs == 2 else [cfg.via_seed, legs]
        first = 0 if legs == 2 else 1  # the straight segment is priced with the two-leg ones
        paths, costs = via_candidates(metric, start, goal, cfg.via, cfg.via_pieces, seed, legs=legs,
                                      screen_pieces=cfg.via_screen_pieces, screen_keep=cfg.via_screen_keep,
                                      keep=cfg.via_refine + first, stages=cfg.via_stages)
        for k in np.argsort(costs[first:], kind="stable")[:cfg.via_refine] + first:
            if np.isfinite(costs[k]):  # not a candidate the screening dropped (via_refine > via_screen_keep)
                out.append((float(costs[k]), paths[k], "straight" if k == 0 else "via"))
    return sorted(out, key=lambda c: c[0])[:cfg.via_refine]


def grid_search(tm, start: np.ndarray, goal: np.ndarray, cfg: PlanConfig):
    """A* on the query's grid; (points (K+1, 6) with the exact ends or None, expanded, priced,
    calls, reason)."""
    grid = query_grid(start, cfg.nodes)
    edges = LazyEdgeCosts(grid, neighbour_offsets(cfg.neighbours), metric_cost(tm))
    count = [0]

    def expand(v):
        count[0] += 1
        if count[0] > cfg.max_expansions:
            raise ExpansionLimit
        return edges.expand(v)

    s, g = int(grid.nearest(start)), int(grid.nearest(goal))
    kappa = cfg.heuristic_weight * (math.sqrt(MIN_EIGENVALUE) if cfg.heuristic == "floor"
                                    else local_slope(tm, start, goal, grid.spacing))
    try:
        hv = distance_heuristic(grid, g, kappa)
        res = astar(expand, s, g, heuristic_many=hv.many, prefetch=edges, batch=cfg.batch)
        nodes = res.nodes
    except ExpansionLimit:
        nodes = None
    if nodes is None:
        reason = "expansion limit" if count[0] > cfg.max_expansions else "unreachable"
        return None, count[0], edges.evaluated, edges.calls, reason
    return grid_points(grid, nodes, start, goal), count[0], edges.evaluated, edges.calls, ""


def grid_points(grid: Grid, nodes, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Node coordinates of a grid path (K+1, 6), the first replaced by the exact start (it is
    a node up to rounding) and the exact goal appended unless it is the last node."""
    pts = grid.coords(np.asarray(nodes))
    if not np.allclose(pts[-1], goal, rtol=0, atol=1e-12):
        pts = np.vstack([pts, goal])
    pts[0] = start
    return pts


def lattice_search(tm, start: np.ndarray, goal: np.ndarray, cfg: PlanConfig):
    """The exact shortest path on the whole query grid (``lattice``: G tabulated at every node,
    node-averaged edge costs, Dijkstra); (points or None, seconds {field, graph, search}, reason)."""
    grid = query_grid(start, cfg.nodes)
    s, g = int(grid.nearest(start)), int(grid.nearest(goal))
    res = lattice_shortest_path(grid, neighbour_offsets(cfg.neighbours), tm, s, g)
    if res.nodes is None:
        return None, res.seconds, "unreachable"
    return grid_points(grid, res.nodes, start, goal), res.seconds, ""


def powered_metric(metric, p: float):
    """x (..., 6) → G(x)^p: the same eigenvectors, eigenvalues λ^p.  With G = exp(2H̃) (η = I) this
    is exp(2pH̃): the learned field with its log-spectrum stretched by p, so the ratio of the cost
    per radian across an obstacle to that in free space is raised to the power p while the cheapest
    directions stay the same.  A planner option: training and the field are unchanged.  p = 1
    returns ``metric`` itself; an integer p the matrix product, any other p ``spd_power`` (one
    eigendecomposition); both are differentiable (refinement's ∂G/∂q)."""
    return metric if p == 1 else PoweredMetric(metric, p)


class PoweredMetric:
    """G(x)^p of a metric (``powered_metric``); ``quadratic_form(x, v)`` = vᵀ G^p v by the metric's own
    ``power_quadratic_form(x, v, p)`` where it has one and p is an integer, else through G^p."""

    def __init__(self, metric, p: float):
        self.metric, self.p = metric, p

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if float(self.p).is_integer():
            return torch.linalg.matrix_power(self.metric(x), int(self.p))
        return spd_power(self.metric(x), self.p)

    def quadratic_form(self, x: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
        own = getattr(self.metric, "power_quadratic_form", None)
        if own is not None and float(self.p).is_integer():
            return own(x, v, int(self.p))
        return torch.einsum("...i,...ij,...j->...", v, self(x).to(torch.float64), v)


def refinement_starts(metric, cands: list[tuple[float, np.ndarray, str]], cfg: PlanConfig):
    """What the full refinement starts from, as (cost, points, source, start points): every candidate
    itself, or with ``refine_screen`` = s > 0 and several candidates only the one whose refinement on
    the two coarse levels (s/2, s segments) is the cheapest, starting from that coarse path (module doc)."""
    if not cfg.refine_screen or len(cands) < 2:
        return [(c0, p0, src, p0) for c0, p0, src in cands]
    coarse = refinements(metric, [p0 for _, p0, _ in cands], cfg, segments=cfg.refine_screen, levels=2)
    k = min(range(len(cands)), key=lambda i: coarse[i].cost)
    c0, p0, src = cands[k]
    return [(c0, p0, src, coarse[k].points)]


def refinements(metric, paths: list[np.ndarray], cfg: PlanConfig, segments: int, levels: int = 4):
    """Each path refined (``refine_geodesic``), or all at once with ``refine_batched`` (``refine_geodesics``, which
    alone has the preconditioner: ``refine_precondition`` refines there whatever the number of paths)."""
    if (cfg.refine_batched and len(paths) > 1) or cfg.refine_precondition:
        return refine_geodesics(metric, paths, -LIMIT, LIMIT, segments=segments, iterations=cfg.iterations,
                                levels=levels, precondition=cfg.refine_precondition)
    with torch.enable_grad():
        return [refine_geodesic(metric, p, -LIMIT, LIMIT, segments=segments, iterations=cfg.iterations, levels=levels)
                for p in paths]


def finely_priced(metric, paths: list[np.ndarray], points: int) -> np.ndarray:
    """Metric lengths (P,) of polylines (K_p+1, 6), each cut finely and priced by the midpoint rule in one call.

    Every vertex is kept and each segment is cut into pieces in proportion to its joint length, at least one
    (``fine_polyline``: about ``points`` points a path), so a polyline's price under a constant metric is exact
    and, on any smooth G, converges to its metric length ∫ sqrt(γ'ᵀ G γ') as O(1/points²).  A path's price at its
    own segments is what its refinement lowered, and it can sit far below its metric length where the segments
    are longer than the learned features they cross; priced alike and finely, paths compare by what they cost."""
    fine = [fine_polyline(np.asarray(p, dtype=np.float64), points) for p in paths]
    n = max(len(f) for f in fine)  # paths padded with their end point: zero-length segments cost nothing
    stacked = np.stack([np.concatenate([f, np.repeat(f[-1:], n - len(f), axis=0)]) for f in fine])
    return polyline_costs(metric, torch.from_numpy(stacked)).numpy()


def fine_polyline(path: np.ndarray, points: int) -> np.ndarray:
    """The polyline (K+1, d) with each segment i cut into max(1, ⌈(points − 1)·ℓ_i/ℓ⌉) equal pieces
    (ℓ_i its length, ℓ the path's): its vertices kept, (M, d) with M ≤ points + K."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=-1)
    total = seg.sum()
    if total <= 0:
        pieces = np.ones(len(seg), dtype=np.int64)
    else:  # the 1e-9: a segment of exactly k pieces' length is not cut into k + 1 by rounding
        pieces = np.maximum(1, np.ceil((points - 1) * seg / total - 1e-9).astype(np.int64))
    i = np.repeat(np.arange(len(seg)), pieces)
    t = (np.arange(len(i)) - np.repeat(np.cumsum(pieces) - pieces, pieces)) / np.repeat(pieces, pieces)
    return np.concatenate([path[i] + t[:, None] * (path[i + 1] - path[i]), path[-1:]])


def plan_joint_path(metric, start: np.ndarray, goal: np.ndarray, cfg: PlanConfig = PlanConfig()) -> Plan6D:
    """Initial paths under ``metric`` (x (..., 6) → G (..., 6, 6)), then refinement; the path of
    least metric length wins.  search 'astar': the grid A* path; 'via': the ``via_refine``
    cheapest via-point candidates (``via_candidates``); 'lattice': the exact shortest path of the
    whole grid (``lattice``); 'a+b': all of them."""
    t_all = time.perf_counter()
    start, goal = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    tm = TimedMetric(powered_metric(metric, cfg.metric_power))
    cands: list[tuple[float, np.ndarray, str]] = []
    expanded = priced = calls = 0
    reason = ""
    t0 = time.perf_counter()
    lattice_secs: dict = {}
    if "lattice" in cfg.searches:
        pts, lattice_secs, reason = lattice_search(tm, start, goal, cfg)
        if pts is not None:
            cands.append((polyline_cost(tm, pts), pts, "lattice"))
    if "astar" in cfg.searches:
        pts, expanded, priced, calls, why = grid_search(tm, start, goal, cfg)
        reason = reason or why
        if pts is not None:
            cands.append((polyline_cost(tm, pts), pts, "astar"))
    if "via" in cfg.searches:
        cands.extend(via_search(tm, start, goal, cfg))
    t_search = time.perf_counter() - t0
    field_search = tm.seconds
    if not cands:
        return Plan6D(None, math.inf, None, math.inf, False, expanded,
                      {"field": field_search, "search": t_search - field_search, "refine": 0.0,
                       "total": time.perf_counter() - t_all}, reason, priced, calls)
    # options: (final cost, final points, initial cost, initial points, refined, source)
    options = [(c0, p0, c0, p0, False, src) for c0, p0, src in cands]
    t_ref = field_refine = 0.0
    if cfg.refine:
        t1 = time.perf_counter()
        f0 = tm.seconds
        starts = refinement_starts(tm, cands, cfg)
        refined_paths = refinements(tm, [s[3] for s in starts], cfg, cfg.segments, cfg.refine_levels)
        for (c0, p0, src, _), ref in zip(starts, refined_paths):
            if ref.cost < min(ref.initial_cost, c0):
                options.append((ref.cost, ref.points, c0, p0, True, src))
        t_ref = time.perf_counter() - t1
        field_refine = tm.seconds - f0
    t_select = 0.0
    if cfg.select_points:
        t2 = time.perf_counter()
        fine = finely_priced(tm, [o[1] for o in options], cfg.select_points)
        options = [(float(c), *o[1:]) for c, o in zip(fine, options)]
        t_select = time.perf_counter() - t2
    cost, final, init_cost, init_pts, refined, source = min(options, key=lambda o: o[0])
    best: dict[str, tuple[float, np.ndarray]] = {}
    for c, pts, *_, src in options:  # the best final path of each search, for comparing searches
        key = "via" if src == "straight" else src
        if key not in best or c < best[key][0]:
            best[key] = (c, pts)
    secs = {"field": field_search, "search": t_search - field_search, "graph": lattice_secs.get("graph", 0.0),
            "refine": t_ref, "refine_field": field_refine, "select": t_select, "total": time.perf_counter() - t_all}
    return Plan6D(final, cost, init_pts, init_cost, refined, expanded, secs, "", priced, calls, source, best)
