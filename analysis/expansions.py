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

from analysis.slicing import PointGeometry
from analysis.surfaces import SurfacePoints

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


def expansions_3p1(pg: PointGeometry, sp: SurfacePoints) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Θ_out, Θ_in, valid): the 3+1 expansions Θ± = ±D_i s^i + K_ij s^i s^j − K on a spacelike slice.

    γ_ij = g_ij, β_i = g_ti, α² = −g_tt + β_i β^i, s_i = ∂_iF/|∂F|_γ, and
    K_ij = (D_iβ_j + D_jβ_i − ∂_tγ_ij)/(2α) (K > 0 converging; the PG slice of Schwarzschild has
    Θ_out = (2/r)(1 − √(2M/r))).  D_i s^i = ∂_i s^i + s^i ∂_i ln√γ with ∂_i s^i expanded in
    γ^{ij}, ∂_kγ_ij and F's first and second derivatives.  The lapse enters only through K, so a
    time-symmetric slice (β = 0, ∂_tγ = 0: K = 0) is read correctly where α → 0 (the throat of
    isotropic Schwarzschild).  valid where γ is positive definite."""
    g, dg = pg.g, pg.dg
    gam = g[:, 1:, 1:]
    dgam = dg[:, 1:, 1:, 1:]  # ∂_k γ_ij [k, i, j]
    with np.errstate(all="ignore"):
        w = np.linalg.eigvalsh(gam)
        valid = np.isfinite(w).all(-1) & (w[:, 0] > 1e-12 * np.abs(w).max(-1))
        gi = np.linalg.inv(np.where(valid[:, None, None], gam, np.eye(gam.shape[-1])))
        dF, ddF = sp.dF, sp.ddF
        dgi = -np.einsum("pka,pcab,pbl->pckl", gi, dgam, gi)  # ∂_c γ^{kl}
        N = np.sqrt(np.einsum("pk,pkl,pl->p", dF, gi, dF))
        s_up = np.einsum("pij,pj->pi", gi, dF) / N[:, None]
        dN = (np.einsum("pckl,pk,pl->pc", dgi, dF, dF) + 2 * np.einsum("pkl,pck,pl->pc", gi, ddF, dF)) / (2 * N[:, None])
        div = (np.einsum("piij,pj->p", dgi, dF) / N + np.einsum("pij,pij->p", gi, ddF) / N
               - np.einsum("pij,pj,pi->p", gi, dF, dN) / N**2)
        div = div + 0.5 * np.einsum("pi,pab,piab->p", s_up, gi, dgam)
        beta = g[:, 0, 1:]
        alpha = np.sqrt(np.maximum(-g[:, 0, 0] + np.einsum("pi,pij,pj->p", beta, gi, beta), 1e-300))
        low = 0.5 * (np.einsum("pikj->pkij", dgam) + np.einsum("pjki->pkij", dgam) - np.einsum("pkij->pkij", dgam))
        Gam = np.einsum("pak,pkij->paij", gi, low)  # Γ^a_ij of γ
        dbeta = dg[:, 1:, 0, 1:]  # ∂_i β_j
        Dbeta = dbeta - np.einsum("paij,pa->pij", Gam, beta)
        K = (Dbeta + np.swapaxes(Dbeta, -1, -2) - dg[:, 0, 1:, 1:]) / (2 * alpha[:, None, None])
        Kss = np.einsum("pij,pi,pj->p", K, s_up, s_up)
        trK = np.einsum("pij,pij->p", gi, K)
    valid = valid & np.isfinite(div) & np.isfinite(Kss) & np.isfinite(trK)
    return div + Kss - trK, -div + Kss - trK, valid


def null_condition(ginv: np.ndarray, dF: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, orientation, valid): Φ = g^{ij}∂_iF∂_jF / |g^{ij}|_F (P,), orientation = −g^{ti}∂_iF
    divided by the same scale (P,) (see the module docstring)."""
    scale = np.linalg.norm(ginv[:, 1:, 1:], axis=(-1, -2)) * np.maximum((dF * dF).sum(-1), 1e-300)
    phi = np.einsum("pi,pij,pj->p", dF, ginv[:, 1:, 1:], dF) / scale
    orient = -np.einsum("pi,pi->p", ginv[:, 0, 1:], dF) / np.sqrt(scale)
    valid = np.isfinite(phi) & np.isfinite(orient) & (scale > 0)
    return phi, orient, valid
