"""The pool settings both robotics regimes share: pool and batch sizes, the held-out set, the seed.

Each regime's path configuration subclasses ``PoolConfig`` and adds how its paths are made
(planar2d: ``robotics.planar2d.regime.PlanarPoolConfig``; manipulator6d:
``robotics.manipulator6d.regime.ArmPathConfig``).  The field names are those of the
checkpoints written before the split, so their config dicts load unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PoolConfig:
    n_pos: int = 600  # positives in the training pool
    n_neg: int = 1800  # negatives in the training pool
    batch_pos: int = 80  # drawn per epoch without replacement
    batch_neg: int = 160
    eval_pos: int = 200  # held-out paths (another seed) for ``separation``
    eval_neg: int = 400
    pool_seed: int = 0

    def __post_init__(self):
        if min(self.n_pos, self.n_neg, self.batch_pos, self.batch_neg, self.eval_pos, self.eval_neg) < 1:
            raise ValueError("pool and batch sizes must be >= 1")
        if self.batch_pos > self.n_pos or self.batch_neg > self.n_neg:
            raise ValueError("a batch cannot be larger than its pool (paths are drawn without replacement)")

    def seed(self, which: str) -> int:
        """The seed of the training pool ("train") or the held-out one ("eval")."""
        return self.pool_seed * 7919 + (1 if which == "train" else 2)
