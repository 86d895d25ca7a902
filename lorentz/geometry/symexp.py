"""Exponential of a clamped symmetric matrix from one eigendecomposition.

For symmetric H = U diag(λ) Uᵀ (float64) and a clamp scale L (or none):

    s  = max_i |λ_i|                        spectral norm
    c  = tanh(s/L)/(s/L + ε)                Cartan factor (c = 1 without a clamp)
    μ  = c·λ                                eigenvalues of H̃ = c·H
    E  = exp(H̃) = U diag(e^μ) Uᵀ

The backward pass is the Daleckii–Krein formula,
    H̃̄ = U (F ∘ (Uᵀ Ē U) + diag(μ̄)) Uᵀ,   F_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j),
with the divided difference written as e^{max(μ_i,μ_j)}·(1 − e^{−d})/d, d = |μ_i − μ_j|, so it
is exact and finite when eigenvalues coincide (H = t_0·I is the common case).  The clamp
contributes H̄ = c·H̃̄ + (∂c/∂s)⟨H̃̄, H⟩·∂s/∂H, where ∂s/∂H averages sign(λ_i) u_i u_iᵀ
over the eigenvalues that attain the norm (a symmetric subgradient when the top
eigenvalue is repeated).  Unlike torch.linalg.eigh's own backward, nothing divides by
λ_i − λ_j.
"""

from __future__ import annotations

import torch

from lorentz.geometry.clamp import EPS, cartan_factor, cartan_factor_derivatives


def exp_divided_differences(mu: torch.Tensor) -> torch.Tensor:
    """F: (..., n, n), F_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j), F_ii = e^{μ_i}, for μ: (..., n).

    Written as e^{max(μ_i, μ_j)}·(1 − e^{−d})/d with d = |μ_i − μ_j| and 1 − e^{−d} = −expm1(−d):
    exactly symmetric, no intermediate above e^{max μ}, accurate to rounding as d → 0 (the limit 1
    at d = 0), and 3× faster than the e^{(μ_i+μ_j)/2}·sinh(d/2)/(d/2) it replaces (1.6 against
    4.8 ms at 9,600 3×3 matrices, float64, one thread)."""
    a = mu.unsqueeze(-1)
    b = mu.unsqueeze(-2)
    d = (a - b).abs()
    same = d == 0
    q = torch.where(same, 1.0, -torch.expm1(-d) / torch.where(same, 1.0, d))
    return torch.exp(torch.maximum(a, b)) * q


def symmetric_eigh(H: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(λ: (..., n) ascending, U: (..., n, n) orthonormal columns) with H = U diag(λ) Uᵀ, for
    symmetric H: (..., n, n).  n = 2 in closed form: with m = (a + c)/2, d = (a − c)/2, ρ = hypot(d, b)
    and θ = atan2(b, d)/2, λ = m ∓ ρ with eigenvectors (−sin θ, cos θ) and (cos θ, sin θ) — backward
    stable as LAPACK's (errors of order ε‖H‖), and 7× faster than its per-matrix call at 15,360
    matrices; other n: torch.linalg.eigh."""
    if H.shape[-1] != 2:
        return torch.linalg.eigh(H)
    a, b, c = H[..., 0, 0], H[..., 0, 1], H[..., 1, 1]
    m, d = 0.5 * (a + c), 0.5 * (a - c)
    rho = torch.hypot(d, b)
    theta = 0.5 * torch.atan2(b, d)
    cs, sn = torch.cos(theta), torch.sin(theta)
    lam = torch.stack([m - rho, m + rho], -1)
    U = torch.stack([torch.stack([-sn, cs], -1), torch.stack([cs, sn], -1)], -2)
    return lam, U


class _CartanExp(torch.autograd.Function):
    @staticmethod
    def forward(ctx, H, L):
        lam, U = symmetric_eigh(H)
        s = lam.abs().amax(dim=-1)
        if L is None:
            c = torch.ones_like(s)
        else:
            c = cartan_factor(s, L)
        mu = c.unsqueeze(-1) * lam
        E = (U * torch.exp(mu).unsqueeze(-2)) @ U.transpose(-1, -2)
        ctx.has_L = L is not None
        ctx.save_for_backward(H, lam, U, s, c, mu, L if L is not None else s)
        ctx.mark_non_differentiable(s)
        return E, mu, s

    @staticmethod
    def backward(ctx, gE, gmu, _gs):
        H, lam, U, s, c, mu, L = ctx.saved_tensors
        Ut = U.transpose(-1, -2)
        inner = torch.zeros_like(H)
        if gE is not None:
            inner = exp_divided_differences(mu) * (Ut @ gE @ U)
        if gmu is not None:
            inner = inner + torch.diag_embed(gmu)
        gHt = U @ inner @ Ut  # gradient w.r.t. H̃
        if not ctx.has_L:
            return gHt, None
        proj = (gHt * H).sum(dim=(-1, -2))  # ⟨H̃̄, H⟩
        dc_ds, dc_dL = cartan_factor_derivatives(s, L, EPS)
        tol = 64.0 * torch.finfo(lam.dtype).eps * s.clamp_min(torch.finfo(lam.dtype).tiny)
        top = (lam.abs() >= (s - tol).unsqueeze(-1)).to(lam.dtype)
        weights = top * torch.sign(lam) / top.sum(dim=-1, keepdim=True)
        ds_dH = (U * weights.unsqueeze(-2)) @ Ut
        gH = c[..., None, None] * gHt + (dc_ds * proj)[..., None, None] * ds_dH
        gL = dc_dL * proj if ctx.needs_input_grad[1] else None
        return gH, gL


def _sinhc(x: torch.Tensor) -> torch.Tensor:
    """sinh(x)/x, by its Taylor series near 0 (both branches finite, so autograd through the
    ``where`` is too)."""
    small = x.abs() < 1e-3
    xs = torch.where(small, torch.ones_like(x), x)
    x2 = x * x
    return torch.where(small, 1.0 + x2 / 6.0 + x2 * x2 / 120.0, torch.sinh(xs) / xs)


def _cartan_exp_2x2(H: torch.Tensor, L: torch.Tensor | None):
    """``cartan_exp`` for n = 2 in closed form, differentiated by autograd.

    With m = (H₀₀ + H₁₁)/2, d = (H₀₀ − H₁₁)/2, b = (H₀₁ + H₁₀)/2 and ρ = √(d² + b²) the eigenvalues
    are m ∓ ρ, ‖H‖ = |m| + ρ, and with x = cρ, e = e^{cm}

        exp(cH) = e·[cosh x·I + sinh x·(H − m I)/ρ],   sinh x/ρ = c·sinhc(x)

    finite and smooth where H = m·I.  The diagonal entry whose two terms would cancel (E₀₀ for
    d < 0, E₁₁ for d > 0) is written e·[e^{−x} + c·sinhc(x)·b²/(ρ + |d|)] instead, the same value
    (cosh x − sinh x·|d|/ρ, with ρ − |d| = b²/(ρ + |d|)) without the loss: the small eigenvalue of E
    keeps its relative precision when the two differ by e^{2L} (planar2d's L = 12).  ρ carries
    the smallest normal number under the root so that its gradient at H = m·I is 0, the symmetric
    subgradient of ‖H‖ that ``_CartanExp`` uses there.  3× faster than the eigendecomposition
    and its Daleckii–Krein backward (forward and backward, 15,360 matrices, float64)."""
    a, c, b = H[..., 0, 0], H[..., 1, 1], 0.5 * (H[..., 0, 1] + H[..., 1, 0])
    m, d = 0.5 * (a + c), 0.5 * (a - c)
    rho = torch.sqrt(d * d + b * b + torch.finfo(H.dtype).tiny)
    s = m.abs() + rho
    cf = torch.ones_like(s) if L is None else cartan_factor(s, L)
    x = cf * rho
    e = torch.exp(cf * m)
    k = cf * _sinhc(x)  # sinh(x)/ρ
    ch = torch.cosh(x)
    small = torch.exp(-x) + k * b * b / (rho + d.abs())
    e00 = e * torch.where(d >= 0, ch + k * d, small)
    e11 = e * torch.where(d <= 0, ch - k * d, small)
    e01 = e * k * b
    E = torch.stack([torch.stack([e00, e01], -1), torch.stack([e01, e11], -1)], -2)
    return E, torch.stack([cf * (m - rho), cf * (m + rho)], -1), s.detach()


def cartan_exp(H: torch.Tensor, L: torch.Tensor | None = None):
    """E = exp(c·H) for symmetric H: (..., n, n); L: (...) or None (no clamp).

    Returns (E: (..., n, n), μ: (..., n) eigenvalues of H̃ ascending, s: (...) = ‖H‖).
    n = 2 in closed form (``_cartan_exp_2x2``); other n from one eigendecomposition.
    """
    if H.shape[-1] != H.shape[-2]:
        raise ValueError(f"H must be square, got shape {tuple(H.shape)}")
    if L is not None:
        L = torch.as_tensor(L, dtype=H.dtype, device=H.device).expand(H.shape[:-2]).contiguous()
    if H.shape[-1] == 2:
        return _cartan_exp_2x2(H, L)
    return _CartanExp.apply(H, L)


def sym_expm(H: torch.Tensor) -> torch.Tensor:
    """exp(H) for symmetric H: (..., n, n), with the stable backward."""
    return cartan_exp(H, None)[0]
