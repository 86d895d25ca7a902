"""Null expansions of a closed surface S = {t = t_k, F(y) = 0} and the null-surface condition.

S has codimension 2 in spacetime.  Its normal covectors are spanned by e_t = dt and e_F = dF,
with the Gram matrix M_AB = g^{μν}(e_A)_μ(e_B)_ν:

    M_tt = g^{tt},   M_tF = g^{ti} ∂_iF,   M_FF = g^{ij} ∂_iF ∂_jF.

S is spacelike where M is Lorentzian (det M < 0); its two null normals ℓ_μ = c_t dt + c_F dF solve
cᵀ M c = 0.  Time orientation: −∇t is future-directed wherever t is a time function (g^{tt} ≤ 0);
the two null normals are signed so that g(ℓ₁, ℓ₂) = c₁ᵀ M c₂ < 0 (both future or both past) and
dt(ℓ₁ + ℓ₂) > 0 (future) — robust on null slices, where dt(ℓ_in) vanishes up to rounding.  Of the two future null normals the outgoing one has the larger dF(ℓ)/dt(ℓ).  With
the projector onto S, q^{μν} = g^{μν} − Σ_AB (M⁻¹)^{AB} e_A^μ e_B^ν, the expansion is

    θ_ℓ = q^{μν} ∇_μ ℓ_ν = q^{μν} (c_F ∂_μ∂_νF − Γ^λ_μν ℓ_λ),

because q annihilates dt and dF, so derivatives of c_t and c_F drop out: θ is pointwise in the
metric, its first derivatives (∂_t g included) and F's first two derivatives.  This is the
apparent-horizon expansion Θ = D_i s^i + K_ij s^i s^j − K of the 3+1 split (up to a positive
factor) on spacelike slices, and it stays defined on null slices (ingoing Eddington–Finkelstein)
where the spatial metric is degenerate.  Each ℓ is scaled to |c| = 1, so only signs and roots of
θ carry meaning.

A time-independent surface F = 0 is null where g^{μν}∂_μF∂_νF = M_FF = 0 (a Killing horizon of a
stationary field, in any chart; static charts included, where g^{ij} stays smooth although g_rr
has a pole).  ``null_condition`` returns M_FF / |g^{ij}|_F and the orientation −M_tF = dF(−∇t):
negative when future light cones point into F < 0 (a future, black-hole horizon), positive for a
past (white-hole or expanding) one, zero in a time-symmetric chart.
"""

from __future__ import annotations

import numpy as np

from .slicing import PointGeometry
from .surfaces import SurfacePoints

TIME_FUNCTION_TOL = 1e-2  # g^{tt} may exceed 0 by this fraction of max|M| (interpolation error on null slices)


def normal_gram(ginv: np.ndarray, dF: np.ndarray) -> np.ndarray:
    """M: (P, 2, 2) from g^{μν} (P, d, d) and the spatial gradient ∂_iF (P, D)."""
    M = np.empty((len(dF), 2, 2))
    M[:, 0, 0] = ginv[:, 0, 0]
    M[:, 0, 1] = M[:, 1, 0] = np.einsum("pi,pi->p", ginv[:, 0, 1:], dF)
    M[:, 1, 1] = np.einsum("pi,pij,pj->p", dF, ginv[:, 1:, 1:], dF)
    return M


def null_normals(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(c_out, c_in, valid): the future outgoing and ingoing null normals as coefficients (P, 2)
    of (dt, dF), unit Euclidean norm; valid where S is spacelike (det M < 0) and t is a time
    function (g^{tt} ≤ 0), so that the time orientation is defined."""
    with np.errstate(all="ignore"):
        w, Q = np.linalg.eigh(np.where(np.isfinite(M), M, 0.0))
    scale = np.abs(np.where(np.isfinite(M), M, 0.0)).max(axis=(-1, -2))
    valid = (np.isfinite(M).all(axis=(-1, -2)) & (w[:, 0] < 0) & (w[:, 1] > 0)
             & (M[:, 0, 0] <= TIME_FUNCTION_TOL * scale))  # t a time function: g^{tt} ≤ 0 (up to rounding)
    a, b = np.sqrt(np.maximum(w[:, 1], 0.0)), np.sqrt(np.maximum(-w[:, 0], 0.0))
    c1 = np.einsum("pij,pj->pi", Q, np.stack([a, b], -1))
    c2 = np.einsum("pij,pj->pi", Q, np.stack([a, -b], -1))
    c1 /= np.maximum(np.linalg.norm(c1, axis=-1, keepdims=True), 1e-300)
    c2 /= np.maximum(np.linalg.norm(c2, axis=-1, keepdims=True), 1e-300)
    # both future or both past: g(ℓ1, ℓ2) < 0; then future: dt(ℓ1 + ℓ2) > 0 (robust on null slices,
    # where dt(ℓ_in) = 0 up to rounding but dt(ℓ_out) > 0)
    c2 = np.where((np.einsum("pi,pij,pj->p", c1, M, c2) > 0)[:, None], -c2, c2)
    past = np.einsum("pj,pj->p", M[:, 0], c1 + c2) < 0
    c1 = np.where(past[:, None], -c1, c1)
    c2 = np.where(past[:, None], -c2, c2)
    dt1, dF1 = np.einsum("pij,pj->pi", M, c1).T
    dt2, dF2 = np.einsum("pij,pj->pi", M, c2).T
    first_out = dF1 * dt2 - dF2 * dt1 > 0
    c_out = np.where(first_out[:, None], c1, c2)
    c_in = np.where(first_out[:, None], c2, c1)
    return c_out, c_in, valid


def expansions(pg: PointGeometry, sp: SurfacePoints) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ_out, θ_in, valid): (P,) null expansions of S at its points."""
    P, d = pg.g.shape[0], pg.g.shape[-1]
    M = normal_gram(pg.ginv, sp.dF)
    c_out, c_in, valid = null_normals(M)
    e = np.zeros((P, 2, d))
    e[:, 0, 0] = 1.0
    e[:, 1, 1:] = sp.dF
    up = np.einsum("pmn,pan->pam", pg.ginv, e)  # e_A^μ
    with np.errstate(all="ignore"):
        Minv = np.linalg.inv(np.where(valid[:, None, None], M, np.eye(2)))
    q = pg.ginv - np.einsum("pam,pab,pbn->pmn", up, Minv, up)
    ddF = np.zeros((P, d, d))
    ddF[:, 1:, 1:] = sp.ddF
    out = []
    for c in (c_out, c_in):
        ell = c[:, :1] * e[:, 0] + c[:, 1:] * e[:, 1]  # ℓ_λ (P, d)
        A = c[:, 1, None, None] * ddF - np.einsum("plmn,pl->pmn", pg.christoffel, ell)
        out.append(np.einsum("pmn,pmn->p", q, A))
    theta_out, theta_in = out
    valid = valid & np.isfinite(theta_out) & np.isfinite(theta_in)
    return theta_out, theta_in, valid


def null_condition(ginv: np.ndarray, dF: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, orientation, valid): Φ = g^{ij}∂_iF∂_jF / |g^{ij}|_F (P,), orientation = −g^{ti}∂_iF
    divided by the same scale (P,) (see the module docstring)."""
    scale = np.linalg.norm(ginv[:, 1:, 1:], axis=(-1, -2)) * np.maximum((dF * dF).sum(-1), 1e-300)
    phi = np.einsum("pi,pij,pj->p", dF, ginv[:, 1:, 1:], dF) / scale
    orient = -np.einsum("pi,pi->p", ginv[:, 0, 1:], dF) / np.sqrt(scale)
    valid = np.isfinite(phi) & np.isfinite(orient) & (scale > 0)
    return phi, orient, valid
