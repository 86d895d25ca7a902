"""The readout points' motion without Jacobians (robotics.manipulator6d.link_motion) and the pull-back's
quadratic forms built on it (TabulatedPullback.quadratic_form, power_quadratic_form).

Facts checked, each two implementations agreeing: the twist J v and the wrench Jᵀ w against the
closed-form Jacobians (float64, 1e-13); virtual work ⟨J v, w⟩ = ⟨v, Jᵀ w⟩; the kinematics' second
derivative contracted (velocity_gradient) against autograd; vᵀ G^p v for p = 1, 2, 3
against the formed G^p, values and gradients in x and v (float64, 1e-12 relative); a field without the
points' motion takes the formed G; bad powers are refused.
"""

import numpy as np
import pytest
import torch

from lorentz.train.config import apply_overrides

from robotics.manipulator6d.kinematics import PAPER_ARM
from robotics.manipulator6d.link_motion import LinkPoints, subdivided_links
from robotics.manipulator6d.regime import DENSE_READOUT_LINKS, READOUT_LINKS, make_field, manipulator6d

torch.set_num_threads(1)
SMALL_NET = ["field.readout=pullback", "field.grid_shape=8,8,8", "cnn_hidden=4", "feature_dim=4", "mlp_hidden=8",
             "pe_frequencies=1"]


def _q(count, seed):
    return torch.from_numpy(np.random.default_rng(seed).uniform(-np.pi, np.pi, (count, 6)))


@pytest.mark.parametrize("links", [READOUT_LINKS, DENSE_READOUT_LINKS], ids=["readout", "dense"])
def test_twist_and_wrench_are_the_jacobian_and_its_transpose(links):
    lp = LinkPoints(PAPER_ARM, links)
    q = _q(50, 1)
    rng = np.random.default_rng(2)
    v = torch.from_numpy(rng.normal(size=(50, 6)))
    w = torch.from_numpy(rng.normal(size=(50, lp.count, 3)))
    p, J = lp.jacobians(q)
    f = lp.frames(q)
    torch.testing.assert_close(f.points, p, rtol=0, atol=1e-14)
    u = lp.velocities(f, v)
    torch.testing.assert_close(u, torch.einsum("bpcn,bn->bpc", J, v), rtol=0, atol=1e-13)
    tau = lp.forces(f, w)
    torch.testing.assert_close(tau, torch.einsum("bpcn,bpc->bn", J, w), rtol=0, atol=1e-13)
    torch.testing.assert_close((u * w).sum((-1, -2)), (v * tau).sum(-1), rtol=1e-12, atol=1e-12)  # virtual work
    # the base joint turns every point about z: a unit v_1 moves p at z × p
    e1 = torch.zeros(50, 6, dtype=torch.float64)
    e1[:, 0] = 1
    z = torch.tensor([0.0, 0.0, 1.0], dtype=torch.float64).expand_as(p)
    torch.testing.assert_close(lp.velocities(f, e1), torch.linalg.cross(z, p, dim=-1), rtol=0, atol=1e-14)


def test_the_velocity_gradient_is_the_derivative_of_the_power():
    """∂/∂q Σ_k ⟨y_k, J_k(q) a⟩ in closed form against autograd through the twist (float64, 1e-12)."""
    lp = LinkPoints(PAPER_ARM, READOUT_LINKS)
    q = _q(30, 6).requires_grad_(True)
    rng = np.random.default_rng(7)
    a = torch.from_numpy(rng.normal(size=(30, 6)))
    y = torch.from_numpy(rng.normal(size=(30, lp.count, 3)))
    (ref,) = torch.autograd.grad((lp.velocities(lp.frames(q), a) * y).sum(), q)
    with torch.no_grad():
        f = lp.frames(q)
        mine = lp.velocity_gradient(f, a, y)
        given = lp.velocity_gradient(f, a, y, lp.velocities(f, a))
    torch.testing.assert_close(mine, ref, rtol=0, atol=1e-12 * float(ref.abs().max()))
    torch.testing.assert_close(given, mine, rtol=0, atol=0)


def test_links_outside_the_arm_are_refused():
    with pytest.raises(ValueError, match="links"):
        LinkPoints(PAPER_ARM, ((6, (0.5,)),))


def test_subdivided_links_are_a_finer_partition_of_each_link():
    """Each link's n points j/n become mn points j/(mn) of weight 1/m; with a constant workspace metric the
    weighted pull-back Σ_k w_k J_kᵀ J_k is a right-endpoint rule of ∫ JᵀJ along the links (J linear in the
    fraction), so its error against a fine partition halves with each doubling of m."""
    links, w = subdivided_links(READOUT_LINKS, 1)
    assert links == READOUT_LINKS and torch.equal(w, torch.ones(11, dtype=torch.float64))
    links, w = subdivided_links(READOUT_LINKS, 2)
    assert links[0] == (1, tuple(j / 8 for j in range(1, 9))) and links[3] == (5, (0.5, 1.0))
    assert w.shape == (22,) and bool((w == 0.5).all())
    q = _q(20, 8)

    def pulled(m):
        lk, wt = subdivided_links(READOUT_LINKS, m)
        J = LinkPoints(PAPER_ARM, lk).jacobians(q)[1]
        return torch.einsum("p,bpcn,bpcm->bnm", wt, J, J)

    fine = pulled(256)
    errors = [float((pulled(m) - fine).abs().max()) for m in (1, 2, 4, 8)]
    assert all(0.4 < b / a < 0.6 for a, b in zip(errors, errors[1:])), errors
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="subdivision"):
            subdivided_links(READOUT_LINKS, bad)
    with pytest.raises(ValueError, match="j/2"):
        subdivided_links(((1, (0.3, 1.0)),), 2)


@pytest.fixture(scope="module", params=[1, 2], ids=["own points", "density 2"])
def tabulated(request):
    torch.manual_seed(0)
    f = make_field(apply_overrides(manipulator6d(), SMALL_NET + ["field.network_dtype=float64"]))
    with torch.no_grad():
        return f.tabulated(f.encode(), 9, 0.4, density=request.param)


def test_the_denser_pullback_is_the_weighted_sum_written_out(tabulated):
    q = _q(6, 9)
    with torch.no_grad():
        p, J = tabulated.motion.jacobians(q)
        w = torch.ones(p.shape[1], dtype=torch.float64) if tabulated.weights is None else tabulated.weights
        g = tabulated.table(p)
        want = torch.einsum("p,bpcn,bpcd,bpdm->bnm", w, J, g, J) + 0.05 * torch.eye(6, dtype=torch.float64)
        torch.testing.assert_close(tabulated(q), want, rtol=1e-12, atol=1e-14)
    assert p.shape[1] == (11 if tabulated.weights is None else 22)


@pytest.mark.parametrize("power", [1, 2, 3])
def test_the_quadratic_form_is_that_of_the_formed_metric(tabulated, power):
    rng = np.random.default_rng(3)
    x = torch.from_numpy(rng.uniform(-3, 3, (4, 5, 6))).requires_grad_(True)
    v = torch.from_numpy(rng.normal(size=(4, 5, 6))).requires_grad_(True)
    fast = tabulated.power_quadratic_form(x, v, power)
    G = torch.linalg.matrix_power(tabulated(x), power)
    ref = torch.einsum("...i,...ij,...j->...", v, G, v)
    assert fast.shape == (4, 5) and bool((ref > 0).all())
    torch.testing.assert_close(fast, ref, rtol=1e-12, atol=0)
    g_fast = torch.autograd.grad(fast.sum(), (x, v))
    g_ref = torch.autograd.grad(ref.sum(), (x, v))
    for a, b in zip(g_fast, g_ref):
        torch.testing.assert_close(a, b, rtol=1e-11, atol=1e-11 * float(b.abs().max()))
    if power == 1:
        torch.testing.assert_close(tabulated.quadratic_form(x, v), fast, rtol=0, atol=0)


def test_without_the_points_motion_the_formed_metric_prices(tabulated):
    x, v = _q(7, 4), _q(7, 5)
    with torch.no_grad():
        fast = tabulated.power_quadratic_form(x, v, 2)
        motion, tabulated.motion = tabulated.motion, None
        try:
            formed = tabulated.power_quadratic_form(x, v, 2)
        finally:
            tabulated.motion = motion
    torch.testing.assert_close(fast, formed, rtol=1e-12, atol=0)
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="power"):
            tabulated.power_quadratic_form(x, v, bad)
