"""Matplotlib figures of a sampled field and of a training history, as embeddable PNGs.

Every function takes arrays (float64) and returns a ``matplotlib.figure.Figure`` built without
pyplot's global state; ``lorentz.viz.html.img`` embeds one in a page.

* ``profiles_figure``: G_tt(r) per time slice (angular medians), the median over time, the
  horizon radii and reference fits, on a symmetric-log axis (G_tt spans ±e^{2L}).
* ``sheet_figure``: the rubber sheet, G_tt over the (x¹, x²) plane of one slice as a surface.
* ``maps_figure``: on the same plane, the signature (number of negative eigenvalues of G, the
  violations marked) and the cross terms G_ti split into radial c·x̂ and tangential |c − (c·x̂)x̂|.
* ``history_figure``: small multiples of every numeric training metric over epochs.
* ``plane_figure``: Riemannian fields: ½·log det G over a plane with unit-cost ellipses.

Matplotlib is imported by the functions that draw, so that importing this module (the commands'
``--help``) does not load it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from lorentz.viz.colours import LINTHRESH

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _figure(**kwargs) -> Figure:
    """A figure outside pyplot's global state."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def _symlog_axis(ax, values: np.ndarray) -> None:
    ax.set_yscale("symlog", linthresh=LINTHRESH)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.grid(True, which="major", alpha=0.3)


def profiles_figure(r: np.ndarray, g_tt: np.ndarray, times: np.ndarray, over_time: np.ndarray,
                    horizons: list[float], fits: list[tuple[str, np.ndarray, np.ndarray]] = (),
                    title: str = "G_tt(r)") -> Figure:
    """r: (B,), g_tt: (T, B) per slice, times: (T,), over_time: (B,); fits: (label, r_fit, g_fit)."""
    fig = _figure(figsize=(7.5, 4.2))
    ax = fig.add_subplot()
    from matplotlib import colormaps

    colors = colormaps["viridis"](np.linspace(0.0, 0.9, max(len(times), 1)))
    for t, f, c in zip(times, g_tt, colors):
        ax.plot(r, f, color=c, lw=1.0, alpha=0.85, label=f"t = {t:+.2f}")
    ax.plot(r, over_time, color="black", lw=2.2, label="median over time")
    for label, rf, gf in fits:
        ax.plot(rf, gf, ls="--", lw=1.6, label=label)
    for h in horizons:
        ax.axvline(h, color="crimson", ls=":", lw=1.2)
    if horizons:
        ax.plot([], [], color="crimson", ls=":", label="horizon " + ", ".join(f"{h:.3f}" for h in horizons))
    _symlog_axis(ax, g_tt)
    ax.set_xlabel("spatial radius r")
    ax.set_ylabel("G_tt (symmetric log)")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2, loc="best")
    return fig


def _plane_extent(x1: np.ndarray, x2: np.ndarray) -> list[float]:
    return [float(x1[0]), float(x1[-1]), float(x2[0]), float(x2[-1])]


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


HISTORY_ORDER = ("loss", "pos_cost", "neg_cost", "eval_pos_cost", "eval_neg_cost", "train_separation", "separation",
                 "g_tt_center", "g_tt_far", "horizon_r", "clamp_saturation")
PANELS = (("loss", ("loss",), "linear"),
          ("mean path cost", ("pos_cost", "neg_cost", "eval_pos_cost", "eval_neg_cost"), "log"),
          ("separation (neg/pos)", ("train_separation", "separation"), "log"),
          ("G_tt centre / far", ("g_tt_center", "g_tt_far"), "symlog"),
          ("horizon radius", ("horizon_r",), "linear"),
          ("clamp saturation share", ("clamp_saturation",), "linear"))
SKIP = ("epoch", "step_seconds", "grad_norm", "sign_changes")


def history_series(history: list[dict]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{key: (epochs, values)} for every numeric metric, NaN entries kept (a gap in the plot)."""
    keys: dict[str, None] = {}
    for h in history:
        for k, v in h.items():
            if k not in SKIP and isinstance(v, (int, float)) and not isinstance(v, bool):
                keys[k] = None
    out = {}
    for k in keys:
        ep = np.array([h["epoch"] for h in history if k in h], dtype=np.float64)
        val = np.array([float(h[k]) for h in history if k in h], dtype=np.float64)
        out[k] = (ep, val)
    return out


def history_figure(history: list[dict]) -> Figure | None:
    series = history_series(history)
    if not series:
        return None
    panels = [(t, [k for k in ks if k in series], s) for t, ks, s in PANELS]
    panels = [p for p in panels if p[1]]
    grouped = {k for _, ks, _ in PANELS for k in ks}
    panels += [(k, [k], "linear") for k in series if k not in grouped]
    first, last = min(float(e[0].min()) for e in series.values()), max(float(e[0].max()) for e in series.values())
    if first == last:
        first, last = first - 0.5, last + 0.5
    cols = 3
    rows = math.ceil(len(panels) / cols)
    fig = _figure(figsize=(12.0, 2.9 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, (title, keys, scale) in zip(axes, panels):
        for k in keys:
            ep, val = series[k]
            sparse = np.isnan(val).any()  # e.g. horizon_r: only where a horizon exists
            ax.plot(ep, val, lw=0 if sparse else 1.2, marker="." if sparse else None, ms=3, label=k)
        if scale == "log" and all(np.nanmin(series[k][1]) > 0 for k in keys):
            ax.set_yscale("log")
        elif scale == "symlog":
            _symlog_axis(ax, series[keys[0]][1])
        ax.set_xlim(first, last)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("epoch", fontsize=8)
        ax.grid(True, alpha=0.3)
        if len(keys) > 1:
            ax.legend(fontsize=7)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def plane_figure(x1: np.ndarray, x2: np.ndarray, half_logdet: np.ndarray, ellipses: np.ndarray | None,
                 scene: np.ndarray | None, title: str) -> Figure:
    """½ log det G: (N1, N2) indexed [i1, i2]; ellipses: (k, P, 2) world outlines; scene (M1, M2) density."""
    fig = _figure(figsize=(6.4, 5.4))
    ax = fig.add_subplot()
    ext = _plane_extent(x1, x2)
    im = ax.imshow(half_logdet.T, origin="lower", extent=ext, cmap="viridis", interpolation="nearest")
    fig.colorbar(im, ax=ax, label="½ log det G", shrink=0.85)
    if scene is not None:
        s1 = np.linspace(ext[0], ext[1], scene.shape[0])
        s2 = np.linspace(ext[2], ext[3], scene.shape[1])
        if np.ptp(scene) > 0:
            ax.contour(s1, s2, scene.T, levels=[0.5 * (scene.min() + scene.max())], colors="white", linewidths=1.2)
    if ellipses is not None:
        for e in ellipses:
            ax.plot(e[:, 0], e[:, 1], color="black", lw=0.6)
    ax.set_xlabel("x⁰")
    ax.set_ylabel("x¹")
    ax.set_title(title, fontsize=10)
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
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_xlabel("spatial radius r")
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
