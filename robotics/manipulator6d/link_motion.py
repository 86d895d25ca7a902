"""How points fixed on an arm's links move: J v and Jᵀ w without forming the Jacobians.

A point fixed on the body that joints 1 … b turn (b = k + 1 for a point of link k, which runs from
o_k to o_{k+1}) has the revolute Jacobian J[:, i] = z_{i−1} × (p − o_{i−1}) for i ≤ b and 0 beyond.
Its velocity under a joint velocity v is the body's twist applied to the point,

    J v = ω_b × p + ν_b,      ω_b = Σ_{i≤b} v_i z_{i−1},   ν_b = Σ_{i≤b} v_i (o_{i−1} × z_{i−1}),

(z × (p − o) = z × p + o × z), and the joint torques of forces w_k on the points are the transpose,
by virtual work,

    (Jᵀ w)_i = ⟨z_{i−1}, M_i⟩ + ⟨o_{i−1} × z_{i−1}, F_i⟩,   F_i = Σ_{k: b_k ≥ i} w_k,   M_i = Σ_{k: b_k ≥ i} p_k × w_k.

Why: the planner prices δᵀ G(m) δ and G(m) δ of the pull-back G = Σ_k J_kᵀ g_k J_k + ε·I on tens of
thousands of midpoints, where forming J (B, P, 3, 6), g J and Jᵀ(g J) costs batched 3×3·3×6 and
6×33·33×6 products; the twist and the wrench are cumulative sums over the six joints and one small
product.  The refinement's gradient needs the kinematics' second derivative contracted with two vectors,
which ``velocity_gradient`` gives from the same twists.

Shapes: q, v (B, n) and w (B, P, 3), float64; n = the arm's joints, P = the points.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import torch

from lorentz.geometry.contract import dot, last_sum

from robotics.manipulator6d.kinematics import DHArm, link_points


class LinkFrames(NamedTuple):
    points: torch.Tensor  # (B, P, 3) the points
    axes: torch.Tensor  # (B, n, 3) z_0 … z_{n−1}: joint i + 1 turns about z_i
    moments: torch.Tensor  # (B, n, 3) o_i × z_i: the axes' moments about the base (Plücker coordinates)


class LinkPoints:
    """Points o_k + f (o_{k+1} − o_k) on the links of ``arm`` (``links``: ((k, fractions), …), link-major
    as ``link_points``) with their positions, Jacobians, velocities and forces (module doc)."""

    def __init__(self, arm: DHArm, links: tuple):
        self.arm, self.links = arm, links
        if any(not 0 <= k < arm.dof for k, _ in links):
            raise ValueError(f"links must be in 0 … {arm.dof - 1}, got {[k for k, _ in links]}")
        bodies = [k + 1 for k, fr in links for _ in fr]  # joints 1 … k+1 move a point of link k
        self.count = len(bodies)
        # S[i, p] = 1 where joint i + 1 moves point p: the wrench's suffix sums as one product
        self._moved_by = torch.tensor([[float(b > i) for b in bodies] for i in range(arm.dof)], dtype=torch.float64)
        self._body = torch.tensor([b - 1 for b in bodies])

    @property
    def bodies(self) -> torch.Tensor:
        """(P,) long: b_k − 1, the last of the joints 0 … b_k − 1 that move point k."""
        return self._body

    @functools.cached_property
    def weights(self) -> torch.Tensor:
        """W: (P, n + 1) with p = W o over the frame origins o_0 … o_n (``link_points`` of each unit origin)."""
        unit = torch.eye(self.arm.dof + 1, dtype=torch.float64).unsqueeze(-1)
        cols = torch.cat([link_points(unit, fr, (k,)) for k, fr in self.links], dim=-2)  # (n+1, P, 1)
        return cols[..., 0].T.contiguous()

    def on_links(self, origins: torch.Tensor) -> torch.Tensor:
        """The points' combination (..., P, c) of frame quantities (..., n + 1, c) (origins or their derivatives)."""
        W = self.weights.to(dtype=origins.dtype, device=origins.device)
        return _rows_times(origins, W)

    def __call__(self, q: torch.Tensor) -> torch.Tensor:
        """The points (..., P, 3) of configurations q (..., n), in q's dtype."""
        return self.on_links(self.arm.chain_origins(q))

    def jacobians(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(points (..., P, 3), ∂p/∂q (..., P, 3, n)): a point's Jacobian is the same combination of the
        origins' (``DHArm.origin_jacobians``)."""
        o, dO = self.arm.origin_jacobians(q)  # dO: (..., n+1, 3, n)
        J = self.on_links(dO.flatten(-2))  # (..., P, 3·n)
        return self.on_links(o), J.unflatten(-1, (3, dO.shape[-1]))

    def frames(self, q: torch.Tensor) -> LinkFrames:
        """The points, the joint axes and their moments of configurations q (B, n)."""
        o, z = self.arm._chain(q)  # (B, n+1, 3) each
        n = self.arm.dof
        return LinkFrames(self.on_links(o), z[:, :n], torch.linalg.cross(o[:, :n], z[:, :n], dim=-1))

    def velocities(self, f: LinkFrames, v: torch.Tensor) -> torch.Tensor:
        """J v: (..., B, P, 3), the points' velocities under joint velocities v (..., B, n)."""
        twist = torch.cat([f.axes, f.moments], dim=-1) * v.unsqueeze(-1)  # (…, B, n, 6): v_i (z_{i−1}, ζ_{i−1})
        body = twist.cumsum(-2).index_select(-2, self._body.to(v.device))  # (…, B, P, 6): each point's (ω, ν)
        return _cross(body[..., :3], f.points) + body[..., 3:]

    def forces(self, f: LinkFrames, w: torch.Tensor) -> torch.Tensor:
        """Jᵀ w: (B, n), the joint torques of forces w (B, P, 3) on the points."""
        wrench = torch.cat([torch.linalg.cross(f.points, w, dim=-1), w], dim=-1)  # (B, P, 6): (p × w, w)
        S = self._moved_by.to(dtype=w.dtype, device=w.device)
        suffix = _rows_times(wrench, S)  # (B, n, 6): (M_i, F_i) over the points joint i moves
        return dot(f.axes, suffix[..., :3]) + dot(f.moments, suffix[..., 3:])

    def velocity_gradient(self, f: LinkFrames, a: torch.Tensor, y: torch.Tensor,
                          u: torch.Tensor | None = None) -> torch.Tensor:
        """∂/∂q_j Σ_k ⟨y_k, J_k(q) a⟩ with a (..., B, n) and y (..., B, P, 3) held fixed: (..., B, n), the
        second derivative of the kinematics contracted (u = J a where the caller has it; leading axes of a,
        y and u, if any, are several contractions at once).  From the revolute
        chain's ∂_j J[:, i] = z_{m−1} × J[:, M] (m = min(i, j), M = max(i, j)), for a point that joint j moves

            ∂_j (J_k a) = z_{j−1} × (u_k − ω^{≤j} × p_k − ν^{≤j}) + ω^{≤j} × (z_{j−1} × p_k + ζ_{j−1}),

        (ω^{≤j}, ν^{≤j}) the twist of joints 1 … j alone, ζ = o × z.  With ⟨y, z × r⟩ = ⟨z, r × y⟩ and
        (c × p) × y = p ⟨y, c⟩ − c ⟨y, p⟩ the sum over the points that joint j moves needs only
        Σ u_k × y_k, Σ p_k y_kᵀ, Σ ⟨p_k, y_k⟩ and Σ y_k: one product with the (n, P) incidence."""
        if u is None:
            u = self.velocities(f, a)
        p = f.points
        per_point = torch.cat([_cross(u, y), (p.unsqueeze(-1) * y.unsqueeze(-2)).flatten(-2), dot(p, y).unsqueeze(-1), y],
                              dim=-1)  # (B, P, 16)
        sums = _rows_times(per_point, self._moved_by.to(dtype=y.dtype, device=y.device))  # (B, n, 16)
        uy, A, py, Y = sums[..., :3], sums[..., 3:12].unflatten(-1, (3, 3)), sums[..., 12:13], sums[..., 13:]
        # (…, B, n, ·) each
        partial = (torch.cat([f.axes, f.moments], dim=-1) * a.unsqueeze(-1)).cumsum(-2)  # (…, B, n, 6): joints ≤ j
        omega, nu, z = partial[..., :3], partial[..., 3:], f.axes

        def A_times(c: torch.Tensor) -> torch.Tensor:  # Σ_k p_k ⟨y_k, c⟩
            return last_sum(A * c.unsqueeze(-2))

        first = uy - (A_times(omega) - omega * py) - _cross(nu, Y)  # Σ_k (u_k − ω × p_k − ν) × y_k
        second = (A_times(z) - z * py) + _cross(f.moments, Y)  # Σ_k (z × p_k + ζ) × y_k
        return dot(z, first) + dot(omega, second)


def subdivided_links(links: tuple, m: int) -> tuple[tuple, torch.Tensor]:
    """(links, weights (P,)): each link's points at fractions j/n (j = 1 … n) replaced by j/(mn) (j = 1 … mn),
    each of weight 1/m, so that a sum Σ_k w_k f(p_k) over the points is the same right-endpoint rule of
    ∫ f along each link on an m times finer partition (``LinkPoints`` of the result; m = 1: the links as
    given, weights 1).  ValueError for a link whose fractions are not j/n, j = 1 … n."""
    if isinstance(m, bool) or not isinstance(m, int) or m < 1:
        raise ValueError(f"the subdivision must be an integer >= 1, not {m!r}")
    out, weights = [], []
    for k, fractions in links:
        n = len(fractions)
        if any(abs(f - (j + 1) / n) > 1e-12 for j, f in enumerate(fractions)):
            raise ValueError(f"link {k}'s points {fractions} are not at j/{n}, j = 1 … {n}: no finer partition of them")
        out.append((k, tuple((j + 1) / (m * n) for j in range(m * n))))
        weights += [1.0 / m] * (m * n)
    return tuple(out), torch.tensor(weights, dtype=torch.float64)


def _cross(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """a × b over the last axis, broadcasting (``linalg.cross`` wants equal ranks)."""
    if a.dim() != b.dim():
        a, b = torch.broadcast_tensors(a, b)
    return torch.linalg.cross(a, b, dim=-1)


def _rows_times(x: torch.Tensor, A: torch.Tensor) -> torch.Tensor:
    """A x over the second-last axis: (..., m, c) → (..., r, c) for A (r, m), as one matrix product
    (…·c, m) @ (m, r): a third of the time of the batched product that broadcasting A makes at
    the planner's batches (12,312 × 11 × 6: 3.4 against 8.1 ms)."""
    m, c = x.shape[-2:]
    out = x.mT.reshape(-1, m) @ A.T
    return out.reshape(*x.shape[:-2], c, A.shape[0]).mT
