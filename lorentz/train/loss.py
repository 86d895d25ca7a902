"""Contrastive losses on path costs (``lorentz.geometry.cost``); pos: (P,) ingoing (positive), neg: (Q,).

* ``ratio`` — the paper's causal contrastive loss, Eq. (loss):
      𝓛 = mean(pos)/(mean(neg) + 0.1) + 0.001·mean(pos).
* ``log_ratio`` — the same contrast on a log scale, invariant to a common rescaling of the costs:
      𝓛 = log(mean(pos) + ε) − log(mean(neg) + ε) + 0.001·mean(pos),  ε = 0.1.
* ``hinge`` — pairwise: every negative must cost at least e^m = 2 times every positive,
      𝓛 = mean_{i,j} max(0, m + log(pos_i + ε) − log(neg_j + ε)) + 0.001·mean(pos),  m = log 2;
  zero once the sets are separated by that margin (the ratio loss keeps pushing them apart).

The anchor term 0.001·mean(pos) keeps the costs from growing without bound in all three.
"""

from __future__ import annotations

import math
from typing import Callable

import torch

RATIO_OFFSET = 0.1
ANCHOR = 1e-3
HINGE_MARGIN = math.log(2.0)


def causal_contrastive_loss(pos: torch.Tensor, neg: torch.Tensor) -> torch.Tensor:
    """𝓛 (ratio, the paper's) from path costs pos: (P,), neg: (Q,)."""
    mp, mn = pos.mean(), neg.mean()
    return mp / (mn + RATIO_OFFSET) + ANCHOR * mp


def log_ratio_loss(pos: torch.Tensor, neg: torch.Tensor) -> torch.Tensor:
    """log(mean pos + ε) − log(mean neg + ε) + anchor."""
    mp, mn = pos.mean(), neg.mean()
    return torch.log(mp + RATIO_OFFSET) - torch.log(mn + RATIO_OFFSET) + ANCHOR * mp


def hinge_loss(pos: torch.Tensor, neg: torch.Tensor) -> torch.Tensor:
    """mean over all (positive, negative) pairs of max(0, m + log pos_i − log neg_j) + anchor (ε inside the logs)."""
    lp, ln = torch.log(pos + RATIO_OFFSET), torch.log(neg + RATIO_OFFSET)
    return torch.relu(HINGE_MARGIN + lp[:, None] - ln[None, :]).mean() + ANCHOR * pos.mean()


LOSSES: dict[str, Callable[[torch.Tensor, torch.Tensor], torch.Tensor]] = {
    "ratio": causal_contrastive_loss, "log_ratio": log_ratio_loss, "hinge": hinge_loss}
