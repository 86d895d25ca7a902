"""What a figure shows, for the tests: pixels of a PNG (bytes, a file or a data: URL) that
differ from its background (the most common colour), instead of a file size."""

from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np


def png_rgb(png: bytes | str | Path) -> np.ndarray:
    """(H, W, 3) uint8 of a PNG given as bytes, a path or a ``data:image/png;base64,`` URL."""
    from matplotlib.image import imread

    if isinstance(png, str) and png.startswith("data:image/png;base64,"):
        png = base64.b64decode(png.split(",", 1)[1])
    elif isinstance(png, (str, Path)):
        png = Path(png).read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return (imread(io.BytesIO(png), format="png")[..., :3] * 255).round().astype(np.uint8)


def drawn_share(png: bytes | str | Path) -> float:
    """Share of pixels that differ from the most common colour (the background)."""
    px = png_rgb(png).astype(np.int64)
    flat = px.reshape(-1, 3) @ np.array([1, 256, 65536])
    _, counts = np.unique(flat, return_counts=True)
    return 1.0 - counts.max() / flat.size


def colours(png: bytes | str | Path) -> int:
    """Number of distinct colours (a plot with lines, text and a colour map has hundreds)."""
    px = png_rgb(png).astype(np.int64)
    return len(np.unique(px.reshape(-1, 3) @ np.array([1, 256, 65536])))
