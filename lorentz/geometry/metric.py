"""Metric assembly, Eq. (G_unified): G = Eᵀ η E with E = exp(H̃).

E is symmetric (the exponential of a symmetric matrix), so G = E η E.  For η = I the
paper adds the shift max(0, 0.05 − λ_min(G))·I; λ_min(G) = exp(2·min μ) exactly because
G = exp(2H̃) there.  The shift is never applied to an indefinite η.
"""

from __future__ import annotations

import torch

from lorentz.geometry.signature import Signature

MIN_EIGENVALUE = 0.05


def assemble_metric(E: torch.Tensor, mu: torch.Tensor, signature: Signature) -> torch.Tensor:
    """G: (..., n, n) from E: (..., n, n) and the eigenvalues μ: (..., n) of H̃."""
    n = signature.n
    if E.shape[-1] != n:
        raise ValueError(f"E has dimension {E.shape[-1]}, signature has {n}")
    if signature.is_riemannian:
        return eigenvalue_floor(E @ E, mu)
    eta = torch.tensor(signature.diagonal, dtype=E.dtype, device=E.device)
    return (E * eta.unsqueeze(-2)) @ E


def eigenvalue_floor(G: torch.Tensor, mu: torch.Tensor) -> torch.Tensor:
    """G + max(0, 0.05 − λ_min(G))·I for a Riemannian G = exp(2H̃): (..., n, n), λ_min(G) = exp(2·min μ)."""
    shift = torch.relu(MIN_EIGENVALUE - torch.exp(2.0 * mu.amin(dim=-1)))
    return G + shift[..., None, None] * torch.eye(G.shape[-1], dtype=G.dtype, device=G.device)


def clamped_metric(H: torch.Tensor, L: torch.Tensor | None, signature: Signature,
                   closed_form_3x3: bool | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(G: (..., n, n), μ: (..., n), s: (...)): the metric exp(H̃) η exp(H̃) of the clamped H̃ = c·H for
    H: (..., n, n), L: (...) or None, with the eigenvalues μ of H̃ and s = ‖H‖ (``symexp.cartan_exp`` then
    ``assemble_metric``).  Where the compiled loops serve the call (n ≥ 3 under a gradient, ``symexp.compiled_call``)
    the product with η runs inside them (``benchmarks/bench_assembly.py``, ``benchmarks/bench_compiled_step.py``)."""
    from lorentz.geometry.symexp import cartan_exp, compiled_call

    if H.shape[-1] != signature.n:
        raise ValueError(f"H has dimension {H.shape[-1]}, signature has {signature.n}")
    Lb = None if L is None else torch.as_tensor(L, dtype=H.dtype, device=H.device).expand(H.shape[:-2]).contiguous()
    out = compiled_call(H, Lb, closed_form_3x3, eta=signature.diagonal)
    if out is not None:
        G, mu, s = out
        return (eigenvalue_floor(G, mu) if signature.is_riemannian else G), mu, s
    E, mu, s = cartan_exp(H, Lb, closed_form_3x3)
    return assemble_metric(E, mu, signature), mu, s
