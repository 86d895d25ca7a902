"""Exponential of a clamped symmetric matrix from one eigendecomposition.

For symmetric H = U diag(λ) Uᵀ (float64) and a clamp scale L (or none):

    s  = max_i |λ_i|                        spectral norm
    c  = tanh(s/L)/(s/L + ε)                Cartan factor (c = 1 without a clamp)
    μ  = c·λ                                eigenvalues of H̃ = c·H
    E  = exp(H̃) = U diag(e^μ) Uᵀ

The backward pass is the Daleckii–Krein formula,
    H̃̄ = U (F ∘ (Uᵀ Ē U) + diag(μ̄)) Uᵀ,   F_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j),
with the divided difference written as e^{max(μ_i,μ_j)}·(1 − e^{−d})/d, d = |μ_i − μ_j|, so it
is exact and finite when eigenvalues coincide (H = t_0·I is the common case).  The clamp
contributes H̄ = c·H̃̄ + (∂c/∂s)⟨H̃̄, H⟩·∂s/∂H, where ∂s/∂H averages sign(λ_i) u_i u_iᵀ
over the eigenvalues that attain the norm (a symmetric subgradient when the top
eigenvalue is repeated).  Unlike torch.linalg.eigh's own backward, nothing divides by
λ_i − λ_j.
"""

from __future__ import annotations

import math

import torch

from lorentz.geometry.clamp import EPS, cartan_factor, cartan_factor_derivatives


def exp_divided_differences(mu: torch.Tensor) -> torch.Tensor:
    """F: (..., n, n), F_ij = (e^{μ_i} − e^{μ_j})/(μ_i − μ_j), F_ii = e^{μ_i}, for μ: (..., n).

    Written as e^{max(μ_i, μ_j)}·(1 − e^{−d})/d with d = |μ_i − μ_j| and 1 − e^{−d} = −expm1(−d):
    exactly symmetric, no intermediate above e^{max μ}, accurate to rounding as d → 0 (the limit 1
    at d = 0), and 3× faster than the e^{(μ_i+μ_j)/2}·sinh(d/2)/(d/2) it replaces (1.6 against
    4.8 ms at 9,600 3×3 matrices, float64, one thread)."""
    a = mu.unsqueeze(-1)
    b = mu.unsqueeze(-2)
    d = (a - b).abs()
    same = d == 0
    q = torch.where(same, 1.0, -torch.expm1(-d) / torch.where(same, 1.0, d))
    return torch.exp(torch.maximum(a, b)) * q


def symmetric_eigh(H: torch.Tensor, closed_form_3x3: bool = False) -> tuple[torch.Tensor, torch.Tensor]:
    """(λ: (..., n) ascending, U: (..., n, n) orthonormal columns) with H = U diag(λ) Uᵀ, for
    symmetric H: (..., n, n).  n = 2 in closed form: with m = (a + c)/2, d = (a − c)/2, ρ = hypot(d, b)
    and θ = atan2(b, d)/2, λ = m ∓ ρ with eigenvectors (−sin θ, cos θ) and (cos θ, sin θ) — backward
    stable as LAPACK's (errors of order ε‖H‖), and 7× faster than its per-matrix call at 15,360
    matrices; n = 3 in closed form (``_eigh_3x3``) if ``closed_form_3x3``; otherwise torch.linalg.eigh."""
    if H.shape[-1] == 3 and closed_form_3x3:
        return _eigh_3x3(H)
    if H.shape[-1] != 2:
        return torch.linalg.eigh(H)
    a, b, c = H[..., 0, 0], H[..., 0, 1], H[..., 1, 1]
    m, d = 0.5 * (a + c), 0.5 * (a - c)
    rho = torch.hypot(d, b)
    theta = 0.5 * torch.atan2(b, d)
    cs, sn = torch.cos(theta), torch.sin(theta)
    lam = torch.stack([m - rho, m + rho], -1)
    U = torch.stack([torch.stack([-sn, cs], -1), torch.stack([cs, sn], -1)], -2)
    return lam, U


def _eigh_3x3(H: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``symmetric_eigh`` for n = 3 without iteration, on the six entries as (...)-shaped tensors.

    H is first divided by its largest entry (no overflow or underflow in the squares).  With
    q = tr H/3, B = (H − qI)/p and p = ‖H − qI‖_F/√6, B's eigenvalues are 2cos(φ + 2πk/3) with
    φ = acos(det B/2)/3 (Smith 1961).  The largest (det B ≥ 0, φ ≤ π/6) or else the smallest is
    *isolated*: at least √3 from the other two in B's units.  Its eigenvector v, the largest
    cross product of two rows of B − βI, is well conditioned by that gap, and its eigenvalue is the
    Rayleigh quotient vᵀBv; the other two solve the 2×2 problem on the plane ⟂ v (basis u, w with
    u from the axis v leans on least), so that repeated eigenvalues need no special case and U is
    orthonormal by construction; H = qI gives U = I exactly.  Errors of order ε‖H‖ as LAPACK's
    (``tests/test_symexp.py``)."""
    where = torch.where
    scale = H.abs().amax(dim=(-1, -2))
    scale = where(scale > 0, scale, 1.0)
    k0 = 1.0 / scale
    a, b, c = H[..., 0, 0] * k0, H[..., 1, 1] * k0, H[..., 2, 2] * k0
    d = 0.5 * (H[..., 0, 1] + H[..., 1, 0]) * k0
    e = 0.5 * (H[..., 1, 2] + H[..., 2, 1]) * k0
    f = 0.5 * (H[..., 0, 2] + H[..., 2, 0]) * k0
    q = (a + b + c) / 3.0
    a, b, c = a - q, b - q, c - q
    p = torch.sqrt((a * a + b * b + c * c + 2.0 * (d * d + e * e + f * f)) / 6.0)
    k = 1.0 / where(p > 0, p, 1.0)  # p = 0: H = qI, B = 0 and every basis diagonalises it
    a, b, c, d, e, f = a * k, b * k, c * k, d * k, e * k, f * k
    r = 0.5 * (a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f))
    phi = torch.acos(r.clamp(-1.0, 1.0)) / 3.0
    top = r >= 0
    beta = 2.0 * torch.cos(where(top, phi, phi + 2.0 * math.pi / 3.0))
    ma, mb, mc = a - beta, b - beta, c - beta
    # the rows of B − βI are (ma, d, f), (d, mb, e), (f, e, mc); their three cross products
    x1, y1, z1 = d * e - f * mb, f * d - ma * e, ma * mb - d * d
    x2, y2, z2 = d * mc - f * e, f * f - ma * mc, ma * e - d * f
    x3, y3, z3 = mb * mc - e * e, e * f - d * mc, d * e - mb * f
    n1, n2, n3 = x1 * x1 + y1 * y1 + z1 * z1, x2 * x2 + y2 * y2 + z2 * z2, x3 * x3 + y3 * y3 + z3 * z3
    two = n2 > n1
    x, y, z, n = where(two, x2, x1), where(two, y2, y1), where(two, z2, z1), torch.maximum(n1, n2)
    three = n3 > n
    x, y, z, n = where(three, x3, x), where(three, y3, y), where(three, z3, z), torch.maximum(n, n3)
    none = n == 0  # B = 0
    kv = torch.rsqrt(where(none, 1.0, n))
    vx, vy, vz = where(none, 1.0, x * kv), y * kv, z * kv
    lean = vx.abs() > vy.abs()  # u = v × e_y / |…| if v leans on x more than on y, else v × e_x
    ku = torch.rsqrt(where(lean, vx * vx + vz * vz, vy * vy + vz * vz))
    ux, uy, uz = where(lean, -vz, 0.0) * ku, where(lean, 0.0, vz) * ku, where(lean, vx, -vy) * ku
    wx, wy, wz = vy * uz - vz * uy, vz * ux - vx * uz, vx * uy - vy * ux

    def B_times(x, y, z):
        return a * x + d * y + f * z, d * x + b * y + e * z, f * x + e * y + c * z

    bux, buy, buz = B_times(ux, uy, uz)
    bwx, bwy, bwz = B_times(wx, wy, wz)
    bvx, bvy, bvz = B_times(vx, vy, vz)
    m00 = ux * bux + uy * buy + uz * buz
    m11 = wx * bwx + wy * bwy + wz * bwz
    m01 = 0.5 * (ux * bwx + uy * bwy + uz * bwz + wx * bux + wy * buy + wz * buz)
    iso = vx * bvx + vy * bvy + vz * bvz
    mm, dd = 0.5 * (m00 + m11), 0.5 * (m00 - m11)
    rho = torch.hypot(dd, m01)
    # the rotation (cos θ, sin θ) with tan 2θ = m01/dd from half-angle formulas: the larger of the two
    # is √((1 + |dd|/ρ)/2), the other m01/(2ρ·larger); exact zeros stay zero (a block-diagonal H
    # keeps G_ti = 0 exactly), and ρ = 0 (a multiple of I on the plane) is no rotation
    flat = rho > 0
    rs = where(flat, rho, 1.0)
    larger = where(flat, torch.sqrt(0.5 + 0.5 * dd.abs() / rs), 1.0)
    other = m01 / (2.0 * rs * larger)
    right = dd >= 0
    cs, sn = where(right, larger, other), where(right, other, larger)
    lo = (cs * wx - sn * ux, cs * wy - sn * uy, cs * wz - sn * uz)  # eigenvector of mm − ρ
    hi = (cs * ux + sn * wx, cs * uy + sn * wy, cs * uz + sn * wz)  # … of mm + ρ
    v = (vx, vy, vz)
    # ascending: (lo, hi, v) where the isolated eigenvalue is the largest, else (v, lo, hi); max and
    # min only settle rounding where it ties with its neighbour
    l0, l1 = mm - rho, mm + rho
    lam = [where(top, l0, torch.minimum(iso, l0)), where(top, l1, l0), where(top, torch.maximum(iso, l1), l1)]
    cols = [[where(top, lo[i], v[i]) for i in range(3)], [where(top, hi[i], lo[i]) for i in range(3)],
            [where(top, v[i], hi[i]) for i in range(3)]]
    lam = (q + p * torch.stack(lam)) * scale  # (3, ...): stacked on a new first axis, the fast copy
    U = torch.stack([cols[j][i] for i in range(3) for j in range(3)])  # (9, ...): U_ij row-major
    lam, U = lam.movedim(0, -1), U.movedim(0, -1).reshape(*H.shape[:-2], 3, 3)
    # H = qI (p = 0; the common H = t_0·I): λ = H₀₀ three times and U = I exactly, as LAPACK gives
    # them, where the cross products above would leave U orthonormal only to rounding
    iso_H = (p == 0).unsqueeze(-1)
    lam = where(iso_H, H[..., :1, 0].expand_as(lam), lam)
    U = where(iso_H.unsqueeze(-1), torch.eye(3, dtype=H.dtype, device=H.device), U)
    return lam, U


class _CartanExp(torch.autograd.Function):
    @staticmethod
    def forward(ctx, H, L, closed_form=None):
        # 3×3 in closed form where a gradient is taken (training: 9,600 matrices a btz3d step, 72 →
        # 60 ms a step); LAPACK where none is (validation, probes, planning): the validator's
        # marginal surface fits move with 10⁻¹⁵ changes of G (commit 7b69827), so a checkpoint's
        # reading does not depend on the solver.  (Without a gradient the closed form is also slower
        # below ~500 matrices, the horizon finder's calls: 1.02 against 0.81 ms at 448, 0.92 against
        # 0.23 at 64; 0.67× LAPACK's time at 9,600, 0.31× at 10⁵.)
        lam, U = symmetric_eigh(H, closed_form_3x3=ctx.needs_input_grad[0] if closed_form is None else closed_form)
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
            return gHt, None, None
        proj = (gHt * H).sum(dim=(-1, -2))  # ⟨H̃̄, H⟩
        dc_ds, dc_dL = cartan_factor_derivatives(s, L, EPS)
        tol = 64.0 * torch.finfo(lam.dtype).eps * s.clamp_min(torch.finfo(lam.dtype).tiny)
        top = (lam.abs() >= (s - tol).unsqueeze(-1)).to(lam.dtype)
        weights = top * torch.sign(lam) / top.sum(dim=-1, keepdim=True)
        ds_dH = (U * weights.unsqueeze(-2)) @ Ut
        gH = c[..., None, None] * gHt + (dc_ds * proj)[..., None, None] * ds_dH
        gL = dc_dL * proj if ctx.needs_input_grad[1] else None
        return gH, gL, None


def _sinhc(x: torch.Tensor) -> torch.Tensor:
    """sinh(x)/x, by its Taylor series near 0 (both branches finite, so autograd through the
    ``where`` is too)."""
    small = x.abs() < 1e-3
    xs = torch.where(small, torch.ones_like(x), x)
    x2 = x * x
    return torch.where(small, 1.0 + x2 / 6.0 + x2 * x2 / 120.0, torch.sinh(xs) / xs)


def _cartan_exp_2x2(H: torch.Tensor, L: torch.Tensor | None):
    """``cartan_exp`` for n = 2 in closed form, differentiated by autograd.

    With m = (H₀₀ + H₁₁)/2, d = (H₀₀ − H₁₁)/2, b = (H₀₁ + H₁₀)/2 and ρ = √(d² + b²) the eigenvalues
    are m ∓ ρ, ‖H‖ = |m| + ρ, and with x = cρ, e = e^{cm}

        exp(cH) = e·[cosh x·I + sinh x·(H − m I)/ρ],   sinh x/ρ = c·sinhc(x)

    finite and smooth where H = m·I.  The diagonal entry whose two terms would cancel (E₀₀ for
    d < 0, E₁₁ for d > 0) is written e·[e^{−x} + c·sinhc(x)·b²/(ρ + |d|)] instead, the same value
    (cosh x − sinh x·|d|/ρ, with ρ − |d| = b²/(ρ + |d|)) without the loss: the small eigenvalue of E
    keeps its relative precision when the two differ by e^{2L} (planar2d's L = 12).  ρ carries
    the smallest normal number under the root so that its gradient at H = m·I is 0, the symmetric
    subgradient of ‖H‖ that ``_CartanExp`` uses there.  3× faster than the eigendecomposition
    and its Daleckii–Krein backward (forward and backward, 15,360 matrices, float64)."""
    a, c, b = H[..., 0, 0], H[..., 1, 1], 0.5 * (H[..., 0, 1] + H[..., 1, 0])
    m, d = 0.5 * (a + c), 0.5 * (a - c)
    rho = torch.sqrt(d * d + b * b + torch.finfo(H.dtype).tiny)
    s = m.abs() + rho
    cf = torch.ones_like(s) if L is None else cartan_factor(s, L)
    x = cf * rho
    e = torch.exp(cf * m)
    k = cf * _sinhc(x)  # sinh(x)/ρ
    ch = torch.cosh(x)
    small = torch.exp(-x) + k * b * b / (rho + d.abs())
    e00 = e * torch.where(d >= 0, ch + k * d, small)
    e11 = e * torch.where(d <= 0, ch - k * d, small)
    e01 = e * k * b
    E = torch.stack([torch.stack([e00, e01], -1), torch.stack([e01, e11], -1)], -2)
    return E, torch.stack([cf * (m - rho), cf * (m + rho)], -1), s.detach()


# Training (a gradient to H) of n ≥ 3 fields on the CPU in float64: the compiled loops of
# ``lorentz.geometry.compiled_cartan`` (numba), the tensor path's arithmetic one matrix at a time after the same
# eigendecomposition (3×3 in closed form, also compiled), forward and backward in 0.41× the tensor path's time
# at the btz3d batch, 0.70× in 4D, 0.79× in 6D (``benchmarks/bench_assembly.py``; the steps:
# ``benchmarks/bench_compiled_step.py``).
# COMPILED = False: the tensor path (a benchmark that counts operations under a dispatch mode, which sees
# the tensor path's and not a compiled loop's, sets it).
COMPILED = True


def cartan_exp(H: torch.Tensor, L: torch.Tensor | None = None, closed_form_3x3: bool | None = None):
    """E = exp(c·H) for symmetric H: (..., n, n); L: (...) or None (no clamp).

    Returns (E: (..., n, n), μ: (..., n) eigenvalues of H̃ ascending, s: (...) = ‖H‖).
    n = 2 in closed form (``_cartan_exp_2x2``); other n from one eigendecomposition: for n = 3 the
    closed-form one (``_eigh_3x3``) where a gradient to H is taken, LAPACK's otherwise, unless
    ``closed_form_3x3`` says which (a planner's table of 10⁵ matrices a call: 0.2–0.3× LAPACK's time).
    """
    if H.shape[-1] != H.shape[-2]:
        raise ValueError(f"H must be square, got shape {tuple(H.shape)}")
    if L is not None:
        L = torch.as_tensor(L, dtype=H.dtype, device=H.device).expand(H.shape[:-2]).contiguous()
    if H.shape[-1] == 2:
        return _cartan_exp_2x2(H, L)
    out = compiled_call(H, L, closed_form_3x3)
    if out is not None:
        return out
    return _CartanExp.apply(H, L, closed_form_3x3)


def compiled_call(H: torch.Tensor, L: torch.Tensor | None, closed_form_3x3: bool | None = None,
                  eta: tuple[float, ...] | None = None):
    """(E: (..., n, n), μ, s) by the compiled loops (``lorentz.geometry.compiled_cartan``), or with ``eta`` (the
    signature's diagonal) (G = E η E, μ, s), where they serve the call (``COMPILED``; n ≥ 3 under a gradient,
    ``takes_compiled``); None where they do not.  The eigendecomposition is the one the tensor path would take:
    for n = 3 the closed form unless ``closed_form_3x3`` is False, LAPACK's otherwise.  L: (...) like H's batch,
    or None."""
    if not (COMPILED and H.shape[-1] >= 3 and H.dim() >= 3):
        return None
    from lorentz.geometry.compiled_cartan import CompiledCartanExp, CompiledCartanMetric, takes_compiled

    if not takes_compiled(H, L):
        return None
    batch, n = H.shape[:-2], H.shape[-1]
    flat = (H.reshape(-1, n, n), None if L is None else L.reshape(-1))
    closed = closed_form_3x3 is not False
    try:
        if eta is None:
            E, mu, s = CompiledCartanExp.apply(*flat, closed)
        else:
            E, mu, s = CompiledCartanMetric.apply(*flat, tuple(float(v) for v in eta), closed)
    except (RuntimeError, TypeError):  # a tensor a transform wraps (torch.func), which has no numpy view
        return None
    return E.reshape(H.shape), mu.reshape(*batch, n), s.reshape(batch)


def sym_expm(H: torch.Tensor) -> torch.Tensor:
    """exp(H) for symmetric H: (..., n, n), with the stable backward."""
    return cartan_exp(H, None)[0]
