"""The planar2d regime: a Riemannian metric field on [−1.5, 1.5]² trained on one scene (T1),
on the core's one loop (``lorentz.train.train``).  The ``Regime`` that names this code is in
``robotics.planar2d.plugin``.

Field (section 2D of the paper): η = I, m = 3, a 2D CNN over the 64 × 64 density grid,
bilinear features ⊕ positional encoding, MLP, uniform Cartan clamp L = 12, the eigenvalue
floor 0.05.  The field's ``scene`` buffer is the training scene's density grid; zero-shot use
encodes a new scene with ``field.encode(scene_tensor(new_scene))``.

Task: pools of 600 collision-free roadmap paths and 1 800 penetrating straight lines, 80
and 160 drawn per epoch without replacement; ``evaluate`` reports the costs and their ratio
``separation`` on a held-out set drawn from the same scene with another seed.

The positives keep a clearance (default 0.1, about two raster cells) from the obstacles.
The paper does not state one.  It matters because pass/fail is decided by an exact
continuous checker: the loss only requires cost where negatives go and positives do not, so
the learned boundary settles inside the band the positives leave free.  With 0.05 the
T1-trained field grazed sharp polygon corners by 0.002–0.03 (76% pass over the 90 suite
scenes); with 0.1 it passed 98%.
"""

from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import numpy as np
import torch

from lorentz.geometry.clamp import ClampConfig
from lorentz.field.metric_field import FieldConfig, MetricField
from lorentz.train.config import setting
from lorentz.train.loop import PooledTask, TrainConfig

from robotics.common.pools import PoolConfig
from robotics.planar2d.paths import Roadmap, free_paths, occupancy_costs, penetrating_lines
from robotics.planar2d.raster import scene_tensor
from robotics.planar2d.scene import WORLD, load_scene


def planar_field_config() -> FieldConfig:
    return FieldConfig(n=2, signature="riemannian", grid_shape=(64, 64), grid_channels=1, box=WORLD,
                       clamp=ClampConfig(kind="uniform", L=12.0))


@dataclass(frozen=True)
class PlanarPoolConfig(PoolConfig):
    """The shared pool sizes (``robotics.common.pools``) and how planar paths are made."""

    segments: int = setting(64, "K: every path has K + 1 points")
    clearance: float = setting(0.1, "positives keep this distance (≈ 2 raster cells) from obstacles")
    roadmap_nodes: int = setting(64, "the roadmap that makes positives is an N × N lattice of the world")
    roadmap_radius: int = setting(2, "roadmap moves reach this many cells (1: 8-connected, 2: 16-connected)")
    min_length: float = setting(0.5, "a positive's start and goal are at least this far apart")

    def __post_init__(self):
        super().__post_init__()
        if self.segments < 1 or self.roadmap_nodes < 2 or self.roadmap_radius < 1:
            raise ValueError("segments >= 1, roadmap_nodes >= 2, roadmap_radius >= 1")
        if self.clearance < 0 or self.min_length < 0:
            raise ValueError("clearance and min_length must be >= 0")


@dataclass(frozen=True)
class Planar2DRun:
    regime: str = setting("planar2d", "the regime's name (fixed by the command's REGIME argument)")
    scene: str = setting("T1", "the training scene: a built-in name (T1) or the scene's JSON text (--scene FILE sets it)")
    field: FieldConfig = dc_field(default_factory=planar_field_config)
    pools: PlanarPoolConfig = dc_field(default_factory=PlanarPoolConfig)
    train: TrainConfig = dc_field(default_factory=lambda: TrainConfig(grad_clip=10.0))

    def __post_init__(self):
        f = self.field
        if f.n != 2 or f.signature != "riemannian" or len(f.grid_shape) != 2 or f.grid_channels != 1:
            raise ValueError("planar2d needs n=2, signature=riemannian, a 2-axis grid and 1 channel")


def planar2d() -> Planar2DRun:
    return Planar2DRun()


def scene_grid(cfg: Planar2DRun, scene=None) -> torch.Tensor:
    """(1, N0, N1) density grid of ``scene`` (default: the run's scene) at the field's resolution."""
    sc = load_scene(cfg.scene) if scene is None else scene
    n0, n1 = cfg.field.grid_shape
    if n0 != n1:
        raise ValueError("planar2d rasterizes to a square grid")
    return scene_tensor(sc, n0, world=cfg.field.box)


def make_field(cfg: Planar2DRun) -> MetricField:
    return MetricField(cfg.field, scene=scene_grid(cfg))


def build_pools(scene, pc: PlanarPoolConfig, seed: int, n_pos: int, n_neg: int, roadmap: Roadmap | None = None):
    """(positives (n_pos, K+1, 2), negatives (n_neg, K+1, 2)) as float64 tensors."""
    rm = roadmap or Roadmap.build(pc.roadmap_nodes, pc.roadmap_radius)
    rng = np.random.default_rng(seed)
    occ = occupancy_costs(scene, rm, pc.clearance)
    pos = free_paths(scene, rm, n_pos, pc.segments, rng, pc.clearance, pc.min_length, costs=occ)
    neg = penetrating_lines(scene, n_neg, pc.segments, rng)
    return torch.from_numpy(pos), torch.from_numpy(neg)


class Planar2DTask(PooledTask):
    def __init__(self, cfg: Planar2DRun):
        self.cfg = cfg
        pc = cfg.pools
        self.scene_obj = load_scene(cfg.scene)
        rm = Roadmap.build(pc.roadmap_nodes, pc.roadmap_radius)
        self.pool_pos, self.pool_neg = build_pools(self.scene_obj, pc, pc.seed("train"), pc.n_pos, pc.n_neg, rm)
        self.eval_pos, self.eval_neg = build_pools(self.scene_obj, pc, pc.seed("eval"), pc.eval_pos,
                                                   pc.eval_neg, rm)
        self.grid = scene_grid(cfg, self.scene_obj)
        self.batch_sizes = (pc.batch_pos, pc.batch_neg)
