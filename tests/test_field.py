
import torch

from lorentz.train.checkpoint import build_field
from lorentz.train.config import apply_overrides
from lorentz.spacetime.regime import btz3d


def small(*sets):
    return apply_overrides(btz3d(), ["grid_shape=6,6,6", "feature_dim=8", "cnn_hidden=8", "mlp_hidden=16", *sets])


def pts(N, n=3, seed=0):
    return 2 * torch.rand(N, n, generator=torch.Generator().manual_seed(seed), dtype=torch.float64) - 1


def test_field_output_is_float64_lorentzian_and_clamped():
    cfg = small("L_c=8")
    f = build_field(cfg)
    with torch.no_grad():
        # make the network output large so the clamp matters
        f.head[-1].weight.mul_(50)
        s = f.evaluate(pts(4000))
    assert s.G.dtype == torch.float64 and s.G.shape == (4000, 3, 3)
    assert (s.mu.abs().amax(-1) <= s.L).all()
    ev = torch.linalg.eigvalsh(s.G)
    assert ((ev < 0).sum(-1) == 1).all()
    r = pts(4000)[:, 1:].norm(dim=-1)
    assert torch.allclose(s.L, cfg.field.clamp.scale(r))
    # |det G| = exp(2 tr H̃); LU's relative error grows with the condition number κ = e^{2(μmax − μmin)}
    kappa = torch.exp(2 * (s.mu.amax(-1) - s.mu.amin(-1)))
    rel = (torch.linalg.det(s.G).abs() / torch.exp(2 * s.mu.sum(-1)) - 1).abs()
    assert (rel <= 1e-10 + 1e-14 * kappa).all()


def test_frozen_time_axis_makes_field_static():
    f = build_field(small("frozen_axes=0"))
    x = pts(50)
    y = x.clone()
    y[:, 0] = -x[:, 0]
    with torch.no_grad():
        assert torch.equal(f(x), f(y))
    g = build_field(small())
    with torch.no_grad():
        assert not torch.allclose(g(x), g(y))


def test_weights_seeded_and_latent_grid_fixed():
    a, b = build_field(small()), build_field(small())
    for (ka, va), (kb, vb) in zip(a.state_dict().items(), b.state_dict().items()):
        assert ka == kb and torch.equal(va, vb)
    c = build_field(small("train.seed=1"))
    assert torch.equal(a.scene, c.scene)  # the latent grid depends on latent_seed only
    assert not torch.equal(a.head[0].weight, c.head[0].weight)


def test_gradients_reach_every_parameter():
    f = build_field(small())
    f(pts(64)).sum().backward()
    for name, p in f.named_parameters():
        assert p.grad is not None and torch.isfinite(p.grad).all(), name
