"""Joint-space paths for the 6D regime: random collision-free configurations, colliding
straight lines (negatives), RRTConnect paths (positives), fixed-length resampling, and the
on-disk pool cache.

Every path handed to the loss is (K+1, 6) with K+1 = ``points`` (20, as the paper checks
paths at 20 interpolation points).  A negative is the straight segment between two
collision-free configurations, sampled at ``points`` equally spaced points, whose label
(``ArmCollision.label``) says it collides.  A positive is an RRTConnect + simplification path
between two collision-free configurations (a share ``hard_fraction`` of the queries is drawn
so that their straight segment collides, forcing a detour), resampled to ``points`` points
*keeping its vertices* (so the polyline, and its collision-freedom at joint steps ≤ 0.01 rad,
is unchanged).  Queries RRTConnect cannot solve within its budget are redrawn.  The budgets are
collision checks (``plan_checks`` per query, ``simplify_checks`` per simplification), so the
same seed gives the same pool on any machine under any load; with plan_checks = 0 they are
wall time (``plan_seconds``, ``simplify_seconds``), as before, and a loaded machine solves
fewer queries and simplifies less.

With a ``clearance`` c > 0 the positives are planned with the moving links inflated to
capsules of radius ρ + c (ρ = 0.08; the fixed base link keeps ρ, no path can move it, and in T1
it sits 0.04 from a sphere): their endpoints are drawn collision-free for the inflated arm and
RRTConnect checks states and motions against it, so every positive keeps each moving link ≥ c from
every sphere at joint steps ≤ 0.01 rad.  Which queries are "hard" (straight segment colliding)
is still decided by the true arm, and negatives and labels are untouched.  c = 0 is the
paper's construction.  With ``clearance_fallback`` the clearance is kept where the query allows it:
endpoints are drawn free for the true arm, and a query whose ends come closer than c, or that the
inflated arm's RRTConnect does not solve within its budget, is planned for the true arm instead (so
narrow passages appear among the positives, and only there).

Pools are cached as ``.npz`` (no pickles) under a directory, keyed by a hash of everything
that determines them; the generation times go into a ``.json`` beside the arrays.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from lorentz.geometry.cost import straight_paths
from lorentz.train.files import atomic_write, write_json

from robotics.manipulator6d.collision import ArmCollision

TWO_PI = 2 * math.pi


def random_free(checker: ArmCollision, rng: np.random.Generator, count: int, batch: int = 4096) -> np.ndarray:
    """count collision-free configurations uniform in the joint box: (count, 6)."""
    lo, hi = checker.arm.limits
    out, have = [], 0
    for _ in range(10_000):
        q = rng.uniform(lo, hi, size=(batch, checker.arm.dof))
        q = q[~checker.collides(torch.from_numpy(q)).numpy()]
        out.append(q)
        have += len(q)
        if have >= count:
            return np.concatenate(out)[:count]
    raise RuntimeError("the scene leaves almost no collision-free configurations")


def colliding_lines(checker: ArmCollision, rng: np.random.Generator, count: int, points: int = 20,
                    min_length: float = 0.0) -> np.ndarray:
    """count straight paths (count, points, 6) between free configurations whose label collides."""
    out, have = [], 0
    for _ in range(10_000):
        a, b = random_free(checker, rng, 2048), random_free(checker, rng, 2048)
        keep = np.linalg.norm(b - a, axis=-1) >= min_length
        a, b = a[keep], b[keep]
        lab = checker.label(torch.from_numpy(np.stack([a, b], axis=1))).numpy()
        out.append(straight_paths(a[lab], b[lab], points))
        have += int(lab.sum())
        if have >= count:
            return np.concatenate(out)[:count]
    raise RuntimeError("could not find colliding straight lines")


def perturbed_negatives(checker: ArmCollision, positives: np.ndarray, rng: np.random.Generator, count: int,
                        sigma: float = 0.3, modes: int = 3, limit: float = math.pi,
                        max_depth: float = math.inf) -> np.ndarray:
    """count colliding paths (count, K+1, 6) made by bending collision-free ones: a positive p(t)
    (t = i/K) plus the smooth displacement d(t) = Σ_{k=1..modes} a_k sin(kπt), a_k ~ N(0, σ²/k²)
    per joint (ends fixed), clipped into [−limit, limit]⁶; kept when its label (the 20-point
    check) collides.  They run beside a free path and touch an obstacle: negatives close to
    the positives, where straight lines between random configurations rarely go.

    ``max_depth`` = d < inf keeps only the shallow ones: those whose deepest label sample is at most d
    inside a sphere (clearance in [−d, 0)), paths that graze an obstacle.  inf (the default) keeps
    every colliding one, drawing exactly as before the option existed."""
    positives = np.asarray(positives, dtype=np.float64)
    K = positives.shape[1] - 1
    t = np.arange(K + 1) / K
    basis = np.stack([np.sin(k * np.pi * t) for k in range(1, modes + 1)])  # (modes, K+1)
    basis[:, [0, -1]] = 0.0  # sin(kπ) is ~1e-16 in floating point: the ends stay exactly fixed
    scale = sigma / np.arange(1, modes + 1)
    out, have = [], 0
    for _ in range(10_000):
        base = positives[rng.integers(0, len(positives), 1024)]
        a = rng.normal(size=(len(base), modes, 6)) * scale[None, :, None]
        cand = np.clip(base + np.einsum("mk,pmj->pkj", basis, a), -limit, limit)
        clr = checker.label_clearance(torch.from_numpy(cand)).numpy()
        lab = (clr < 0) & (clr >= -max_depth)
        out.append(cand[lab])
        have += int(lab.sum())
        if have >= count:
            return np.concatenate(out)[:count]
    raise RuntimeError("could not bend the positives into colliding paths")


def free_lines(checker: ArmCollision, rng: np.random.Generator, count: int, points: int = 20) -> np.ndarray:
    """count straight paths (count, points, 6) between free configurations that are collision-free
    at joint steps ≤ 0.01 rad (the dense check)."""
    out: list[np.ndarray] = []
    while len(out) < count:
        a, b = random_free(checker, rng, 256), random_free(checker, rng, 256)
        lab = checker.label(torch.from_numpy(np.stack([a, b], axis=1))).numpy()
        for i in np.nonzero(~lab)[0]:
            if checker.dense_free(torch.from_numpy(np.stack([a[i], b[i]]))):
                out.append(straight_paths(a[i:i + 1], b[i:i + 1], points)[0])
                if len(out) == count:
                    break
    return np.stack(out)


def resample_keep_vertices(path: np.ndarray, points: int) -> np.ndarray:
    """The polyline (V, n) as exactly ``points`` points: its V vertices plus points − V extra
    points shared out over the segments in proportion to their length (largest remainders).
    If V > points, falls back to equal arc-length resampling (the polyline then changes)."""
    path = np.asarray(path, dtype=np.float64)
    V = len(path)
    if V == points:
        return path.copy()
    if V > points:
        from robotics.common.planning import resample_polyline

        return resample_polyline(path, points)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=-1)
    extra = points - V
    share = seg / seg.sum() * extra if seg.sum() > 0 else np.full(len(seg), extra / len(seg))
    k = np.floor(share).astype(int)
    for i in np.argsort(-(share - k))[: extra - int(k.sum())]:
        k[i] += 1
    out = [path[:1]]
    for i in range(len(seg)):
        t = np.arange(1, k[i] + 2)[:, None] / (k[i] + 1)
        out.append(path[i] + t * (path[i + 1] - path[i]))
    return np.concatenate(out)


@dataclass
class PositiveStats:
    queries: int = 0
    unsolved: int = 0
    seconds: float = 0.0
    fallback: int = 0  # positives planned for the true arm (clearance_fallback)


RUNAWAY_SECONDS = 60.0  # the wall-time cap of a work-bounded query: never reached unless a check hangs


def rrt_positives(checker: ArmCollision, rng: np.random.Generator, count: int, points: int = 20,
                  hard_fraction: float = 0.5, plan_seconds: float = 0.5, simplify_seconds: float = 0.2,
                  seed: int = 0, progress=None, clearance: float = 0.0, plan_checks: int = 0,
                  simplify_checks: int = 0, clearance_fallback: bool = False) -> tuple[np.ndarray, PositiveStats]:
    """count RRTConnect + simplification paths (count, points, 6) and the planning statistics;
    with clearance > 0 planned for the arm with links inflated by it (module docstring), and with
    ``clearance_fallback`` for the true arm where the query's ends or the inflated search do not allow it.
    plan_checks > 0: each query may spend that many collision checks, and the simplification
    simplify_checks (reproducible); else plan_seconds and simplify_seconds of wall time.
    progress(done, count) after each path; None: a tqdm bar (shown on a terminal only)."""
    from robotics.manipulator6d.ompl import RRTConnectPlanner

    bar = None
    if progress is None:
        from tqdm import tqdm

        bar = tqdm(total=count, desc="pool positives (RRTConnect)", unit="path", disable=None, leave=False)
        progress = lambda done, total: bar.update(1)  # noqa: E731
    if plan_checks > 0:
        budget = dict(time_limit=RUNAWAY_SECONDS, max_checks=plan_checks, simplify_seconds=RUNAWAY_SECONDS,
                      simplify_checks=simplify_checks)
    else:
        budget = dict(time_limit=plan_seconds, simplify_seconds=simplify_seconds)

    if clearance < 0:
        raise ValueError("clearance must be >= 0")
    plan_checker = checker.inflated(clearance) if clearance > 0 else checker
    fallback = clearance_fallback and clearance > 0
    draw = checker if fallback else plan_checker
    planner = RRTConnectPlanner(plan_checker, seed=seed)
    plain = RRTConnectPlanner(checker, seed=seed) if fallback else None
    st = PositiveStats()
    out: list[np.ndarray] = []
    t0 = time.perf_counter()
    while len(out) < count:
        want_hard = rng.random() < hard_fraction
        a, b = random_free(draw, rng, 64), random_free(draw, rng, 64)
        lab = checker.label(torch.from_numpy(np.stack([a, b], axis=1))).numpy()
        idx = np.nonzero(lab == want_hard)[0]
        if len(idx) == 0:
            continue
        i = int(idx[0])
        st.queries += 1
        res = None
        if not fallback or not bool(plan_checker.collides(torch.from_numpy(np.stack([a[i], b[i]]))).any()):
            res = planner.plan(a[i], b[i], **budget)
        if fallback and (res is None or not res.solved):
            res = plain.plan(a[i], b[i], **budget)
            st.fallback += int(res.solved)
        if not res.solved:
            st.unsolved += 1
            continue
        out.append(resample_keep_vertices(res.path, points))
        progress(len(out), count)
    st.seconds = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    return np.stack(out), st


def _positives_job(args: tuple) -> tuple[np.ndarray, PositiveStats, dict]:
    import torch as _torch

    _torch.set_num_threads(1)
    checker, rng, count, kwargs = args
    pos, st = rrt_positives(checker, rng, count, **kwargs)
    return pos, st, rng.bit_generator.state


def rrt_positives_fresh(checker: ArmCollision, rng: np.random.Generator, count: int, **kwargs
                        ) -> tuple[np.ndarray, PositiveStats]:
    """``rrt_positives`` in a new process: OMPL has one random-number generator per process,
    seeded once (a second ``RNG.setSeed`` is ignored), so a pool built after another in the same
    process would depend on what ran before it.  A fresh process makes the pool a function of its
    own seed; ``rng`` continues where the worker left it."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as ex:
        pos, st, state = ex.submit(_positives_job, (checker, rng, count, kwargs)).result()
    rng.bit_generator.state = state
    return pos, st


def cache_key(payload: dict) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]


def cached_arrays(directory: str | os.PathLike | None, name: str, payload: dict, build):
    """Load ``name-<key>.npz`` from directory, or call build() → (dict of arrays, info dict),
    save it with info beside it as JSON, and return (arrays, info)."""
    if not directory:
        arrays, info = build()
        return arrays, {**info, "cached": False}
    d = Path(directory)
    key = cache_key(payload)
    f, meta = d / f"{name}-{key}.npz", d / f"{name}-{key}.json"
    if f.exists():
        with np.load(f, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        info = json.loads(meta.read_text()) if meta.exists() else {}
        return arrays, {**info, "cached": True}
    arrays, info = build()
    d.mkdir(parents=True, exist_ok=True)
    write_json(meta, {**info, "payload": payload})  # first: a pool file never stands without its record
    atomic_write(f, lambda fh: np.savez_compressed(fh, **arrays))
    return arrays, {**info, "cached": False}
