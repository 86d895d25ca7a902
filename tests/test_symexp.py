"""cartan_exp against torch.linalg.matrix_exp: forward and gradient, random and degenerate."""

import pytest
import torch
from hypothesis import given, settings, strategies as st

from lorentz.geometry.clamp import cartan_factor
from lorentz.geometry.symexp import cartan_exp, exp_divided_differences, sym_expm

# float64 tolerances: relative 1e-10 on values, 1e-8 on gradients
RTOL, ATOL = 1e-10, 1e-12
GRTOL, GATOL = 1e-8, 1e-10


def rand_sym(batch, n, scale=1.0, seed=0):
    g = torch.Generator().manual_seed(seed)
    A = scale * torch.randn(batch, n, n, generator=g, dtype=torch.float64)
    return 0.5 * (A + A.transpose(-1, -2))


def degenerate(n, seed=0):
    """H = t0·I, and H with a repeated eigenvalue pair (U diag(a, a, b, …) Uᵀ)."""
    g = torch.Generator().manual_seed(seed)
    iso = 0.7 * torch.eye(n, dtype=torch.float64)
    Q, _ = torch.linalg.qr(torch.randn(n, n, generator=g, dtype=torch.float64))
    lam = torch.linspace(-1.0, 1.0, n, dtype=torch.float64)
    lam[1] = lam[0]
    rep = Q @ torch.diag(lam) @ Q.T
    return torch.stack([iso, 0.5 * (rep + rep.T)])


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_forward_matches_matrix_exp(n):
    H = torch.cat([rand_sym(16, n, 2.0, n), degenerate(n)])
    assert torch.allclose(sym_expm(H), torch.linalg.matrix_exp(H), rtol=RTOL, atol=ATOL)
    L = torch.full((len(H),), 0.8, dtype=torch.float64)
    E, mu, s = cartan_exp(H, L)
    c = cartan_factor(torch.linalg.eigvalsh(H).abs().amax(-1), L)
    assert torch.allclose(E, torch.linalg.matrix_exp(c[:, None, None] * H), rtol=RTOL, atol=ATOL)
    assert torch.allclose(mu, c[:, None] * torch.linalg.eigvalsh(H), rtol=RTOL, atol=ATOL)


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_gradient_matches_matrix_exp_including_degenerate(n):
    H0 = torch.cat([rand_sym(8, n, 1.5, 10 + n), degenerate(n, 3)])
    W = rand_sym(len(H0), n, 1.0, 99)  # a fixed cotangent
    H1 = H0.clone().requires_grad_(True)
    (sym_expm(H1) * W).sum().backward()
    H2 = H0.clone().requires_grad_(True)
    (torch.linalg.matrix_exp(H2) * W).sum().backward()
    assert torch.isfinite(H1.grad).all()
    assert torch.allclose(H1.grad, H2.grad, rtol=GRTOL, atol=GATOL)


def test_eigh_backward_would_fail_where_ours_does_not():
    """torch.linalg.eigh's own backward is undefined at repeated eigenvalues (the reason for ours)."""
    H = (0.7 * torch.eye(3, dtype=torch.float64)).requires_grad_(True)
    lam, U = torch.linalg.eigh(H)
    (U * torch.exp(lam).unsqueeze(-2) @ U.T).sum().backward()
    assert not torch.isfinite(H.grad).all()
    H2 = (0.7 * torch.eye(3, dtype=torch.float64)).requires_grad_(True)
    sym_expm(H2).sum().backward()
    assert torch.allclose(H2.grad, torch.exp(torch.tensor(0.7, dtype=torch.float64)) * torch.ones(3, 3, dtype=torch.float64))


@pytest.mark.parametrize("n", [3, 4])
def test_clamped_gradcheck(n):
    """Whole chain incl. the clamp factor's dependence on ‖H‖ and on L, by finite differences."""
    H = rand_sym(3, n, 2.0, 5).requires_grad_(True)
    L = torch.tensor([0.5, 1.3, 6.0], dtype=torch.float64, requires_grad=True)

    def f(H, L):
        Hs = 0.5 * (H + H.transpose(-1, -2))
        E, mu, _ = cartan_exp(Hs, L)
        return E, mu

    assert torch.autograd.gradcheck(f, (H, L), eps=1e-6, atol=1e-6, rtol=1e-5)


def test_isotropic_clamp_gradient_matches_closed_form():
    """H = t·I: E = exp(c(t)·t)·I with c(t) = tanh(t/L)/(t/L + ε), so dΣE/dt = n·e^{tanh(t/L)L'}·d/dt[...]."""
    n, t, L = 3, 2.0, 1.5
    tt = torch.tensor(t, dtype=torch.float64, requires_grad=True)
    E, _, _ = cartan_exp(tt * torch.eye(n, dtype=torch.float64), torch.tensor(L, dtype=torch.float64))
    torch.diagonal(E).sum().backward()
    tt2 = torch.tensor(t, dtype=torch.float64, requires_grad=True)
    ref = n * torch.exp(cartan_factor(tt2, L) * tt2)
    ref.backward()
    assert torch.allclose(tt.grad, tt2.grad, rtol=1e-10)


@settings(max_examples=25, deadline=None)
@given(n=st.sampled_from([2, 3, 4, 6]), seed=st.integers(0, 9999), scale=st.floats(0.01, 100.0))
def test_spectral_radius_bounded_by_L(n, seed, scale):
    H = rand_sym(200, n, scale, seed)
    L = torch.rand(200, dtype=torch.float64, generator=torch.Generator().manual_seed(seed)) * 5 + 0.1
    _, mu, s = cartan_exp(H, L)
    assert (mu.abs().amax(-1) <= L).all()
    assert torch.allclose(s, torch.linalg.eigvalsh(H).abs().amax(-1))


def test_divided_differences_limits():
    mu = torch.tensor([0.3, 0.3 + 1e-9, 2.0], dtype=torch.float64)
    F = exp_divided_differences(mu)
    assert torch.allclose(torch.diagonal(F), torch.exp(mu), rtol=1e-14)
    assert torch.allclose(F[0, 1], torch.exp(torch.tensor(0.3, dtype=torch.float64)), rtol=1e-8)
    exact = (torch.exp(mu[2]) - torch.exp(mu[0])) / (mu[2] - mu[0])
    assert torch.allclose(F[0, 2], exact, rtol=1e-13)


def test_divided_differences_are_symmetric_and_the_quotient():
    """F is exactly symmetric, and where μ_i and μ_j are apart (|Δμ| > 10⁻², so the quotient loses at
    most ~10⁻¹⁴ to cancellation) it is (e^{μ_i} − e^{μ_j})/(μ_i − μ_j) to 10⁻¹³, over |μ| ≤ 12."""
    g = torch.Generator().manual_seed(5)
    mu = (torch.rand(500, 4, dtype=torch.float64, generator=g) - 0.5) * 24
    F = exp_divided_differences(mu)
    assert torch.equal(F, F.mT)
    a, b = mu.unsqueeze(-1), mu.unsqueeze(-2)
    apart = (a - b).abs() > 1e-2
    quotient = (torch.exp(a) - torch.exp(b)) / torch.where(apart, a - b, 1.0)
    torch.testing.assert_close(F[apart], quotient[apart], rtol=1e-13, atol=0)


@pytest.mark.parametrize("dtype,tol", [(torch.float64, 1e-14), (torch.float32, 1e-6)])
def test_the_closed_form_2x2_eigendecomposition_is_lapacks(dtype, tol):
    """symmetric_eigh's n = 2 closed form against torch.linalg.eigh (LAPACK): the same ascending
    eigenvalues and H = U diag(λ) Uᵀ with orthonormal U, to tol·‖H‖, on random matrices, multiples of
    the identity (the common H = t₀I), diagonal ones in either order, and entries from 1e-8 to 1e8."""
    from lorentz.geometry.symexp import symmetric_eigh

    g = torch.Generator().manual_seed(0)
    X = torch.randn(4000, 2, 2, generator=g, dtype=torch.float64)
    H = X + X.transpose(-1, -2)
    H[:100] = 3.0 * torch.eye(2, dtype=torch.float64)
    H[100:200, 0, 1] = H[100:200, 1, 0] = 0.0
    H[200:300] *= 10.0 ** torch.linspace(-8, 8, 100, dtype=torch.float64)[:, None, None]
    H = H.to(dtype)
    lam, U = symmetric_eigh(H)
    ref = torch.linalg.eigvalsh(H)
    norm = H.abs().amax(dim=(-1, -2)).clamp_min(torch.finfo(dtype).tiny)
    assert ((lam - ref).abs().amax(-1) <= tol * norm).all()
    assert (lam[..., 0] <= lam[..., 1]).all()
    rebuilt = U @ torch.diag_embed(lam) @ U.transpose(-1, -2)
    assert ((rebuilt - H).abs().amax(dim=(-1, -2)) <= 4 * tol * norm).all()
    assert ((U.transpose(-1, -2) @ U - torch.eye(2, dtype=dtype)).abs().max() <= 4 * tol)
    # and the Cartan exponential built on it is the matrix exponential
    Hs = H[:200].double()  # entries of order one (exp overflows at 1e8)
    E = cartan_exp(Hs, None)[0]
    ref_E = torch.linalg.matrix_exp(Hs)
    assert ((E - ref_E).abs().amax(dim=(-1, -2)) <= RTOL * ref_E.abs().amax(dim=(-1, -2))).all()


def _eigh_cases_3x3(dtype):
    """Random symmetric 3×3 matrices and the hard cases: a repeated eigenvalue below and above the
    third, a pair 1e-9 apart, multiples of the identity, zero, diagonal, a small spread about a large
    mean, and entries from 1e-150 to 1e150 (1e-30 to 1e30 in float32)."""
    g = torch.Generator().manual_seed(3)
    X = torch.randn(6000, 3, 3, generator=g, dtype=torch.float64)
    H = X + X.mT
    Q, _ = torch.linalg.qr(torch.randn(600, 3, 3, generator=g, dtype=torch.float64))
    for k, lam in enumerate(([1.0, 1.0, 2.0], [-3.0, 2.0, 2.0], [-3.0, 2.0, 2.0 + 1e-9])):
        H[200 * k:200 * (k + 1)] = Q[200 * k:200 * (k + 1)] @ torch.diag(torch.tensor(lam, dtype=torch.float64)) @ Q[200 * k:200 * (k + 1)].mT
    H[600:700] = 0.7 * torch.eye(3, dtype=torch.float64)
    H[700:710] = 0.0
    H[710:900] = torch.diag_embed(torch.randn(190, 3, generator=g, dtype=torch.float64))
    H[900:1100] = 1e-6 * H[900:1100] + 5.0 * torch.eye(3, dtype=torch.float64)
    top = 150.0 if dtype == torch.float64 else 30.0
    H[1100:1600] *= 10.0 ** torch.linspace(-top, top, 500, dtype=torch.float64)[:, None, None]
    return (0.5 * (H + H.mT)).to(dtype)


@pytest.mark.parametrize("dtype,tol", [(torch.float64, 64 * 2.2e-16), (torch.float32, 64 * 1.2e-7)])
def test_the_closed_form_3x3_eigendecomposition_is_lapacks(dtype, tol):
    """``_eigh_3x3`` against torch.linalg.eigh (LAPACK): the same ascending eigenvalues, and
    H = U diag(λ) Uᵀ with orthonormal U, to 64ε·‖H‖ (measured: 13ε at most), on the cases of
    ``_eigh_cases_3x3``; where eigenvalues repeat only U's span is defined, which the
    reconstruction tests."""
    from lorentz.geometry.symexp import _eigh_3x3

    H = _eigh_cases_3x3(dtype)
    lam, U = _eigh_3x3(H)
    ref = torch.linalg.eigvalsh(H.double()).to(dtype)
    norm = H.abs().amax(dim=(-1, -2)).clamp_min(torch.finfo(dtype).tiny)
    assert ((lam - ref).abs().amax(-1) <= tol * norm).all()
    assert (lam[..., :-1] <= lam[..., 1:]).all()
    assert ((H @ U - U * lam[..., None, :]).abs().amax(dim=(-1, -2)) <= tol * norm).all()
    assert (U.mT @ U - torch.eye(3, dtype=dtype)).abs().max() <= tol
    # a block-diagonal H (time decoupled: H_ti = 0) keeps U block-diagonal exactly, as LAPACK does,
    # so that such a field's G_ti is exactly 0 (tests/test_theorems.py)
    Hb = H[:3000].clone()
    Hb[:, 0, 1:] = Hb[:, 1:, 0] = 0.0
    _, Ub = _eigh_3x3(Hb)
    assert ((Ub[:, 0, :] != 0).sum(-1) == 1).all() and ((Ub[:, 1:, :] != 0).sum(-2) != 3).all()
    # H = qI (the common H = t_0·I, and H = 0): λ = q and U = I exactly, as LAPACK gives them
    q = torch.tensor([0.0, 0.3, -2.5, 1e-300], dtype=dtype)
    lam_i, U_i = _eigh_3x3(q[:, None, None] * torch.eye(3, dtype=dtype))
    assert torch.equal(lam_i, q[:, None].expand(-1, 3)) and torch.equal(U_i, torch.eye(3, dtype=dtype).expand(4, 3, 3))


def test_the_3x3_cartan_exp_takes_the_closed_form_only_under_a_gradient():
    """With a gradient to H (training) the Cartan exp runs on ``_eigh_3x3`` and agrees with the
    LAPACK path in E, μ and both gradients; without one (validation) it is the LAPACK path bit for
    bit, so that a checkpoint's validator reading does not depend on the closed form."""
    from lorentz.geometry.symexp import _CartanExp

    H0 = rand_sym(800, 3, scale=3.0, seed=31)
    H0[::8] = 0.3 * torch.eye(3, dtype=torch.float64)
    L0 = torch.full((800,), 4.0, dtype=torch.float64)
    w = torch.randn(800, 3, 3, dtype=torch.float64, generator=torch.Generator().manual_seed(32))
    E_plain, mu_plain, _ = cartan_exp(H0, L0)
    lam, U = torch.linalg.eigh(H0)
    c = cartan_factor(lam.abs().amax(-1), L0)
    mu = c[:, None] * lam
    assert torch.equal(mu_plain, mu)
    assert torch.equal(E_plain, (U * torch.exp(mu).unsqueeze(-2)) @ U.mT)
    out = {}
    for closed in (True, False):
        H, L = H0.clone().requires_grad_(True), L0.clone().requires_grad_(True)
        import lorentz.geometry.symexp as se

        keep = se.symmetric_eigh
        se.symmetric_eigh = lambda A, closed_form_3x3=False: keep(A, closed_form_3x3=closed)
        try:
            E, mu, s = _CartanExp.apply(H, L)
        finally:
            se.symmetric_eigh = keep
        (E * w).sum().backward()
        out[closed] = (E.detach(), mu.detach(), H.grad, L.grad)
    for a, b in zip(out[True], out[False]):
        torch.testing.assert_close(a, b, rtol=1e-12, atol=1e-12)
    # and the library's own choice under a gradient is the closed form: as tensor operations with
    # ``COMPILED`` off, as compiled loops (tests/test_compiled_cartan.py) otherwise
    import lorentz.geometry.symexp as se

    se.COMPILED = False
    try:
        assert torch.equal(cartan_exp(H0.clone().requires_grad_(True), L0)[0].detach(), out[True][0])
    finally:
        se.COMPILED = True
    torch.testing.assert_close(cartan_exp(H0.clone().requires_grad_(True), L0)[0].detach(), out[True][0],
                               rtol=1e-12, atol=1e-12)


def test_the_3x3_cartan_exp_takes_the_eigendecomposition_it_is_told():
    """``closed_form_3x3`` overrides the default (a planner's table build takes the closed form without a
    gradient): True gives the closed form's E without a gradient, equal to LAPACK's to 1e-12; False keeps
    LAPACK under a gradient; None is the default (LAPACK here, no gradient)."""
    H0 = rand_sym(500, 3, scale=3.0, seed=41)
    H0[::7] = 0.3 * torch.eye(3, dtype=torch.float64)
    L0 = torch.full((500,), 4.0, dtype=torch.float64)
    lapack, _, _ = cartan_exp(H0, L0)
    closed, _, _ = cartan_exp(H0, L0, closed_form_3x3=True)
    assert not torch.equal(closed, lapack)  # another algorithm ran
    torch.testing.assert_close(closed, lapack, rtol=1e-12, atol=1e-12)
    assert torch.equal(cartan_exp(H0, L0, closed_form_3x3=None)[0], lapack)
    assert torch.equal(cartan_exp(H0, L0, closed_form_3x3=False)[0], lapack)
    import lorentz.geometry.symexp as se

    se.COMPILED = False  # the tensor path; the compiled loops after the same LAPACK call: tests/test_compiled_cartan.py
    try:
        graded = cartan_exp(H0.clone().requires_grad_(True), L0, closed_form_3x3=False)[0]
    finally:
        se.COMPILED = True
    assert torch.equal(graded.detach(), lapack)


def test_the_closed_form_2x2_cartan_exp_is_the_eigendecomposition_path():
    """n = 2 runs in closed form (``_cartan_exp_2x2``, autograd); the eigendecomposition path
    (``_CartanExp``, Daleckii–Krein backward) is a second implementation of the same map.  They
    agree in E, μ, ‖H‖ and in the gradients to H and L, including at H = m·I (for E; the μ gradient
    there is a subgradient), over ‖H‖ up to ~40 with planar2d's L = 12.  Where G's eigenvalues
    differ by e^{±12} on the axes (H diagonal) the small entry of E keeps its relative precision."""
    from lorentz.geometry.symexp import _CartanExp

    H0 = rand_sym(600, 2, scale=8.0, seed=21)
    H0[::6] = 0.3 * torch.eye(2, dtype=torch.float64)
    H0[1::6, 0, 1] = H0[1::6, 1, 0] = 0.0
    L0 = torch.full((600,), 12.0, dtype=torch.float64)
    w = torch.randn(600, 2, 2, dtype=torch.float64, generator=torch.Generator().manual_seed(22))
    out = {}
    for name, f in (("closed", cartan_exp), ("eigh", _CartanExp.apply)):
        H, L = H0.clone().requires_grad_(True), L0.clone().requires_grad_(True)
        E, mu, s = f(H, L)
        (E * w).sum().backward()
        # H is symmetric: only the gradient's symmetric part is defined (the closed form reads
        # H₀₁ and H₁₀ as their mean, the eigendecomposition path leaves the asymmetric part of Ē)
        out[name] = (E.detach(), mu.detach(), s.detach(), 0.5 * (H.grad + H.grad.mT), L.grad)
    for a, b in zip(out["closed"], out["eigh"]):
        scale = b.abs().flatten(1).amax(-1).clamp_min(1e-300) if b.dim() > 1 else b.abs().clamp_min(1e-300)
        err = (a - b).abs().flatten(1).amax(-1) if b.dim() > 1 else (a - b).abs()
        assert (err / scale).max() <= 1e-11
    E = out["closed"][0][1::6]
    c = cartan_factor(out["closed"][2][1::6], 12.0)
    exact = torch.exp(c[:, None] * torch.diagonal(H0[1::6], dim1=-2, dim2=-1))
    torch.testing.assert_close(torch.diagonal(E, dim1=-2, dim2=-1), exact, rtol=1e-14, atol=0)
    assert bool((E[:, 0, 1] == 0).all())
