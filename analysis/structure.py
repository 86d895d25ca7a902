"""Where a slice's structure is and where ∂_t stops being timelike: the centre and the static limit.

* ``structure_centre``: within the largest connected region where G_tt > τ (the ergoregion or
  trapped interior, τ the zero band of ``profiles.zero_tolerance``) that does not touch the box:
  the region's centroid when the region is a shell (its centroid lies outside it), else the
  centroid of its nodes in the top decile of G_tt (the extremum: the singular point of a moving
  hole, the ring of Kerr, a learned core); the grid origin when there is none (say so: ``method``).  The horizon finders
  start from it, and a slice's reported centre is then the volume centroid of its outermost
  black-hole horizon where one is found.
* ``static_limit_surfaces``: G_tt along rays from the centre (cubic splines on the grid, or the
  live field itself, steps of h/4), its sign changes located by linear interpolation between samples (values within ±τ
  count as zero, so a double root that only touches zero is no surface).  The k-th sign change
  of every ray (on the rays whose count is the most common one) is one closed surface G_tt = 0:
  the static limit (the ergosurface of Kerr, not its horizon).  Also returns the sign pattern of
  G_tt from the centre outwards along those rays.
"""

from __future__ import annotations

import numpy as np

from analysis.profiles import zero_tolerance
from analysis.slicing import Interpolant
from analysis.surfaces import directions


def structure_centre(g_tt: np.ndarray, axes: tuple[np.ndarray, ...], tol: float | None = None) -> tuple[np.ndarray, str]:
    """(centre (D,), method) of one slice's G_tt: (N_1, …, N_D) on the spatial axes."""
    from scipy import ndimage

    tol = zero_tolerance(g_tt) if tol is None else tol
    labels, count = ndimage.label(g_tt > tol)
    if count:
        edge = np.zeros(g_tt.shape, dtype=bool)
        for k in range(g_tt.ndim):
            sl = [slice(None)] * g_tt.ndim
            sl[k] = 0
            edge[tuple(sl)] = True
            sl[k] = -1
            edge[tuple(sl)] = True
        touching = set(np.unique(labels[edge & (labels > 0)]))
        sizes = ndimage.sum_labels(np.ones_like(g_tt), labels, index=np.arange(1, count + 1))
        inner = [(s, k + 1) for k, s in enumerate(sizes) if k + 1 not in touching]
        if inner:
            _, lab = max(inner)
            idx = np.argwhere(labels == lab)
            whole = idx.mean(0)
            if labels[tuple(np.round(whole).astype(int))] != lab:  # a shell: its centre lies in its hole
                c = np.array([np.interp(whole[k], np.arange(len(a)), a) for k, a in enumerate(axes)])
                return c, "centroid of the shell G_tt > 0"
            vals = g_tt[tuple(idx.T)]
            core = idx[vals >= np.quantile(vals, 0.9)]  # the extremum of G_tt within the region
            c = np.array([np.interp(core[:, k].mean(), np.arange(len(a)), a) for k, a in enumerate(axes)])
            return c, "centroid of the G_tt extremum in the region G_tt > 0"
    return np.zeros(len(axes)), "grid origin (no closed region with G_tt > 0)"


def ball_radius(axes: tuple[np.ndarray, ...], centre: np.ndarray) -> float:
    lo = np.array([a[0] for a in axes])
    hi = np.array([a[-1] for a in axes])
    return float(min((centre - lo).min(), (hi - centre).min()))


def static_limit_surfaces(g_tt: np.ndarray, axes: tuple[np.ndarray, ...], centre: np.ndarray,
                          count: int | None = None, tol: float | None = None, g_tt_at=None, order: int = 3) -> dict:
    """{surfaces [{r_median, r_min, r_max, inside_sign}], signs (centre outwards), rays_agreeing,
    rays_negative}.

    signs: the commonest sign pattern of G_tt along rays from ``centre`` among the rays with the
    commonest number of crossings (``rays_agreeing``: their share); ``rays_negative``: the share of rays
    on which G_tt < 0 throughout — above zero where a G_tt > 0 region does not enclose the centre (the
    ergoregion of super-extremal Kerr, a torus about its ring).

    g_tt_at: spatial points (P, D) → G_tt (P,) evaluated exactly (a live field: a learned G_tt
    steeper than the grid would make a spline ring into spurious sign changes); otherwise G_tt
    is interpolated from the nodes with splines of ``order`` (3; 1 for a learned field's median,
    which has no closed form to ring against)."""
    D = len(axes)
    tol = zero_tolerance(g_tt) if tol is None else tol
    h = float(max(np.diff(a).max() for a in axes))
    n = directions(D, count or (64 if D == 2 else 200))
    rmax = ball_radius(axes, centre) - 0.5 * h
    radii = np.arange(0.0, max(rmax, 0.0) + 1e-12, 0.25 * h)
    if len(radii) < 2:
        return {"surfaces": [], "signs": [], "rays_agreeing": 0.0, "rays_negative": 0.0}
    pts = (centre[None, None] + radii[None, :, None] * n[:, None]).reshape(-1, D)
    f = (g_tt_at(pts) if g_tt_at is not None else Interpolant(g_tt[None], axes, order)(pts)[:, 0]).reshape(
        len(n), len(radii))
    cls = np.where(f > tol, 1, np.where(f < -tol, -1, 0))
    rays = []
    for k in range(len(n)):
        nz = np.flatnonzero(cls[k])
        cross, signs = [], []
        for a, b in zip(nz[:-1], nz[1:]):
            if cls[k, a] != cls[k, b]:
                fa, fb = f[k, a], f[k, b]
                cross.append(float(radii[a] - fa * (radii[b] - radii[a]) / (fb - fa)))
        for j in nz:
            if not signs or signs[-1] != cls[k, j]:
                signs.append(int(cls[k, j]))
        rays.append((cross, tuple(signs)))
    counts = np.array([len(c) for c, _ in rays])
    mode = int(np.bincount(counts).argmax())
    agree = [r for r in rays if len(r[0]) == mode]
    pattern = max({s for _, s in agree}, key=lambda s: sum(1 for _, t in agree if t == s))
    surfaces = []
    for j in range(mode):
        rs = np.array([c[j] for c, s in agree])
        surfaces.append({"r_median": float(np.median(rs)), "r_min": float(rs.min()), "r_max": float(rs.max()),
                         "inside_sign": pattern[j] if j < len(pattern) else 0})
    negative = sum(1 for _, t in rays if 1 not in t)
    return {"surfaces": surfaces, "signs": list(pattern), "rays_agreeing": float(len(agree) / len(rays)),
            "rays_negative": float(negative / len(rays))}
