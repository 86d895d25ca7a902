"""A* against brute-force shortest paths, the planner on metrics with known geodesics.

Tolerances (float64): path costs of the same graph agree to 1e-9 relative; the continuous
geodesic distance is matched to 1e-3 relative at 128 segments (midpoint rule, O(K⁻²)).
"""

import math

import numpy as np
import pytest
import scipy.sparse as sp
import torch
from scipy.sparse.csgraph import dijkstra

from robotics.planar2d.paths import Roadmap, plan_metric
from robotics.common.planning import (Grid, astar, cost_per_length, distance_heuristic, edge_table, euclidean_cost,
                               grid_path, lazy_expander, metric_cost, neighbour_table, polyline_cost,
                               lattice_metric_costs, primitive_offsets, refine_geodesic, resample_polyline,
                               table_expander, table_path)

torch.set_num_threads(1)


def constant_metric(A):
    A = torch.as_tensor(A, dtype=torch.float64)
    return lambda x: A.expand(*x.shape[:-1], *A.shape)


def test_primitive_offsets():
    assert len(primitive_offsets(2, 1)) == 8
    assert len(primitive_offsets(2, 2)) == 16  # + knight moves
    assert len(primitive_offsets(3, 1)) == 26
    assert len(primitive_offsets(6, 1)) == 3**6 - 1
    o = primitive_offsets(2, 2)
    assert not any(tuple(v) in {(2, 0), (2, 2), (0, -2)} for v in o.tolist())  # no repeated shorter moves


@pytest.mark.parametrize("shape,radius,seed", [((7, 9), 1, 0), ((6, 6), 2, 1), ((4, 5, 3), 1, 2)])
def test_astar_equals_dijkstra_on_random_grids(shape, radius, seed):
    rng = np.random.default_rng(seed)
    grid = Grid(shape, (0.0,) * len(shape), tuple(float(s - 1) for s in shape))
    off = primitive_offsets(grid.d, radius)
    nbr = neighbour_table(grid, off)
    costs = np.where(nbr >= 0, rng.uniform(0.5, 3.0, nbr.shape) * np.linalg.norm(off, axis=1), np.inf)
    costs[rng.random(nbr.shape) < 0.15] = np.inf  # blocked moves (directed)
    i, k = np.nonzero(np.isfinite(costs))
    graph = sp.csr_matrix((costs[i, k], (i, nbr[i, k])), shape=(grid.size, grid.size))
    kappa = cost_per_length(grid, nbr, costs, off)
    for _ in range(10):
        s, g = (int(v) for v in rng.integers(grid.size, size=2))
        want = dijkstra(graph, indices=s)[g]
        for h in (None, distance_heuristic(grid, g, kappa)):
            res = astar(table_expander(nbr, costs), s, g, h)
            if not np.isfinite(want):
                assert res.nodes is None
                continue
            assert res.cost == pytest.approx(want, rel=1e-9)
            walked = sum(costs[a, list(nbr[a]).index(b)] for a, b in zip(res.nodes[:-1], res.nodes[1:]))
            assert walked == pytest.approx(res.cost, rel=1e-12)
            assert res.nodes[0] == s and res.nodes[-1] == g


def _bumpy_metric(x):
    """A smooth anisotropic SPD field on the plane: G = (1 + bump) I + shear, (..., 2, 2)."""
    b = 1.0 + 4.0 * torch.exp(-8.0 * ((x[..., 0] - 0.2) ** 2 + (x[..., 1] + 0.1) ** 2))
    s = 0.3 * torch.sin(3.0 * x[..., 0]) * torch.cos(2.0 * x[..., 1])
    return torch.stack([torch.stack([b + s * s, s], -1), torch.stack([s, b], -1)], -2)


def test_lattice_metric_costs_equal_the_edge_table():
    """G once per distinct midpoint on the doubled grid gives the same costs as the edge table's
    midpoint rule, to rounding (the midpoints are computed as lo + k·h/2 instead of (p + q)/2)."""
    rm = Roadmap.build(24, 2)
    ref = edge_table(rm.grid, rm.nbr, metric_cost(_bumpy_metric), offsets=rm.offsets)
    ours = lattice_metric_costs(rm.grid, rm.nbr, rm.offsets, _bumpy_metric)
    assert np.array_equal(np.isfinite(ref), np.isfinite(ours))
    fin = np.isfinite(ref)
    np.testing.assert_allclose(ours[fin], ref[fin], rtol=1e-13, atol=0)
    with pytest.raises(ValueError, match="negation"):
        lattice_metric_costs(rm.grid, rm.nbr, rm.offsets[:3], _bumpy_metric)


def test_table_path_costs_what_astar_costs():
    """Compiled Dijkstra on the table against our A* with the admissible heuristic: the same
    shortest cost on every query, a path that walks the table at that cost, the exact ends."""
    rm = Roadmap.build(20, 2)
    costs = lattice_metric_costs(rm.grid, rm.nbr, rm.offsets, _bumpy_metric)
    costs[np.random.default_rng(3).random(costs.shape) < 0.1] = np.inf
    kappa = cost_per_length(rm.grid, rm.nbr, costs, rm.offsets)
    rng = np.random.default_rng(4)
    for _ in range(12):
        a, b = rng.uniform(-1, 1, (2, 2))
        pts, res = table_path(rm.grid, rm.nbr, costs, a, b)
        ref_pts, ref = grid_path(rm.grid, table_expander(rm.nbr, costs), kappa, a, b)
        if ref.nodes is None:
            assert pts is None and res.nodes is None
            continue
        assert res.cost == pytest.approx(ref.cost, rel=1e-12)
        walked = sum(costs[u, list(rm.nbr[u]).index(v)] for u, v in zip(res.nodes[:-1], res.nodes[1:]))
        assert walked == pytest.approx(res.cost, rel=1e-12)
        np.testing.assert_array_equal(pts[0], a)
        np.testing.assert_array_equal(pts[-1], b)


def test_lazy_expander_matches_table():
    grid = Grid.cube(5, 3, -1.0, 1.0)
    off = primitive_offsets(3, 1)
    nbr = neighbour_table(grid, off)
    A = np.array([[2.0, 0.3, 0.0], [0.3, 1.0, -0.2], [0.0, -0.2, 0.5]])
    cost = metric_cost(constant_metric(A))
    table = edge_table(grid, nbr, cost, offsets=off)
    full = edge_table(grid, nbr, cost)  # without the symmetric shortcut
    np.testing.assert_allclose(table, full, rtol=1e-15)
    s, g = 0, grid.size - 1
    a = astar(table_expander(nbr, table), s, g)
    b = astar(lazy_expander(grid, off, cost), s, g)
    assert a.cost == pytest.approx(b.cost, rel=1e-12)


def test_astar_uniform_anisotropic_metric_is_the_straight_norm():
    """Constant G = A: every move costs ‖δ‖_A, a norm, so a lattice path from s to g costs at
    least ‖g − s‖_A (triangle inequality), with equality along a multiple of one move."""
    th = 0.4
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    A = R @ np.diag([6.0, 0.3]) @ R.T
    rm = Roadmap.build(33, 2, world=(-1.5, 1.5))
    h = 3.0 / 32
    metric = constant_metric(A)
    norm = lambda v: math.sqrt(v @ A @ v)
    for move, k in (((1, 2), 7), ((2, -1), 6), ((1, 1), 12), ((1, 0), 20)):
        s = np.array([-1.5 + 4 * h, -1.5 + 8 * h])
        g = s + k * h * np.asarray(move, dtype=float)
        plan = plan_metric(metric, rm, s, g)
        assert plan.search.cost == pytest.approx(norm(g - s), rel=1e-12)
        assert plan.cost == pytest.approx(norm(g - s), rel=1e-12)
    # general displacement: the lattice path costs more; the refinement recovers the
    # straight segment and its cost
    s, g = np.array([-1.2, -0.9]), np.array([1.1, 1.3])
    plan = plan_metric(metric, rm, s, g)
    assert plan.cost >= norm(g - s) * (1 - 1e-12)
    ref = refine_geodesic(metric, plan.points, rm.lo, rm.hi, segments=64, iterations=200)
    assert ref.cost == pytest.approx(norm(g - s), rel=1e-8)
    u = (g - s) / np.linalg.norm(g - s)
    off_line = (ref.points - s) - ((ref.points - s) @ u)[:, None] * u
    assert np.abs(off_line).max() < 1e-5
    # the planner with refinement keeps the better path; its default budget (10 L-BFGS iterations
    # a level) ends within 1e-4 of the straight segment's cost (the lattice path is 4% above it),
    # 200 iterations within 1e-8
    pr = plan_metric(metric, rm, s, g, refine=True)
    assert plan.cost > norm(g - s) * 1.04
    assert pr.refined and pr.cost == pytest.approx(norm(g - s), rel=1e-4)
    pr = plan_metric(metric, rm, s, g, refine=True, refine_iterations=200)
    assert pr.refined and pr.cost == pytest.approx(norm(g - s), rel=1e-8)


def test_refinement_finds_poincare_half_plane_geodesic():
    """G = I/y²: geodesics are half-circles centred on y = 0, d = arccosh(1 + |Δ|²/(2 y₁ y₂))."""
    metric = lambda x: torch.eye(2, dtype=torch.float64) / (x[..., 1, None, None] ** 2)
    a, b = np.array([-0.6, 0.5]), np.array([0.6, 0.5])
    exact = math.acosh(1 + np.sum((b - a) ** 2) / (2 * a[1] * b[1]))
    straight = np.linspace(a, b, 9)
    assert polyline_cost(metric, straight) > exact * 1.05  # the straight line is far from geodesic
    ref = refine_geodesic(metric, straight, np.array([-2.0, 0.05]), np.array([2.0, 3.0]), segments=128,
                          iterations=400)
    assert ref.cost == pytest.approx(exact, rel=1e-3)
    r = np.hypot(ref.points[:, 0], ref.points[:, 1])  # on the circle |x| = √(0.6² + 0.5²)
    assert np.abs(r - math.hypot(0.6, 0.5)).max() < 5e-3
    # energy minimisers have constant speed: equal metric lengths per segment
    p = torch.from_numpy(ref.points)
    d = p[1:] - p[:-1]
    seg = torch.sqrt(torch.einsum("ki,kij,kj->k", d, metric(0.5 * (p[1:] + p[:-1])), d))
    assert float(seg.std() / seg.mean()) < 1e-2


def test_resample_and_grid_helpers():
    p = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    q = resample_polyline(p, 5)
    np.testing.assert_allclose(q, [[0, 0], [0.5, 0], [1, 0], [1, 0.5], [1, 1]], atol=1e-15)
    grid = Grid.cube(5, 2, -1.0, 1.0)
    assert grid.nearest(np.array([0.26, -0.74])) == np.ravel_multi_index((3, 1), (5, 5))
    np.testing.assert_allclose(grid.coords(grid.nearest(np.array([0.5, -0.5]))), [0.5, -0.5])
    pts, res = grid_path(grid, table_expander(*_euclid(grid)), 1.0, np.array([-0.9, -0.9]), np.array([0.9, 0.9]))
    assert np.allclose(pts[0], [-0.9, -0.9]) and np.allclose(pts[-1], [0.9, 0.9])  # exact ends appended
    assert res.cost == pytest.approx(4 * math.sqrt(2) * 0.5, rel=1e-12)


def _euclid(grid):
    off = primitive_offsets(2, 1)
    nbr = neighbour_table(grid, off)
    return nbr, edge_table(grid, nbr, euclidean_cost, offsets=off)


def test_the_refinement_is_torch_lbfgs_without_the_dynamo_import():
    """``refine_geodesic``'s optimizer is ``torch.optim.LBFGS`` bit for bit (the same iterates on a curved metric)
    and constructing it leaves ``torch._dynamo`` unimported (a fresh interpreter)."""
    import subprocess
    import sys

    import robotics.common.planning as planning

    def bumpy(x):  # G = (1 + 4 exp(−|x|²/0.1))·I: a geodesic bends around the bump at the origin
        w = 1.0 + 4.0 * torch.exp(-(x * x).sum(-1) / 0.1)
        return w[..., None, None] * torch.eye(2, dtype=x.dtype)

    straight = np.linspace([-1.0, 0.05], [1.0, -0.01], 9)  # off the symmetric saddle through the centre
    ours = refine_geodesic(bumpy, straight, -2.0, 2.0, segments=32, iterations=10)
    keep = planning._LBFGS
    planning._LBFGS = torch.optim.LBFGS
    try:
        theirs = refine_geodesic(bumpy, straight, -2.0, 2.0, segments=32, iterations=10)
    finally:
        planning._LBFGS = keep
    assert ours.cost < 0.95 * ours.initial_cost  # it did bend around the bump
    assert np.array_equal(ours.points, theirs.points) and ours.cost == theirs.cost
    code = ("import sys, torch; from robotics.common.planning import _LBFGS; "
            "_LBFGS([torch.zeros(2, requires_grad=True)]); print(any(m.startswith('torch._dynamo') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"
