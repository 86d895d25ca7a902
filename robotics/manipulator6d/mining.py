"""The planner's own failures as negatives (issue 15; ``paths.mine_every`` > 0, off by default).

Every ``mine_every`` epochs the training task plans, with the current field, ``mine_queries``
queries of the training scene, using the suite's planner (``robotics.manipulator6d.plan``,
``PlanConfig()``: via-point candidates and refinement; ``mine_refine`` = false: the via
candidates alone), checks each planned path at joint steps ≤ 0.01 rad (``ArmCollision.dense_free``,
the suite's pass test) and keeps the colliding ones as negatives, resampled to the pools'
K+1 points: exactly the paths the metric prices cheapest although they collide.

With several training scenes (``scenes`` > 1) each round spreads its queries over them in turn
(``scene_counts``): query j of round r belongs to scene (r·Q + j) mod S, so every scene is mined
alike over the run, and a mined path joins the batches of its own scene only.

The queries are the training scene's own: the (start, goal) of training positives (RRTConnect
solved them, so a collision-free path is known to exist, as for the suite's certified queries)
whose straight joint segment collides at joint steps ≤ 0.01 rad, as the suite's queries do.
Uncertified random queries would not do: on T1, RRTConnect solves only 3 of 16 such draws within
the suite's 250 000 checks, so most planned failures would be paths that must collide.  The
queries of epoch e are drawn by ``numpy.random.default_rng([seed, e, 15])`` (seed = ``train.seed``),
so mining keeps no random state of its own: a resumed run draws the same queries as the
uninterrupted one, and only the mined paths ride in the checkpoint.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.paths import resample_keep_vertices
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path

MINING_STREAM = 15  # third entry of the queries' seed sequence: apart from every other stream of the run


def mining_queries(checker: ArmCollision, positives: torch.Tensor, seed: int, epoch: int, count: int,
                   scene: int = 0) -> np.ndarray:
    """Up to ``count`` queries (Q, 2, 6) = (start, goal) of training positives (P, K+1, 6), in the
    order of a permutation drawn from (seed, epoch) (training scene ``scene`` > 0: from (seed, epoch,
    scene)), keeping those whose straight joint segment collides (dense check); fewer than ``count``
    only when fewer positives have one."""
    key = [int(seed), int(epoch), MINING_STREAM] + ([int(scene)] if scene else [])
    rng = np.random.default_rng(key)
    ends = torch.stack([positives[:, 0], positives[:, -1]], dim=1).to(torch.float64)  # (P, 2, 6)
    out: list[np.ndarray] = []
    for i in rng.permutation(len(ends)):
        if not checker.dense_free(ends[i]):
            out.append(ends[i].numpy())
            if len(out) == count:
                break
    return np.stack(out) if out else np.zeros((0, 2, 6))


def scene_counts(round_index: int, queries: int, scenes: int) -> list[int]:
    """Queries of each of ``scenes`` training scenes in mining round ``round_index`` (Q = ``queries``
    in all): query j goes to scene (round_index·Q + j) mod S, so the rounds take the scenes in turn.
    One scene: [Q]."""
    counts = [0] * scenes
    for j in range(queries):
        counts[(round_index * queries + j) % scenes] += 1
    return counts


@dataclass
class MiningRound:
    """One round: the colliding planned paths (M, K+1, 6) float64 and what it took."""

    paths: torch.Tensor
    queries: int  # planned queries
    failed: int  # planned paths that collide (dense check), ≥ len(paths)
    seconds: float

    def metrics(self) -> dict[str, float]:
        """The round as training metrics: its failure rate on the training scene, the paths kept, the time."""
        return {"mine_fail_rate": self.failed / max(1, self.queries), "mined": float(len(self.paths)),
                "mine_seconds": self.seconds}


def mine_failures(metric, checker: ArmCollision, queries: np.ndarray, points: int,
                  plan: PlanConfig = PlanConfig()) -> MiningRound:
    """Plans each query (Q, 2, 6) under ``metric`` (x (..., 6) → G (..., 6, 6)) with ``plan`` and
    returns the final paths that collide (dense check) as (M, points, 6) float64 negatives,
    resampled keeping their vertices when they have at most ``points`` (``resample_keep_vertices``)
    and at equal arc length otherwise; a path whose resampled polyline no longer collides is
    dropped (so every returned path collides under the dense check)."""
    t0 = time.perf_counter()
    kept: list[np.ndarray] = []
    failed = 0
    for start, goal in queries:
        res = plan_joint_path(metric, start, goal, plan)
        if res.points is None or checker.dense_free(torch.from_numpy(res.points)):
            continue  # no path (never with 'via') or a pass: nothing to learn here
        failed += 1
        path = resample_keep_vertices(res.points, points)
        if not checker.dense_free(torch.from_numpy(path)):
            kept.append(path)
    paths = torch.from_numpy(np.stack(kept)) if kept else torch.zeros((0, points, 6), dtype=torch.float64)
    return MiningRound(paths, len(queries), failed, time.perf_counter() - t0)
