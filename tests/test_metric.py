"""Sylvester's law and |det G| = exp(2 tr H̃) for n ∈ {2, 3, 4, 6}, both signatures."""

import pytest
import torch
from hypothesis import given, settings, strategies as st

from lorentz.geometry.basis import assemble, positive_trace, sym_dim
from lorentz.geometry.metric import MIN_EIGENVALUE, assemble_metric
from lorentz.geometry.signature import Signature, lorentzian, riemannian
from lorentz.geometry.symexp import cartan_exp


def field_like(n, seed, scale, L):
    g = torch.Generator().manual_seed(seed)
    t = positive_trace(scale * torch.randn(64, sym_dim(n), generator=g, dtype=torch.float64))
    H = assemble(t, n)
    E, mu, _ = cartan_exp(H, torch.full((64,), L, dtype=torch.float64))
    return H, E, mu


@settings(max_examples=30, deadline=None)
@given(n=st.sampled_from([2, 3, 4, 6]), seed=st.integers(0, 9999), scale=st.floats(0.05, 20.0),
       L=st.floats(0.3, 4.0))
def test_sylvester_and_determinant(n, seed, scale, L):
    H, E, mu = field_like(n, seed, scale, L)
    tr_Ht = mu.sum(-1)  # tr H̃ = Σ μ
    for sig in (lorentzian(n), riemannian(n)):
        G = assemble_metric(E, mu, sig)
        assert torch.allclose(G, G.transpose(-1, -2), atol=1e-12 * G.abs().amax())
        ev = torch.linalg.eigvalsh(G)
        assert ((ev < 0).sum(-1) == sig.negatives).all()
        assert ((ev > 0).sum(-1) == sig.positives).all()
        if sig.is_lorentzian:
            # det G = det(E)² det η = −exp(2 tr H̃); relative tolerance for float64 products
            assert torch.allclose(torch.linalg.det(G), -torch.exp(2 * tr_Ht), rtol=1e-8)
        # tr H̃ = c·n·t0 > 0 → |det G| > 1 (before any eigenvalue shift)
        assert (tr_Ht > 0).all()


def test_riemannian_metric_is_exp_2H_and_floored():
    n = 3
    H = torch.diag(torch.tensor([-3.0, 0.5, 2.0], dtype=torch.float64)).unsqueeze(0)
    E, mu, _ = cartan_exp(H, None)
    G = assemble_metric(E, mu, riemannian(n))
    lam_min = torch.exp(torch.tensor(-6.0, dtype=torch.float64))
    shift = MIN_EIGENVALUE - lam_min
    expected = torch.linalg.matrix_exp(2 * H) + shift * torch.eye(n, dtype=torch.float64)
    assert torch.allclose(G, expected, rtol=1e-12)
    assert torch.allclose(torch.linalg.eigvalsh(G).min(), torch.tensor(MIN_EIGENVALUE, dtype=torch.float64))


def test_no_shift_for_lorentzian():
    H = torch.diag(torch.tensor([-3.0, 0.5, 2.0], dtype=torch.float64)).unsqueeze(0)
    E, mu, _ = cartan_exp(H, None)
    G = assemble_metric(E, mu, lorentzian(3))
    expected = torch.diag(torch.tensor([-1.0, 1.0, 1.0], dtype=torch.float64)) * torch.exp(2 * torch.diagonal(H[0]))
    assert torch.allclose(G[0], expected, rtol=1e-12)


def test_identity_H_gives_eta():
    for sig in (lorentzian(4), Signature((1, -1, 1))):
        E, mu, _ = cartan_exp(torch.zeros(1, sig.n, sig.n, dtype=torch.float64), None)
        assert torch.equal(assemble_metric(E, mu, sig)[0], sig.eta())


def test_signature_validation():
    with pytest.raises(ValueError):
        Signature((1, 0, 1))
    with pytest.raises(ValueError):
        lorentzian(1)
    assert str(lorentzian(4)) == "(-,+,+,+)"
