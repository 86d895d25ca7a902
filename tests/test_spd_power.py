"""spd_power: G^p of symmetric positive-definite matrices and its Daleckii–Krein backward.

Exact facts: G¹ = G, G² = G·G, (G^{1/2})² = G, G^p G^q = G^{p+q}, scipy's fractional_matrix_power,
d/dt (I + tS)^p at t = 0 is p·S (eigenvalues all equal: torch.linalg.eigh's backward is not finite
there), and the gradient against finite differences (torch.autograd.gradcheck)."""

import numpy as np
import pytest
import scipy.linalg
import torch

from lorentz.geometry.spd_power import spd_power

# float64 throughout: eigendecomposition and recomposition of well-conditioned 6×6 matrices agree
# with the products to ~1e-13 relative; 1e-11 leaves room for condition numbers up to ~1e2
RTOL = 1e-11


def spd(n: int, batch: int, seed: int, cond: float = 30.0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    Q, _ = torch.linalg.qr(torch.randn(batch, n, n, generator=g, dtype=torch.float64))
    lam = torch.exp(torch.rand(batch, n, generator=g, dtype=torch.float64) * np.log(cond))
    return (Q * lam.unsqueeze(-2)) @ Q.transpose(-1, -2)


def test_integer_and_half_powers_match_products():
    G = spd(6, 8, 0)
    scale = G.abs().amax()
    assert torch.allclose(spd_power(G, 1.0), G, rtol=0, atol=RTOL * scale)
    assert torch.allclose(spd_power(G, 2.0), G @ G, rtol=0, atol=RTOL * scale**2)
    assert torch.allclose(spd_power(G, 3), torch.linalg.matrix_power(G, 3), rtol=0, atol=RTOL * scale**3)
    root = spd_power(G, 0.5)
    assert torch.allclose(root @ root, G, rtol=0, atol=RTOL * scale)
    assert torch.allclose(spd_power(G, 0.0), torch.eye(6, dtype=G.dtype).expand_as(G), rtol=0, atol=RTOL)


def test_powers_add_and_agree_with_scipy():
    G = spd(5, 4, 1)
    a, b = spd_power(G, 1.5), spd_power(G, 0.7)
    assert torch.allclose(a @ b, spd_power(G, 2.2), rtol=RTOL * 100, atol=0)
    for k in range(len(G)):
        ref = scipy.linalg.fractional_matrix_power(G[k].numpy(), 1.5)
        np.testing.assert_allclose(a[k].numpy(), np.real(ref), rtol=1e-9, atol=0)


def test_gradient_matches_finite_differences():
    X = torch.randn(3, 4, 4, dtype=torch.float64, generator=torch.Generator().manual_seed(2))

    def f(X):  # a symmetric positive-definite parametrisation of G
        return spd_power(X @ X.transpose(-1, -2) + torch.eye(4, dtype=X.dtype), 1.5)

    assert torch.autograd.gradcheck(f, (X.requires_grad_(),), eps=1e-6, atol=1e-7, rtol=1e-6)


def test_gradient_at_repeated_eigenvalues():
    """(I + tS)^p = I + p t S + O(t²): the gradient of ⟨W, G^p⟩ at G = I is p·sym(W), finite although
    every eigenvalue is the same (eigh's own backward divides by their differences there)."""
    p = 1.5
    G = (2.0 * torch.eye(3, dtype=torch.float64)).requires_grad_()
    W = torch.tensor([[1.0, 2.0, 0.0], [0.5, -1.0, 3.0], [0.0, 1.0, 2.0]], dtype=torch.float64)
    (spd_power(G, p) * W).sum().backward()
    expected = p * 2.0 ** (p - 1) * 0.5 * (W + W.T)
    assert torch.isfinite(G.grad).all()
    assert torch.allclose(G.grad, expected, rtol=0, atol=1e-13)


def test_refuses_what_is_not_positive_definite_or_square():
    with pytest.raises(ValueError, match="positive-definite"):
        spd_power(torch.diag(torch.tensor([1.0, -1.0], dtype=torch.float64)), 1.5)
    with pytest.raises(ValueError, match="square"):
        spd_power(torch.ones(2, 3, dtype=torch.float64), 1.5)
    with pytest.raises(ValueError, match="finite"):
        spd_power(torch.eye(2, dtype=torch.float64), float("nan"))
