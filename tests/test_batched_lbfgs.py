"""Batched L-BFGS (``robotics.common.lbfgs``) and the batched geodesic refinement against exact solutions.

Tolerances (float64): quadratics end with f within 1e-13 of its minimum at A⁻¹b; a problem solved in a
batch follows the same iterates as alone to 1e-12 (only reductions over a row's own entries enter);
geodesic lengths to 1e-8 relative (Euclidean, the straight segment) and 1e-3 (Poincaré half-plane at 128
segments, the midpoint rule's O(K⁻²)).
"""

import math

import numpy as np
import pytest
import torch

from robotics.common.lbfgs import batched_lbfgs
from robotics.common.planning import laplacian_inverse, polyline_cost, refine_geodesic, refine_geodesics

torch.set_num_threads(1)


def hessians_and_gradients(B=5, D=7, seed=0):
    """A (B, D, D) symmetric positive definite with condition numbers 1 … 10⁴ across the batch, b (B, D)."""
    g = torch.Generator().manual_seed(seed)
    Q = torch.linalg.qr(torch.randn(B, D, D, generator=g, dtype=torch.float64))[0]
    lam = torch.stack([torch.logspace(0, k, D, dtype=torch.float64) for k in range(B)])
    return Q @ torch.diag_embed(lam) @ Q.transpose(-1, -2), torch.randn(B, D, generator=g, dtype=torch.float64)


def quadratics(B=5, D=7, seed=0):
    """f_b(x) = ½ xᵀA_b x − b_bᵀx (``hessians_and_gradients``): minimiser A_b⁻¹ b_b."""
    A, b = hessians_and_gradients(B, D, seed)
    calls = []

    def objective(x, rows):
        calls.append(rows.clone())
        Ax = torch.einsum("bij,bj->bi", A[rows], x)
        return 0.5 * (x * Ax).sum(-1) - (b[rows] * x).sum(-1), Ax - b[rows]

    return objective, torch.linalg.solve(A, b), calls


def test_quadratics_reach_their_exact_minimisers_each_with_its_own_scale():
    objective, exact, calls = quadratics()
    res = batched_lbfgs(objective, torch.zeros_like(exact), iterations=200, tol=0.0)
    last_call = calls[-1]
    assert res.evaluations == len(calls)
    f_exact, _ = objective(exact, torch.arange(len(exact)))
    # a line search on values stops where f changes by rounding: f within 1e-13 of f*, so
    # |x − x*| ≲ sqrt(2·1e-13/λ_min) = 4.5e-7 (λ_min = 1)
    np.testing.assert_allclose(res.f, f_exact, rtol=0, atol=1e-13)
    np.testing.assert_allclose(res.x, exact, rtol=0, atol=5e-7)
    # the ill-conditioned problems take more steps; the solved ones leave the calls
    assert res.iterations[0] < res.iterations[-1]
    assert len(last_call) < len(exact)


def test_a_problem_in_a_batch_follows_its_iterates_alone():
    objective, exact, _ = quadratics()
    x0 = torch.ones_like(exact)
    together = batched_lbfgs(objective, x0, iterations=6)
    for k in range(len(exact)):
        def alone(x, rows, k=k):
            return objective(x, torch.full_like(rows, k))
        one = batched_lbfgs(alone, x0[k:k + 1], iterations=6)
        np.testing.assert_allclose(one.x[0], together.x[k], rtol=0, atol=1e-12)


def test_rosenbrock_batch_converges_to_one_one():
    """f(x, y) = (a − x)² + 100 (y − x²)², minimum (1, 1) with a = 1, from several starts at once."""
    def objective(z, rows):
        x, y = z[:, 0], z[:, 1]
        f = (1 - x) ** 2 + 100 * (y - x ** 2) ** 2
        g = torch.stack([-2 * (1 - x) - 400 * x * (y - x ** 2), 200 * (y - x ** 2)], dim=-1)
        return f, g

    x0 = torch.tensor([[-1.2, 1.0], [0.0, 0.0], [2.0, -1.0], [-0.5, 2.5]], dtype=torch.float64)
    res = batched_lbfgs(objective, x0, iterations=300)
    np.testing.assert_allclose(res.x, torch.ones_like(x0), atol=1e-6)


def test_the_exact_inverse_hessian_as_preconditioner_is_newton_one_step_to_each_minimiser():
    """With h0 = A_b⁻¹ the first step d = −A⁻¹ g at t = 1 lands on A⁻¹ b (condition numbers up to 10⁴),
    which the identity's steepest-descent first step does not."""
    objective, exact, _ = quadratics()
    A, _ = hessians_and_gradients()
    res = batched_lbfgs(objective, torch.zeros_like(exact), iterations=1, h0=lambda g: torch.linalg.solve(A, g))
    np.testing.assert_allclose(res.x, exact, rtol=0, atol=1e-9)
    plain = batched_lbfgs(objective, torch.zeros_like(exact), iterations=1)
    assert (plain.x - exact).abs().max() > 1e-2


def test_a_scaled_preconditioner_still_converges_and_keeps_problems_apart():
    """h0 = 10·A⁻¹ (the wrong scale): the line search cuts the first step, γ = sᵀy/yᵀM⁻¹y rescales the
    rest; each problem reaches its minimiser and in a batch follows its iterates alone (1e-12)."""
    objective, exact, _ = quadratics()
    A, _ = hessians_and_gradients()
    h0 = lambda g: 10 * torch.linalg.solve(A, g)
    res = batched_lbfgs(objective, torch.zeros_like(exact), iterations=50, tol=0.0, h0=h0)
    np.testing.assert_allclose(res.x, exact, rtol=0, atol=1e-7)
    together = batched_lbfgs(objective, torch.ones_like(exact), iterations=4, h0=h0)
    for k in range(len(exact)):
        one = batched_lbfgs(lambda x, rows, k=k: objective(x, torch.full_like(rows, k)), torch.ones_like(exact[k:k + 1]),
                            iterations=4, h0=lambda g, k=k: 10 * torch.linalg.solve(A[k:k + 1], g))
        np.testing.assert_allclose(one.x[0], together.x[k], rtol=0, atol=1e-12)


def test_laplacian_inverse_inverts_the_path_laplacian():
    for K in (2, 3, 8, 64):
        L = (2 * torch.eye(K - 1, dtype=torch.float64) - torch.diag(torch.ones(K - 2, dtype=torch.float64), 1)
             - torch.diag(torch.ones(K - 2, dtype=torch.float64), -1))
        np.testing.assert_allclose(laplacian_inverse(K) @ L, np.eye(K - 1), rtol=0, atol=1e-12)


def test_preconditioned_refinement_straightens_a_constant_metric_path_in_one_step():
    """G = c·I (c = 3): the energy K Σ c|δ|² is the quadratic of Hessian 2Kc(L ⊗ I) that the preconditioner
    inverts, so one iteration on one level lands on the straight segment at equal spacing (1e-10), from a bent
    start; without it one step does not."""
    metric = lambda x: 3.0 * torch.eye(2, dtype=x.dtype).expand(*x.shape[:-1], 2, 2)
    bent = np.array([[0.0, 0.0], [0.2, 0.9], [0.5, -0.4], [1.0, 0.0]])
    straight = np.linspace([0.0, 0.0], [1.0, 0.0], 17)
    (pre,) = refine_geodesics(metric, [bent], -2.0, 2.0, segments=16, iterations=1, levels=1, precondition=True)
    (plain,) = refine_geodesics(metric, [bent], -2.0, 2.0, segments=16, iterations=1, levels=1)
    np.testing.assert_allclose(pre.points, straight, rtol=0, atol=1e-10)
    assert np.abs(plain.points - straight).max() > 1e-2
    assert pre.cost == pytest.approx(np.sqrt(3.0), rel=1e-12)


def test_bad_shapes_are_refused():
    objective, exact, _ = quadratics()
    with pytest.raises(ValueError, match="x0 must be"):
        batched_lbfgs(objective, exact[0])
    with pytest.raises(ValueError, match=">= 1"):
        batched_lbfgs(objective, exact, iterations=0)


def test_batched_refinement_finds_the_straight_segment_and_the_half_plane_geodesic():
    """Euclidean: the geodesic is the straight segment, length |b − a|.  Poincaré half-plane G = I/y²:
    d = arccosh(1 + |Δ|²/(2 y₁ y₂)).  Both in one batch, each from a bent start, against
    ``refine_geodesic`` on the same starts."""
    def metric(x):  # rows with x₀ > 5 are Euclidean (the first problem is shifted there)
        eye = torch.eye(2, dtype=torch.float64)
        half = eye / x[..., 1, None, None] ** 2
        return torch.where((x[..., 0] > 5)[..., None, None], eye.expand_as(half), half)

    a, b = np.array([-0.6, 0.5]), np.array([0.6, 0.5])
    bent = np.array([a, [0.0, 0.3], b])
    e0, e1 = np.array([6.0, 1.0]), np.array([8.0, 2.5])
    euclid = np.array([e0, [7.5, 1.2], [7.9, 2.0], e1])
    lo, hi = np.array([-2.0, 0.05]), np.array([10.0, 3.0])
    exact = math.acosh(1 + np.sum((b - a) ** 2) / (2 * a[1] * b[1]))
    straight = float(np.linalg.norm(e1 - e0))
    assert polyline_cost(metric, bent) > exact * 1.05
    ref_e, ref_h = refine_geodesics(metric, [euclid, bent], lo, hi, segments=128, iterations=400)
    assert ref_e.cost == pytest.approx(straight, rel=1e-8)
    assert ref_h.cost == pytest.approx(exact, rel=1e-3)
    assert ref_h.initial_cost == pytest.approx(polyline_cost(metric, np.linspace(a, [0.0, 0.3], 65)[:-1].tolist()
                                                             + np.linspace([0.0, 0.3], b, 65).tolist()), rel=1e-2)
    np.testing.assert_allclose(ref_e.points[[0, -1]], [e0, e1], atol=0)  # the ends stay
    np.testing.assert_allclose(ref_h.points[[0, -1]], [a, b], atol=0)
    one = refine_geodesic(metric, bent, lo, hi, segments=128, iterations=400)
    assert ref_h.cost == pytest.approx(one.cost, rel=1e-4)


def test_batched_refinement_stays_in_the_box():
    """A metric that rewards leaving the box (cheaper the higher x₁, beyond the wall x₁ = 1 too): the
    clamp keeps every point inside, the path pressed against the wall."""
    metric = lambda x: (0.01 + torch.sigmoid(-20 * (x[..., 1] - 1.0)))[..., None, None] * torch.eye(2, dtype=x.dtype)
    path = np.array([[-1.0, 0.9], [0.0, 0.9], [1.0, 0.9]])
    (ref,) = refine_geodesics(metric, [path], -1.0, 1.0, segments=32, iterations=50)
    assert ref.points.max() <= 1.0 and ref.points.min() >= -1.0
    assert ref.points[:, 1].max() == pytest.approx(1.0)  # pressed against the wall the metric pulls it to
