"""Figures of a training run, drawn for its report (``lorentz.viz.report``) and reused by
``analysis``'s pages: arrays in (float64), a ``matplotlib.figure.Figure`` out, built without
pyplot's global state; ``lorentz.viz.html.img`` embeds one.

* ``profiles_figure``: G_tt(r) per time slice (angular medians), the median over time, the
  horizon radii and reference fits, on a symmetric-log axis (G_tt spans ±e^{2L}).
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


def figure(**kwargs) -> Figure:
    """A figure outside pyplot's global state."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


_SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def power_label(x: float) -> str:
    """A tick value as plain text with a Unicode power of ten: 0, 10⁻², −10⁴, 2×10³; other
    mantissas as %.3g (10⁻⁵ as 1e-05 would read worse)."""
    if x == 0:
        return "0"
    if not math.isfinite(x):
        return str(x)
    sign = "−" if x < 0 else ""
    e = math.floor(math.log10(abs(x)) + 1e-9)
    m = abs(x) / 10.0**e
    if abs(m - round(m)) > 1e-6:
        return f"{x:.3g}"
    power = "10" + str(e).translate(_SUPERSCRIPTS)
    return sign + (power if round(m) == 1 else f"{round(m)}×{power}")


def log_scale(ax, kind: str = "log", **kwargs) -> None:
    """``ax.set_yscale(kind, …)`` ("log" or "symlog") with matplotlib's choice of labelled ticks
    written by ``power_label``.  Its own labels are mathtext ($10^{-2}$), and parsing them
    (pyparsing) took about 0.5 s of a validator page's 3 s."""
    from matplotlib.ticker import LogFormatterSciNotation

    class PowerLabels(LogFormatterSciNotation):
        def __call__(self, x, pos=None):
            return super().__call__(x, pos) and power_label(x)

    ax.set_yscale(kind, **kwargs)
    for formatter, setter in ((ax.yaxis.get_major_formatter(), ax.yaxis.set_major_formatter),
                              (ax.yaxis.get_minor_formatter(), ax.yaxis.set_minor_formatter)):
        if type(formatter) is LogFormatterSciNotation:
            setter(PowerLabels(labelOnlyBase=formatter.labelOnlyBase, minor_thresholds=formatter.minor_thresholds))


def symlog_axis(ax) -> None:
    log_scale(ax, "symlog", linthresh=LINTHRESH)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.grid(True, which="major", alpha=0.3)


def profiles_figure(r: np.ndarray, g_tt: np.ndarray, times: np.ndarray, over_time: np.ndarray,
                    horizons: list[float], fits: list[tuple[str, np.ndarray, np.ndarray]] = (),
                    title: str = "G_tt(r)") -> Figure:
    """r: (B,), g_tt: (T, B) per slice, times: (T,), over_time: (B,); fits: (label, r_fit, g_fit)."""
    fig = figure(figsize=(7.5, 4.2))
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
    symlog_axis(ax)
    ax.set_xlabel("spatial radius r")
    ax.set_ylabel("G_tt (symmetric log)")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2, loc="best")
    return fig


def plane_extent(x1: np.ndarray, x2: np.ndarray) -> list[float]:
    return [float(x1[0]), float(x1[-1]), float(x2[0]), float(x2[-1])]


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
    fig = figure(figsize=(12.0, 2.9 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, (title, keys, scale) in zip(axes, panels):
        for k in keys:
            ep, val = series[k]
            sparse = np.isnan(val).any()  # e.g. horizon_r: only where a horizon exists
            ax.plot(ep, val, lw=0 if sparse else 1.2, marker="." if sparse else None, ms=3, label=k)
        if scale == "log" and all(np.nanmin(series[k][1]) > 0 for k in keys):
            log_scale(ax, "log")
        elif scale == "symlog":
            symlog_axis(ax)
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
    fig = figure(figsize=(6.4, 5.4))
    ax = fig.add_subplot()
    ext = plane_extent(x1, x2)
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
