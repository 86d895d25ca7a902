"""The pool settings both robotics regimes share: pool and batch sizes, the held-out set, the seed.

Each regime's path configuration subclasses ``PoolConfig`` and adds how its paths are made
(planar2d: ``robotics.planar2d.regime.PlanarPoolConfig``; manipulator6d:
``robotics.manipulator6d.regime.ArmPathConfig``).  The field names are those of the
checkpoints written before the split, so their config dicts load unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

from lorentz.train.config import setting


@dataclass(frozen=True)
class PoolConfig:
    n_pos: int = setting(600, "positives (collision-free paths) in the training pool")
    n_neg: int = setting(1800, "negatives (paths through obstacles) in the training pool")
    batch_pos: int = setting(80, "positives drawn from the pool per epoch, without replacement")
    batch_neg: int = setting(160, "negatives drawn from the pool per epoch, without replacement")
    eval_pos: int = setting(200, "held-out positives (another seed) for the separation metric")
    eval_neg: int = setting(400, "held-out negatives (another seed) for the separation metric")
    pool_seed: int = setting(0, "seeds the training and held-out pools")

    def __post_init__(self):
        if min(self.n_pos, self.n_neg, self.batch_pos, self.batch_neg, self.eval_pos, self.eval_neg) < 1:
            raise ValueError("pool and batch sizes must be >= 1")
        if self.batch_pos > self.n_pos or self.batch_neg > self.n_neg:
            raise ValueError("a batch cannot be larger than its pool (paths are drawn without replacement)")

    def seed(self, which: str) -> int:
        """The seed of the training pool ("train") or the held-out one ("eval")."""
        return self.pool_seed * 7919 + (1 if which == "train" else 2)
