"""Exact arm–sphere collision: links are capsules around the segments between consecutive
frame origins, obstacles are spheres.

The distance from a sphere center c to the segment [p, p′] is |c − (p + t(p′ − p))| with
t = clip(⟨c − p, p′ − p⟩/|p′ − p|², 0, 1) (t = 0 for a zero-length segment, where the capsule
is a ball).  The signed clearance of a configuration is

    clr(q) = min over links k, spheres s of  dist(c_s, [o_k(q), o_{k+1}(q)]) − r_s − ρ,

ρ = 0.08 the link radius; q collides iff clr(q) < 0.  ``inflated(c)`` gives the checker of
the same arm with the moving links' radius ρ + c (the fixed base link keeps ρ), used to plan
paths that keep a clearance c.  This is exact for capsules and
spheres (no sampling along a link).

Along a path two checks exist and they are kept apart:
  * ``label`` — the training label: the path resampled at 20 points equally spaced in joint
    arc length, as the paper checks;
  * ``dense_free`` — pass or fail of a planned path: every polyline segment subdivided so that
    no joint moves more than ``max_step`` = 0.01 rad between checked configurations.  It
    decides, it never feeds a planner.
Paths are (K+1, 6) or batches (P, K+1, 6), float64.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from robotics.common.planning import resample_polyline
from robotics.manipulator6d.kinematics import PAPER_ARM, DHArm
from robotics.manipulator6d.scene import LINK_RADIUS, SphereScene

LABEL_POINTS = 20
DENSE_STEP = 0.01


def segment_point_distance(p0: torch.Tensor, p1: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
    """Distance from points c: (S, 3) to segments [p0, p1]: (..., 3) → (..., S)."""
    d = p1 - p0
    dd = (d * d).sum(-1, keepdim=True)  # (..., 1)
    w = c - p0.unsqueeze(-2)  # (..., S, 3)
    t = (w * d.unsqueeze(-2)).sum(-1) / torch.where(dd > 0, dd, torch.ones_like(dd))
    t = torch.where(dd > 0, t, torch.zeros_like(t)).clamp(0.0, 1.0)
    closest = p0.unsqueeze(-2) + t.unsqueeze(-1) * d.unsqueeze(-2)
    return (c - closest).norm(dim=-1)


def segment_point_distance_numpy(p0: np.ndarray, p1: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``segment_point_distance`` in numpy (float64): p0, p1 (..., 3), c (S, 3) → (..., S)."""
    d = p1 - p0
    dd = (d * d).sum(-1, keepdims=True)
    w = c - p0[..., None, :]
    t = np.clip(np.where(dd > 0, (w * d[..., None, :]).sum(-1) / np.where(dd > 0, dd, 1.0), 0.0), 0.0, 1.0)
    return np.linalg.norm(w - t[..., None] * d[..., None, :], axis=-1)


def densify(path: torch.Tensor, max_step: float = DENSE_STEP) -> torch.Tensor:
    """The polyline (K+1, n) with every segment split so that max_j |Δq_j| ≤ max_step."""
    pieces = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        m = max(1, math.ceil(float((b - a).abs().max()) / max_step))
        t = torch.arange(1, m + 1, dtype=path.dtype, device=path.device) / m
        pieces.append(a + t.unsqueeze(-1) * (b - a))
    return torch.cat(pieces)


def joint_path_length(path: torch.Tensor) -> float:
    """Euclidean joint-space length Σ |q_{i+1} − q_i| of a polyline (K+1, n)."""
    return float((path[1:] - path[:-1]).norm(dim=-1).sum())


class ArmCollision:
    """The collision checker of one scene for one arm."""

    def __init__(self, scene: SphereScene, arm: DHArm = PAPER_ARM, link_radius: float = LINK_RADIUS,
                 margin: float = 0.0):
        self.scene, self.arm, self.link_radius, self.margin = scene, arm, float(link_radius), float(margin)
        fixed = arm.fixed_link_count()
        # per-link capsule radius (dof,): ρ for the fixed base link(s), ρ + margin for the moving ones
        self.link_radii = torch.tensor([self.link_radius + (self.margin if k >= fixed else 0.0)
                                        for k in range(arm.dof)], dtype=torch.float64)
        self.centers = torch.from_numpy(scene.centers)  # (S, 3)
        self.radii = torch.from_numpy(scene.radii)  # (S,)
        # numpy copies for ``clearance_numpy``: its own memory, not a view of the tensors, whose
        # storage moves to shared memory (and the old one is freed) when a process pool pickles them
        self._centers_np, self._radii_np = scene.centers.copy(), scene.radii.copy()
        self._link_radii_np = self.link_radii.numpy().copy()

    def inflated(self, margin: float) -> "ArmCollision":
        """The same scene and arm with the moving links' radius ρ + margin (the fixed base link,
        which no configuration can move, keeps ρ): q collides iff a moving link comes closer than
        margin to a sphere or the base link touches one."""
        return ArmCollision(self.scene, self.arm, self.link_radius, self.margin + float(margin))

    def link_sphere_clearance(self, q: torch.Tensor) -> torch.Tensor:
        """Signed clearance of every link against every sphere: q (..., 6) → (..., 6, S)."""
        o = self.arm.origins(q.to(torch.float64))
        dist = segment_point_distance(o[..., :-1, :], o[..., 1:, :], self.centers)
        return dist - self.radii - self.link_radii[:, None]

    def clearance(self, q: torch.Tensor) -> torch.Tensor:
        """clr(q): (...) float64; +inf in a scene without spheres."""
        q = torch.as_tensor(q, dtype=torch.float64)
        if len(self.radii) == 0:
            return torch.full(q.shape[:-1], math.inf, dtype=torch.float64)
        return self.link_sphere_clearance(q).flatten(-2).amin(-1)

    def collides(self, q: torch.Tensor) -> torch.Tensor:
        """(...) bool."""
        return self.clearance(q) < 0

    def clearance_numpy(self, q: np.ndarray) -> np.ndarray:
        """``clearance`` in numpy, equal to rounding: q (..., 6) → (...) float64.  RRTConnect's
        callbacks (``robotics.manipulator6d.ompl``) check one state or one short motion at a time;
        there this takes 0.38× torch's time on one state and 0.39× on 8, 0.58× on 64
        (``benchmarks/bench_kinematics.py``, an L5 scene); the certification of a suite query
        0.46×.  Larger batches (labels, the dense check) keep ``clearance``."""
        q = np.asarray(q, dtype=np.float64)
        if len(self._radii_np) == 0:
            return np.full(q.shape[:-1], math.inf)
        o = self.arm.chain_origins_numpy(q)
        dist = segment_point_distance_numpy(o[..., :-1, :], o[..., 1:, :], self._centers_np)
        return (dist - self._radii_np - self._link_radii_np[:, None]).reshape(*q.shape[:-1], -1).min(-1)

    def collides_numpy(self, q: np.ndarray) -> np.ndarray:
        """(...) bool, as ``collides``."""
        return self.clearance_numpy(q) < 0

    def label(self, paths: torch.Tensor, points: int = LABEL_POINTS) -> torch.Tensor:
        """Training label: does the path collide at one of its ``points`` arc-length samples?
        paths (P, K+1, 6) → (P,) bool (a straight path (P, 2, 6) is sampled on its segment)."""
        return self.label_clearance(paths, points) < 0

    def label_clearance(self, paths: torch.Tensor, points: int = LABEL_POINTS) -> torch.Tensor:
        """The least clearance over the ``label``'s ``points`` samples of each path: (P, K+1, 6) → (P,)
        float64 (negative exactly where ``label`` says the path collides; −value is its deepest sample)."""
        paths = torch.as_tensor(paths, dtype=torch.float64)
        if paths.shape[1] == 2:
            t = torch.linspace(0.0, 1.0, points, dtype=torch.float64)
            pts = paths[:, :1] + t[None, :, None] * (paths[:, 1:] - paths[:, :1])
        else:
            pts = torch.stack([resample_polyline(p, points) for p in paths])
        return self.clearance(pts).amin(-1)

    def min_clearance(self, path: torch.Tensor, max_step: float = DENSE_STEP, chunk: int = 20_000) -> float:
        """The least clearance along a path (K+1, 6) at joint steps ≤ max_step (negative exactly
        when ``dense_free`` fails; −value is the deepest penetration)."""
        pts = densify(torch.as_tensor(path, dtype=torch.float64), max_step)
        return min(float(self.clearance(pts[i:i + chunk]).min()) for i in range(0, len(pts), chunk))

    def dense_free(self, path: torch.Tensor, max_step: float = DENSE_STEP, chunk: int = 20_000) -> bool:
        """Pass/fail of a path (K+1, 6): collision-free at joint steps ≤ max_step."""
        return self.min_clearance(path, max_step, chunk) >= 0

    def first_collision(self, path: torch.Tensor, max_step: float = DENSE_STEP) -> float | None:
        """Fraction of the dense samples at the first colliding configuration, None if free."""
        pts = densify(torch.as_tensor(path, dtype=torch.float64), max_step)
        hit = self.collides(pts).nonzero()
        return None if len(hit) == 0 else float(hit[0, 0]) / max(1, len(pts) - 1)

    def numpy_clearance(self, q: np.ndarray) -> np.ndarray:
        return self.clearance(torch.from_numpy(np.asarray(q, dtype=np.float64))).numpy()
