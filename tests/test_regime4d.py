"""The 4D Lorentzian regime (schwarzschild4d) end to end: a short training on the paper's 12⁴
latent grid with small batches, then facts about the trained field and its checkpoint.

  * configuration: n = 4, m = 10 coefficients, η = diag(−1, +1, +1, +1), radial clamp
    L_c = 8, L_f = 0.5, r_tr = 0.20, w = 0.01; the checkpoint rebuilds the same config;
  * the checkpoint round-trips to an identical field (G bit for bit on a point cloud);
  * resume ≡ uninterrupted (4 epochs = 2 + 2, same weights bit for bit);
  * Sylvester: sig(G) = (1 negative, 3 positive) at every sampled point — also with the
    network output scaled up so that the clamp saturates at L_c (entries of G up to e^{2L_c});
  * |det G| = exp(2 tr H̃) (det E = e^{tr H̃}, |det η| = 1), to the LU error allowed by the
    condition number κ = e^{2(μ_max − μ_min)};
  * the clamp holds: max|μ| < L(r) and L(r) is the radial profile;
  * the training log's probe agrees with the loaded field (G_tt at the origin);
  * 10 epochs separate ingoing from outgoing paths on held-out paths.
Float64 tolerances as written at each assertion; the network runs in float32.
"""

from __future__ import annotations

import math

import pytest
import torch

from lorentz.train.checkpoint import load_field, read_checkpoint
from lorentz.cli import run_training
from lorentz.train.config import to_dict

torch.set_num_threads(1)

SMALL = ["n_pos=40", "n_neg=80", "eval_paths=32", "checkpoint_every=2"]
OPTS = {"rerun": False, "report": False}


def points(count: int, seed: int) -> torch.Tensor:
    """Uniform points of [−1, 1]⁴, the 16 box corners, the time axis and a shell at r_tr."""
    g = torch.Generator().manual_seed(seed)
    box = 2 * torch.rand(count, 4, generator=g, dtype=torch.float64) - 1
    corners = torch.tensor([[1.0 if (c >> a) & 1 else -1.0 for a in range(4)] for c in range(16)],
                           dtype=torch.float64)
    t_axis = torch.zeros(21, 4, dtype=torch.float64)
    t_axis[:, 0] = torch.linspace(-1, 1, 21, dtype=torch.float64)
    d = torch.randn(200, 3, generator=g, dtype=torch.float64)
    shell = torch.cat([2 * torch.rand(200, 1, generator=g, dtype=torch.float64) - 1,
                       0.2 * d / d.norm(dim=-1, keepdim=True)], -1)
    return torch.cat([box, corners, t_axis, shell])


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("r4d")
    state, ckpt = run_training("schwarzschild4d", out / "run", SMALL + ["epochs=4"], quiet=True, options=OPTS)
    return state, ckpt, out


def test_configuration_is_the_papers(trained):
    state, ckpt, _ = trained
    cfg = state.cfg
    assert cfg.regime == "schwarzschild4d" and cfg.field.n == 4 and cfg.field.m == 10
    assert cfg.field.grid_shape == (12, 12, 12, 12) and cfg.field.feature_dim == 20
    assert cfg.field.sig.diagonal == (-1, 1, 1, 1)
    c = cfg.field.clamp
    assert (c.kind, c.L_c, c.L_f, c.r_tr, c.w) == ("radial", 8.0, 0.5, 0.20, 0.01)
    assert cfg.train.lr == 3e-3
    assert state.field.head[-1].out_features == 10
    field, cfg2, data = load_field(ckpt)
    assert to_dict(cfg2) == to_dict(cfg) and data["complete"] and data["epoch"] == 4


def test_checkpoint_round_trips_to_identical_metric(trained):
    state, ckpt, _ = trained
    live = state.field.eval()
    field, _, _ = load_field(ckpt)
    x = points(2000, seed=1)
    with torch.no_grad():
        G_live, G_loaded = live(x), field(x)
    assert G_loaded.dtype == torch.float64 and G_loaded.shape == (len(x), 4, 4)
    assert torch.equal(G_live, G_loaded)
    ref = read_checkpoint(ckpt)["model"]
    assert all(torch.equal(ref[k], v) for k, v in field.state_dict().items())


def test_resume_is_exact(trained, tmp_path):
    state, ckpt, _ = trained
    run_training("schwarzschild4d", tmp_path / "b", SMALL + ["epochs=2"], quiet=True, options=OPTS)
    s2, c2 = run_training("schwarzschild4d", tmp_path / "b", SMALL + ["epochs=4"], resume=True, quiet=True,
                          options=OPTS)
    w1, w2 = read_checkpoint(ckpt)["model"], read_checkpoint(c2)["model"]
    assert all(torch.equal(w1[k], w2[k]) for k in w1)
    assert [h["loss"] for h in state.history] == [h["loss"] for h in s2.history]


def _signature_and_determinant(field, x):
    with torch.no_grad():
        s = field.evaluate(x)
    ev = torch.linalg.eigvalsh(s.G)
    assert ((ev < 0).sum(-1) == 1).all() and ((ev > 0).sum(-1) == 3).all()
    # |det G| = exp(2 tr H̃); relative LU error bounded by ~eps·κ
    kappa = torch.exp(2 * (s.mu.amax(-1) - s.mu.amin(-1)))
    rel = (torch.linalg.det(s.G).abs() / torch.exp(2 * s.mu.sum(-1)) - 1).abs()
    assert (rel <= 1e-10 + 1e-14 * kappa).all()
    assert (torch.linalg.det(s.G) < 0).all()  # det η = −1
    # symmetric to rounding of the entries' size
    scale = s.G.abs().amax(dim=(-1, -2), keepdim=True)
    assert ((s.G - s.G.transpose(-1, -2)).abs() <= 1e-13 * scale).all()
    return s


def test_sylvester_and_determinant_on_the_trained_field(trained):
    field, cfg, _ = load_field(trained[1])
    x = points(4000, seed=2)
    s = _signature_and_determinant(field, x)
    r = x[:, 1:].norm(dim=-1)
    torch.testing.assert_close(s.L, cfg.field.clamp.scale(r), rtol=0, atol=0)
    assert (s.mu.abs().amax(-1) < s.L).all()
    for r0, sig in ((0.0, 1 / (1 + math.exp(-20.0))), (1.0, 1 / (1 + math.exp(80.0)))):  # σ((0.2 − r)/0.01)
        L = float(cfg.field.clamp.scale(torch.tensor(r0, dtype=torch.float64)))
        assert abs(L - (0.5 + 7.5 * sig)) < 1e-14


def test_sylvester_and_determinant_with_a_saturated_clamp(trained):
    """Network output ×50: the clamp saturates (μ near ±L_c at the centre), G spans e^{±16}."""
    field, cfg, _ = load_field(trained[1])
    with torch.no_grad():
        field.head[-1].weight.mul_(50)
        field.head[-1].bias.mul_(50)
    x = points(4000, seed=3)
    s = _signature_and_determinant(field, x)
    core = x[:, 1:].norm(dim=-1) < 0.15
    assert core.any()
    assert (s.mu[core].abs().amax(-1) > 0.9 * 8.0).float().mean() > 0.5  # the clamp is what bounds μ here
    assert (s.mu.abs().amax(-1) < s.L).all()


def test_probe_in_the_log_agrees_with_the_loaded_field(trained):
    state, ckpt, _ = trained
    field, _, _ = load_field(ckpt)
    last = state.history[-1]
    for key in ("g_tt_center", "g_tt_far", "separation", "clamp_saturation", "horizon_r"):
        assert key in last
    with torch.no_grad():
        g0 = float(field(torch.zeros(1, 4, dtype=torch.float64))[0, 0, 0])
    # the probe evaluates a (48, 16, 4) batch, this a single point: float32-network rounding
    assert math.isclose(last["g_tt_center"], g0, rel_tol=1e-4, abs_tol=1e-6)


def test_ten_epochs_separate_ingoing_from_outgoing(tmp_path):
    """Measured (seed 0, CPU): loss 0.96 → 0.17, held-out separation 0.97 → 6.7 (it takes off at epoch 8)."""
    state, _ = run_training("schwarzschild4d", tmp_path / "r", ["n_pos=60", "n_neg=120", "eval_paths=64", "epochs=10"],
                            quiet=True, options=OPTS)
    first, last = state.history[0], state.history[-1]
    assert last["loss"] < 0.5 * first["loss"]
    assert last["separation"] > 3.0
