"""6D joint-grid A* against Dijkstra on the same graph, the neighbour sets under a metric with
cross terms, and the geodesic refinement on constant metrics (geodesics: straight lines)."""

import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
import torch

from robotics.manipulator6d.plan import PlanConfig, neighbour_offsets, plan_joint_path, query_grid


def constant_metric(G0):
    G0 = torch.as_tensor(G0, dtype=torch.float64)
    return lambda x: G0.expand(*x.shape[:-1], 6, 6)


def bumpy_metric(x):
    """G(x) = (1 + 4 exp(−|x − c|²)) (I + 0.3 offdiag): a smooth, position-dependent SPD metric."""
    c = torch.tensor([0.5, -0.5, 0.0, 0.5, 0.0, -0.5], dtype=torch.float64)
    s = 1 + 4 * torch.exp(-((x - c) ** 2).sum(-1))
    B = torch.eye(6, dtype=torch.float64) + 0.3 * (torch.ones(6, 6, dtype=torch.float64) - torch.eye(6))
    return s[..., None, None] * B


def test_neighbour_sets():
    assert len(neighbour_offsets("axis")) == 12
    assert len(neighbour_offsets("pairs")) == 12 + 4 * 15
    assert len(neighbour_offsets("full")) == 3**6 - 1
    with pytest.raises(ValueError):
        neighbour_offsets("knight")


def test_query_grid_has_the_start_as_a_node():
    s = np.array([0.3, -3.0, 3.1, 0.0, -1.234, 2.0])
    g = query_grid(s, 9)
    assert np.allclose(g.coords(g.nearest(s)), s, atol=1e-12)
    assert np.all(np.asarray(g.lo) >= -math.pi - 1e-12) and np.all(np.asarray(g.hi) <= math.pi + 1e-12)


@pytest.mark.parametrize("kind", ["axis", "pairs"])
def test_astar_equals_dijkstra_on_the_same_graph(kind):
    """Admissible heuristic (floor, w = 1): A* returns the graph's shortest path cost."""
    start, goal = np.array([-math.pi] * 6), np.array([math.pi, 0, math.pi, 0, -math.pi, 0.0])
    cfg = PlanConfig(nodes=3, neighbours=kind, heuristic="floor", heuristic_weight=1.0, refine=False,
                     max_expansions=10_000, search="astar")
    plan = plan_joint_path(bumpy_metric, start, goal, cfg)
    grid = query_grid(start, 3)
    offs = neighbour_offsets(kind)
    idx = np.stack(np.unravel_index(np.arange(grid.size), grid.shape), -1)
    rows, cols, w = [], [], []
    for o in offs:
        tgt = idx + o
        ok = np.all((tgt >= 0) & (tgt < 3), -1)
        a = grid.coords(np.arange(grid.size)[ok])
        b = grid.coords(np.ravel_multi_index(tuple(tgt[ok].T), grid.shape))
        d = torch.from_numpy(b - a)
        G = bumpy_metric(torch.from_numpy(0.5 * (a + b)))
        w.append(torch.einsum("ei,eij,ej->e", d, G, d).sqrt().numpy())
        rows.append(np.arange(grid.size)[ok])
        cols.append(np.ravel_multi_index(tuple(tgt[ok].T), grid.shape))
    A = sp.csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(grid.size,) * 2)
    ref = dijkstra(A, indices=int(grid.nearest(start)))[int(grid.nearest(goal))]
    assert plan.astar_cost == pytest.approx(ref, rel=1e-12)


def test_pairs_see_the_cross_terms_and_refinement_finds_the_straight_geodesic():
    """G0 with strong cross terms: the straight line is the geodesic, of length sqrt(δᵀG0δ).
    Axis moves price only diag(G0); pair moves use G0_ij and find a cheaper graph path; the
    refinement reaches the straight-line length from either."""
    B = np.eye(6)
    B[0, 1] = B[1, 0] = -0.9
    B[2, 3] = B[3, 2] = 0.9
    G0 = B @ B + 0.05 * np.eye(6)
    start = np.array([-2.0, -2.0, -2.0, 2.0, 0.0, 0.0])
    goal = np.array([2.0, 2.0, 2.0, -2.0, 0.0, 0.0])
    geodesic = float(np.sqrt((goal - start) @ G0 @ (goal - start)))
    m = constant_metric(G0)
    res = {}
    for kind in ("axis", "pairs"):
        res[kind] = plan_joint_path(m, start, goal, PlanConfig(nodes=5, neighbours=kind, heuristic="local",
                                                               heuristic_weight=1.5, segments=32, iterations=200,
                                                               search="astar"))
    assert res["pairs"].astar_cost < 0.8 * res["axis"].astar_cost
    for kind, p in res.items():
        assert p.astar_cost >= geodesic - 1e-9  # no polyline beats the geodesic
        assert p.refined and p.cost == pytest.approx(geodesic, rel=1e-3)
        line = start + np.linspace(0, 1, len(p.points))[:, None] * (goal - start)
        assert np.abs(p.points - line).max() < 2e-2


@pytest.mark.parametrize("kind", ["axis", "pairs"])
def test_batched_astar_equals_unbatched(kind):
    """Speculative prefetch (k nodes priced per metric call) leaves the search unchanged: the
    same node path, cost and expansion count as k = 1, with fewer metric calls."""
    start, goal = np.array([-math.pi] * 6), np.array([math.pi, 0, math.pi, 0, -math.pi, 0.0])
    plans = {}
    for k in (1, 7, 64):
        cfg = PlanConfig(nodes=4, neighbours=kind, heuristic="local", heuristic_weight=1.5, refine=False,
                         max_expansions=20_000, batch=k, search="astar")
        plans[k] = plan_joint_path(bumpy_metric, start, goal, cfg)
    ref = plans[1]
    assert ref.points is not None and ref.field_calls == ref.priced
    for k in (7, 64):
        p = plans[k]
        np.testing.assert_array_equal(p.astar_points, ref.astar_points)
        assert p.astar_cost == pytest.approx(ref.astar_cost, rel=1e-12)
        assert p.expanded == ref.expanded and p.priced >= ref.priced
        assert p.field_calls < ref.field_calls


def test_via_candidates_price_the_polyline_and_include_the_straight_segment():
    """Candidate 0 is the straight segment (cost sqrt(δᵀG0δ) under a constant metric); every
    candidate's cost equals the midpoint rule on its polyline; under a constant metric the
    straight segment is the cheapest, so search 'via' returns it (refinement cannot improve)."""
    from robotics.manipulator6d.plan import via_candidates
    from robotics.common.planning import polyline_cost

    B = np.eye(6)
    B[0, 1] = B[1, 0] = -0.9
    G0 = B @ B + 0.05 * np.eye(6)
    m = constant_metric(G0)
    start, goal = np.array([-2.0, -1.0, 0.5, 2.0, 0.0, 0.3]), np.array([2.0, 1.5, -0.5, -2.0, 1.0, 0.0])
    paths, costs = via_candidates(m, start, goal, 20, 4, seed=3)
    assert paths.shape == (21, 9, 6) and costs.shape == (21,)
    np.testing.assert_allclose(paths[:, 0], np.broadcast_to(start, (21, 6)), atol=0)
    np.testing.assert_allclose(paths[:, -1], np.broadcast_to(goal, (21, 6)), atol=0)
    d = goal - start
    assert costs[0] == pytest.approx(math.sqrt(d @ G0 @ d), rel=1e-12)
    for k in (0, 5, 17):
        assert costs[k] == pytest.approx(polyline_cost(m, paths[k]), rel=1e-12)
    assert int(np.argmin(costs)) == 0
    plan = plan_joint_path(m, start, goal, PlanConfig(search="via", via=20, via_pieces=4, segments=16,
                                                      iterations=20))
    assert plan.source == "straight" and plan.cost == pytest.approx(costs[0], rel=1e-6)


def test_three_leg_candidates_bend_only_at_their_two_via_points():
    """via_legs = 3: each candidate is start → v₁ → v₂ → goal, straight between (second differences
    vanish except at points pieces and 2·pieces), candidate 0 the straight segment; its cost is the
    midpoint rule on its polyline; under a constant metric the search over two and three legs
    still returns the straight segment, priced once (with the two-leg candidates)."""
    from robotics.manipulator6d.plan import via_candidates, via_search
    from robotics.common.planning import polyline_cost

    m = constant_metric(np.eye(6))
    start, goal = np.array([-2.0, -1.0, 0.5, 2.0, 0.0, 0.3]), np.array([2.0, 1.5, -0.5, -2.0, 1.0, 0.0])
    paths, costs = via_candidates(m, start, goal, 16, 4, seed=3, legs=3)
    assert paths.shape == (17, 13, 6)
    np.testing.assert_allclose(paths[0], start + np.linspace(0, 1, 13)[:, None] * (goal - start), atol=1e-14)
    bends = np.abs(np.diff(paths, 2, axis=1)).max(-1)  # (17, 11): at interior point i + 1
    assert (np.delete(bends, [3, 7], axis=1) < 1e-12).all() and (bends[1:, [3, 7]] > 1e-6).all()
    for k in (0, 4, 15):
        assert costs[k] == pytest.approx(polyline_cost(m, paths[k]), rel=1e-12)
    two, c2 = via_candidates(m, start, goal, 16, 4, seed=3)
    assert two.shape == (17, 9, 6) and costs[0] == pytest.approx(c2[0], rel=1e-12)

    best = via_search(m, start, goal, PlanConfig(search="via", via=16, via_pieces=4, via_legs=3))
    assert len(best) == 1 and best[0][2] == "straight" and best[0][0] == pytest.approx(c2[0], rel=1e-12)


def test_screened_via_pricing_prices_the_coarse_cheapest_exactly_and_sees_fewer_points():
    """via_screen_pieces = s: every candidate priced with s pieces a leg, the screen_keep cheapest
    there priced as without screening (the same costs to 1e-12), the rest +inf; the field sees
    (count + 1)·2·s + keep·2·pieces points; keep ≥ count + 1 is no screening at all."""
    from robotics.manipulator6d.plan import via_candidates, via_search

    seen = []

    def bump(x):  # a smooth non-constant metric: (1 + 20 exp(−|x − c|²)) I
        seen.append(int(np.prod(x.shape[:-1])))
        c = torch.tensor([0.5, 0.0, 0.0, 0.0, 0.0, 0.0], dtype=x.dtype)
        w = 1 + 20 * torch.exp(-(x - c).square().sum(-1))
        return w[..., None, None] * torch.eye(6, dtype=x.dtype)

    start, goal = np.array([-2.0, -1.0, 0.5, 2.0, 0.0, 0.3]), np.array([2.0, 1.5, -0.5, -2.0, 1.0, 0.0])
    full_paths, full = via_candidates(bump, start, goal, 40, 8, seed=3)
    seen.clear()
    paths, costs = via_candidates(bump, start, goal, 40, 8, seed=3, screen_pieces=2, screen_keep=6)
    assert sum(seen) == 41 * 2 * 2 + 6 * 2 * 8
    np.testing.assert_array_equal(paths, full_paths)
    kept = np.isfinite(costs)
    assert kept.sum() == 6
    np.testing.assert_allclose(costs[kept], full[kept], rtol=1e-12)
    _, coarse = via_candidates(bump, start, goal, 40, 2, seed=3)
    assert set(np.flatnonzero(kept)) == set(np.argsort(coarse, kind="stable")[:6])
    _, same = via_candidates(bump, start, goal, 40, 8, seed=3, screen_pieces=2, screen_keep=41)
    np.testing.assert_array_equal(same, full)
    # on this smooth field the screened search picks the candidate full pricing picks
    cfg = dict(search="via", via=40, via_pieces=8, via_seed=3)
    best = via_search(bump, start, goal, PlanConfig(**cfg))[0]
    screened = via_search(bump, start, goal, PlanConfig(**cfg, via_screen_pieces=2, via_screen_keep=6))[0]
    assert screened[0] == best[0] and np.array_equal(screened[1], best[1])
    kept = via_search(bump, start, goal, PlanConfig(**cfg, via_screen_pieces=2, via_screen_keep=3, via_refine=5))
    assert len(kept) == 3 and all(np.isfinite(c) for c, *_ in kept)  # never a candidate the screening dropped
    with pytest.raises(ValueError, match="via_screen"):
        PlanConfig(via_screen_pieces=-1)


def test_powered_metric_raises_the_eigenvalues_and_keeps_the_eigenvectors():
    """G^p of a random SPD field: V diag(λ^p) Vᵀ of G's eigendecomposition (float64, 1e-9
    relative); p = 1 is the metric itself; a plan under p = 2 prices its path under G²."""
    from robotics.manipulator6d.plan import powered_metric

    A = torch.randn(6, 6, dtype=torch.float64, generator=torch.Generator().manual_seed(0))
    G0 = A @ A.T + 0.5 * torch.eye(6, dtype=torch.float64)
    metric = lambda x: (1 + x.square().sum(-1))[..., None, None] * G0  # noqa: E731
    x = torch.rand(5, 6, dtype=torch.float64)
    lam, V = torch.linalg.eigh(metric(x))
    for p in (2, 3, 1.5):
        want = V @ torch.diag_embed(lam**p) @ V.transpose(-1, -2)
        assert torch.allclose(powered_metric(metric, p)(x), want, rtol=1e-9, atol=0)
    assert powered_metric(metric, 1) is metric
    start, goal = np.full(6, -0.5), np.full(6, 0.5)
    plan = plan_joint_path(metric, start, goal, PlanConfig(refine=False, via=4, metric_power=2))
    seg = torch.from_numpy(plan.points)
    d, m = seg[1:] - seg[:-1], 0.5 * (seg[1:] + seg[:-1])
    cost = torch.einsum("ki,kij,kj->k", d, torch.linalg.matrix_power(metric(m), 2), d).sqrt().sum()
    assert math.isclose(plan.cost, float(cost), rel_tol=1e-9)
    for bad in (0, 0.5, float("nan"), True):
        with pytest.raises(ValueError, match="metric_power"):
            PlanConfig(metric_power=bad)


def test_several_refined_starts_never_end_dearer_and_screening_refines_one_in_full():
    """via_refine = k refines the k cheapest candidates, so its final path costs at most the k = 1
    plan's (that candidate and its refinement are among the options, computed identically);
    refine_screen = s refines every start on the coarse levels (s/2, s segments) and only the
    coarse-cheapest in full, so the field sees fewer points than with k full refinements."""
    from robotics.manipulator6d.plan import refinement_starts, via_search
    from robotics.common.planning import refine_geodesic

    seen = []

    def bumps(x):  # two smooth bumps between start and goal, so that the candidates differ
        seen.append(int(np.prod(x.shape[:-1])))
        c1 = torch.tensor([0.3, 0.2, 0.0, 0.0, 0.0, 0.0], dtype=x.dtype)
        c2 = torch.tensor([-0.3, -0.2, 0.4, 0.0, 0.0, 0.0], dtype=x.dtype)
        w = 1 + 30 * torch.exp(-2 * (x - c1).square().sum(-1)) + 30 * torch.exp(-2 * (x - c2).square().sum(-1))
        return w[..., None, None] * torch.eye(6, dtype=x.dtype)

    start, goal = np.array([-2.0, -1.0, 0.5, 1.0, 0.0, 0.3]), np.array([2.0, 1.5, -0.5, -1.0, 0.5, 0.0])
    base = dict(search="via", via=32, via_pieces=4, segments=32, iterations=10, via_seed=1)
    one = plan_joint_path(bumps, start, goal, PlanConfig(**base))
    seen.clear()
    four = plan_joint_path(bumps, start, goal, PlanConfig(**base, via_refine=4))
    full_points, four_calls = sum(seen), len(seen)
    assert four.cost <= one.cost + 1e-12
    seen.clear()
    screened = plan_joint_path(bumps, start, goal, PlanConfig(**base, via_refine=4, refine_screen=8))
    assert sum(seen) < full_points
    assert screened.cost <= min(c for c, *_ in via_search(bumps, start, goal, PlanConfig(**base, via_refine=4)))
    # the one full refinement starts from the candidate whose coarse refinement is the cheapest
    cfg = PlanConfig(**base, via_refine=4, refine_screen=8)
    cands = via_search(bumps, start, goal, cfg)
    with torch.enable_grad():
        coarse = [refine_geodesic(bumps, p, -math.pi, math.pi, segments=8, iterations=10, levels=2).cost
                  for _, p, _ in cands]
    (chosen,) = refinement_starts(bumps, cands, cfg)
    assert chosen[1] is cands[int(np.argmin(coarse))][1]
    assert len(refinement_starts(bumps, cands, PlanConfig(**base, via_refine=4))) == 4
    # refine_batched: the same four starts in one batched L-BFGS (its own line search, so near but not
    # at the same paths), in about a quarter of the field calls
    seen.clear()
    batched = plan_joint_path(bumps, start, goal, PlanConfig(**base, via_refine=4, refine_batched=True))
    assert batched.refined and batched.cost == pytest.approx(four.cost, rel=1e-2)
    assert len(seen) < 0.5 * four_calls
    for bad in (-1, 1, 32):
        with pytest.raises(ValueError, match="refine_screen"):
            PlanConfig(**base, refine_screen=bad)


def test_refine_levels_sets_the_coarse_to_fine_segment_counts():
    """refine_levels = L refines on segments/2^(L−1), …, segments: with L = 1 every refinement call
    prices the final 32 segments only (32 midpoints a call), with the default 4 also 4, 8 and 16; the
    final path has segments + 1 points either way."""
    seen = []

    def bump(x):
        seen.append(int(np.prod(x.shape[:-1])))
        w = 1 + 20 * torch.exp(-2 * x.square().sum(-1))
        return w[..., None, None] * torch.eye(6, dtype=x.dtype)

    start, goal = np.array([-1.5, -1.0, 0.5, 1.0, 0.0, 0.3]), np.array([1.5, 1.2, -0.5, -1.0, 0.5, 0.0])
    base = dict(search="via", via=16, via_pieces=4, segments=32, iterations=5, via_seed=1, via_stages=1)
    plans, sizes = {}, {}
    for levels in (1, 4):
        plans[levels] = plan_joint_path(bump, start, goal, PlanConfig(**base, refine_levels=levels))
        sizes[levels] = set(seen)  # the batch sizes the field saw: candidates' pricing and each level's calls
        seen.clear()
    assert plans[1].refined and len(plans[1].points) == 33
    assert 32 in sizes[1] and not {4, 8, 16} & sizes[1]
    assert {4, 8, 16, 32} <= sizes[4]
    with pytest.raises(ValueError, match="refine_levels"):
        PlanConfig(**base, refine_levels=0)


def test_a_metric_with_its_own_quadratic_form_plans_as_through_g():
    """A metric offering quadratic_form / power_quadratic_form (as the tabulated pull-back does) is
    priced by them, in the candidates and the refinement alike, under G and G²; the plans equal those
    through the formed G (the same arithmetic up to rounding: costs to 1e-9 relative)."""
    calls = {"G": 0, "quadratic": 0}

    class Priced:
        def __call__(self, x):
            calls["G"] += 1
            return bumpy_metric(x)

        def power_quadratic_form(self, x, v, power):
            calls["quadratic"] += 1
            s = 1 + 4 * torch.exp(-((x - torch.tensor([0.5, -0.5, 0.0, 0.5, 0.0, -0.5], dtype=x.dtype)) ** 2).sum(-1))
            B = torch.eye(6, dtype=x.dtype) + 0.3 * (torch.ones(6, 6, dtype=x.dtype) - torch.eye(6, dtype=x.dtype))
            w = v
            for _ in range(power):
                w = s[..., None] * (w @ B)
            return (v * w).sum(-1)

        def quadratic_form(self, x, v):
            return self.power_quadratic_form(x, v, 1)

    start, goal = np.array([-1.0, 0.8, -0.5, 1.0, 0.2, -0.3]), np.array([1.2, -1.0, 0.6, -0.8, 0.0, 0.5])
    base = dict(search="via", via=16, via_pieces=4, segments=16, iterations=5, via_refine=2, refine_batched=True)
    for power in (1, 2):
        cfg = PlanConfig(**base, metric_power=power)
        calls.update(G=0, quadratic=0)
        fast = plan_joint_path(Priced(), start, goal, cfg)
        assert calls["quadratic"] > 0 and calls["G"] == 0
        ref = plan_joint_path(bumpy_metric, start, goal, cfg)
        assert fast.refined and ref.refined
        assert math.isclose(fast.cost, ref.cost, rel_tol=1e-9)
        np.testing.assert_allclose(fast.points, ref.points, rtol=0, atol=1e-6)


@pytest.mark.parametrize("stages", [2, 3, 4, 7])
def test_bounded_pricing_keeps_the_cheapest_exact_and_drops_only_dearer_ones(stages):
    """cheapest_polylines against polyline_costs on 60 random polylines of 12 segments under a bumpy metric:
    the keep cheapest (by the exact lengths) are finite and equal to 1e-12 relative, every finite one is exact,
    every +inf one is at least the keep-th least length, and never more configurations are priced than all
    (fewer for the cheapest alone)."""
    from robotics.common.planning import cheapest_polylines, polyline_costs

    g = torch.Generator().manual_seed(stages)
    ends = (torch.rand(60, 3, 6, generator=g, dtype=torch.float64) * 2 - 1) * 2.5
    t = torch.linspace(0, 1, 7, dtype=torch.float64)[None, :, None]
    paths = torch.cat([ends[:, :1] + (ends[:, 1:2] - ends[:, :1]) * t,
                       (ends[:, 1:2] + (ends[:, 2:] - ends[:, 1:2]) * t)[:, 1:]], dim=1)  # (60, 13, 6)
    seen = []

    def counted(x):
        seen.append(int(np.prod(x.shape[:-1])))
        return bumpy_metric(x)

    exact = polyline_costs(bumpy_metric, paths)
    for keep in (1, 4, 10):
        seen.clear()
        costs = cheapest_polylines(counted, paths, keep, stages)
        order = torch.argsort(exact)
        torch.testing.assert_close(costs[order[:keep]], exact[order[:keep]], rtol=1e-12, atol=0)
        finite = torch.isfinite(costs)
        torch.testing.assert_close(costs[finite], exact[finite], rtol=1e-12, atol=0)
        assert bool((exact[~finite] >= exact[order[keep - 1]]).all())
        assert sum(seen) <= 60 * 12 and (keep > 1 or sum(seen) < 60 * 12)  # the cheapest alone: fewer priced
    assert torch.equal(cheapest_polylines(bumpy_metric, paths, 60, stages), exact)  # keep all: priced at once
    with pytest.raises(ValueError, match="keep"):
        cheapest_polylines(bumpy_metric, paths, 0)


def test_the_via_search_chooses_the_same_candidates_with_bounded_pricing():
    from robotics.manipulator6d.plan import via_search

    start, goal = np.array([-2.0, -1.0, 0.5, 2.0, 0.0, 0.3]), np.array([2.0, 1.5, -0.5, -2.0, 1.0, 0.0])
    cfg = dict(search="via", via=64, via_pieces=6, via_seed=5, via_refine=4, via_legs=3)
    every = via_search(bumpy_metric, start, goal, PlanConfig(**cfg, via_stages=1))
    for stages in (2, 4):
        bounded = via_search(bumpy_metric, start, goal, PlanConfig(**cfg, via_stages=stages))
        assert [s for *_, s in bounded] == [s for *_, s in every]
        for (c, p, _), (c1, p1, _) in zip(bounded, every):
            assert c == pytest.approx(c1, rel=1e-12) and np.array_equal(p, p1)
    with pytest.raises(ValueError, match="via_stages"):
        PlanConfig(via_stages=0)


def test_a_preconditioned_refinement_of_one_path_straightens_a_constant_metric_path_in_one_step():
    """refine_precondition routes even a single path (no refine_batched) through the preconditioned batched
    refinement: under G = 2·I one iteration on one level makes a bent path the straight segment (1e-10)."""
    from robotics.manipulator6d.plan import refinements

    metric = constant_metric(2.0 * torch.eye(6, dtype=torch.float64))
    a, b = np.full(6, -1.0), np.full(6, 1.0)
    bent = np.array([a, [0.5, -0.5, 0.2, 0.9, -0.3, 0.0], b])
    cfg = dict(refine_levels=1, iterations=1, segments=16)
    (pre,) = refinements(metric, [bent], PlanConfig(**cfg, refine_precondition=True), 16, 1)
    (plain,) = refinements(metric, [bent], PlanConfig(**cfg), 16, 1)
    np.testing.assert_allclose(pre.points, np.linspace(a, b, 17), rtol=0, atol=1e-10)
    assert np.abs(plain.points - np.linspace(a, b, 17)).max() > 1e-2


def test_fine_pricing_sees_a_thin_wall_that_a_long_segment_steps_over():
    """``finely_priced`` cuts a polyline into about N pieces (its vertices kept) and prices it by the midpoint
    rule, so its price converges to the metric length ∫ sqrt(γ'ᵀ G γ') dt.  G(x) = (1 + A exp(−(x₀ − ½)²/2σ²)) I
    on the segment x₀ ∈ [0, 1]: its length is ∫₀¹ sqrt(1 + A exp(−(s − ½)²/2σ²)) ds (scipy's quad).  Priced at its own two
    segments (midpoints 0.25, 0.75, far from the wall at ½) it costs ~1; finely, the wall's price; on a
    constant metric c·I a bent polyline's fine price is sqrt(c)·its length (its corners kept)."""
    from scipy.integrate import quad
    from robotics.common.planning import polyline_cost
    from robotics.manipulator6d.plan import fine_polyline, finely_priced

    A, sigma = 400.0, 0.02

    def wall(x):
        w = 1 + A * torch.exp(-(x[..., 0] - 0.5).square() / (2 * sigma ** 2))
        return w[..., None, None] * torch.eye(6, dtype=x.dtype)

    path = np.zeros((3, 6))
    path[:, 0] = [0.0, 0.5, 1.0]
    exact = quad(lambda s: math.sqrt(1 + A * math.exp(-(s - 0.5) ** 2 / (2 * sigma ** 2))), 0, 1,
                 points=[0.5], epsabs=1e-12)[0]
    coarse = polyline_cost(wall, path)
    assert coarse == pytest.approx(1.0, abs=1e-6)  # both midpoints ~12σ from the wall
    assert exact > 1.5
    fine = finely_priced(wall, [path], 4097)
    assert fine.shape == (1,) and fine[0] == pytest.approx(exact, rel=1e-5)  # float64, midpoint rule O(h²)
    c = 2.5
    bent = np.random.default_rng(0).uniform(-1, 1, (5, 6))
    length = float(np.linalg.norm(np.diff(bent, axis=0), axis=-1).sum())
    np.testing.assert_allclose(finely_priced(constant_metric(c * np.eye(6)), [bent, path], 257),
                               [math.sqrt(c) * length, math.sqrt(c)], rtol=1e-12)
    cut = fine_polyline(bent, 257)  # every vertex kept, in order, the pieces of a segment equal
    assert 257 <= len(cut) <= 257 + 4
    kept = [int(np.flatnonzero((cut == v).all(-1))[0]) for v in bent]
    assert kept == sorted(kept) and kept[0] == 0 and kept[-1] == len(cut) - 1


def test_select_points_reports_the_fine_price_of_the_path_it_returns():
    """With ``select_points`` = N the plan's cost is its returned path's price at N points, and no option
    the planner had is finely cheaper: the straight segment (always a candidate) costs at least as much.
    On a constant metric the fine prices are the coarse ones, so the same path is chosen as without."""
    from robotics.manipulator6d.plan import finely_priced

    def wall(x):  # a thin wall across the straight segment's middle, which its own pieces step over
        w = 1 + 400 * torch.exp(-(x[..., 0]).square() / (2 * 0.02 ** 2))
        return w[..., None, None] * torch.eye(6, dtype=x.dtype)

    start, goal = np.array([-1.0, 0.2, 0.0, 0.0, 0.0, 0.0]), np.array([1.0, -0.2, 0.0, 0.0, 0.0, 0.0])
    base = dict(search="via", via=16, via_pieces=2, segments=8, iterations=3, via_refine=2)
    plan = plan_joint_path(wall, start, goal, PlanConfig(**base, select_points=1025))
    assert plan.cost == pytest.approx(float(finely_priced(wall, [plan.points], 1025)[0]), rel=1e-12)
    assert plan.cost <= float(finely_priced(wall, [np.stack([start, goal])], 1025)[0]) + 1e-12
    flat = constant_metric(np.diag([1.0, 2.0, 0.5, 1.5, 1.0, 3.0]))
    a = plan_joint_path(flat, start, goal, PlanConfig(**base))
    b = plan_joint_path(flat, start, goal, PlanConfig(**base, select_points=1025))
    np.testing.assert_array_equal(a.points, b.points)
    assert b.cost == pytest.approx(a.cost, rel=1e-12)
    for bad in (-1, 1):
        with pytest.raises(ValueError, match="select_points"):
            PlanConfig(select_points=bad)
