"""A metric field tabulated on a grid (lorentz.field.tabulated) and the pull-back planned on it
(robotics.manipulator6d.pullback.TabulatedPullback).

Facts checked: the table is exact at its nodes and, being multilinear, reproduces an affine field
everywhere (float64: 1e-12); between the nodes of a steep SPD field it stays positive-definite with
eigenvalues inside the corners' range (the convex-combination bound); a stack reads each point from
the finest table holding it; the pull-back of a table is the pull-back sum of the interpolated g,
converges to the exact field at second order in the spacing, and is differentiable in q; the arm's
reach box holds every readout point; bad tables and options are refused.
"""

import math

import numpy as np
import pytest
import torch

from lorentz.field.tabulated import TableStack, TabulatedMetric, node_coordinates, symmetric_from_components
from lorentz.train.config import apply_overrides

from robotics.manipulator6d.encoding import scene_metric
from robotics.manipulator6d.kinematics import PAPER_ARM
from robotics.manipulator6d.plan import PlanConfig
from robotics.manipulator6d.pullback import pullback_metric
from robotics.manipulator6d.regime import arm_point_jacobians, arm_points, make_field, manipulator6d

torch.set_num_threads(1)
LO, HI = (-1.0, -0.5, 0.0), (1.0, 0.5, 2.0)


def affine_metric(x: torch.Tensor) -> torch.Tensor:
    """g(x) = A + Σ_a x_a B_a, symmetric positive-definite on the box [LO, HI]."""
    A = torch.tensor([[4.0, 0.5, 0.2], [0.5, 3.0, -0.3], [0.2, -0.3, 5.0]], dtype=torch.float64)
    B = torch.tensor([[[0.5, 0.1, 0], [0.1, -0.4, 0], [0, 0, 0.2]],
                      [[0.2, 0, 0.3], [0, 0.6, 0.1], [0.3, 0.1, -0.5]],
                      [[-0.3, 0.2, 0], [0.2, 0.1, 0], [0, 0, 0.4]]], dtype=torch.float64)
    return A + torch.einsum("...a,aij->...ij", x.to(torch.float64), B)


def steep_metric(x: torch.Tensor) -> torch.Tensor:
    """An SPD field whose eigenvalues change by e^{±6} across a sphere's wall, rotating in x."""
    r = (x.to(torch.float64) - torch.tensor([0.1, 0.0, 1.0], dtype=torch.float64)).norm(dim=-1)
    lam = torch.stack([torch.exp(6 * torch.tanh((0.4 - r) / 0.05)), torch.ones_like(r), 0.1 + r], -1)
    c, s = torch.cos(3 * x[..., 0]), torch.sin(3 * x[..., 0])
    U = torch.zeros(*x.shape[:-1], 3, 3, dtype=torch.float64)
    U[..., 0, 0], U[..., 0, 1], U[..., 1, 0], U[..., 1, 1], U[..., 2, 2] = c, -s, s, c, 1.0
    return (U * lam.unsqueeze(-2)) @ U.mT


def _points(count, seed, lo=LO, hi=HI):
    rng = np.random.default_rng(seed)
    return torch.from_numpy(rng.uniform(lo, hi, (count, 3)))


def test_nodes_are_exact_and_an_affine_field_is_exact_everywhere():
    t = TabulatedMetric.of(affine_metric, LO, HI, (5, 4, 6), dtype=torch.float64)
    nodes = node_coordinates(t.lo, t.hi, t.shape)
    torch.testing.assert_close(t(nodes), affine_metric(nodes), rtol=0, atol=1e-12)
    x = _points(200, 1)
    torch.testing.assert_close(t(x), affine_metric(x), rtol=0, atol=1e-12)
    assert t(x.reshape(10, 20, 3)).shape == (10, 20, 3, 3)


def test_between_nodes_a_steep_field_stays_within_its_corners_eigenvalues():
    shape = (9, 9, 9)
    t = TabulatedMetric.of(steep_metric, LO, HI, shape, dtype=torch.float64)
    lam_nodes = torch.linalg.eigvalsh(steep_metric(node_coordinates(t.lo, t.hi, shape)))
    g = t(_points(3000, 2))
    assert torch.allclose(g, g.mT, rtol=0, atol=1e-12)
    lam = torch.linalg.eigvalsh(g)
    assert float(lam.min()) >= float(lam_nodes.min()) * (1 - 1e-12)
    assert float(lam.max()) <= float(lam_nodes.max()) * (1 + 1e-12)


def scaled_metric(x: torch.Tensor) -> torch.Tensor:
    """g(x) = exp(a·x + b)·S with S fixed, det S = 1: log s affine, g/s constant."""
    S = torch.tensor([[2.0, 0.3, 0.0], [0.3, 1.0, 0.2], [0.0, 0.2, 0.8]], dtype=torch.float64)
    S = S / torch.linalg.det(S) ** (1 / 3)
    log_s = x.to(torch.float64) @ torch.tensor([3.0, -2.0, 1.5], dtype=torch.float64) + 0.5
    return log_s.exp()[..., None, None] * S


def test_log_scale_reads_a_geometric_scale_exactly_and_the_nodes_exactly():
    t = TabulatedMetric.of(scaled_metric, LO, HI, (4, 3, 5), dtype=torch.float64, log_scale=True)
    assert t.values.shape == (7, 4, 3, 5)
    x = _points(200, 8)
    torch.testing.assert_close(t(x), scaled_metric(x), rtol=1e-12, atol=0)
    s = TabulatedMetric.of(steep_metric, LO, HI, (9, 9, 9), dtype=torch.float64, log_scale=True)
    torch.testing.assert_close(s(node_coordinates(s.lo, s.hi, s.shape)), steep_metric(node_coordinates(s.lo, s.hi, s.shape)),
                               rtol=1e-11, atol=1e-11)
    lin = TabulatedMetric.of(steep_metric, LO, HI, (9, 9, 9), dtype=torch.float64)
    g_log, g_lin = s(_points(3000, 9)), lin(_points(3000, 9))
    assert float(torch.linalg.eigvalsh(g_log).min()) > 0
    # across the wall the geometric scale is below the linear one (AM ≥ GM of the corners' scales)
    assert float(torch.linalg.det(g_log).median()) < float(torch.linalg.det(g_lin).median())


def test_a_stack_reads_the_finest_table_holding_each_point():
    coarse = TabulatedMetric.of(affine_metric, LO, HI, (3, 3, 3), dtype=torch.float64)
    inner = TabulatedMetric(2 * coarse.values[:, :2, :2, :2].clone(), (-1.0, -0.5, 0.0), (0.0, 0.0, 1.0))
    stack = TableStack([inner, coarse])
    x = _points(400, 3)
    inside = inner.contains(x)
    assert 0 < int(inside.sum()) < len(x)
    got = stack(x)
    torch.testing.assert_close(got[inside], inner(x[inside]), rtol=0, atol=1e-12)
    torch.testing.assert_close(got[~inside], coarse(x[~inside]), rtol=0, atol=1e-12)


def test_components_round_trip_in_triu_order():
    g = steep_metric(_points(7, 4))
    rows, cols = torch.triu_indices(3, 3)
    torch.testing.assert_close(symmetric_from_components(g[:, rows, cols], 3), g, rtol=0, atol=0)


def test_bad_tables_are_refused():
    good = torch.ones(6, 3, 3, 3)
    with pytest.raises(ValueError, match="lo < hi"):
        TabulatedMetric(good, (0, 0, 0), (1, 0, 1))
    with pytest.raises(ValueError, match="values must be"):
        TabulatedMetric(torch.ones(5, 3, 3, 3), LO, HI)
    with pytest.raises(ValueError, match="not finite"):
        TabulatedMetric(good.clone().index_fill_(1, torch.tensor([0]), math.nan), LO, HI)
    with pytest.raises(ValueError, match="coordinates"):
        TabulatedMetric(good, LO, HI)(torch.zeros(4, 2))
    with pytest.raises(ValueError, match="one entry per axis"):
        TabulatedMetric.of(affine_metric, LO, HI, (3, 3))
    with pytest.raises(ValueError, match="with log_scale"):
        TabulatedMetric(good, LO, HI, log_scale=True)
    with pytest.raises(ValueError, match="one kind"):
        TableStack([TabulatedMetric(good, LO, HI), TabulatedMetric(torch.ones(7, 3, 3, 3), LO, HI, log_scale=True)])


def test_the_reach_box_holds_every_readout_point():
    lo, hi = (torch.tensor(b, dtype=torch.float64) for b in PAPER_ARM.reach_box())
    q = torch.from_numpy(np.random.default_rng(5).uniform(-np.pi, np.pi, (20_000, 6)))
    p = arm_points(q)
    assert bool(((p >= lo) & (p <= hi)).all())
    # the cube of the ball about the shoulder (0, 0, d_1) of radius Σ_{i≥2} √(a_i² + d_i²) = 1.95
    torch.testing.assert_close(lo, torch.tensor([-1.95, -1.95, 0.5 - 1.95], dtype=torch.float64), rtol=0, atol=1e-12)
    torch.testing.assert_close(hi, torch.tensor([1.95, 1.95, 0.5 + 1.95], dtype=torch.float64), rtol=0, atol=1e-12)
    assert float((p - torch.tensor([0.0, 0.0, 0.5], dtype=torch.float64)).norm(dim=-1).max()) <= 1.95


SMALL_NET = ["field.readout=pullback", "field.grid_shape=8,8,8", "cnn_hidden=4", "feature_dim=4", "mlp_hidden=8",
             "pe_frequencies=1"]


def _pullback(extra=()):
    torch.manual_seed(0)
    return make_field(apply_overrides(manipulator6d(), SMALL_NET + list(extra)))


def test_the_tabulated_pullback_is_the_pullback_of_the_table_and_converges_at_second_order():
    f = _pullback()
    q = torch.from_numpy(np.random.default_rng(6).uniform(-np.pi, np.pi, (300, 6)))
    with torch.no_grad():
        fmap = f.encode()
        exact = f(q, fmap)
        errors = []
        for nodes, spacing in ((9, 0.4), (17, 0.2), (33, 0.1)):
            m = f.tabulated(fmap, nodes, spacing)
            G = m(q)
            p, J = arm_point_jacobians(q)
            torch.testing.assert_close(G, pullback_metric(J, m.table(p)), rtol=1e-12, atol=1e-12)
            errors.append(float(((G - exact).norm(dim=(-1, -2)) / exact.norm(dim=(-1, -2))).median()))
    # halving h divides the error by about 4 (trilinear: O(h²)); 2.5 allows the network's curvature to vary
    assert errors[0] / errors[1] > 2.5 and errors[1] / errors[2] > 2.5, errors
    assert errors[2] < 2e-3, errors


def test_the_tabulated_pullback_is_differentiable_in_q():
    f = _pullback(["field.network_dtype=float64"])  # a float64 table, for the finite differences
    with torch.no_grad():
        m = f.tabulated(f.encode(), 9, 0.4)
    q = torch.from_numpy(np.random.default_rng(7).uniform(-2.5, 2.5, (3, 6))).requires_grad_(True)
    assert torch.autograd.gradcheck(lambda x: m(x), (q,), eps=1e-6, atol=1e-5, rtol=1e-4)


def test_the_planner_refuses_a_table_for_a_field_that_is_not_a_pullback():
    with pytest.raises(ValueError, match="table_nodes"):
        PlanConfig(table_nodes=1)
    with pytest.raises(ValueError, match="table_spacing"):
        PlanConfig(table_nodes=9, table_spacing=0.0)
    torch.manual_seed(0)
    arm = make_field(apply_overrides(manipulator6d(), SMALL_NET[1:]))
    with pytest.raises(ValueError, match="pullback"):
        scene_metric(arm, arm.scene, PlanConfig(table_nodes=9))


@pytest.mark.parametrize("log_scale", [False, True], ids=["linear", "log_scale"])
def test_the_metric_and_its_gradient_without_autograd_equal_autograd(log_scale):
    """metric_and_gradient of a table and of a stack: ĝ as __call__ gives it and ∂ĝ/∂x_a as autograd
    through the read (float64, 1e-12), points inside both tables, only the outer one, and outside all."""
    outer = TabulatedMetric.of(steep_metric, LO, HI, (5, 6, 7), dtype=torch.float64, log_scale=log_scale)
    inner = TabulatedMetric.of(steep_metric, (-0.5, -0.25, 0.5), (0.5, 0.25, 1.5), (6, 5, 6), dtype=torch.float64,
                               log_scale=log_scale)
    stack = TableStack([inner, outer])
    x = _points(60, 9, lo=(-1.2, -0.6, -0.1), hi=(1.2, 0.6, 2.1))
    for table in (outer, stack):
        g, dg = table.metric_and_gradient(x)
        torch.testing.assert_close(g, table(x), rtol=0, atol=1e-12)
        ref = torch.autograd.functional.jacobian(lambda p: table(p).sum(0), x.clone())  # (3, 3, M, 3)
        torch.testing.assert_close(dg, ref.permute(2, 3, 0, 1), rtol=0, atol=1e-12 * float(ref.abs().max()))
