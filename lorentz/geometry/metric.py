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
        G = E @ E
        lam_min = torch.exp(2.0 * mu.amin(dim=-1))
        shift = torch.relu(MIN_EIGENVALUE - lam_min)
        return G + shift[..., None, None] * torch.eye(n, dtype=E.dtype, device=E.device)
    eta = torch.tensor(signature.diagonal, dtype=E.dtype, device=E.device)
    return (E * eta.unsqueeze(-2)) @ E
