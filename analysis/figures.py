"""Matplotlib figures of a sampled field, as embeddable PNGs.

Every function takes arrays (float64) and returns a ``matplotlib.figure.Figure`` built without
pyplot's global state; ``lorentz.viz.html.img`` embeds one in a page.  The figures a training
run's own report draws (``profiles_figure``, ``history_figure``, ``plane_figure``) are
``lorentz.viz.figures``'s, imported here for the analysis pages.

* ``sheet_figure``: the rubber sheet, G_tt over the (x¹, x²) plane of one slice as a surface.
* ``maps_figure``: on the same plane, the signature (number of negative eigenvalues of G, the
  violations marked) and the cross terms G_ti split into radial c·x̂ and tangential |c − (c·x̂)x̂|.

Matplotlib is imported by the functions that draw, so that importing this module (the commands'
``--help``) does not load it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from lorentz.viz.colours import LINTHRESH
from lorentz.viz.figures import (PANELS, figure as _figure, history_figure, history_series,  # noqa: F401
                                  plane_extent as _plane_extent, plane_figure, profiles_figure,
                                  log_scale as _log_scale)

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def sheet_figure(x1: np.ndarray, x2: np.ndarray, sheets: list[tuple[str, np.ndarray]]) -> Figure:
    """Surfaces of G_tt(x¹, x²), one per (title, g_tt (N1, N2) indexed [i1, i2]); height
    sign·log10(1 + |G_tt|/0.05), diverging colours (red G_tt > 0, blue < 0) on one shared scale."""
    from matplotlib import colormaps
    from matplotlib.colors import SymLogNorm

    fig = _figure(figsize=(4.6 * len(sheets), 4.4))
    X, Y = np.meshgrid(x1, x2, indexing="ij")
    vmax = max(max(float(np.abs(g).max()) for _, g in sheets), 2 * LINTHRESH)
    norm = SymLogNorm(linthresh=LINTHRESH, vmin=-vmax, vmax=vmax)
    zmax = np.log10(1.0 + vmax / LINTHRESH)
    step = max(1, round(max(len(x1), len(x2)) / 40))  # ≤ ~40 quads a side: a 4.6-inch panel shows no more
    for k, (title, g_tt) in enumerate(sheets):
        ax = fig.add_subplot(1, len(sheets), k + 1, projection="3d")
        z = np.sign(g_tt) * np.log10(1.0 + np.abs(g_tt) / LINTHRESH)
        ax.plot_surface(X, Y, z, facecolors=colormaps["RdBu_r"](norm(g_tt)), rstride=step, cstride=step,
                        linewidth=0, antialiased=False, shade=False)
        ax.set_zlim(-zmax, zmax)
        ax.set_xlabel("x¹")
        ax.set_ylabel("x²")
        ax.set_zlabel("sign·log10(1 + |G_tt|/0.05)", fontsize=7)
        ax.set_title(title, fontsize=9)
        ax.view_init(elev=28, azim=-60)
    return fig


def signature_counts(G: np.ndarray, margin: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """(negative eigenvalue count, degenerate mask) of G: (..., d, d), margin relative to max|λ|."""
    lam = np.linalg.eigvalsh(G)
    scale = np.abs(lam).max(axis=-1, keepdims=True)
    return (lam < -margin * scale).sum(-1), (np.abs(lam) <= margin * scale).any(-1)


def cross_parts(G: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Radial |c·x̂| and tangential |c − (c·x̂)x̂| of c = G_{t,1:}: G (..., d, d), x (..., d−1) spatial."""
    c = G[..., 0, 1:]
    r = np.linalg.norm(x, axis=-1, keepdims=True)
    xhat = np.divide(x, r, out=np.zeros_like(x), where=r > 0)
    cr = (c * xhat).sum(-1)
    return np.abs(cr), np.linalg.norm(c - cr[..., None] * xhat, axis=-1)


def maps_figure(x1: np.ndarray, x2: np.ndarray, G: np.ndarray, x: np.ndarray, title: str) -> Figure:
    """G: (N1, N2, d, d) on a plane, x: (N1, N2, d−1) its spatial coordinates."""
    neg, degenerate = signature_counts(G)
    radial, tangential = cross_parts(G, x)
    d = G.shape[-1]
    fig = _figure(figsize=(12.0, 3.8))
    axes = fig.subplots(1, 3)
    ext = _plane_extent(x1, x2)
    im = axes[0].imshow(neg.T, origin="lower", extent=ext, cmap="coolwarm", vmin=0, vmax=d, interpolation="nearest")
    bad = (neg != 1) & ~degenerate
    if bad.any():
        X, Y = np.meshgrid(x1, x2, indexing="ij")
        axes[0].scatter(X[bad], Y[bad], s=6, c="black", marker="x", label=f"{int(bad.sum())} violations")
        axes[0].legend(fontsize=7, loc="upper right")
    axes[0].set_title(f"negative eigenvalues of G (expected 1)\n{int(bad.sum())} violations, {int(degenerate.sum())} degenerate",
                      fontsize=9)
    fig.colorbar(im, ax=axes[0], ticks=range(d + 1), shrink=0.85)
    for ax, part, name in ((axes[1], radial, "radial |G_t·x̂|"), (axes[2], tangential, "tangential |G_t − (G_t·x̂)x̂|")):
        im = ax.imshow(part.T, origin="lower", extent=ext, cmap="magma", interpolation="nearest")
        ax.set_title(f"{name}\nmax {part.max():.3g}", fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.85)
    for ax in axes:
        ax.set_xlabel("x¹")
        ax.set_ylabel("x²")
    fig.suptitle(title, fontsize=10)
    return fig


def invariants_figure(r: np.ndarray, ricci, kretschmann, fits: list[tuple[str, list | None, list | None]]) -> Figure:
    """The field's Ricci and Kretschmann scalars over r (None entries: not computed) beside the fits'."""
    fig = _figure(figsize=(11.0, 3.6))
    axes = fig.subplots(1, 2)
    for ax, own, k, name in ((axes[0], ricci, 1, "Ricci scalar R"), (axes[1], kretschmann, 2, "Kretschmann K")):
        if own is not None:
            ax.plot(r, np.array([np.nan if v is None else v for v in own], dtype=float), color="black", lw=1.6,
                    label="field (numerical)")
        for label, *vals in fits:
            v = vals[k - 1]
            if v is not None:
                ax.plot(r, np.array([np.nan if x is None else x for x in v], dtype=float), ls="--", label=f"{label} fit")
        _log_scale(ax, "symlog", linthresh=1.0)
        ax.set_xlabel("spatial radius r")
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
