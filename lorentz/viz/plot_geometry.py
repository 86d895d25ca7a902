"""Plot geometry on plain float64 arrays: the pixel grid of a coordinate plane, world ↔ pixel
coordinates, the rubber-sheet mesh of a plane image, unit-cost ellipses and circles.

Image convention (``plane_points``): a res × res image of [lo, hi]²; column j holds
x^a = lo + (j + ½)h, row i holds x^b = hi − (i + ½)h (up is up), h = (hi − lo)/res.
"""

from __future__ import annotations

import numpy as np

from lorentz.viz.colours import symlog


def plane_points(n: int, axes: tuple[int, int], lo: float, hi: float, res: int,
                 base: np.ndarray | None = None) -> np.ndarray:
    """Pixel centres of a res × res image of the plane spanned by ``axes``: (res, res, n) float64;
    the other coordinates are taken from ``base`` (n,) (default 0)."""
    h = (hi - lo) / res
    c = lo + (np.arange(res, dtype=np.float64) + 0.5) * h
    x = np.zeros((res, res, n)) if base is None else np.broadcast_to(np.asarray(base, np.float64), (res, res, n)).copy()
    x[..., axes[0]] = c.reshape(1, -1)
    x[..., axes[1]] = c[::-1].reshape(-1, 1)
    return x


def to_pixels(xy: np.ndarray, lo: float, hi: float, res: int) -> np.ndarray:
    """World (x, y): (..., 2) → image pixel coordinates (u, v): (..., 2) of ``plane_points``."""
    h = (hi - lo) / res
    return np.stack([(xy[..., 0] - lo) / h, (hi - xy[..., 1]) / h], axis=-1)


def sheet_mesh(values: np.ndarray, lo: float, hi: float, height: float = 0.6):
    """Rubber sheet of a (res, res) plane image: vertices (res², 3) at the pixel centres with
    z = height·symlog(v)/max|symlog(v)|, triangles (2(res−1)², 3) uint32."""
    res = values.shape[0]
    h = (hi - lo) / res
    c = lo + (np.arange(res) + 0.5) * h
    X, Y = np.meshgrid(c, c[::-1])
    s = symlog(values)
    scale = float(np.max(np.abs(s))) or 1.0
    verts = np.stack([X, Y, height * s / scale], -1).reshape(-1, 3)
    idx = np.arange(res * res).reshape(res, res)
    a, b, c2, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    tris = np.concatenate([np.stack([a, c2, b], -1).reshape(-1, 3), np.stack([b, c2, d], -1).reshape(-1, 3)])
    return verts, tris.astype(np.uint32)


def ellipse_strips(G: np.ndarray, centres: np.ndarray, size: float, segments: int = 32) -> np.ndarray:
    """Outlines of {c + δ : δᵀ G δ = s²} for G: (k, 2, 2) SPD and centres (k, 2): (k, segments+1, 2).
    One s for all, chosen so the largest semi-axis, 1/√λ_min, is ``size``."""
    lam, V = np.linalg.eigh(G)
    semi = 1.0 / np.sqrt(np.clip(lam, 1e-300, None))  # (k, 2)
    s = size / float(semi.max())
    a = np.linspace(0.0, 2 * np.pi, segments + 1)
    u = np.stack([np.cos(a), np.sin(a)], -1)  # (segments+1, 2)
    return centres[:, None, :] + s * np.einsum("kij,kj,pj->kpi", V, semi, u)


def circle(r: float, segments: int = 96) -> np.ndarray:
    """The circle of radius r about 0: (segments+1, 2), closed."""
    a = np.linspace(0.0, 2 * np.pi, segments + 1)
    return r * np.stack([np.cos(a), np.sin(a)], -1)
