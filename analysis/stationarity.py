"""Stationary versus static, measured pointwise; rotation.

* Stationary (∂_t G ≈ 0): the largest local relative change max_{k, x} |G(t_k, x) − Ḡ(x)|_F / |Ḡ(x)|_F
  (Ḡ the median over slices) — pointwise, so a change confined to the horizon region is not
  diluted by the rest of the grid — at most ``STATIONARY_TOL``.  With one slice stationarity is
  unknown (None).
* Static: stationary and ξ_μ = G_tμ (the Killing covector of ∂_t) hypersurface-orthogonal,
  ξ ∧ dξ = 0 (Frobenius).  The normalised twist at a node is

      τ = |ξ ∧ dξ| / (|ξ| |dξ|),  (ξ ∧ dξ)_{μνλ} = ξ_μ dξ_{νλ} + ξ_ν dξ_{λμ} + ξ_λ dξ_{μν},
      dξ_{μν} = ∂_μ ξ_ν − ∂_ν ξ_μ,

  with Euclidean norms over independent components (0 for every static chart, Schwarzschild
  in Kerr–Schild, Painlevé–Gullstrand or Eddington–Finkelstein form included).  Over the nodes
  between 2h and 0.9 of the largest ball about the centre where |dξ| is not negligible and the grid
  resolves ξ (h·|∂ξ|/|ξ| ≤ 0.5: near a singular centre differences are not derivatives) it is
  reported as ``twist`` = Σ|ξ ∧ dξ| / Σ|ξ||dξ| (weighted where ξ changes, so that far nodes
  where dξ is rounding or noise do not decide it), with the median and 95th percentile of τ;
  static when ``twist`` is at most ``TWIST_TOL``.
* Rotation: a twisting ξ with tangential G_ti (frame dragging).  The rotation axis (3 spatial
  dimensions) is the direction of Σ x × c_tan, c the tangential part of G_ti about the centre;
  in 2 spatial dimensions the sense (+1 counter-clockwise).
"""

from __future__ import annotations

import itertools

import numpy as np

from analysis.slicing import derivative
from analysis.structure import ball_radius

STATIONARY_TOL = 0.05
TWIST_TOL = 0.02
RESOLVED = 0.5  # nodes where h·|∂ξ|/|ξ| exceeds this are not resolved by the grid and do not count


def local_change(G: np.ndarray) -> dict:
    """Pointwise relative change over time of G: (T, N…, d, d)."""
    T = G.shape[0]
    if T < 2:
        return {"max_local_change": None, "local_change_p99": None}
    Gm = np.median(G, axis=0)
    den = np.maximum(np.linalg.norm(Gm, axis=(-1, -2)), 1e-300)
    rel = np.max([np.linalg.norm(G[k] - Gm, axis=(-1, -2)) / den for k in range(T)], axis=0)
    return {"max_local_change": float(rel.max()), "local_change_p99": float(np.quantile(rel, 0.99))}


def twist(G: np.ndarray, dG_dt: np.ndarray, axes: tuple[np.ndarray, ...], centre: np.ndarray,
          dG: np.ndarray | None = None) -> dict:
    """Normalised twist of ξ_μ = G_tμ on one slice: G, dG_dt (N…, d, d); ``dG`` (d, N…, d, d) the
    metric's derivatives ∂_α G at the nodes when known exactly (a live field), else the spatial
    ones are taken by finite differences."""
    d = G.shape[-1]
    xi = G[..., 0, :]  # (N…, d)
    if dG is not None:
        dxi = [dG[a][..., 0, :] for a in range(d)]
    else:
        dxi = [dG_dt[..., 0, :]] + [derivative(xi, a, k) for k, a in enumerate(axes)]  # ∂_μ ξ_ν
    F = {(m, v): dxi[m][..., v] - dxi[v][..., m] for m in range(d) for v in range(d)}
    omega = np.stack([xi[..., a] * F[b, c] + xi[..., b] * F[c, a] + xi[..., c] * F[a, b]
                      for a, b, c in itertools.combinations(range(d), 3)], -1)
    dnorm = np.sqrt(sum(F[m, v] ** 2 for m, v in itertools.combinations(range(d), 2)))
    tau = np.linalg.norm(omega, axis=-1) / np.maximum(np.linalg.norm(xi, axis=-1) * dnorm, 1e-300)
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1) - centre
    r = np.linalg.norm(x, axis=-1)
    h = float(max(np.diff(a).max() for a in axes))
    ball = ball_radius(axes, centre)
    xn = np.linalg.norm(xi, axis=-1)
    steep = h * np.sqrt(sum(dxi[m][..., v] ** 2 for m in range(d) for v in range(d))) / np.maximum(xn, 1e-300)
    sel = ((r >= 2 * h) & (r <= 0.9 * ball) & (dnorm > 1e-6 * max(float(dnorm.max()), 1e-300))
           & (steep <= RESOLVED))
    if not sel.any():
        return {"twist": 0.0, "twist_median": 0.0, "twist_p95": 0.0, "axis": None}
    c = G[..., 0, 1:]
    xhat = x / np.maximum(r, 1e-300)[..., None]
    ctan = c - (c * xhat).sum(-1, keepdims=True) * xhat
    if len(axes) == 3:
        L = np.cross(x[sel], ctan[sel]).sum(0)
        axis = (L / np.linalg.norm(L)).tolist() if np.linalg.norm(L) > 0 else None
    else:
        Lz = float((x[sel][:, 0] * ctan[sel][:, 1] - x[sel][:, 1] * ctan[sel][:, 0]).sum())
        axis = [float(np.sign(Lz))]
    wn = (np.linalg.norm(xi, axis=-1) * dnorm)[sel]
    weighted = float(np.linalg.norm(omega, axis=-1)[sel].sum() / max(wn.sum(), 1e-300))
    return {"twist": weighted, "twist_median": float(np.median(tau[sel])), "twist_p95": float(np.quantile(tau[sel], 0.95)),
            "axis": axis}
