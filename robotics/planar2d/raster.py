"""Rasterization of a planar scene to the density grid the encoder reads.

The world [lo, hi]² carries N × N nodes at both ends (the encoder's convention: node i of an
axis sits at x_i = lo + i·h, h = (hi − lo)/(N − 1)); axis 0 is x, axis 1 is y.  The density
of node (i, j) is the covered fraction of its cell [x_i − h/2, x_i + h/2] × [y_j − h/2,
y_j + h/2], estimated at s × s sub-cell centres (membership in the closed union of all
obstacles, so overlaps are not counted twice):

    ρ_ij = (1/s²) Σ_{k,l} 1[(x_i + (k + ½)h/s − h/2, y_j + (l + ½)h/s − h/2) ∈ ∪ O].

A node whose whole cell lies inside (outside) the obstacles has ρ = 1 (0) exactly; the
estimate of the covered area Σ ρ h² converges to the true area as s grows.
"""

from __future__ import annotations

import numpy as np
import torch

from robotics.planar2d.collision import inside, point_distance
from robotics.planar2d.scene import WORLD, Scene

GRID = 64
SUPERSAMPLE = 8


def node_coordinates(n: int = GRID, world: tuple[float, float] = WORLD) -> np.ndarray:
    """x_i: (n,) node coordinates of one axis."""
    return np.linspace(world[0], world[1], n)


def density_grid(scene: Scene, n: int = GRID, supersample: int = SUPERSAMPLE,
                 world: tuple[float, float] = WORLD) -> np.ndarray:
    """ρ: (n, n) float64 in [0, 1], indexed [i (x), j (y)]."""
    if n < 2 or supersample < 1:
        raise ValueError("need n >= 2 nodes per axis and supersample >= 1")
    h = (world[1] - world[0]) / (n - 1)
    x = node_coordinates(n, world)
    sub = (np.arange(supersample) + 0.5) / supersample * h - h / 2
    rho = np.zeros((n, n))
    if not scene.obstacles:
        return rho
    # a cell whose node is farther than its half-diagonal from every obstacle meets none: ρ = 0
    # exactly, without sampling; only the other cells are supersampled
    X, Y = np.meshgrid(x, x, indexing="ij")
    near = np.nonzero(point_distance(scene, np.stack([X, Y], axis=-1)) <= h * np.sqrt(0.5))
    if not len(near[0]):
        return rho
    sx = x[near[0], None, None] + sub[None, :, None]  # (c, s, 1): the sub-centres of the near cells
    sy = x[near[1], None, None] + sub[None, None, :]  # (c, 1, s)
    pts = np.stack(np.broadcast_arrays(sx, sy), axis=-1)  # (c, s, s, 2)
    rho[near] = inside(scene, pts).astype(np.float64).mean(axis=(1, 2))
    return rho


def scene_tensor(scene: Scene, n: int = GRID, supersample: int = SUPERSAMPLE,
                 world: tuple[float, float] = WORLD) -> torch.Tensor:
    """The encoder input: (1, n, n) float32 density grid."""
    return torch.from_numpy(density_grid(scene, n, supersample, world)).to(torch.float32).unsqueeze(0)
