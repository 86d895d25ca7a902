"""Forward kinematics of the paper's 6-DOF arm (Table "DH parameters"), standard DH.

Standard (distal) Denavit–Hartenberg: the transform from frame i−1 to frame i is

    A_i(θ_i) = Rot_z(θ_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i)

        = [[cθ, −sθ cα,  sθ sα, a cθ],
           [sθ,  cθ cα, −cθ sα, a sθ],
           [ 0,     sα,     cα,    d],
           [ 0,      0,      0,    1]],

and T_i = A_1 ⋯ A_i, T_0 = I (the base frame sits at the world origin).  With the paper's
table (d = 0.5, 0, 0, 0.3, 0, 0.15; a = 0, 0.8, 0.7, 0, 0, 0; α = π/2, 0, 0, π/2, −π/2, 0)
the frame origins o_0 … o_6 are: the base o_0 = 0, the shoulder o_1 = (0, 0, 0.5) (fixed for
every q), the elbow o_2, the wrist o_3, o_4 = o_5 (joints 4 and 5 share an origin), and the
flange o_6.  Joints are revolute, q ∈ [−π, π]⁶ (no wrap-around: the box is the configuration
space).

Everything is batched and differentiable in torch: q: (..., 6) → T: (..., 7, 4, 4), origins
(..., 7, 3), in q's dtype.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

DH_D = (0.5, 0.0, 0.0, 0.3, 0.0, 0.15)
DH_A = (0.0, 0.8, 0.7, 0.0, 0.0, 0.0)
DH_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
JOINT_LIMITS = (-math.pi, math.pi)
DOF = 6


@dataclass(frozen=True)
class DHArm:
    """A serial arm of revolute joints in standard DH: one (d, a, α) per joint."""

    d: tuple[float, ...] = DH_D
    a: tuple[float, ...] = DH_A
    alpha: tuple[float, ...] = DH_ALPHA
    limits: tuple[float, float] = JOINT_LIMITS

    def __post_init__(self) -> None:
        if not len(self.d) == len(self.a) == len(self.alpha) >= 1:
            raise ValueError("DH table needs equal, non-empty d, a, alpha")
        if not self.limits[0] < self.limits[1]:
            raise ValueError("joint limits must be (lo, hi) with lo < hi")

    @property
    def dof(self) -> int:
        return len(self.d)

    def transforms(self, q: torch.Tensor) -> torch.Tensor:
        """T: (..., dof+1, 4, 4): T[..., 0] = I, T[..., i] = A_1(q_1) ⋯ A_i(q_i)."""
        if q.shape[-1] != self.dof:
            raise ValueError(f"configurations must have {self.dof} joint angles, got shape {tuple(q.shape)}")
        A = dh_transforms(q, torch.tensor(self.d, dtype=q.dtype, device=q.device),
                          torch.tensor(self.a, dtype=q.dtype, device=q.device),
                          torch.tensor(self.alpha, dtype=q.dtype, device=q.device))
        eye = torch.eye(4, dtype=q.dtype, device=q.device).expand(*q.shape[:-1], 4, 4)
        out = [eye]
        for i in range(self.dof):
            out.append(out[-1] @ A[..., i, :, :])
        return torch.stack(out, dim=-3)

    def origins(self, q: torch.Tensor) -> torch.Tensor:
        """Frame origins o_0 … o_dof: (..., dof+1, 3); o_0 = 0 is the base."""
        return self.transforms(q)[..., :3, 3]

    def chain_origins(self, q: torch.Tensor) -> torch.Tensor:
        """The frame origins of ``origins`` (..., dof+1, 3), equal to rounding, by elementwise
        operations: T_i = T_{i−1} A_i carried as the rotation's columns (x, y, z) and the origin p,

            u = cθ x + sθ y,   w = −sθ x + cθ y,
            x' = u,   y' = cα w + sα z,   z' = −sα w + cα z,   p' = p + a u + d z,

        instead of 4×4 matrix products and stacks: 6–7× faster on the readout's batches of 4,560 and
        8,208 in float64 (``benchmarks/bench_kinematics.py``), but 1.6× slower on one configuration
        (0.51 against 0.31 ms: more, smaller ops), so collision checks, which RRTConnect calls one
        state at a time, keep ``origins``."""
        return self._chain(q, axes=False)[0]

    def _chain(self, q: torch.Tensor, axes: bool = True) -> tuple[torch.Tensor, torch.Tensor | None]:
        """(origins (..., dof+1, 3), z axes (..., dof+1, 3) or None without ``axes``) of frames 0 … dof,
        by the recursion of ``chain_origins``."""
        if q.shape[-1] != self.dof:
            raise ValueError(f"configurations must have {self.dof} joint angles, got shape {tuple(q.shape)}")
        c, s = torch.cos(q).unsqueeze(-1), torch.sin(q).unsqueeze(-1)  # (..., dof, 1)
        e = torch.eye(3, dtype=q.dtype, device=q.device).expand(*q.shape[:-1], 3, 3)
        x, y, z = e[..., 0, :], e[..., 1, :], e[..., 2, :]
        p = torch.zeros_like(x)
        out, zs = [p], [z]
        for i, (d, a, alpha) in enumerate(zip(self.d, self.a, self.alpha)):
            ca, sa = math.cos(alpha), math.sin(alpha)
            ci, si = c[..., i, :], s[..., i, :]
            u, w = ci * x + si * y, ci * y - si * x
            p = p + d * z + a * u if a else p + d * z
            x, y, z = u, ca * w + sa * z, ca * z - sa * w
            out.append(p)
            zs.append(z)
        return torch.stack(out, dim=-2), torch.stack(zs, dim=-2) if axes else None

    def chain_origins_numpy(self, q: np.ndarray) -> np.ndarray:
        """The frame origins of ``origins`` in numpy: q (..., dof) float64 → (..., dof+1, 3), equal
        to rounding.  The recursion of ``chain_origins`` with the frame's rows (x, y, z) as one
        matrix R, so that a joint is one 3×3 product: R' = K_i R with

            K_i = [[cθ, sθ, 0], [−cα sθ, cα cθ, sα], [sα sθ, −sα cθ, cα]],   p' = p + d z + a x'.

        For the collision checks that RRTConnect makes one state (or one short motion) at a time,
        where torch's per-operation overhead is most of the time."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape[-1] != self.dof:
            raise ValueError(f"configurations must have {self.dof} joint angles, got shape {q.shape}")
        c, s = np.cos(q), np.sin(q)
        ca, sa = np.cos(self.alpha), np.sin(self.alpha)
        K = np.stack([c, s, np.zeros_like(c), -ca * s, ca * c, np.broadcast_to(sa, c.shape),
                      sa * s, -sa * c, np.broadcast_to(ca, c.shape)], axis=-1).reshape(*q.shape, 3, 3)
        R = np.eye(3)
        p = np.zeros(q.shape[:-1] + (3,))
        out = [p]
        for i, (d, a) in enumerate(zip(self.d, self.a)):
            z = R[..., 2, :]
            R = K[..., i, :, :] @ R
            p = p + d * z + a * R[..., 0, :] if a else p + d * z
            out.append(p)
        return np.stack(out, axis=-2)

    def origin_jacobians(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(origins (..., dof+1, 3), ∂o_m/∂q_i (..., dof+1, 3, dof)) for revolute joints: joint i
        turns frames i … dof about the axis z_{i−1} through o_{i−1}, so ∂o_m/∂q_i = z_{i−1} × (o_m − o_{i−1})
        for i ≤ m and 0 otherwise (i, m counted from 1 and 0).  The frames by the recursion of
        ``chain_origins`` and the cross product written out: 0.73× the time of the 4×4 products and
        ``linalg.cross`` at the planner's 20,520 configurations (median of 15, interleaved in one process;
        equal to 7e-16)."""
        o, z = self._chain(q)  # origins and z axes of frames 0 … dof
        n = self.dof
        lever = o.unsqueeze(-2) - o[..., :n, :].unsqueeze(-3)  # (..., m, i, 3): o_m − o_{i−1}
        zi = z[..., :n, :].unsqueeze(-3)  # (..., 1, i, 3)
        d = torch.stack([zi[..., 1] * lever[..., 2] - zi[..., 2] * lever[..., 1],
                         zi[..., 2] * lever[..., 0] - zi[..., 0] * lever[..., 2],
                         zi[..., 0] * lever[..., 1] - zi[..., 1] * lever[..., 0]], dim=-2)  # (..., m, 3, i)
        moves = torch.arange(n + 1, device=q.device)[:, None] > torch.arange(n, device=q.device)[None, :]
        return o, d * moves[:, None, :].to(d.dtype)

    def in_limits(self, q: torch.Tensor) -> torch.Tensor:
        """(...) bool: every joint inside [lo, hi]."""
        lo, hi = self.limits
        return ((q >= lo) & (q <= hi)).all(dim=-1)

    def reach_box(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(lo, hi): a box that holds every point of every link for every q.  Each joint moves the
        origin by p' − p = d z + a x' with z ⊥ x', so |o_m − o_k| ≤ Σ_{i=k+1}^{m} √(a_i² + d_i²); the
        links are segments between origins, so the ball of that radius about the last fixed
        origin (o_1 = (0, 0, d_1) when a_1 = 0, else the base) holds them all: the box is its cube."""
        k = self.fixed_link_count()
        centre = (0.0, 0.0, self.d[0] if k else 0.0)
        radius = sum(math.hypot(a, d) for a, d in zip(self.a[k:], self.d[k:]))
        return tuple(c - radius for c in centre), tuple(c + radius for c in centre)

    def fixed_link_count(self) -> int:
        """Number of leading links whose end points do not depend on q.  Link k runs from
        o_k to o_{k+1}; o_0 = 0 and o_1 = (0, 0, d_1) never move (joint 1 turns about z_0)."""
        return 1 if self.a[0] == 0.0 else 0


def dh_transforms(theta: torch.Tensor, d: torch.Tensor, a: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
    """A_i for each joint: theta (..., J), d, a, alpha (J,) → (..., J, 4, 4)."""
    ct, st = torch.cos(theta), torch.sin(theta)
    ca, sa = torch.cos(alpha).expand_as(theta), torch.sin(alpha).expand_as(theta)
    zero, one = torch.zeros_like(theta), torch.ones_like(theta)
    rows = [
        torch.stack([ct, -st * ca, st * sa, a * ct], dim=-1),
        torch.stack([st, ct * ca, -ct * sa, a * st], dim=-1),
        torch.stack([zero, sa, ca, d.expand_as(theta)], dim=-1),
        torch.stack([zero, zero, zero, one], dim=-1),
    ]
    return torch.stack(rows, dim=-2)


PAPER_ARM = DHArm()


def link_points(origins: torch.Tensor, fractions: tuple[float, ...], links: tuple[int, ...]) -> torch.Tensor:
    """Points on links: o_k + f (o_{k+1} − o_k) for each link k in ``links`` and f in
    ``fractions``.  origins: (..., J+1, 3) → (..., len(links)·len(fractions), 3), link-major."""
    f = torch.tensor(fractions, dtype=origins.dtype, device=origins.device)
    idx = torch.tensor(links, device=origins.device)
    p0, p1 = origins[..., idx, :], origins[..., idx + 1, :]
    pts = p0.unsqueeze(-2) + f[:, None] * (p1 - p0).unsqueeze(-2)  # (..., links, F, 3)
    return pts.flatten(-3, -2)
