"""The causal contrastive loss, Eq. (loss), on path costs (``lorentz.geometry.cost``):

    𝓛 = mean(pos)/(mean(neg) + 0.1) + 0.001·mean(pos).
"""

from __future__ import annotations

import torch

RATIO_OFFSET = 0.1
ANCHOR = 1e-3


def causal_contrastive_loss(pos: torch.Tensor, neg: torch.Tensor) -> torch.Tensor:
    """𝓛 from path costs pos: (P,), neg: (Q,)."""
    mp, mn = pos.mean(), neg.mean()
    return mp / (mn + RATIO_OFFSET) + ANCHOR * mp
