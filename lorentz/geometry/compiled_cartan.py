"""The clamped exponential of symmetric matrices (n ≥ 3) for training, forward and backward, as compiled loops (numba).

The same mathematics as ``symexp._CartanExp`` after the same eigendecomposition (for n = 3 the closed form
``symexp._eigh_3x3``, compiled here too; LAPACK's for n ≥ 4 and where asked), one matrix at a time instead of
~200 tensor operations over the batch (3×3; for n ≥ 4 tens of batched n×n products):

    H = U diag(λ) Uᵀ,  s = max_i |λ_i|,  c = tanh(s/L)/(s/L + ε),  μ = c·λ,
    E = U diag(e^μ) Uᵀ;

backward (Daleckii–Krein, then the clamp's chain rule)

    H̃̄ = U (F ∘ (Uᵀ Ē U) + diag(μ̄)) Uᵀ,   F_ij = e^{max(μ_i, μ_j)}·(1 − e^{−|μ_i − μ_j|})/|μ_i − μ_j|,
    H̄ = c·H̃̄ + (∂c/∂s)⟨H̃̄, H⟩·∂s/∂H,   L̄ = (∂c/∂L)⟨H̃̄, H⟩,

with ∂s/∂H the mean of sign(λ_i) u_i u_iᵀ over the eigenvalues that attain s; ``CompiledCartanMetric`` also forms
G = E η E and takes Ē = Ḡ E η + η E Ḡ.  Why: at the training batch (9,600 matrices a btz3d step) the tensor path
is ~200 launches of small elementwise kernels forward and ~30 batched 3×3 products backward, each paying its
dispatch; here each matrix is a few hundred flops in registers.  H ↦ G forward and backward takes 0.41× the
tensor path's time in 3D, 0.70× in 4D, 0.79× in 6D (``python benchmarks/bench_assembly.py``), the btz3d training
step 0.85–0.91× (``python benchmarks/bench_compiled_step.py --switch cartan``).  n = 2 keeps the tensor closed form
``symexp._cartan_exp_2x2``: with a compiled 2×2 eigendecomposition in front of these loops the planar2d step took
1.01× its time.

Arithmetic: float64 throughout, the operations of the tensor path in its order, so the two agree to rounding
(the transcendental functions are libm's here and torch's vectorised ones there).  ``tests/test_compiled_cartan.py``
compares values and gradients.

Shapes: H (N, n, n), L (N,) or none → E or G (N, n, n), μ (N, n) ascending, s (N,).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import torch

from lorentz.geometry.clamp import EPS as EPS_CLAMP  # the ε of c(s); a compiled loop reads it as a constant

_F64_EPS = float(np.finfo(np.float64).eps)
_TINY = float(np.finfo(np.float64).tiny)


class CompiledCartanExp(torch.autograd.Function):
    """(H (N, n, n) float64, L (N,) float64 or None) → (E (N, n, n), μ (N, n), s (N,)); differentiable in H, L.
    The eigendecomposition compiled for n = 3 (``_eigh_3x3``) unless ``closed_form`` is False, LAPACK's
    (``torch.linalg.eigh``, as the tensor path takes it) otherwise and for n ≥ 4."""

    @staticmethod
    def forward(ctx, H: torch.Tensor, L: torch.Tensor | None, closed_form: bool = True):
        Hn = np.ascontiguousarray(H.detach().numpy())
        N, n = Hn.shape[0], Hn.shape[-1]
        has_L = L is not None
        Ln = np.ascontiguousarray(L.detach().numpy()) if has_L else np.ones(N)
        E, s, c, mu = np.empty((N, n, n)), np.empty(N), np.empty(N), np.empty((N, n))
        if n == 3 and closed_form:
            lam, U = np.empty((N, n)), np.empty((N, n, n))
            _eigh_3x3(Hn, lam, U)
        else:  # LAPACK's, as the tensor path takes it (symexp.symmetric_eigh)
            lam_t, U_t = torch.linalg.eigh(H.detach())
            lam, U = np.ascontiguousarray(lam_t.numpy()), np.ascontiguousarray(U_t.numpy())
        _clamped_exp(Ln, has_L, lam, U, E, s, c, mu)
        ctx.has_L = has_L
        ctx.arrays = (Hn, Ln, lam, U, s, c, mu)
        s_t = torch.from_numpy(s)
        ctx.mark_non_differentiable(s_t)
        return torch.from_numpy(E), torch.from_numpy(mu), s_t

    @staticmethod
    def backward(ctx, gE, gmu, _gs):
        Hn, Ln, lam, U, s, c, mu = ctx.arrays
        N, n = Hn.shape[0], Hn.shape[-1]
        gEn = np.zeros((N, n, n)) if gE is None else np.ascontiguousarray(gE.detach().to(torch.float64).numpy())
        gmun = np.zeros((N, n)) if gmu is None else np.ascontiguousarray(gmu.detach().to(torch.float64).numpy())
        gH, gL = np.empty((N, n, n)), np.empty(N)
        _backward(Hn, Ln, ctx.has_L, lam, U, s, c, mu, gEn, gmun, gH, gL)
        return torch.from_numpy(gH), (torch.from_numpy(gL) if ctx.has_L and ctx.needs_input_grad[1] else None), None


class CompiledCartanMetric(torch.autograd.Function):
    """(H (N, n, n), L (N,) or None, η (n,) the signature's diagonal) → (G = E η E (N, n, n), μ (N, n), s (N,)),
    with E = exp(H̃) as ``CompiledCartanExp``'s; differentiable in H, L.  Backward: Ē = Ḡ E η + η E Ḡ (E is
    symmetric, η diagonal), then ``CompiledCartanExp``'s."""

    @staticmethod
    def forward(ctx, H: torch.Tensor, L: torch.Tensor | None, eta: tuple[float, ...], closed_form: bool = True):
        E_t, mu_t, s_t = CompiledCartanExp.forward(ctx, H, L, closed_form)
        E, eta_n = E_t.numpy(), np.asarray(eta, dtype=np.float64)
        G = np.empty_like(E)
        _metric(E, eta_n, G)
        ctx.E, ctx.eta = E, eta_n
        return torch.from_numpy(G), mu_t, s_t

    @staticmethod
    def backward(ctx, gG, gmu, _gs):
        gE = None
        if gG is not None:
            gE = np.empty_like(ctx.E)
            _metric_backward(ctx.E, ctx.eta, np.ascontiguousarray(gG.detach().to(torch.float64).numpy()), gE)
            gE = torch.from_numpy(gE)
        gH, gL, _ = CompiledCartanExp.backward(ctx, gE, gmu, None)
        return gH, gL, None, None


def takes_compiled(H: torch.Tensor, L: torch.Tensor | None) -> bool:
    """Whether the compiled loops serve a ``cartan_exp`` call: training's (a gradient to H) on plain CPU float64
    tensors, H (..., n, n) with n ≥ 3, with no dispatch mode active (one that counts or transforms operations must
    see them)."""
    if not (H.requires_grad and torch.is_grad_enabled()) or H.dim() < 3 or H.shape[-1] < 3:
        return False
    for t in (H,) if L is None else (H, L):
        if t.device.type != "cpu" or type(t) is not torch.Tensor or t.dtype != torch.float64:
            return False
    return torch._C._len_torch_dispatch_stack() == 0


@numba.njit(cache=True)
def _eigh_3x3(H, lam_out, U_out):
    """Smith's closed form, ``symexp._eigh_3x3``'s operations one matrix at a time: λ (N, 3) ascending, U (N, 3, 3)."""
    N = H.shape[0]
    for p in range(N):
        scale = 0.0
        for i in range(3):
            for j in range(3):
                scale = max(scale, abs(H[p, i, j]))
        if not scale > 0:
            scale = 1.0
        k0 = 1.0 / scale
        a, b, c = H[p, 0, 0] * k0, H[p, 1, 1] * k0, H[p, 2, 2] * k0
        d = 0.5 * (H[p, 0, 1] + H[p, 1, 0]) * k0
        e = 0.5 * (H[p, 1, 2] + H[p, 2, 1]) * k0
        f = 0.5 * (H[p, 0, 2] + H[p, 2, 0]) * k0
        q = (a + b + c) / 3.0
        a, b, c = a - q, b - q, c - q
        pn = math.sqrt((a * a + b * b + c * c + 2.0 * (d * d + e * e + f * f)) / 6.0)
        k = 1.0 / (pn if pn > 0 else 1.0)
        a, b, c, d, e, f = a * k, b * k, c * k, d * k, e * k, f * k
        r = 0.5 * (a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f))
        phi = math.acos(min(max(r, -1.0), 1.0)) / 3.0
        top = r >= 0
        beta = 2.0 * math.cos(phi if top else phi + 2.0 * math.pi / 3.0)
        ma, mb, mc = a - beta, b - beta, c - beta
        x1, y1, z1 = d * e - f * mb, f * d - ma * e, ma * mb - d * d
        x2, y2, z2 = d * mc - f * e, f * f - ma * mc, ma * e - d * f
        x3, y3, z3 = mb * mc - e * e, e * f - d * mc, d * e - mb * f
        n1, n2, n3 = x1 * x1 + y1 * y1 + z1 * z1, x2 * x2 + y2 * y2 + z2 * z2, x3 * x3 + y3 * y3 + z3 * z3
        x, y, z, n = x1, y1, z1, n1
        if n2 > n1:
            x, y, z = x2, y2, z2
        n = max(n1, n2)
        if n3 > n:
            x, y, z = x3, y3, z3
        n = max(n, n3)
        none = n == 0
        kv = 1.0 / math.sqrt(1.0 if none else n)
        vx, vy, vz = (1.0 if none else x * kv), y * kv, z * kv
        lean = abs(vx) > abs(vy)
        ku = 1.0 / math.sqrt(vx * vx + vz * vz if lean else vy * vy + vz * vz)
        ux = (-vz if lean else 0.0) * ku
        uy = (0.0 if lean else vz) * ku
        uz = (vx if lean else -vy) * ku
        wx, wy, wz = vy * uz - vz * uy, vz * ux - vx * uz, vx * uy - vy * ux
        bux, buy, buz = a * ux + d * uy + f * uz, d * ux + b * uy + e * uz, f * ux + e * uy + c * uz
        bwx, bwy, bwz = a * wx + d * wy + f * wz, d * wx + b * wy + e * wz, f * wx + e * wy + c * wz
        bvx, bvy, bvz = a * vx + d * vy + f * vz, d * vx + b * vy + e * vz, f * vx + e * vy + c * vz
        m00 = ux * bux + uy * buy + uz * buz
        m11 = wx * bwx + wy * bwy + wz * bwz
        m01 = 0.5 * (ux * bwx + uy * bwy + uz * bwz + wx * bux + wy * buy + wz * buz)
        iso = vx * bvx + vy * bvy + vz * bvz
        mm, dd = 0.5 * (m00 + m11), 0.5 * (m00 - m11)
        rho = math.hypot(dd, m01)
        flat = rho > 0
        rs = rho if flat else 1.0
        larger = math.sqrt(0.5 + 0.5 * abs(dd) / rs) if flat else 1.0
        other = m01 / (2.0 * rs * larger)
        cs, sn = (larger, other) if dd >= 0 else (other, larger)
        lox, loy, loz = cs * wx - sn * ux, cs * wy - sn * uy, cs * wz - sn * uz
        hix, hiy, hiz = cs * ux + sn * wx, cs * uy + sn * wy, cs * uz + sn * wz
        l0, l1 = mm - rho, mm + rho
        if top:
            lam0, lam1, lam2 = l0, l1, max(iso, l1)
            c0x, c0y, c0z, c1x, c1y, c1z, c2x, c2y, c2z = lox, loy, loz, hix, hiy, hiz, vx, vy, vz
        else:
            lam0, lam1, lam2 = min(iso, l0), l0, l1
            c0x, c0y, c0z, c1x, c1y, c1z, c2x, c2y, c2z = vx, vy, vz, lox, loy, loz, hix, hiy, hiz
        if pn == 0:  # H = qI: λ = H₀₀ three times and U = I exactly
            lam0 = lam1 = lam2 = H[p, 0, 0]
            c0x, c0y, c0z, c1x, c1y, c1z, c2x, c2y, c2z = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        else:
            lam0, lam1, lam2 = (q + pn * lam0) * scale, (q + pn * lam1) * scale, (q + pn * lam2) * scale
        U_out[p, 0, 0], U_out[p, 1, 0], U_out[p, 2, 0] = c0x, c0y, c0z
        U_out[p, 0, 1], U_out[p, 1, 1], U_out[p, 2, 1] = c1x, c1y, c1z
        U_out[p, 0, 2], U_out[p, 1, 2], U_out[p, 2, 2] = c2x, c2y, c2z
        lam_out[p, 0], lam_out[p, 1], lam_out[p, 2] = lam0, lam1, lam2


@numba.njit(cache=True)
def _clamped_exp(L, has_L, lam, U, E, s_out, c_out, mu_out):
    """s = max|λ|, c = tanh(s/L)/(s/L + ε) (1 without a clamp), μ = c·λ, E = U diag(e^μ) Uᵀ."""
    N, n = lam.shape
    ex = np.empty(n)
    for p in range(N):
        s = 0.0
        for k in range(n):
            s = max(s, abs(lam[p, k]))
        if has_L:
            u = s / L[p]
            cf = math.tanh(u) / (u + EPS_CLAMP)
        else:
            cf = 1.0
        s_out[p], c_out[p] = s, cf
        for k in range(n):
            mu_out[p, k] = cf * lam[p, k]
            ex[k] = math.exp(mu_out[p, k])
        for i in range(n):
            for j in range(i, n):
                v = 0.0
                for k in range(n):
                    v += U[p, i, k] * ex[k] * U[p, j, k]
                E[p, i, j] = v
                E[p, j, i] = v


@numba.njit(cache=True)
def _backward(H, L, has_L, lam, U, s_arr, c_arr, mu, gE, gmu, gH, gL):
    """H̄ (N, n, n) and L̄ (N,) from Ē (N, n, n) and μ̄ (N, n): Daleckii–Krein, then the clamp (module doc)."""
    N, n = lam.shape
    F = np.empty((n, n))
    M = np.empty((n, n))
    T = np.empty((n, n))
    G = np.empty((n, n))
    w = np.empty(n)
    ex = np.empty(n)
    for p in range(N):
        for i in range(n):  # F: the divided differences of exp at μ, e^{max(μ_i, μ_j)} from the diagonal's
            ex[i] = math.exp(mu[p, i])
            F[i, i] = ex[i]
        for i in range(n):
            for j in range(i + 1, n):
                dm = abs(mu[p, i] - mu[p, j])
                qf = 1.0 if dm == 0 else -math.expm1(-dm) / dm
                v = (ex[i] if mu[p, i] >= mu[p, j] else ex[j]) * qf
                F[i, j] = v
                F[j, i] = v
        for i in range(n):  # T = Ē U
            for j in range(n):
                v = 0.0
                for k in range(n):
                    v += gE[p, i, k] * U[p, k, j]
                T[i, j] = v
        for i in range(n):  # M = F ∘ (Uᵀ T) + diag(μ̄)
            for j in range(n):
                v = 0.0
                for k in range(n):
                    v += U[p, k, i] * T[k, j]
                M[i, j] = F[i, j] * v
            M[i, i] += gmu[p, i]
        for i in range(n):  # T = U M
            for j in range(n):
                v = 0.0
                for k in range(n):
                    v += U[p, i, k] * M[k, j]
                T[i, j] = v
        for i in range(n):  # H̃̄ = T Uᵀ
            for j in range(n):
                v = 0.0
                for k in range(n):
                    v += T[i, k] * U[p, j, k]
                G[i, j] = v
        if not has_L:
            for i in range(n):
                for j in range(n):
                    gH[p, i, j] = G[i, j]
            gL[p] = 0.0
            continue
        proj = 0.0
        for i in range(n):
            for j in range(n):
                proj += G[i, j] * H[p, i, j]
        s, cf = s_arr[p], c_arr[p]
        u = s / L[p]
        th = math.tanh(u)
        dc_du = ((1.0 - th * th) * (u + EPS_CLAMP) - th) / ((u + EPS_CLAMP) * (u + EPS_CLAMP))
        dc_ds, dc_dL = dc_du / L[p], -dc_du * s / (L[p] * L[p])
        tol = 64.0 * _F64_EPS * max(s, _TINY)
        count = 0.0
        for k in range(n):  # ∂s/∂H: the mean of sign(λ_k) u_k u_kᵀ over the eigenvalues that attain s
            w[k] = 1.0 if abs(lam[p, k]) >= s - tol else 0.0
            count += w[k]
        for k in range(n):
            w[k] *= np.sign(lam[p, k]) / count
        kk = dc_ds * proj
        for i in range(n):
            for j in range(n):
                ds = 0.0
                for k in range(n):
                    ds += U[p, i, k] * w[k] * U[p, j, k]
                gH[p, i, j] = cf * G[i, j] + kk * ds
        gL[p] = dc_dL * proj


@numba.njit(cache=True)
def _metric(E, eta, G):
    """G_ij = Σ_k η_k E_ki E_kj."""
    N, n = E.shape[0], E.shape[1]
    for p in range(N):
        for i in range(n):
            for j in range(i, n):
                v = 0.0
                for k in range(n):
                    v += eta[k] * E[p, k, i] * E[p, k, j]
                G[p, i, j] = v
                G[p, j, i] = v


@numba.njit(cache=True)
def _metric_backward(E, eta, gG, gE):
    """Ē = Ḡ E η + η E Ḡ:  Ē_km = Σ_j (Ḡ_kj E_jm η_m + η_k E_kj Ḡ_jm)."""
    N, n = E.shape[0], E.shape[1]
    for p in range(N):
        for k in range(n):
            for m in range(n):
                a, b = 0.0, 0.0
                for j in range(n):
                    a += gG[p, k, j] * E[p, j, m]
                    b += E[p, k, j] * gG[p, j, m]
                gE[p, k, m] = a * eta[m] + eta[k] * b
