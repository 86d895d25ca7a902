"""Real power of a symmetric positive-definite matrix, from one eigendecomposition.

For SPD G = U diag(λ) Uᵀ (λ > 0) and a real p, with ν = log λ:

    G^p = U diag(e^{pν}) Uᵀ

The backward pass is the Daleckii–Krein formula Ḡ = U (F ∘ (Uᵀ sym(Ē) U)) Uᵀ with the divided
differences of f(λ) = λ^p,

    F_ij = (λ_i^p − λ_j^p)/(λ_i − λ_j) = p · D(pν)_ij / D(ν)_ij,   F_ii = p λ_i^{p−1},

where D(μ)_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j) is ``exp_divided_differences`` (numerator and
denominator both divided by ν_i − ν_j): finite and exact to rounding where eigenvalues coincide
(G = I, or the isotropic free space of a pull-back metric), where torch.linalg.eigh's own backward
divides by λ_i − λ_j.  For integer p, ``torch.linalg.matrix_power`` gives the same matrix by
products; this is for the powers between.
"""

from __future__ import annotations

import math

import torch

from lorentz.geometry.symexp import exp_divided_differences


class _SPDPower(torch.autograd.Function):
    @staticmethod
    def forward(ctx, G, p: float):
        lam, U = torch.linalg.eigh(G)
        if not bool((lam > 0).all()):
            raise ValueError("spd_power needs a positive-definite matrix (an eigenvalue is <= 0)")
        nu = torch.log(lam)
        out = (U * torch.exp(p * nu).unsqueeze(-2)) @ U.transpose(-1, -2)
        ctx.p = p
        ctx.save_for_backward(nu, U)
        return out

    @staticmethod
    def backward(ctx, gout):
        nu, U = ctx.saved_tensors
        p = ctx.p
        F = p * exp_divided_differences(p * nu) / exp_divided_differences(nu)
        Ut = U.transpose(-1, -2)
        sym = 0.5 * (gout + gout.transpose(-1, -2))
        return U @ (F * (Ut @ sym @ U)) @ Ut, None


def spd_power(G: torch.Tensor, p: float) -> torch.Tensor:
    """G^p: (..., n, n) for symmetric positive-definite G: (..., n, n) and real p (module doc);
    differentiable in G.  ValueError where G has an eigenvalue <= 0."""
    if G.shape[-1] != G.shape[-2]:
        raise ValueError(f"G must be square, got shape {tuple(G.shape)}")
    p = float(p)
    if not math.isfinite(p):
        raise ValueError(f"the power must be finite, not {p}")
    return _SPDPower.apply(G, p)
