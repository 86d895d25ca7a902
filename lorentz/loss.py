"""Path cost, Eq. (pathcost), and the causal contrastive loss, Eq. (loss).

A path is (K+1, n) points p_0 … p_K; with δ_i = p_{i+1} − p_i and m_i = (p_i + p_{i+1})/2,

    cost = Σ_i sqrt(|δ_iᵀ G(m_i) δ_i| + ε),   ε = 1e-12

(ε only keeps the gradient finite on exactly null segments).  The loss is

    𝓛 = mean(pos)/(mean(neg) + 0.1) + 0.001·mean(pos).
"""

from __future__ import annotations

from typing import Callable

import torch

COST_EPS = 1e-12
RATIO_OFFSET = 0.1
ANCHOR = 1e-3


def midpoints_and_steps(paths: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """paths: (P, K+1, n) → (midpoints (P, K, n), steps δ (P, K, n))."""
    if paths.dim() != 3 or paths.shape[1] < 2:
        raise ValueError(f"paths must be (P, K+1, n) with K >= 1, got {tuple(paths.shape)}")
    return 0.5 * (paths[:, 1:] + paths[:, :-1]), paths[:, 1:] - paths[:, :-1]


def segment_costs(G: torch.Tensor, steps: torch.Tensor) -> torch.Tensor:
    """sqrt(|δᵀ G δ| + ε): G (..., n, n), δ (..., n) → (...)."""
    q = torch.einsum("...i,...ij,...j->...", steps, G, steps)
    return torch.sqrt(q.abs() + COST_EPS)


def path_costs(metric: Callable[[torch.Tensor], torch.Tensor], paths: torch.Tensor) -> torch.Tensor:
    """Costs (P,) of paths (P, K+1, n) under metric: (..., n) → (..., n, n)."""
    mids, steps = midpoints_and_steps(paths.to(torch.float64))
    return segment_costs(metric(mids), steps).sum(dim=-1)


def causal_contrastive_loss(pos: torch.Tensor, neg: torch.Tensor) -> torch.Tensor:
    """𝓛 from path costs pos: (P,), neg: (Q,)."""
    mp, mn = pos.mean(), neg.mean()
    return mp / (mn + RATIO_OFFSET) + ANCHOR * mp


def separation(pos: torch.Tensor, neg: torch.Tensor) -> float:
    """mean(neg)/mean(pos): how much dearer the negative paths are."""
    return float(neg.mean() / pos.mean())
