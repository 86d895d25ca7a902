"""Star-shaped closed surfaces about a centre, in D = 2 (closed curves) or D = 3 spatial dimensions.

A surface is F(y) = |y − c| − h(n) = 0 with n = (y − c)/|y − c| on the unit sphere S^{D−1} and

    h(n) = Σ_m a_m b_m(n),

b_m the polynomials in the components of n of total degree ≤ L whose last component appears at
most linearly — on S^{D−1} they span exactly the harmonics of degree ≤ L ((L+1)² functions for
D = 3, 2L + 1 for D = 2) — orthonormalised on the sphere once (QR at quadrature directions), so
the coefficients are well conditioned.  For AHFinderDirect-style horizon finding the finders
need F's gradient and Hessian at the surface point y = c + h(n) n; with P = I − n nᵀ,
g = ∇_n h and H = ∇_n∇_n h (derivatives of the polynomial in ℝ^D):

    ∂_i F = n_i − (P g)_i / ρ,
    ∂_i ∂_j F = P_ij/ρ − ∂_j[(P g)_i/ρ],
    ∂_j[(P g)_i] = [(H P)_ij − P_ij (n·g) − n_i ((P g)_j + (nᵀ H P)_j)]/ρ,

at ρ = |y − c| = h(n).  Directions: equally spaced on the circle (D = 2), a Fibonacci lattice
(near-uniform, equal weights) on the sphere (D = 3).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np


def directions(D: int, count: int) -> np.ndarray:
    """count near-uniform unit vectors on S^{D−1}: (count, D), equal quadrature weights."""
    if D == 2:
        a = 2 * np.pi * (np.arange(count) + 0.5) / count
        return np.stack([np.cos(a), np.sin(a)], -1)
    if D == 3:
        k = np.arange(count) + 0.5
        z = 1 - 2 * k / count
        phi = np.pi * (1 + 5**0.5) * k
        s = np.sqrt(1 - z * z)
        return np.stack([s * np.cos(phi), s * np.sin(phi), z], -1)
    raise ValueError(f"surfaces need 2 or 3 spatial dimensions, got {D}")


def _exponents(D: int, L: int) -> list[tuple[int, ...]]:
    out = []
    for deg in range(L + 1):
        for alpha in itertools.product(range(deg + 1), repeat=D):
            if sum(alpha) == deg and alpha[-1] <= 1:
                out.append(alpha)
    return out


class Basis:
    """The orthonormalised polynomial basis of degree ≤ L on S^{D−1}."""

    def __init__(self, D: int, degree: int):
        self.D, self.degree = D, degree
        self.exps = np.array(_exponents(D, degree), dtype=np.int64)  # (m, D)
        q = directions(D, max(4 * len(self.exps), 512))
        B = self._monomials(q)
        _, R = np.linalg.qr(B / math.sqrt(len(q)))
        self.T = np.linalg.inv(R)  # b = monomials @ T: the mean of b_m b_n over the sphere is δ_mn
        self.constant = 1.0 / self.T[0, 0]  # b_0 is the constant T[0, 0]: h ≡ ρ has a_0 = ρ·constant

    @property
    def size(self) -> int:
        return len(self.exps)

    def _monomials(self, n: np.ndarray) -> np.ndarray:
        return np.prod(n[:, None, :] ** self.exps[None], axis=-1)

    def values(self, n: np.ndarray) -> np.ndarray:
        """b(n): (P, m)."""
        return self._monomials(n) @ self.T

    def gradients(self, n: np.ndarray) -> np.ndarray:
        """∂b_m/∂n_j: (P, m, D)."""
        out = np.zeros((len(n), self.size, self.D))
        for j in range(self.D):
            e = self.exps.copy()
            c = e[:, j].astype(np.float64)
            e[:, j] = np.maximum(e[:, j] - 1, 0)
            out[:, :, j] = (c[None] * np.prod(n[:, None, :] ** e[None], axis=-1)) @ self.T
        return out

    def hessians(self, n: np.ndarray) -> np.ndarray:
        """∂²b_m/∂n_j∂n_k: (P, m, D, D)."""
        out = np.zeros((len(n), self.size, self.D, self.D))
        for j in range(self.D):
            for k in range(j, self.D):
                e = self.exps.copy()
                c = e[:, j].astype(np.float64)
                e[:, j] = np.maximum(e[:, j] - 1, 0)
                c = c * e[:, k]
                e[:, k] = np.maximum(e[:, k] - 1, 0)
                v = (c[None] * np.prod(n[:, None, :] ** e[None], axis=-1)) @ self.T
                out[:, :, j, k] = v
                out[:, :, k, j] = v
        return out

    def sphere(self, radius: float) -> np.ndarray:
        """Coefficients of h ≡ radius."""
        a = np.zeros(self.size)
        a[0] = radius * self.constant
        return a


@lru_cache(maxsize=None)
def basis(D: int, degree: int) -> Basis:
    return Basis(D, degree)


@lru_cache(maxsize=64)
def _tables(D: int, degree: int, key: bytes, count: int):
    """b, ∇b, ∇∇b and the projector P = I − nnᵀ at directions n (cached: they do not depend on the centre)."""
    n = np.frombuffer(key, dtype=np.float64).reshape(count, D)
    b = basis(D, degree)
    return b.values(n), b.gradients(n), b.hessians(n), np.eye(D)[None] - n[:, :, None] * n[:, None, :]


@dataclass(frozen=True)
class SurfacePoints:
    """A surface sampled along directions n: points y (P, D), radii h (P,), ∂F (P, D), ∂∂F (P, D, D)."""

    n: np.ndarray
    h: np.ndarray
    y: np.ndarray
    dF: np.ndarray
    ddF: np.ndarray


class StarSurface:
    """h(n) = Σ a_m b_m(n) about ``centre``, evaluated on fixed directions."""

    def __init__(self, centre: np.ndarray, D: int, degree: int, n: np.ndarray):
        self.centre = np.asarray(centre, dtype=np.float64)
        self.D = D
        self.basis = basis(D, degree)
        self.n = n
        self._b, self._db, self._ddb, self.P = _tables(D, degree, n.tobytes(), len(n))



    def radii(self, a: np.ndarray) -> np.ndarray:
        return self._b @ a

    def local(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(h (P,), g = ∇_n h (P, D), H = ∇_n∇_n h (P, D, D)) at the directions: linear in a."""
        return self._b @ a, np.einsum("pmj,m->pj", self._db, a), np.einsum("pmjk,m->pjk", self._ddb, a)

    def points(self, a: np.ndarray) -> SurfacePoints:
        return self.points_from(*self.local(a))

    def points_from(self, h: np.ndarray, g: np.ndarray, H: np.ndarray) -> SurfacePoints:
        """The surface points and F's derivatives from the local values of h (see the module doc)."""
        n, P = self.n, self.P
        rho = h[:, None]
        Pg = np.einsum("pij,pj->pi", P, g)
        ng = (n * g).sum(-1)
        dF = n - Pg / rho
        HP = H @ P
        nHP = np.einsum("pi,pij->pj", n, HP)
        dPg = (HP - P * ng[:, None, None] - n[:, :, None] * (Pg + nHP)[:, None, :]) / rho[..., None]  # [i, j]
        d_Pg_over_rho = dPg / rho[..., None] - Pg[:, :, None] * n[:, None, :] / rho[..., None] ** 2
        ddF = P / rho[..., None] - d_Pg_over_rho
        ddF = 0.5 * (ddF + np.swapaxes(ddF, -1, -2))
        return SurfacePoints(n, h, self.centre + h[:, None] * n, dF, ddF)

    def jacobian(self, residual, a: np.ndarray, r0: np.ndarray, step: float, same_points=None) -> np.ndarray:
        """∂r_k/∂a_m (P, m) of a pointwise residual r(points) by finite differences in the local
        values (h, ∇h, ∇∇h) at each point — 1 + D + D(D+1)/2 evaluations instead of m.  Only the
        h column moves the points; ``same_points(list of SurfacePoints) → list of r``, where given,
        evaluates the ∇h and ∇∇h columns at once (the same values as ``residual`` on each)."""
        h, g, H = self.local(a)
        J = np.zeros((len(h), len(a)))
        J += ((residual(self.points_from(h + step, g, H)) - r0) / step)[:, None] * self._b
        shifts, weights = [], []
        for j in range(self.D):
            e = np.zeros(self.D)
            e[j] = step
            shifts.append(self.points_from(h, g + e, H))
            weights.append(self._db[:, :, j])
            for k in range(j, self.D):
                E = np.zeros((self.D, self.D))
                E[j, k] = E[k, j] = step
                shifts.append(self.points_from(h, g, H + E))
                weights.append(self._ddb[:, :, j, k])
        rs = same_points(shifts) if same_points is not None else [residual(sp) for sp in shifts]
        for r, w in zip(rs, weights):
            J += ((r - r0) / step)[:, None] * w
        return J


def centroid(centre: np.ndarray, n: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Volume centroid of the star-shaped region {c + ρ n : ρ < h(n)} from equal-weight directions:
    c + D/(D+1) · Σ n h^{D+1} / Σ h^D."""
    D = n.shape[-1]
    return np.asarray(centre) + D / (D + 1) * (n * h[:, None] ** (D + 1)).sum(0) / (h**D).sum()


def induced_area(points: np.ndarray, n: np.ndarray, spatial_metric) -> float:
    """Area (D = 3) or length (D = 2) of the surface through ``points`` (P, D), ordered as the
    directions n, in the metric ``spatial_metric(y: (Q, D)) -> (Q, D, D)``: the closed polygon
    (D = 2) or the triangulation of the directions' convex hull (D = 3), each piece measured with
    the metric at its midpoint (second order in the spacing)."""
    D = points.shape[-1]
    if D == 2:
        order = np.argsort(np.arctan2(n[:, 1], n[:, 0]))
        p = points[order]
        q = np.roll(p, -1, axis=0)
        e = q - p
        g = spatial_metric(0.5 * (p + q))
        return float(np.sqrt(np.maximum(np.einsum("pi,pij,pj->p", e, g, e), 0.0)).sum())
    from scipy.spatial import ConvexHull

    tri = ConvexHull(n).simplices
    a, b, c = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    e1, e2 = b - a, c - a
    g = spatial_metric((a + b + c) / 3.0)
    g11 = np.einsum("pi,pij,pj->p", e1, g, e1)
    g22 = np.einsum("pi,pij,pj->p", e2, g, e2)
    g12 = np.einsum("pi,pij,pj->p", e1, g, e2)
    return float(0.5 * np.sqrt(np.maximum(g11 * g22 - g12**2, 0.0)).sum())


def radius_stats(points: np.ndarray, about: np.ndarray) -> dict:
    r = np.linalg.norm(points - np.asarray(about)[None], axis=-1)
    return {"r_median": float(np.median(r)), "r_min": float(r.min()), "r_max": float(r.max())}
