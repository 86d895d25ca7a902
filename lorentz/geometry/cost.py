"""Path cost, Eq. (pathcost), and the separation of two path sets: the one copy of each.

A path is (K+1, n) points p_0 … p_K; with δ_i = p_{i+1} − p_i and m_i = (p_i + p_{i+1})/2,

    cost = Σ_i sqrt(|δ_iᵀ G(m_i) δ_i| + ε),   ε = 1e-12

(ε only keeps the gradient finite on exactly null segments).  The separation of positive and
negative paths is mean(neg cost) / mean(pos cost).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch

COST_EPS = 1e-12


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
    """Costs (P,) of paths (P, K+1, n) under metric: (..., n) → (..., n, n), in float64."""
    mids, steps = midpoints_and_steps(torch.as_tensor(paths).to(torch.float64))
    return segment_costs(metric(mids), steps).sum(dim=-1)


def separation(pos_costs, neg_costs) -> float:
    """mean(neg)/mean(pos): how much dearer the negative paths are (tensors or arrays)."""
    return float(neg_costs.mean() / pos_costs.mean())


def straight_paths(a, b, points: int):
    """Straight paths from a (P, n) to b (P, n) through ``points`` evenly spaced points (both ends
    included): (P, points, n), a numpy array or a tensor like a."""
    if points < 2:
        raise ValueError(f"a path needs at least 2 points, got {points}")
    if isinstance(a, torch.Tensor):
        t = torch.linspace(0.0, 1.0, points, dtype=a.dtype, device=a.device).view(1, -1, 1)
        b = torch.as_tensor(b, dtype=a.dtype, device=a.device)
    else:
        a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
        t = np.linspace(0.0, 1.0, points)[None, :, None]
    return a[:, None, :] + t * (b - a)[:, None, :]
