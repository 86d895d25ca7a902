"""The compiled clamped exponential (``lorentz.geometry.compiled_cartan``) against the tensor path
(``symexp._CartanExp`` after the same eigendecomposition: the 3×3 closed form ``_eigh_3x3`` or LAPACK's): values
and gradients for n = 3, 4 and 6, degenerate spectra, exact zeros, shapes, which calls take it, and
``metric.clamped_metric`` for both signatures.

Tolerances (float64): values and gradients to 1e-12 relative (measured ≤ 3e-14 entrywise, ≤ 3e-15 of the largest
entry: the same operations in the same order, libm's transcendental functions against torch's vectorised ones)."""

import contextlib

import pytest
import torch

import lorentz.geometry.symexp as symexp
from lorentz.geometry.compiled_cartan import CompiledCartanExp, takes_compiled
from lorentz.geometry.symexp import cartan_exp

RTOL, ATOL = 1e-12, 1e-12


def spectra(n_matrices: int = 600, seed: int = 0, n: int = 3) -> torch.Tensor:
    """Random symmetric n×n H (scales 10⁻³ to 10) with every awkward case mixed in: H = qI (q = 0 too), a
    repeated eigenvalue pair either side of the others, a block-diagonal H (H_0i = 0), a diagonal H, entries of
    10¹⁵⁰ and 10⁻¹⁵⁰."""
    g = torch.Generator().manual_seed(seed)
    A = torch.randn(n_matrices, n, n, dtype=torch.float64, generator=g)
    H = 0.5 * (A + A.mT) * torch.logspace(-3, 1, n_matrices, dtype=torch.float64)[:, None, None]
    Q, _ = torch.linalg.qr(torch.randn(n, n, dtype=torch.float64, generator=g))
    I = torch.eye(n, dtype=torch.float64)
    low = torch.linspace(-1.1, 1.7, n, dtype=torch.float64)
    low[1] = low[0]
    high = torch.linspace(-0.9, 1.3, n, dtype=torch.float64)
    high[-2] = high[-1]
    block = torch.zeros(n, n, dtype=torch.float64)
    block[0, 0] = -1.0
    block[1:, 1:] = 0.5 * (A[0, 1:, 1:] + A[0, 1:, 1:].T)
    special = [0.7 * I, 0.0 * I, -2.0 * I, Q @ torch.diag(low) @ Q.T, Q @ torch.diag(high) @ Q.T, block,
               torch.diag(torch.linspace(-3.0, 2.0, n, dtype=torch.float64)), 1e150 * H[0], 1e-150 * H[1]]
    for k, S in enumerate(special):
        H[7 * k] = 0.5 * (S + S.T)
    return H


def run(f, H0, L0, with_mu: bool = True):
    """(E, μ, s, ∂/∂H, ∂/∂L) of Σ E∘W (+ Σ μ∘w) under f(H, L)."""
    g = torch.Generator().manual_seed(99)
    W = torch.randn(H0.shape, dtype=torch.float64, generator=g)
    w = torch.randn(H0.shape[:-1], dtype=torch.float64, generator=g)
    H = H0.clone().requires_grad_(True)
    L = None if L0 is None else L0.clone().requires_grad_(True)
    E, mu, s = f(H, L)
    ((E * W).sum() + ((mu * w).sum() if with_mu else 0.0)).backward()
    return E.detach(), mu.detach(), s, H.grad, None if L is None else L.grad


@contextlib.contextmanager
def tensor_path():
    saved = symexp.COMPILED
    symexp.COMPILED = False
    try:
        yield
    finally:
        symexp.COMPILED = saved


def tensor_closed_form(H, L, closed: bool = True):
    with tensor_path():
        return cartan_exp(H, L, None if closed else False)


@pytest.mark.parametrize("n,closed", [(3, True), (3, False), (4, True), (6, True)])
@pytest.mark.parametrize("clamp", ["radial", "none"])
@pytest.mark.parametrize("with_mu", [True, False])
def test_the_compiled_loops_are_the_tensor_paths(n, closed, clamp, with_mu):
    """After the same eigendecomposition (3×3: the closed form, or LAPACK's where asked; n ≥ 4: LAPACK's) the
    compiled loops give the tensor path's E, μ, s and gradients."""
    H0 = spectra(n=n)
    scale = H0.abs().amax(dim=(-1, -2)).clamp_min(1e-300)
    L0 = None if clamp == "none" else 0.5 + 6.0 * torch.rand(len(H0), dtype=torch.float64,
                                                               generator=torch.Generator().manual_seed(3))
    if L0 is None:  # unclamped: keep exp(H) finite (the 10¹⁵⁰ matrix would overflow either path)
        H0 = H0 / scale[:, None, None].clamp_min(1.0)
    a = run(lambda H, L: CompiledCartanExp.apply(H, L, closed), H0, L0, with_mu)
    b = run(lambda H, L: tensor_closed_form(H, L, closed), H0, L0, with_mu)
    for name, x, y in zip(("E", "mu", "s", "dH", "dL"), a, b):
        if y is None:
            assert x is None, name
            continue
        assert torch.isfinite(x).all(), name
        torch.testing.assert_close(x, y, rtol=RTOL, atol=ATOL, msg=name)


def test_the_compiled_gradient_is_the_derivative():
    """Finite differences of the whole chain, the clamp's dependence on ‖H‖ and on L included."""
    g = torch.Generator().manual_seed(5)
    A = 2.0 * torch.randn(4, 3, 3, dtype=torch.float64, generator=g)
    H = (0.5 * (A + A.mT)).requires_grad_(True)
    L = torch.tensor([0.5, 1.3, 6.0, 2.0], dtype=torch.float64, requires_grad=True)

    def f(H, L):
        E, mu, _ = CompiledCartanExp.apply(0.5 * (H + H.mT), L, True)
        return E, mu

    assert torch.autograd.gradcheck(f, (H, L), eps=1e-6, atol=1e-6, rtol=1e-5)


def test_exact_cases_stay_exact():
    """H = qI gives E = e^{cq}·I and μ = cq exactly; a block-diagonal H (no time–space entries) gives E_0i = 0
    exactly, as the tensor path does (a static field's G_ti stays 0)."""
    q = torch.tensor([0.0, 0.3, -2.5], dtype=torch.float64)
    H = (q[:, None, None] * torch.eye(3, dtype=torch.float64)).requires_grad_(True)
    L = torch.full((3,), 4.0, dtype=torch.float64)
    E, mu, _ = CompiledCartanExp.apply(H, L, True)
    c = torch.tanh(q.abs() / 4.0) / (q.abs() / 4.0 + 1e-12)
    c = torch.where(q == 0, torch.tanh(torch.zeros(())) / 1e-12, c)
    assert torch.equal(mu, (c * q)[:, None].expand(-1, 3))
    assert torch.equal(E, torch.exp(c * q)[:, None, None] * torch.eye(3, dtype=torch.float64))
    B = torch.tensor([[[-1.0, 0, 0], [0, 0.3, 0.2], [0, 0.2, 0.5]]], dtype=torch.float64).requires_grad_(True)
    E, _, _ = CompiledCartanExp.apply(B, torch.full((1,), 4.0, dtype=torch.float64), True)
    assert (E[0, 0, 1:] == 0).all() and (E[0, 1:, 0] == 0).all()


def test_cartan_exp_takes_the_compiled_loops_under_a_gradient_only():
    """Training's calls (a gradient to H, plain float64 CPU tensors, no dispatch mode) take the compiled loops, in
    any batch shape, with the eigendecomposition the tensor path would take; calls without a gradient keep
    LAPACK's tensor path, a dispatch mode and ``COMPILED = False`` the tensor path; n = 2 keeps its closed form."""
    H0 = spectra(96, seed=7).reshape(4, 24, 3, 3)
    L0 = torch.full((4, 24), 3.0, dtype=torch.float64)
    calls = []
    keep = CompiledCartanExp.apply

    def counted(*a):
        calls.append((a[0].shape, a[2]))
        return keep(*a)

    CompiledCartanExp.apply = counted
    try:
        E, mu, s = cartan_exp(H0.clone().requires_grad_(True), L0)
        assert calls == [(torch.Size([96, 3, 3]), True)] and E.shape == (4, 24, 3, 3) and mu.shape == (4, 24, 3)
        assert s.shape == (4, 24)
        cartan_exp(H0.clone().requires_grad_(True), L0, closed_form_3x3=False)  # LAPACK asked for
        assert calls[-1] == (torch.Size([96, 3, 3]), False)
        cartan_exp(spectra(70, n=4).requires_grad_(True), None)
        assert calls[-1] == (torch.Size([70, 4, 4]), True) and len(calls) == 3
        with torch.no_grad():
            lapack = cartan_exp(H0, L0)[0]
        assert torch.equal(lapack, cartan_exp(H0, L0, closed_form_3x3=False)[0])
        with tensor_path():
            cartan_exp(H0.clone().requires_grad_(True), L0)
        from torch.utils.flop_counter import FlopCounterMode

        with FlopCounterMode(display=False):
            cartan_exp(H0.clone().requires_grad_(True), L0)
        cartan_exp(torch.eye(2, dtype=torch.float64).expand(5, 2, 2).clone().requires_grad_(True), None)
        assert len(calls) == 3
    finally:
        CompiledCartanExp.apply = keep
    assert takes_compiled(H0.clone().requires_grad_(True), L0)
    assert not takes_compiled(H0.clone().float().requires_grad_(True), L0)
    assert not takes_compiled(H0.reshape(-1, 9).requires_grad_(True), None)


@pytest.mark.parametrize("n", [3, 4, 6])
@pytest.mark.parametrize("signature", ["lorentzian", "riemannian"])
def test_the_compiled_metric_is_the_tensor_paths(signature, n):
    """``clamped_metric`` under a gradient (G = E η E inside the compiled loops, then the Riemannian floor) against
    ``cartan_exp`` and ``assemble_metric`` as tensor operations: G, μ and the gradients to H and L; without a
    gradient it is that path bit for bit."""
    from lorentz.geometry.metric import assemble_metric, clamped_metric
    from lorentz.geometry.signature import from_name

    sig = from_name(signature, n)
    H0 = spectra(300, seed=11, n=n)
    L0 = 0.5 + 6.0 * torch.rand(len(H0), dtype=torch.float64, generator=torch.Generator().manual_seed(12))

    def compiled(H, L):
        return clamped_metric(H, L, sig)

    def tensor(H, L):
        with tensor_path():
            E, mu, s = cartan_exp(H, L)
            return assemble_metric(E, mu, sig), mu, s

    a, b = run(compiled, H0, L0), run(tensor, H0, L0)
    for name, x, y in zip(("G", "mu", "s", "dH", "dL"), a, b):
        assert torch.isfinite(x).all(), name
        torch.testing.assert_close(x, y, rtol=RTOL, atol=ATOL, msg=name)
    with torch.no_grad():
        E, mu, _ = cartan_exp(H0, L0)
        assert torch.equal(clamped_metric(H0, L0, sig)[0], assemble_metric(E, mu, sig))
