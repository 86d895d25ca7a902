"""The tabulated pull-back's quadratic form s = vᵀ G(q) v and its derivatives as one compiled loop (numba).

For each configuration q and velocity v (the planner's midpoint and segment), with G = Σ_k w_k J_kᵀ g_k J_k + ε·I:

    o_j, z_j      the frame origins and joint axes of the DH chain (``DHArm._chain``'s recursion),
    p_k = Σ_m W_km o_m,   J_k[:, j] = z_j × (p_k − o_j)  for the joints j < b_k that move point k,
    u_k = J_k v,   g_k = ĝ(p_k)  (``TableStack``'s read: the finest table holding p_k, trilinear, faces outside),
    s = Σ_k w_k u_kᵀ g_k u_k + ε |v|²,

and with ``gradient``

    ∂s/∂v = 2 (Σ_k J_kᵀ y_k + ε v),                 y_k = w_k g_k u_k,
    ∂s/∂q_j = Σ_k 2 ⟨∂_j u_k, y_k⟩ + w_k Σ_a J_k[a, j] u_kᵀ (∂_a ĝ) u_k,
    ∂_j u_k = z_j × Σ_{i≥j} v_i J_k[:, i] + (Σ_{i<j} v_i z_i) × J_k[:, j]   (∂_j J[:, i] = z_min × J[:, max]),

the same quantities as ``TabulatedPullback._form`` at power 1, which gets them from tensor operations over the
batch: the twist and the wrench (``link_motion``), the table's gathers (``grid_read``), tens of small kernels a
call.  Why compiled: at the planner's batches (a few hundred to 30,000 configurations, 11 points each) those
kernels' per-call overhead and intermediate tensors are most of the plan's time, while this loop keeps one
configuration's frames in registers and reads each point's eight corners directly.  numba (a JIT compiler for
numpy loops, cached on disk) compiles it once per installation, a few seconds, and loads it in each process when
``form_data`` is made, so that this time falls to the scene's encoding, not to a plan.  Without gradient J v is
the twist's ω × p + ν (``link_motion``), with it J's columns, which ∂s/∂q needs.

Arithmetic: float64 throughout, the table's float32 values widened as read (``grid_read`` interpolates in the
table's dtype), so s agrees with the tensor path to about 1e-7 relative, not bit for bit
(``tests/test_compiled_form.py``).  The read's gradient is 0 along an axis where the point lies outside the
table, as ``grid_read``'s.

Shapes: q, v (B, n) float64 → s (B,), ∂s/∂q (B, n), ∂s/∂v (B, n) float64.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
import torch


class FormData(NamedTuple):
    """What the loop reads, as contiguous numpy arrays (``form_data``)."""

    dh_d: np.ndarray  # (n,) DH offsets d
    dh_a: np.ndarray  # (n,) DH lengths a
    cos_alpha: np.ndarray  # (n,)
    sin_alpha: np.ndarray  # (n,)
    link_start: np.ndarray  # (P + 1,) int64: W's nonzero entries of row k are link_start[k] … link_start[k + 1] − 1
    link_frame: np.ndarray  # (nnz,) int64 their frame m
    link_weight: np.ndarray  # (nnz,) their value W_km: p_k = Σ_m W_km o_m
    moved_by: np.ndarray  # (P,) int64 b_k: joints 0 … b_k − 1 move point k
    weights: np.ndarray  # (P,) w_k
    nodes: np.ndarray  # (ΣN, 6) in the tables' dtype: the tables' nodes one after the other (the last axis
    # contiguous), g's upper-triangle components
    box_lo: np.ndarray  # (T, 3) each table's box
    box_hi: np.ndarray  # (T, 3)
    per_h: np.ndarray  # (T, 3) nodes per unit length
    sizes: np.ndarray  # (T, 3) int64 nodes per axis
    strides: np.ndarray  # (T, 3) int64
    offsets: np.ndarray  # (T,) int64 where each table's nodes begin
    epsilon: float


def form_data(arm, on_links: torch.Tensor, moved_by: torch.Tensor, weights: torch.Tensor | None, table,
              epsilon: float) -> FormData:
    """The loop's arrays of an arm (``DHArm``), its points' combination W (P, n + 1) of the frame origins and
    bodies b_k − 1 (``LinkPoints.weights``, ``LinkPoints.bodies``), their weights (None: 1) and a ``TableStack`` of
    3D tables of g's six components (not ``log_scale``)."""
    if table.d != 3 or table.tables[0].log_scale:
        raise ValueError("the compiled form reads 3D tables of g's components (not log_scale)")
    P = on_links.shape[0]
    W = on_links.detach().to(torch.float64).numpy()
    rows, frames = np.nonzero(W)  # row-major: each row's entries together, in order
    start = np.searchsorted(rows, np.arange(P + 1)).astype(np.int64)
    nodes = np.ascontiguousarray(torch.cat([t.values.flatten(1) for t in table.tables], dim=1).T.numpy())
    grids = table._grids

    def f64(t: torch.Tensor) -> np.ndarray:
        return np.ascontiguousarray(t.detach().to(torch.float64).numpy())

    data = FormData(np.asarray(arm.d, dtype=np.float64), np.asarray(arm.a, dtype=np.float64),
                    np.cos(np.asarray(arm.alpha, dtype=np.float64)), np.sin(np.asarray(arm.alpha, dtype=np.float64)),
                    start, frames.astype(np.int64), np.ascontiguousarray(W[rows, frames]),
                    np.ascontiguousarray(moved_by.numpy().astype(np.int64) + 1),
                    np.ones(P) if weights is None else f64(weights), nodes,
                    f64(torch.stack([t.lo for t in table.tables])), f64(torch.stack([t.hi for t in table.tables])),
                    f64(grids.per_h), f64(grids.sizes).astype(np.int64), f64(grids.strides).astype(np.int64),
                    f64(grids.offsets).astype(np.int64), float(epsilon))
    _forms(np.zeros((1, arm.dof)), np.zeros((1, arm.dof)), *data, True)  # compiled (or loaded) now, with the table
    return data


def quadratic_forms(data: FormData, q: torch.Tensor, v: torch.Tensor, gradient: bool):
    """(s (B,), ∂s/∂q (B, n) or None, ∂s/∂v (B, n) or None) float64 tensors of q, v (B, n) (module doc)."""
    qn = np.ascontiguousarray(q.detach().to(torch.float64).numpy())
    vn = np.ascontiguousarray(v.detach().to(torch.float64).numpy())
    s, dq, dv = _forms(qn, vn, *data, gradient)
    if not gradient:
        return torch.from_numpy(s), None, None
    return torch.from_numpy(s), torch.from_numpy(dq), torch.from_numpy(dv)


@numba.njit(cache=True)
def _forms(q, v, dh_d, dh_a, cos_alpha, sin_alpha, link_start, link_frame, link_weight, moved_by, weights, nodes,
           box_lo, box_hi, per_h, sizes, strides, offsets, epsilon, gradient):
    B, n = q.shape
    P, T = moved_by.shape[0], box_lo.shape[0]
    s = np.zeros(B)
    rows = B if gradient else 0  # the derivatives' rows, none where no gradient is asked
    dq = np.zeros((rows, n))
    dv = np.zeros((rows, n))
    twist = np.zeros((n + 1, 6))
    o = np.zeros((n + 1, 3))
    z = np.zeros((n + 1, 3))
    J = np.zeros((n, 3))
    p = np.zeros(3)
    u = np.zeros(3)
    y = np.zeros(3)
    comp = np.zeros(6)
    dcomp = np.zeros((3, 6))
    h = np.zeros(3)
    R = np.zeros(3)
    omega = np.zeros(3)
    f = np.zeros(3)
    scale = np.zeros(3)
    for b in range(B):
        # the chain: rotation columns (x, y, z) and origin, as DHArm._chain
        x0, x1, x2, y0, y1, y2, z0, z1, z2 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        px, py, pz = 0.0, 0.0, 0.0
        z[0, 0], z[0, 1], z[0, 2] = 0.0, 0.0, 1.0
        for i in range(n):
            ci, si = math.cos(q[b, i]), math.sin(q[b, i])
            u0, u1, u2 = ci * x0 + si * y0, ci * x1 + si * y1, ci * x2 + si * y2
            w0, w1, w2 = ci * y0 - si * x0, ci * y1 - si * x1, ci * y2 - si * x2
            di, ai = dh_d[i], dh_a[i]
            px, py, pz = px + di * z0 + ai * u0, py + di * z1 + ai * u1, pz + di * z2 + ai * u2
            ca, sa = cos_alpha[i], sin_alpha[i]
            x0, x1, x2 = u0, u1, u2
            y0, y1, y2, z0, z1, z2 = (ca * w0 + sa * z0, ca * w1 + sa * z1, ca * w2 + sa * z2,
                                      ca * z0 - sa * w0, ca * z1 - sa * w1, ca * z2 - sa * w2)
            o[i + 1, 0], o[i + 1, 1], o[i + 1, 2] = px, py, pz
            z[i + 1, 0], z[i + 1, 1], z[i + 1, 2] = z0, z1, z2
        if not gradient:  # twist[j] = (ω, ν) = Σ_{i<j} v_i (z_i, o_i × z_i)
            for j in range(n):
                zx, zy, zz, ox, oy, oz, vj = z[j, 0], z[j, 1], z[j, 2], o[j, 0], o[j, 1], o[j, 2], v[b, j]
                twist[j + 1, 0] = twist[j, 0] + vj * zx
                twist[j + 1, 1] = twist[j, 1] + vj * zy
                twist[j + 1, 2] = twist[j, 2] + vj * zz
                twist[j + 1, 3] = twist[j, 3] + vj * (oy * zz - oz * zy)
                twist[j + 1, 4] = twist[j, 4] + vj * (oz * zx - ox * zz)
                twist[j + 1, 5] = twist[j, 5] + vj * (ox * zy - oy * zx)
        total = 0.0
        for k in range(P):
            p[0], p[1], p[2] = 0.0, 0.0, 0.0
            for e in range(link_start[k], link_start[k + 1]):  # W's nonzero entries in row k
                m, wm = link_frame[e], link_weight[e]
                p[0] += wm * o[m, 0]
                p[1] += wm * o[m, 1]
                p[2] += wm * o[m, 2]
            nb = moved_by[k]
            if gradient:  # the Jacobian's columns, for ∂s/∂q and ∂s/∂v
                u[0], u[1], u[2] = 0.0, 0.0, 0.0
                for j in range(nb):
                    r0, r1, r2 = p[0] - o[j, 0], p[1] - o[j, 1], p[2] - o[j, 2]
                    J[j, 0] = z[j, 1] * r2 - z[j, 2] * r1
                    J[j, 1] = z[j, 2] * r0 - z[j, 0] * r2
                    J[j, 2] = z[j, 0] * r1 - z[j, 1] * r0
                    for a in range(3):
                        u[a] += v[b, j] * J[j, a]
            else:  # u = ω × p + ν of the twist of the joints that move p
                u[0] = twist[nb, 1] * p[2] - twist[nb, 2] * p[1] + twist[nb, 3]
                u[1] = twist[nb, 2] * p[0] - twist[nb, 0] * p[2] + twist[nb, 4]
                u[2] = twist[nb, 0] * p[1] - twist[nb, 1] * p[0] + twist[nb, 5]
            # the read (TableStack): the finest table whose box holds p, the last where none does; trilinear,
            # faces outside, the gradient 0 along an axis outside.  Written out here: a call with array arguments
            # costs their reference counts, several times the read itself
            t = T - 1
            for tk in range(T - 1):
                if (box_lo[tk, 0] <= p[0] <= box_hi[tk, 0] and box_lo[tk, 1] <= p[1] <= box_hi[tk, 1]
                        and box_lo[tk, 2] <= p[2] <= box_hi[tk, 2]):
                    t = tk
                    break
            base = offsets[t]
            for a in range(3):
                ua = (p[a] - box_lo[t, a]) * per_h[t, a]
                last = sizes[t, a] - 1
                scale[a] = per_h[t, a] if 0.0 <= ua <= last else 0.0
                ua = min(max(ua, 0.0), float(last))
                i0 = min(int(ua), max(last - 1, 0))
                f[a] = ua - i0
                base += i0 * strides[t, a]
            s0, s1 = strides[t, 0], strides[t, 1]
            f0, f1, f2 = f[0], f[1], f[2]
            g0, g1, g2 = 1.0 - f0, 1.0 - f1, 1.0 - f2
            for c in range(6):  # along the last axis, then the middle, then the first
                v000, v001 = float(nodes[base, c]), float(nodes[base + 1, c])
                v010, v011 = float(nodes[base + s1, c]), float(nodes[base + s1 + 1, c])
                v100, v101 = float(nodes[base + s0, c]), float(nodes[base + s0 + 1, c])
                v110, v111 = float(nodes[base + s0 + s1, c]), float(nodes[base + s0 + s1 + 1, c])
                a00, a01 = g2 * v000 + f2 * v001, g2 * v010 + f2 * v011
                a10, a11 = g2 * v100 + f2 * v101, g2 * v110 + f2 * v111
                b0, b1 = g1 * a00 + f1 * a01, g1 * a10 + f1 * a11
                comp[c] = g0 * b0 + f0 * b1
                if gradient:
                    dcomp[0, c] = (b1 - b0) * scale[0]
                    dcomp[1, c] = (g0 * (a01 - a00) + f0 * (a11 - a10)) * scale[1]
                    dcomp[2, c] = (g0 * (g1 * (v001 - v000) + f1 * (v011 - v010))
                                   + f0 * (g1 * (v101 - v100) + f1 * (v111 - v110))) * scale[2]
            wk = weights[k]
            y[0] = wk * (comp[0] * u[0] + comp[1] * u[1] + comp[2] * u[2])
            y[1] = wk * (comp[1] * u[0] + comp[3] * u[1] + comp[4] * u[2])
            y[2] = wk * (comp[2] * u[0] + comp[4] * u[1] + comp[5] * u[2])
            total += u[0] * y[0] + u[1] * y[1] + u[2] * y[2]
            if not gradient:
                continue
            for a in range(3):  # w_k uᵀ (∂_a ĝ) u
                h[a] = wk * (dcomp[a, 0] * u[0] * u[0] + dcomp[a, 3] * u[1] * u[1] + dcomp[a, 5] * u[2] * u[2]
                             + 2.0 * (dcomp[a, 1] * u[0] * u[1] + dcomp[a, 2] * u[0] * u[2]
                                      + dcomp[a, 4] * u[1] * u[2]))
                R[a] = u[a]  # Σ_{i ≥ j} v_i J[:, i], from j = 0
                omega[a] = 0.0  # Σ_{i < j} v_i z_i
            for j in range(nb):
                dv[b, j] += 2.0 * (J[j, 0] * y[0] + J[j, 1] * y[1] + J[j, 2] * y[2])
                e0 = z[j, 1] * R[2] - z[j, 2] * R[1] + omega[1] * J[j, 2] - omega[2] * J[j, 1]
                e1 = z[j, 2] * R[0] - z[j, 0] * R[2] + omega[2] * J[j, 0] - omega[0] * J[j, 2]
                e2 = z[j, 0] * R[1] - z[j, 1] * R[0] + omega[0] * J[j, 1] - omega[1] * J[j, 0]
                dq[b, j] += 2.0 * (e0 * y[0] + e1 * y[1] + e2 * y[2]) + J[j, 0] * h[0] + J[j, 1] * h[1] + J[j, 2] * h[2]
                for a in range(3):
                    R[a] -= v[b, j] * J[j, a]
                    omega[a] += v[b, j] * z[j, a]
        vv = 0.0
        for j in range(n):
            vv += v[b, j] * v[b, j]
            if gradient:
                dv[b, j] += 2.0 * epsilon * v[b, j]
        s[b] = total + epsilon * vv
    return s, dq, dv
