"""Figure 2 of the paper: the learned metric on a zero-shot scene and the path it yields.

Each panel shows
  background  log10 of the largest cost per unit length, ½·log10 λ_max(G(x)), on a fine grid
  ellipses    the unit-cost sets {v : vᵀ G(x) v ≤ 1} (the ellipses of G⁻¹, semi-axes λ_i^{-1/2}
              along the eigenvectors of G) on a coarse lattice, scaled so that the largest
              fits its lattice cell; where travel is expensive they shrink to dots
  obstacles   outlines (the planner never saw them)
  paths       learned A* path (solid), after refinement (thin), oracle (dashed), straight line
              (dotted); start green, goal orange
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from robotics.common.figures import write_panel_grid
from robotics.planar2d.scene import WORLD, Scene


def sample_metric(metric, n: int, world=WORLD) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, n, 2), G (n, n, 2, 2)) on an n × n lattice of cell centres, indexed [i (x), j (y)]."""
    h = (world[1] - world[0]) / n
    u = world[0] + h * (np.arange(n) + 0.5)
    X, Y = np.meshgrid(u, u, indexing="ij")
    pts = np.stack([X, Y], -1)
    with torch.no_grad():
        G = metric(torch.from_numpy(pts)).double().numpy()
    return pts, G


def draw_scene(ax, scene: Scene, **kw) -> None:
    from matplotlib.patches import Circle as CirclePatch, Polygon as PolygonPatch

    style = dict(fill=False, edgecolor="black", linewidth=1.2) | kw
    for c, r in scene.circles():
        ax.add_patch(CirclePatch(tuple(c), r, **style))
    for V in scene.polygons():
        ax.add_patch(PolygonPatch(V, closed=True, **style))


def panel(ax, scene: Scene, metric, start, goal, paths: dict, title: str = "", lattice: int = 24,
          background: int = 128, world=WORLD) -> None:
    from matplotlib.collections import EllipseCollection

    _, Gb = sample_metric(metric, background, world)
    lam_max = np.linalg.eigvalsh(Gb)[..., -1]
    img = 0.5 * np.log10(lam_max)
    im = ax.imshow(img.T, origin="lower", extent=(*world, *world), cmap="magma", interpolation="nearest")
    pts, G = sample_metric(metric, lattice, world)
    lam, vec = np.linalg.eigh(G)  # ascending; semi-axes λ^{-1/2}
    semi = lam ** -0.5
    cell = (world[1] - world[0]) / lattice
    scale = 0.48 * cell / semi.max()
    major, minor = semi[..., 0] * scale, semi[..., 1] * scale  # λ_min ↔ longest axis
    major, minor = np.maximum(major, 0.03 * cell), np.maximum(minor, 0.03 * cell)
    ang = np.degrees(np.arctan2(vec[..., 1, 0], vec[..., 0, 0]))
    ax.add_collection(EllipseCollection(2 * major.ravel(), 2 * minor.ravel(), ang.ravel(), units="xy",
                                        offsets=pts.reshape(-1, 2), offset_transform=ax.transData,
                                        facecolors="none", edgecolors="cyan", linewidths=0.6))
    draw_scene(ax, scene, edgecolor="white", linewidth=1.4)
    styles = {"learned": dict(color="#39ff14", lw=2.2, ls="-", label="learned A*"),
              "refined": dict(color="yellow", lw=1.0, ls="-", label="refined"),
              "oracle": dict(color="white", lw=1.2, ls="--", label="oracle A*"),
              "straight": dict(color="#bbbbbb", lw=1.0, ls=":", label="straight")}
    for key, st in styles.items():
        p = paths.get(key)
        if p is not None:
            p = np.asarray(p)
            ax.plot(p[:, 0], p[:, 1], **st)
    ax.plot(*start, "o", color="limegreen", ms=8, mec="black")
    ax.plot(*goal, "o", color="orange", ms=8, mec="black")
    ax.set_xlim(*world)
    ax.set_ylim(*world)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=9)
    return im


def _draw(fig, ax, it: dict, strip: bool, k: int) -> None:
    im = panel(ax, it["scene"], it["metric"], it["start"], it["goal"], it["paths"], it.get("title", ""))
    if not strip:
        fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02, label="½·log10 λmax(G)")
        ax.legend(loc="best", fontsize=6, framealpha=0.6)
    elif k == 0:
        ax.legend(loc="lower left", fontsize=6, framealpha=0.6)


def write_panels(items: list[dict], out_dir: str | Path, prefix: str = "fig2") -> list[Path]:
    """items: dicts with scene, metric, start, goal, paths, title.  Writes one PNG per panel
    (prefix_a.png …) and a 1 × k strip (prefix.png); returns the paths written."""
    return write_panel_grid(items, out_dir, prefix, _draw, panel_size=(4.2, 4.2), panel_dpi=120,
                            strip_panel=(4.0, 4.2), strip_dpi=110, tight_strip=True)
