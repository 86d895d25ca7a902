"""The panel writer both suites' figures use: one PNG per panel (PREFIX_a.png …) and a 1 × k
strip of them (PREFIX.png), drawn on ``matplotlib.figure.Figure`` objects (no pyplot state)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from matplotlib.figure import Figure

# draw(fig, ax, item, strip, k): draws item (panel k) into ax; strip says whether ax is in the strip
Draw = Callable[[Figure, Any, dict, bool, int], None]


def write_panel_grid(items: list[dict], out_dir: str | Path, prefix: str, draw: Draw, *,
                     panel_size: tuple[float, float] = (4.2, 4.2), panel_dpi: float = 120,
                     strip_panel: tuple[float, float] = (4.0, 4.2), strip_dpi: float = 110,
                     projection: str | None = None, tight_strip: bool = False) -> list[Path]:
    """Write each item as OUT/PREFIX_a.png … and all of them as the strip OUT/PREFIX.png
    (``strip_panel`` is the size of one panel in it); returns the paths written.  tight_strip:
    crop the strip to its contents (keeps two-line titles)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for k, it in enumerate(items):
        fig = Figure(figsize=panel_size, dpi=panel_dpi)
        ax = fig.add_subplot(projection=projection)
        draw(fig, ax, it, False, k)
        fig.tight_layout()
        p = out_dir / f"{prefix}_{chr(ord('a') + k)}.png"
        fig.savefig(p)
        written.append(p)
    if items:
        fig = Figure(figsize=(strip_panel[0] * len(items), strip_panel[1]), dpi=strip_dpi)
        for k, it in enumerate(items):
            draw(fig, fig.add_subplot(1, len(items), k + 1, projection=projection), it, True, k)
        fig.tight_layout()
        p = out_dir / f"{prefix}.png"
        fig.savefig(p, **({"bbox_inches": "tight"} if tight_strip else {}))
        written.append(p)
    return written
