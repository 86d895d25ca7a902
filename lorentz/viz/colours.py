"""Colour maps of plain arrays: values (...,) float → colours (..., 3) uint8.

``symlog_rgb`` is the diverging map of G_tt (red > 0 > blue, white at 0, symmetric-log scale);
``sequential_rgb`` a sequential map (viridis) over [min, max]; ``symlog`` the height of a rubber
sheet drawn from the same values.  matplotlib is imported only for its colour maps and norms.
"""

from __future__ import annotations

import numpy as np

LINTHRESH = 0.05


def symlog_rgb(values: np.ndarray, linthresh: float = LINTHRESH, cmap: str = "RdBu_r") -> np.ndarray:
    """Colours (..., 3) uint8 of ``values`` under a symmetric-log norm centred on 0 (matplotlib's
    SymLogNorm, vmax = max |value|): red positive, blue negative, white at 0."""
    from matplotlib import colormaps
    from matplotlib.colors import SymLogNorm

    vmax = float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else 1.0
    vmax = max(vmax, 2 * linthresh)
    norm = SymLogNorm(linthresh=linthresh, vmin=-vmax, vmax=vmax, base=10)
    rgba = colormaps[cmap](norm(np.nan_to_num(values)))
    return (rgba[..., :3] * 255).round().astype(np.uint8)


def sequential_rgb(values: np.ndarray, cmap: str = "viridis") -> np.ndarray:
    """Colours (..., 3) uint8 of ``values`` over [min, max] (matplotlib's Normalize)."""
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    rgba = colormaps[cmap](Normalize(float(np.nanmin(values)), float(np.nanmax(values)))(values))
    return (rgba[..., :3] * 255).round().astype(np.uint8)


def symlog(values: np.ndarray, linthresh: float = LINTHRESH) -> np.ndarray:
    """sign(v)·log10(1 + |v|/linthresh), the height of the rubber sheet."""
    return np.sign(values) * np.log10(1.0 + np.abs(values) / linthresh)
