"""The tabulated lattice (``robotics.lattice``): closed-form shortest paths on the Euclidean
metric, the node-averaged rule against the midpoint rule where they must agree (constant G),
and the lattice's Dijkstra against the lazy A* on the same node-averaged graph."""

import math

import numpy as np
import pytest
import torch

from robotics.common.lattice import half_offsets, lattice_graph, lattice_shortest_path, node_forms
from robotics.manipulator6d.plan import PlanConfig, neighbour_offsets, plan_joint_path
from robotics.common.planning import (Grid, astar, edge_table, metric_cost, neighbour_table, primitive_offsets,
                               table_expander)

TOL = 1e-12  # float64 sums of at most a few hundred edges


def euclidean(d):
    return lambda x: torch.eye(d, dtype=torch.float64).expand(*x.shape[:-1], d, d)


def constant(G0):
    G0 = torch.as_tensor(G0, dtype=torch.float64)
    return lambda x: G0.expand(*x.shape[:-1], *G0.shape)


def bumpy(x):
    """G(x) = (1 + 4 exp(−|x|²)) (I + 0.3 offdiag), any d: smooth, SPD, position-dependent."""
    d = x.shape[-1]
    s = 1 + 4 * torch.exp(-(x ** 2).sum(-1))
    B = torch.eye(d, dtype=torch.float64) + 0.3 * (torch.ones(d, d, dtype=torch.float64) - torch.eye(d))
    return s[..., None, None] * B


def test_half_offsets_keep_one_of_each_pair():
    full = primitive_offsets(3)
    half = half_offsets(full)
    assert len(half) == len(full) // 2
    both = {tuple(o) for o in half} | {tuple(-o) for o in half}
    assert both == {tuple(o) for o in full}
    with pytest.raises(ValueError, match="negation"):
        half_offsets(np.array([[1, 0], [0, 1]]))


def test_euclidean_axis_moves_give_the_manhattan_length():
    grid = Grid.cube(7, 3, -1.0, 1.0)
    h = grid.spacing[0]
    s, g = 0, grid.size - 1  # opposite corners: 6 steps on each of 3 axes
    res = lattice_shortest_path(grid, neighbour_offsets("axis", 3), euclidean(3), s, g)
    assert res.cost == pytest.approx(18 * h, rel=TOL)
    assert res.nodes[0] == s and res.nodes[-1] == g and len(res.nodes) == 19


def test_euclidean_box_moves_give_the_octile_length():
    """2D, 8-connected: from (0, 0) to (6, 2) steps the length is 4 h + 2 √2 h."""
    grid = Grid.cube(7, 2, 0.0, 6.0)
    s, g = int(grid.nearest(np.array([0.0, 0.0]))), int(grid.nearest(np.array([6.0, 2.0])))
    res = lattice_shortest_path(grid, primitive_offsets(2), euclidean(2), s, g)
    assert res.cost == pytest.approx(4 + 2 * math.sqrt(2), rel=TOL)


def test_constant_metric_node_average_is_the_midpoint_rule():
    """For constant G the node-averaged and midpoint weights coincide edge by edge, so the
    lattice's Dijkstra and A* on midpoint costs find the same shortest length."""
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 3))
    G0 = A @ A.T + 0.5 * np.eye(3)
    metric = constant(G0)
    grid = Grid.cube(6, 3, -1.0, 1.0)
    offs = primitive_offsets(3)
    s, g = 0, grid.size - 1
    res = lattice_shortest_path(grid, offs, metric, s, g)
    cost = metric_cost(metric)
    nbr = neighbour_table(grid, offs)
    ref = astar(table_expander(nbr, edge_table(grid, nbr, cost, offsets=offs)), s, g)
    assert res.cost == pytest.approx(ref.cost, rel=TOL)


def test_lattice_dijkstra_equals_astar_on_the_node_averaged_graph():
    """A position-dependent metric: the lattice (forms, CSR, scipy Dijkstra) and the lazy A*
    with the node-averaged cost written out by hand agree on the shortest length."""
    grid = Grid.cube(5, 4, -1.5, 1.5)
    offs = neighbour_offsets("pairs", 4)
    s, g = int(grid.nearest(np.array([-1.5, -1.5, 1.5, 0.0]))), int(grid.nearest(np.array([1.5, 0.75, -1.5, 1.5])))
    res = lattice_shortest_path(grid, offs, bumpy, s, g)

    def averaged(p, q):
        d = torch.from_numpy(q - p)
        Gp, Gq = bumpy(torch.from_numpy(p)), bumpy(torch.from_numpy(q))
        qf = 0.5 * (torch.einsum("ei,eij,ej->e", d, Gp, d) + torch.einsum("ei,eij,ej->e", d, Gq, d))
        return qf.sqrt().numpy()

    nbr = neighbour_table(grid, offs)
    ref = astar(table_expander(nbr, edge_table(grid, nbr, averaged, offsets=offs)), s, g)
    assert res.cost == pytest.approx(ref.cost, rel=TOL)
    # the returned node path has that length on the graph
    half = half_offsets(offs)
    W = lattice_graph(grid, half, node_forms(grid, half, bumpy))
    W = W.maximum(W.T)
    assert sum(W[a, b] for a, b in zip(res.nodes, res.nodes[1:])) == pytest.approx(res.cost, rel=TOL)


def test_plan_joint_path_lattice_search():
    """search 'lattice+via' on the Euclidean metric: every candidate is priced and refined, and
    the final path is the straight segment (the geodesic), at its exact length."""
    start, goal = np.array([-1.0, 0.5, 0.0, 2.0, -2.0, 0.3]), np.array([1.2, -0.4, 1.0, -1.0, 0.5, 0.3])
    cfg = PlanConfig(search="lattice+via", nodes=4, via=8, via_pieces=2, segments=16, iterations=20)
    plan = plan_joint_path(euclidean(6), start, goal, cfg)
    assert set(plan.per_search) == {"lattice", "via"}
    assert plan.cost == pytest.approx(np.linalg.norm(goal - start), rel=1e-9)
    assert np.allclose(plan.points[0], start, atol=TOL) and np.allclose(plan.points[-1], goal, atol=TOL)
    lat_cost, lat_pts = plan.per_search["lattice"]
    assert lat_cost >= plan.cost - 1e-12  # the final path is the cheapest of the searches'
    assert np.allclose(lat_pts[0], start, atol=TOL) and np.allclose(lat_pts[-1], goal, atol=TOL)


def test_search_names_are_checked():
    with pytest.raises(ValueError, match="search must be"):
        PlanConfig(search="lattice+dfs")
    assert PlanConfig(search="lattice+via").searches == ("lattice", "via")
