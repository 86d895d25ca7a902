import pytest
import torch
from hypothesis import given, settings, strategies as st

from lorentz.geometry.basis import assemble, positive_trace, sym_basis, sym_dim

NS = [2, 3, 4, 6]


@pytest.mark.parametrize("n", NS)
def test_basis_spans_sym_n_and_is_independent(n):
    X = sym_basis(n)
    assert X.shape == (sym_dim(n), n, n) == (n * (n + 1) // 2, n, n)
    assert torch.equal(X, X.transpose(-1, -2))
    # rank m in the n² flattening = linearly independent; m = dim Sym(n) → spans Sym(n)
    assert torch.linalg.matrix_rank(X.reshape(len(X), -1)) == sym_dim(n)
    # a random symmetric matrix is reproduced exactly by least squares in the basis
    A = torch.randn(n, n, dtype=torch.float64)
    S = A + A.T
    coef = torch.linalg.lstsq(X.reshape(len(X), -1).T, S.reshape(-1, 1)).solution
    assert torch.allclose(assemble(coef.flatten(), n), S, atol=1e-12)


@pytest.mark.parametrize("n", NS)
def test_basis_layout_matches_paper(n):
    X = sym_basis(n)
    assert torch.equal(X[0], torch.eye(n, dtype=torch.float64))
    for k in range(1, n):
        expected = torch.zeros(n, dtype=torch.float64)
        expected[:k] = 1.0
        expected[k] = -k
        assert torch.equal(X[k], torch.diag(expected))
        assert X[k].trace() == 0
    offs = X[n:]
    assert len(offs) == n * (n - 1) // 2
    assert all(o.trace() == 0 and o.abs().sum() == 2 and torch.diagonal(o).abs().sum() == 0 for o in offs)


@settings(max_examples=40, deadline=None)
@given(n=st.sampled_from(NS), seed=st.integers(0, 10_000), scale=st.floats(0.01, 50.0))
def test_trace_is_n_t0_and_positive(n, seed, scale):
    g = torch.Generator().manual_seed(seed)
    raw = scale * torch.randn(5, sym_dim(n), generator=g, dtype=torch.float64)
    raw[0, 0] = -scale * 40  # deep in softplus' tail: t0 still > 0
    t = positive_trace(raw)
    H = assemble(t, n)
    tr = torch.diagonal(H, dim1=-2, dim2=-1).sum(-1)
    assert torch.allclose(tr, n * t[:, 0], rtol=1e-12, atol=1e-12)
    assert (t[:, 0] > 0).all() and (tr > 0).all()
    assert torch.equal(t[:, 1:], raw[:, 1:])


def test_assemble_rejects_wrong_coefficient_count():
    with pytest.raises(ValueError, match="coefficients"):
        assemble(torch.zeros(5), 3)
