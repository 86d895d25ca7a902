"""Exponential of a clamped symmetric matrix from one eigendecomposition.

For symmetric H = U diag(λ) Uᵀ (float64) and a clamp scale L (or none):

    s  = max_i |λ_i|                        spectral norm
    c  = tanh(s/L)/(s/L + ε)                Cartan factor (c = 1 without a clamp)
    μ  = c·λ                                eigenvalues of H̃ = c·H
    E  = exp(H̃) = U diag(e^μ) Uᵀ

The backward pass is the Daleckii–Krein formula,
    H̃̄ = U (F ∘ (Uᵀ Ē U) + diag(μ̄)) Uᵀ,   F_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j),
with the divided difference written as e^{(μ_i+μ_j)/2}·sinh(d)/d, d = (μ_i − μ_j)/2, so it
is exact and finite when eigenvalues coincide (H = t_0·I is the common case).  The clamp
contributes H̄ = c·H̃̄ + (∂c/∂s)⟨H̃̄, H⟩·∂s/∂H, where ∂s/∂H averages sign(λ_i) u_i u_iᵀ
over the eigenvalues that attain the norm (a symmetric subgradient when the top
eigenvalue is repeated).  Unlike torch.linalg.eigh's own backward, nothing divides by
λ_i − λ_j.
"""

from __future__ import annotations

import torch

from lorentz.geometry.clamp import EPS, cartan_factor, cartan_factor_derivatives


def _sinhc(x: torch.Tensor) -> torch.Tensor:
    """sinh(x)/x, with its Taylor series near 0."""
    small = x.abs() < 1e-3
    xs = torch.where(small, torch.ones_like(x), x)
    x2 = x * x
    return torch.where(small, 1.0 + x2 / 6.0 + x2 * x2 / 120.0, torch.sinh(xs) / xs)


def exp_divided_differences(mu: torch.Tensor) -> torch.Tensor:
    """F: (..., n, n), F_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j), F_ii = e^{μ_i}, for μ: (..., n)."""
    a = mu.unsqueeze(-1)
    b = mu.unsqueeze(-2)
    return torch.exp(0.5 * (a + b)) * _sinhc(0.5 * (a - b))


def _eigh2(H: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """n = 2: with m = (a + c)/2, d = (a − c)/2, ρ = hypot(d, b) and θ = atan2(b, d)/2, λ = m ∓ ρ with
    eigenvectors (−sin θ, cos θ) and (cos θ, sin θ)."""
    a, b, c = H[..., 0, 0], H[..., 0, 1], H[..., 1, 1]
    m, d = 0.5 * (a + c), 0.5 * (a - c)
    rho = torch.hypot(d, b)
    theta = 0.5 * torch.atan2(b, d)
    cs, sn = torch.cos(theta), torch.sin(theta)
    lam = torch.stack([m - rho, m + rho], -1)
    U = torch.stack([torch.stack([-sn, cs], -1), torch.stack([cs, sn], -1)], -2)
    return lam, U


def _cross(a: tuple, b: tuple) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: tuple, b: tuple) -> torch.Tensor:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _unit(a: tuple) -> tuple:
    n = torch.sqrt(_dot(a, a)).clamp_min(torch.finfo(a[0].dtype).tiny)
    return tuple(x / n for x in a)


def _pick(masks: tuple, options: tuple) -> tuple:
    """Componentwise: options[0] where masks[0], else options[1] where masks[1], else options[2]."""
    return tuple(torch.where(masks[0], o0, torch.where(masks[1], o1, o2)) for o0, o1, o2 in zip(*options))


def _eigh3(H: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """n = 3 without iteration.  With q = tr H/3, A = H − qI and p = ‖A‖_F/√6, the eigenvalues are
    q + 2p·cos(φ + 2πk/3), φ = acos(det(A/p)/2)/3 (Smith 1961).  Of the largest and the smallest
    the one farther from the middle eigenvalue is *isolated* (its gap is at least half the spread):
    its eigenvector v is the largest cross product of two rows of A − (λ − q)I, well conditioned
    by that gap, and its eigenvalue the Rayleigh quotient vᵀHv; the other two solve the 2×2
    problem on the plane orthogonal to v (``_eigh2``), so repeated eigenvalues need no special
    case.  U is orthonormal by construction.  Written on the six entries (elementwise kernels, no
    batched 3×3 products)."""
    a, b, c = H[..., 0, 0], H[..., 1, 1], H[..., 2, 2]
    d, e, f = H[..., 0, 1], H[..., 0, 2], H[..., 1, 2]
    q = (a + b + c) / 3.0
    a0, b0, c0 = a - q, b - q, c - q
    p = torch.sqrt((a0 * a0 + b0 * b0 + c0 * c0 + 2.0 * (d * d + e * e + f * f)) / 6.0)
    det = a0 * (b0 * c0 - f * f) - d * (d * c0 - f * e) + e * (d * f - b0 * e)
    r = (0.5 * det / (p * p * p).clamp_min(torch.finfo(H.dtype).tiny)).clamp(-1.0, 1.0)
    phi = torch.acos(r) / 3.0
    top = r >= 0  # φ ≤ π/6: the largest eigenvalue is the isolated one, else the smallest
    shift = 2.0 * p * torch.where(top, torch.cos(phi), torch.cos(phi + 2.0 * torch.pi / 3.0))
    ma, mb, mc = a0 - shift, b0 - shift, c0 - shift
    r0, r1, r2 = (ma, d, e), (d, mb, f), (e, f, mc)
    c01, c02, c12 = _cross(r0, r1), _cross(r0, r2), _cross(r1, r2)
    n01, n02, n12 = _dot(c01, c01), _dot(c02, c02), _dot(c12, c12)
    v = _pick(((n01 >= n02) & (n01 >= n12), n02 >= n12), (c01, c02, c12))
    zero = _dot(v, v) <= 0  # A = 0 (H = qI): any basis
    one = torch.ones_like(a)
    v = _unit((torch.where(zero, 0 * one, v[0]), torch.where(zero, 0 * one, v[1]), torch.where(zero, one, v[2])))
    # an orthonormal basis (u, w) of the plane ⟂ v, from the coordinate axis least aligned with v
    ax, ay, az = v[0].abs(), v[1].abs(), v[2].abs()
    zero_ = 0 * one
    u = _unit(_pick(((ax <= ay) & (ax <= az), ay <= az),
                    ((zero_, v[2], -v[1]), (-v[2], zero_, v[0]), (v[1], -v[0], zero_))))  # v × e_x, e_y, e_z
    w = _cross(v, u)

    def Hx(x):
        return (a * x[0] + d * x[1] + e * x[2], d * x[0] + b * x[1] + f * x[2], e * x[0] + f * x[1] + c * x[2])

    Hu, Hw, Hv = Hx(u), Hx(w), Hx(v)
    P = torch.stack([torch.stack([_dot(u, Hu), _dot(u, Hw)], -1), torch.stack([_dot(w, Hu), _dot(w, Hw)], -1)], -2)
    lam2, U2 = _eigh2(P)
    x0 = tuple(U2[..., 0, 0] * ui + U2[..., 1, 0] * wi for ui, wi in zip(u, w))  # eigenvector of lam2[0]
    x1 = tuple(U2[..., 0, 1] * ui + U2[..., 1, 1] * wi for ui, wi in zip(u, w))
    lam_v = _dot(v, Hv)
    la, lb = lam2[..., 0], lam2[..., 1]
    # ascending: the isolated eigenvalue is the largest (top) or the smallest; max/min only settle
    # rounding where it ties with its neighbour
    lam = torch.where(top[..., None], torch.stack([la, lb, torch.maximum(lam_v, lb)], -1),
                      torch.stack([torch.minimum(lam_v, la), la, lb], -1))
    cols_top = torch.stack([torch.stack(x0, -1), torch.stack(x1, -1), torch.stack(v, -1)], -1)
    cols_bot = torch.stack([torch.stack(v, -1), torch.stack(x0, -1), torch.stack(x1, -1)], -1)
    return lam, torch.where(top[..., None, None], cols_top, cols_bot)


def symmetric_eigh(H: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(λ: (..., n) ascending, U: (..., n, n) orthonormal columns) with H = U diag(λ) Uᵀ, for
    symmetric H: (..., n, n).  n = 2 and 3 in closed form (``_eigh2``, ``_eigh3``; errors of order
    ε‖H‖, as LAPACK's, and several times faster than its per-matrix calls on batches of small
    matrices); other n: torch.linalg.eigh."""
    n = H.shape[-1]
    if n == 2:
        return _eigh2(H)
    if n == 3 and CLOSED_FORM_3x3:
        return _eigh3(H)
    return torch.linalg.eigh(H)


CLOSED_FORM_3x3 = True  # switch for benchmarks (A/B against LAPACK)


class _CartanExp(torch.autograd.Function):
    @staticmethod
    def forward(ctx, H, L):
        lam, U = symmetric_eigh(H)
        s = lam.abs().amax(dim=-1)
        if L is None:
            c = torch.ones_like(s)
        else:
            c = cartan_factor(s, L)
        mu = c.unsqueeze(-1) * lam
        E = (U * torch.exp(mu).unsqueeze(-2)) @ U.transpose(-1, -2)
        ctx.has_L = L is not None
        ctx.save_for_backward(H, lam, U, s, c, mu, L if L is not None else s)
        ctx.mark_non_differentiable(s)
        return E, mu, s

    @staticmethod
    def backward(ctx, gE, gmu, _gs):
        H, lam, U, s, c, mu, L = ctx.saved_tensors
        Ut = U.transpose(-1, -2)
        inner = torch.zeros_like(H)
        if gE is not None:
            inner = exp_divided_differences(mu) * (Ut @ gE @ U)
        if gmu is not None:
            inner = inner + torch.diag_embed(gmu)
        gHt = U @ inner @ Ut  # gradient w.r.t. H̃
        if not ctx.has_L:
            return gHt, None
        proj = (gHt * H).sum(dim=(-1, -2))  # ⟨H̃̄, H⟩
        dc_ds, dc_dL = cartan_factor_derivatives(s, L, EPS)
        tol = 64.0 * torch.finfo(lam.dtype).eps * s.clamp_min(torch.finfo(lam.dtype).tiny)
        top = (lam.abs() >= (s - tol).unsqueeze(-1)).to(lam.dtype)
        weights = top * torch.sign(lam) / top.sum(dim=-1, keepdim=True)
        ds_dH = (U * weights.unsqueeze(-2)) @ Ut
        gH = c[..., None, None] * gHt + (dc_ds * proj)[..., None, None] * ds_dH
        gL = dc_dL * proj if ctx.needs_input_grad[1] else None
        return gH, gL


def cartan_exp(H: torch.Tensor, L: torch.Tensor | None = None):
    """E = exp(c·H) for symmetric H: (..., n, n); L: (...) or None (no clamp).

    Returns (E: (..., n, n), μ: (..., n) eigenvalues of H̃ ascending, s: (...) = ‖H‖).
    """
    if H.shape[-1] != H.shape[-2]:
        raise ValueError(f"H must be square, got shape {tuple(H.shape)}")
    if L is not None:
        L = torch.as_tensor(L, dtype=H.dtype, device=H.device).expand(H.shape[:-2]).contiguous()
    return _CartanExp.apply(H, L)


def sym_expm(H: torch.Tensor) -> torch.Tensor:
    """exp(H) for symmetric H: (..., n, n), with the stable backward."""
    return cartan_exp(H, None)[0]
