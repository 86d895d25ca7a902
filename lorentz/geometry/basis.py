"""The fixed basis {X_k} of Sym(n) from the paper and the map t ↦ H = Σ t_k X_k.

Order of the m = n(n+1)/2 basis matrices:
  k = 0            X_0 = I                                   (trace)
  k = 1 … n−1      X_k = diag(1, …, 1, −k, 0, …, 0)  (k ones)  (traceless diagonals)
  k = n … m−1      E_ij + E_ji for i < j, row-major          (off-diagonal shear)
The identity coefficient is made positive, t_0 = softplus(t_0^raw) + 1e-6, so that
tr H = n·t_0 > 0 (every other X_k is traceless).
"""

from __future__ import annotations

import functools

import torch
import torch.nn.functional as F

T0_FLOOR = 1e-6


def sym_dim(n: int) -> int:
    """m = dim Sym(n) = n(n+1)/2."""
    return n * (n + 1) // 2


@functools.lru_cache(maxsize=None)
def _basis_cpu(n: int) -> torch.Tensor:
    m = sym_dim(n)
    X = torch.zeros(m, n, n, dtype=torch.float64)
    X[0] = torch.eye(n, dtype=torch.float64)
    for k in range(1, n):
        X[k, torch.arange(k), torch.arange(k)] = 1.0
        X[k, k, k] = -float(k)
    idx = n
    for i in range(n):
        for j in range(i + 1, n):
            X[idx, i, j] = 1.0
            X[idx, j, i] = 1.0
            idx += 1
    return X


def sym_basis(n: int, dtype: torch.dtype = torch.float64, device=None) -> torch.Tensor:
    """The basis X: (m, n, n)."""
    if n < 1:
        raise ValueError("n must be >= 1")
    return _basis_cpu(n).to(dtype=dtype, device=device)


def positive_trace(raw: torch.Tensor) -> torch.Tensor:
    """Coefficients t: (..., m) from raw MLP outputs (..., m): t_0 = softplus(raw_0) + 1e-6."""
    t0 = F.softplus(raw[..., :1]) + T0_FLOOR
    return torch.cat([t0, raw[..., 1:]], dim=-1)


def assemble(t: torch.Tensor, n: int) -> torch.Tensor:
    """H = Σ_k t_k X_k.  t: (..., m) → H: (..., n, n), in t's dtype."""
    if t.shape[-1] != sym_dim(n):
        raise ValueError(f"expected {sym_dim(n)} coefficients for n={n}, got {t.shape[-1]}")
    X = sym_basis(n, dtype=t.dtype, device=t.device)
    return torch.einsum("...k,kij->...ij", t, X)
