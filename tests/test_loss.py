import math

import torch

from lorentz.train.loss import causal_contrastive_loss
from lorentz.geometry.cost import path_costs


def straight(a, b, K=16):
    a, b = torch.tensor(a, dtype=torch.float64), torch.tensor(b, dtype=torch.float64)
    s = torch.linspace(0, 1, K + 1, dtype=torch.float64).unsqueeze(-1)
    return (a + s * (b - a)).unsqueeze(0)


def const_metric(M):
    M = torch.tensor(M, dtype=torch.float64)
    return lambda x: M.expand(*x.shape[:-1], *M.shape)


def test_euclidean_cost_is_length():
    p = straight([0.0, 0.0], [3.0, 4.0])
    # ε = 1e-12 inside each sqrt adds K·ε/(2|δ|) ≈ 2.6e-11 here
    assert math.isclose(float(path_costs(const_metric([[1, 0], [0, 1]]), p)), 5.0, rel_tol=1e-10)


def test_minkowski_cost_is_sqrt_abs_interval():
    eta = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]
    # timelike: Δt = 1, |Δx| = 0.6 → sqrt(|−1 + 0.36|) = 0.8 (ε = 1e-12 per segment is negligible)
    p = straight([0.0, 0.0, 0.0], [1.0, 0.6, 0.0])
    assert math.isclose(float(path_costs(const_metric(eta), p)), 0.8, rel_tol=1e-9)
    # null: cost 0 up to K·sqrt(ε)
    q = straight([0.0, 0.0, 0.0], [1.0, 0.6, 0.8])
    assert float(path_costs(const_metric(eta), q)) < 16 * 1e-6 * 1.001


def test_cost_is_reversal_invariant():
    g = torch.Generator().manual_seed(0)
    A = torch.randn(3, 3, generator=g, dtype=torch.float64)
    metric = lambda x: (A + A.T).expand(*x.shape[:-1], 3, 3) * (1 + x[..., :1, None] ** 2)
    p = torch.randn(5, 9, 3, generator=g, dtype=torch.float64)
    assert torch.allclose(path_costs(metric, p), path_costs(metric, p.flip(1)), rtol=1e-13)


def test_loss_formula():
    pos = torch.tensor([1.0, 3.0], dtype=torch.float64)
    neg = torch.tensor([10.0, 20.0, 30.0], dtype=torch.float64)
    assert math.isclose(float(causal_contrastive_loss(pos, neg)), 2.0 / (20.0 + 0.1) + 0.001 * 2.0, rel_tol=1e-15)


def test_log_ratio_and_hinge_formulas():
    from lorentz.train.loss import LOSSES, hinge_loss, log_ratio_loss

    pos = torch.tensor([1.0, 3.0], dtype=torch.float64)
    neg = torch.tensor([10.0, 20.0, 30.0], dtype=torch.float64)
    assert math.isclose(float(log_ratio_loss(pos, neg)), math.log(2.1) - math.log(20.1) + 0.002, rel_tol=1e-15)
    # hinge: max(0, log 2 + log(p + .1) − log(n + .1)) over the 6 pairs; only (3, 5) is inside the margin
    near = torch.tensor([5.0, 20.0, 30.0], dtype=torch.float64)
    want = (math.log(2) + math.log(3.1) - math.log(5.1)) / 6
    assert math.isclose(float(hinge_loss(pos, near)), want + 0.002, rel_tol=1e-14)
    far = torch.tensor([100.0, 200.0], dtype=torch.float64)  # separated by more than the margin: only the anchor
    assert math.isclose(float(hinge_loss(pos, far)), 0.002, rel_tol=1e-15)
    assert set(LOSSES) == {"ratio", "log_ratio", "hinge"}


def test_every_loss_pushes_the_sets_apart():
    """The gradient of each loss raises the negatives' costs and lowers the positives' (equal costs)."""
    from lorentz.train.loss import LOSSES

    for name, loss in LOSSES.items():
        pos = torch.full((4,), 2.0, dtype=torch.float64, requires_grad=True)
        neg = torch.full((5,), 2.0, dtype=torch.float64, requires_grad=True)
        loss(pos, neg).backward()
        assert (pos.grad > 0).all() and (neg.grad < 0).all(), name


def test_an_unknown_loss_is_refused():
    import pytest

    from lorentz.train.loop import TrainConfig

    with pytest.raises(ValueError, match="loss must be one of"):
        TrainConfig(loss="triplet")
