"""Fig. 3 of the paper: the arm along the extracted joint path in sphere scenes (matplotlib 3D).

Each panel draws the scene's spheres, the arm's links (segments between frame origins) at a
few configurations along the path, fading from the start pose (green) to the goal pose
(orange), and the trace of the flange tip.  Written as PNGs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from robotics.common.figures import write_panel_grid
from robotics.common.planning import resample_polyline
from robotics.manipulator6d.kinematics import PAPER_ARM
from robotics.manipulator6d.scene import SphereScene


def arm_origins(path: np.ndarray, poses: int) -> tuple[np.ndarray, np.ndarray]:
    """(poses along the path (poses, 7, 3), tip trace (200, 3)) for a joint path (K+1, 6)."""
    p = torch.from_numpy(np.asarray(path, dtype=np.float64))
    sel = resample_polyline(p, poses)
    dense = resample_polyline(p, 200)
    return PAPER_ARM.origins(sel).numpy(), PAPER_ARM.origins(dense)[:, -1].numpy()


def draw_panel(ax, scene: SphereScene, path: np.ndarray, title: str, poses: int = 7) -> None:
    u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
    for c, r in zip(scene.centers, scene.radii):
        ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                        color="tab:red", alpha=0.35, linewidth=0)
    arms, tip = arm_origins(path, poses)
    ax.plot(tip[:, 0], tip[:, 1], tip[:, 2], color="0.3", lw=1.0, ls="--")
    start, goal = np.array([0.2, 0.7, 0.2]), np.array([1.0, 0.55, 0.1])
    for i, o in enumerate(arms):
        t = i / max(1, len(arms) - 1)
        col = (1 - t) * start + t * goal
        lw, alpha = (3.0, 1.0) if i in (0, len(arms) - 1) else (1.5, 0.55)
        ax.plot(o[:, 0], o[:, 1], o[:, 2], color=col, lw=lw, alpha=alpha, marker="o", ms=2)
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-1.5, 1.5)
    ax.set_zlim(-1.0, 2.0)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title(title, fontsize=9)


def write_panels(items: list[dict], out: str | Path, prefix: str = "fig3") -> list[Path]:
    """items: dicts with scene, path (K+1, 6), title → OUT/fig3_a.png … and the strip OUT/fig3.png."""
    return write_panel_grid(items, out, prefix, lambda fig, ax, it, strip, k: draw_panel(ax, it["scene"], it["path"],
                                                                                          it["title"]),
                            panel_size=(4.2, 4.2), panel_dpi=110, strip_panel=(4.2, 4.4), strip_dpi=100,
                            projection="3d")
