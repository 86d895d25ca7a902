"""The clamped exponential of 3×3 symmetric matrices for training, forward and backward, as compiled loops (numba).

The same mathematics as ``symexp._CartanExp`` with the closed-form eigendecomposition ``symexp._eigh_3x3``, one
matrix at a time instead of ~200 tensor operations over the batch:

    H = U diag(λ) Uᵀ (Smith's closed form),  s = max_i |λ_i|,  c = tanh(s/L)/(s/L + ε),  μ = c·λ,
    E = U diag(e^μ) Uᵀ;

backward (Daleckii–Krein, then the clamp's chain rule)

    H̃̄ = U (F ∘ (Uᵀ Ē U) + diag(μ̄)) Uᵀ,   F_ij = e^{max(μ_i, μ_j)}·(1 − e^{−|μ_i − μ_j|})/|μ_i − μ_j|,
    H̄ = c·H̃̄ + (∂c/∂s)⟨H̃̄, H⟩·∂s/∂H,   L̄ = (∂c/∂L)⟨H̃̄, H⟩,

with ∂s/∂H the mean of sign(λ_i) u_i u_iᵀ over the eigenvalues that attain s.  Why: at the training batch
(9,600 matrices a btz3d step) the tensor path is ~200 launches of small elementwise kernels forward and ~30
batched 3×3 products backward, each paying its dispatch; here each matrix is a few hundred flops in registers
(``benchmarks/bench_cartan_step.py``).

Arithmetic: float64 throughout, the operations of the tensor path in its order, so the two agree to rounding
(the transcendental functions are libm's here and torch's vectorised ones there).  ``tests/test_compiled_cartan.py``
compares values and gradients.

Shapes: H (N, 3, 3), L (N,) or none → E (N, 3, 3), μ (N, 3) ascending, s (N,).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import torch

EPS_CLAMP = 1e-12  # clamp.EPS, the ε of c(s) (the engine's value; copied, as a compiled loop reads a constant)
_F64_EPS = float(np.finfo(np.float64).eps)
_TINY = float(np.finfo(np.float64).tiny)


class CompiledCartanExp(torch.autograd.Function):
    """(H (N, 3, 3) float64, L (N,) float64 or None) → (E (N, 3, 3), μ (N, 3), s (N,)); differentiable in H, L."""

    @staticmethod
    def forward(ctx, H: torch.Tensor, L: torch.Tensor | None):
        Hn = np.ascontiguousarray(H.detach().numpy())
        N = Hn.shape[0]
        has_L = L is not None
        Ln = np.ascontiguousarray(L.detach().numpy()) if has_L else np.ones(N)
        E, lam, U = np.empty((N, 3, 3)), np.empty((N, 3)), np.empty((N, 3, 3))
        s, c, mu = np.empty(N), np.empty(N), np.empty((N, 3))
        _forward(Hn, Ln, has_L, E, lam, U, s, c, mu)
        ctx.has_L = has_L
        ctx.arrays = (Hn, Ln, lam, U, s, c, mu)
        s_t = torch.from_numpy(s)
        ctx.mark_non_differentiable(s_t)
        return torch.from_numpy(E), torch.from_numpy(mu), s_t

    @staticmethod
    def backward(ctx, gE, gmu, _gs):
        Hn, Ln, lam, U, s, c, mu = ctx.arrays
        N = Hn.shape[0]
        gEn = np.zeros((N, 3, 3)) if gE is None else np.ascontiguousarray(gE.detach().to(torch.float64).numpy())
        gmun = np.zeros((N, 3)) if gmu is None else np.ascontiguousarray(gmu.detach().to(torch.float64).numpy())
        gH, gL = np.empty((N, 3, 3)), np.empty(N)
        _backward(Hn, Ln, ctx.has_L, lam, U, s, c, mu, gEn, gmun, gH, gL)
        return torch.from_numpy(gH), (torch.from_numpy(gL) if ctx.has_L and ctx.needs_input_grad[1] else None)


class CompiledCartanMetric(torch.autograd.Function):
    """(H (N, 3, 3), L (N,) or None, η (3,) the signature's diagonal) → (G = E η E (N, 3, 3), μ (N, 3), s (N,)),
    with E = exp(H̃) as ``CompiledCartanExp``'s; differentiable in H, L.  Backward: Ē = Ḡ E η + η E Ḡ (E is
    symmetric, η diagonal), then ``CompiledCartanExp``'s."""

    @staticmethod
    def forward(ctx, H: torch.Tensor, L: torch.Tensor | None, eta: tuple[float, ...]):
        E_t, mu_t, s_t = CompiledCartanExp.forward(ctx, H, L)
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
        gH, gL = CompiledCartanExp.backward(ctx, gE, gmu, None)
        return gH, gL, None


def takes_compiled(H: torch.Tensor, L: torch.Tensor | None) -> bool:
    """Whether the compiled loops serve a ``cartan_exp`` call: training's (a gradient to H) on plain CPU float64
    tensors, H (..., 3, 3), with no dispatch mode active (one that counts or transforms operations must see
    them)."""
    if not (H.requires_grad and torch.is_grad_enabled()) or H.dim() < 3 or H.shape[-2:] != (3, 3):
        return False
    for t in (H,) if L is None else (H, L):
        if t.device.type != "cpu" or type(t) is not torch.Tensor or t.dtype != torch.float64:
            return False
    return torch._C._len_torch_dispatch_stack() == 0


@numba.njit(cache=True)
def _forward(H, L, has_L, E, lam_out, U_out, s_out, c_out, mu_out):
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
        s = max(max(abs(lam0), abs(lam1)), abs(lam2))
        if has_L:
            u = s / L[p]
            cf = math.tanh(u) / (u + EPS_CLAMP)
        else:
            cf = 1.0
        s_out[p], c_out[p] = s, cf
        e0, e1, e2 = math.exp(cf * lam0), math.exp(cf * lam1), math.exp(cf * lam2)
        mu_out[p, 0], mu_out[p, 1], mu_out[p, 2] = cf * lam0, cf * lam1, cf * lam2
        for i in range(3):
            for j in range(i, 3):
                v = U_out[p, i, 0] * e0 * U_out[p, j, 0] + U_out[p, i, 1] * e1 * U_out[p, j, 1] \
                    + U_out[p, i, 2] * e2 * U_out[p, j, 2]
                E[p, i, j] = v
                E[p, j, i] = v


@numba.njit(cache=True)
def _backward(H, L, has_L, lam, U, s_arr, c_arr, mu, gE, gmu, gH, gL):
    N = H.shape[0]
    F = np.empty((3, 3))
    M = np.empty((3, 3))
    T = np.empty((3, 3))
    G = np.empty((3, 3))
    for p in range(N):
        for i in range(3):  # F: the divided differences of exp at μ
            for j in range(3):
                dm = abs(mu[p, i] - mu[p, j])
                qf = 1.0 if dm == 0 else -math.expm1(-dm) / dm
                F[i, j] = math.exp(max(mu[p, i], mu[p, j])) * qf
        for i in range(3):  # T = Ē U
            for j in range(3):
                T[i, j] = gE[p, i, 0] * U[p, 0, j] + gE[p, i, 1] * U[p, 1, j] + gE[p, i, 2] * U[p, 2, j]
        for i in range(3):  # M = F ∘ (Uᵀ T) + diag(μ̄)
            for j in range(3):
                M[i, j] = F[i, j] * (U[p, 0, i] * T[0, j] + U[p, 1, i] * T[1, j] + U[p, 2, i] * T[2, j])
            M[i, i] += gmu[p, i]
        for i in range(3):  # T = U M
            for j in range(3):
                T[i, j] = U[p, i, 0] * M[0, j] + U[p, i, 1] * M[1, j] + U[p, i, 2] * M[2, j]
        for i in range(3):  # H̃̄ = T Uᵀ
            for j in range(3):
                G[i, j] = T[i, 0] * U[p, j, 0] + T[i, 1] * U[p, j, 1] + T[i, 2] * U[p, j, 2]
        if not has_L:
            for i in range(3):
                for j in range(3):
                    gH[p, i, j] = G[i, j]
            gL[p] = 0.0
            continue
        proj = 0.0
        for i in range(3):
            for j in range(3):
                proj += G[i, j] * H[p, i, j]
        s, cf = s_arr[p], c_arr[p]
        u = s / L[p]
        th = math.tanh(u)
        dc_du = ((1.0 - th * th) * (u + EPS_CLAMP) - th) / ((u + EPS_CLAMP) * (u + EPS_CLAMP))
        dc_ds, dc_dL = dc_du / L[p], -dc_du * s / (L[p] * L[p])
        tol = 64.0 * _F64_EPS * max(s, _TINY)
        w0 = (1.0 if abs(lam[p, 0]) >= s - tol else 0.0)
        w1 = (1.0 if abs(lam[p, 1]) >= s - tol else 0.0)
        w2 = (1.0 if abs(lam[p, 2]) >= s - tol else 0.0)
        count = w0 + w1 + w2
        w0 *= np.sign(lam[p, 0]) / count
        w1 *= np.sign(lam[p, 1]) / count
        w2 *= np.sign(lam[p, 2]) / count
        k = dc_ds * proj
        for i in range(3):
            for j in range(3):
                ds = U[p, i, 0] * w0 * U[p, j, 0] + U[p, i, 1] * w1 * U[p, j, 1] + U[p, i, 2] * w2 * U[p, j, 2]
                gH[p, i, j] = cf * G[i, j] + k * ds
        gL[p] = dc_dL * proj


@numba.njit(cache=True)
def _metric(E, eta, G):
    """G_ij = Σ_k η_k E_ki E_kj."""
    for p in range(E.shape[0]):
        for i in range(3):
            for j in range(i, 3):
                v = eta[0] * E[p, 0, i] * E[p, 0, j] + eta[1] * E[p, 1, i] * E[p, 1, j] + eta[2] * E[p, 2, i] * E[p, 2, j]
                G[p, i, j] = v
                G[p, j, i] = v


@numba.njit(cache=True)
def _metric_backward(E, eta, gG, gE):
    """Ē = Ḡ E η + η E Ḡ:  Ē_kl = Σ_j (Ḡ_kj E_jl η_l + η_k E_kj Ḡ_jl)."""
    for p in range(E.shape[0]):
        for k in range(3):
            for m in range(3):
                a = gG[p, k, 0] * E[p, 0, m] + gG[p, k, 1] * E[p, 1, m] + gG[p, k, 2] * E[p, 2, m]
                b = E[p, k, 0] * gG[p, 0, m] + E[p, k, 1] * gG[p, 1, m] + E[p, k, 2] * gG[p, 2, m]
                gE[p, k, m] = a * eta[m] + eta[k] * b
