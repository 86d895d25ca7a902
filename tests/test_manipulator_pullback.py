"""The pull-back readout of the 6D regime, G(q) = Σ_k J_kᵀ g(p_k) J_k + ε·I (robotics.manipulator6d.pullback).

Facts checked: the batched field equals the sum written out point by point with Jacobians by
central differences of the kinematics (two implementations; 1e-7 relative, the differences'
error); G − ε·I is positive semidefinite, so G ⪰ ε·I; G is differentiable in q and in the weights
(torch.autograd.gradcheck, float64 network); a short training run on small pools lowers the loss
and its checkpoint rebuilds the same field.
"""

import numpy as np
import pytest
import torch

from lorentz.train.checkpoint import build_field, load_field, save_checkpoint
from lorentz.train.config import apply_overrides
from lorentz.train.loop import new_state, train

from robotics.manipulator6d.pullback import PullbackField
from robotics.manipulator6d.regime import arm_points, make_field, manipulator6d

torch.set_num_threads(1)
EPS = 0.05
SMALL_NET = ["field.readout=pullback", "field.grid_shape=8,8,8", "cnn_hidden=4", "feature_dim=4", "mlp_hidden=8"]


def _field(extra=()):
    torch.manual_seed(0)
    return make_field(apply_overrides(manipulator6d(), SMALL_NET + list(extra)))


def _configs(count, seed):
    return torch.from_numpy(np.random.default_rng(seed).uniform(-np.pi, np.pi, (count, 6)))


def test_the_field_is_the_pullback_sum_written_out():
    f = _field()
    assert isinstance(f, PullbackField)
    q = _configs(5, 1)
    with torch.no_grad():
        fmap = f.encode()
        G = f(q, fmap)
        h = 1e-6
        eye = torch.eye(6, dtype=torch.float64)
        J = torch.stack([(arm_points(q + h * eye[a]) - arm_points(q - h * eye[a])) / (2 * h) for a in range(6)], -1)
        g = f.workspace_metric(arm_points(q), fmap)  # (5, P, 3, 3)
        want = EPS * eye.expand(5, 6, 6).clone()
        for k in range(J.shape[1]):
            want += J[:, k].transpose(-1, -2) @ g[:, k] @ J[:, k]
    torch.testing.assert_close(G, want, rtol=1e-7, atol=1e-9)


def test_the_metric_is_at_least_the_floor():
    f = _field()
    with torch.no_grad():
        G = f(_configs(300, 2))
    lam = torch.linalg.eigvalsh(G - EPS * torch.eye(6, dtype=torch.float64))
    assert float(lam.min()) > -1e-10  # Σ JᵀgJ is positive semidefinite
    assert torch.allclose(G, G.transpose(-1, -2), rtol=0, atol=1e-12)


def test_gradients_in_q_and_in_the_weights():
    f = _field(["field.network_dtype=float64"])
    fmap = f.encode().detach()
    q = _configs(2, 3).requires_grad_(True)
    assert torch.autograd.gradcheck(lambda x: f(x, fmap), (q,), eps=1e-6, atol=1e-5, rtol=1e-4)
    f(_configs(4, 4), f.encode()).diagonal(dim1=-2, dim2=-1).sum().backward()
    assert all(p.grad is not None and torch.isfinite(p.grad).all() for p in f.parameters())
    assert float(f.head[0].weight.grad.abs().sum()) > 0 and float(f.encoder.net[0].weight.grad.abs().sum()) > 0


def test_a_pullback_run_trains_and_its_checkpoint_rebuilds_it(tmp_path):
    pytest.importorskip("ompl")
    from robotics.manipulator6d.regime import Manipulator6DTask

    cfg = apply_overrides(manipulator6d(), SMALL_NET + [
        "batch_pos=8", "batch_neg=16", "n_pos=16", "n_neg=48", "eval_pos=8", "eval_neg=16", "epochs=15",
        "eval_every=15", "checkpoint_every=15", "plan_checks=20000", "simplify_checks=2000",
        f"pool_dir={tmp_path / 'pools'}"])
    task = Manipulator6DTask(cfg)
    state = new_state(cfg, build_field(cfg), torch.device("cpu"))
    train(state, task)
    h = state.history
    assert np.mean([e["loss"] for e in h[-3:]]) < h[0]["loss"]
    save_checkpoint(state, tmp_path / "ckpt.pt")
    field, cfg2, _ = load_field(tmp_path / "ckpt.pt")
    assert isinstance(field, PullbackField) and cfg2.field.readout == "pullback"
    q = _configs(6, 5)
    with torch.no_grad():
        torch.testing.assert_close(field(q), state.field(q), rtol=0, atol=0)


def test_a_power_of_the_workspace_metric_is_its_log_spectrum_stretched():
    """g^k by the stretched Cartan exponential (k·H, bound k·L) equals the matrix power of g by an
    eigendecomposition (spd_power) where neither meets the eigenvalue floor, k = 2 also the product g g;
    the field's G of power k is the pull-back of g^k; the planner's option is validated."""
    from lorentz.geometry.spd_power import spd_power
    from robotics.manipulator6d.encoding import scene_metric
    from robotics.manipulator6d.plan import PlanConfig
    f = _field()
    q = _configs(40, 5)
    with torch.no_grad():
        fmap = f.encode()
        p = arm_points(q).reshape(-1, 3)
        g = f.workspace_metric(p, fmap)
        for k in (0.5, 1.5, 2.0, 3.0):
            gk = f.workspace_metric(p, fmap, power=k)
            free = (torch.linalg.eigvalsh(g)[:, 0] > EPS) & (torch.linalg.eigvalsh(gk)[:, 0] > EPS)
            assert int(free.sum()) > 100
            torch.testing.assert_close(gk[free], spd_power(g[free], k), rtol=1e-9, atol=1e-12)
        g2 = f.workspace_metric(p, fmap, power=2.0)
        free = torch.linalg.eigvalsh(g)[:, 0] > EPS
        torch.testing.assert_close(g2[free], (g @ g)[free], rtol=1e-9, atol=1e-12)
        sample = f.evaluate(q, fmap, power=2.0)
        torch.testing.assert_close(sample.G, f(q, fmap, 2.0), rtol=0, atol=0)
        torch.testing.assert_close(sample.g, g2.reshape(sample.g.shape), rtol=0, atol=0)
        metric, _ = scene_metric(f, f.scene, PlanConfig(workspace_power=2.0))
        torch.testing.assert_close(metric(q), f(q, fmap, 2.0), rtol=1e-12, atol=0)
    for bad in (0, -1.0, float("nan"), True):
        with pytest.raises(ValueError, match="workspace_power"):
            PlanConfig(workspace_power=bad)
    with pytest.raises(ValueError, match="workspace_power needs"):
        scene_metric(make_field(manipulator6d()), f.scene, PlanConfig(workspace_power=2.0))


def test_the_planner_reads_a_denser_pullback_on_its_table():
    """readout_density = 2 tabulates the same g and pulls it back through 22 points of weight ½ (11 of weight
    1 by default); without a table, or not an integer >= 1, it is refused."""
    from robotics.manipulator6d.encoding import scene_metric
    from robotics.manipulator6d.plan import PlanConfig
    f = _field()
    one, _ = scene_metric(f, f.scene, PlanConfig(table_nodes=5))
    two, _ = scene_metric(f, f.scene, PlanConfig(table_nodes=5, readout_density=2))
    assert one.weights is None and one.motion.count == 11
    assert two.motion.count == 22 and bool((two.weights == 0.5).all())
    torch.testing.assert_close(two.table.tables[0].values, one.table.tables[0].values, rtol=0, atol=0)
    for bad in (0, 2.0, True):
        with pytest.raises(ValueError, match="readout_density"):
            PlanConfig(table_nodes=5, readout_density=bad)
    with pytest.raises(ValueError, match="needs table_nodes"):
        PlanConfig(readout_density=2)


def test_the_readout_is_validated():
    with pytest.raises(ValueError, match="readout"):
        apply_overrides(manipulator6d(), ["field.readout=grid"])


def test_closed_form_jacobians_equal_forward_mode_products():
    """∂o_m/∂q_i = z_{i−1} × (o_m − o_{i−1}) of the revolute chain, combined as the readout points
    combine the origins, against torch.func.jvp of the kinematics (float64 rounding)."""
    from robotics.manipulator6d.regime import arm_point_jacobians

    f = _field()
    generic = PullbackField(f.cfg, f.scene, arm_points)  # no closed form: forward-mode products
    q = _configs(40, 6)
    p1, J1 = arm_point_jacobians(q)
    p2, J2 = generic.jacobians(q)
    torch.testing.assert_close(p1, p2, rtol=0, atol=1e-14)
    torch.testing.assert_close(J1, J2, rtol=0, atol=1e-13)
    assert J1.shape == (40, 11, 3, 6) and float(J1[:, :, :, 5].abs().max()) > 0  # the flange tip turns with q6
