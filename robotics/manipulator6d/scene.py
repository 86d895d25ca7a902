"""The arm's world: spherical obstacles in the workspace box [−0.75, 0.75]³, scene files,
the training scene T1, the 32³ voxel grid the 3D CNN reads, and seeded scene generators.

Scene file (JSON):  {"spheres": [{"center": [x, y, z], "radius": r}, …]}
Centers must lie inside the workspace box (the field only sees the box), radii must be
positive, and no sphere may touch the arm's fixed base column (the capsule from o_0 = 0 to
o_1 = (0, 0, 0.5), radius 0.08), since then every configuration collides.  Anything else is a
``SceneError`` with one line naming the file and the problem.

Voxel grid: node (i, j, k) sits at lo + (i, j, k)·(hi − lo)/(N − 1), the encoders' convention.
Its value is the anti-aliased occupancy of the union of spheres,

    v = clip((r − |x − c|)/h + 1/2, 0, 1)   maximised over spheres,  h = (hi − lo)/(N − 1),

which is 1 inside, 0 outside and ramps across one voxel at the surface (a sphere smaller than
a voxel still leaves a trace).  Shape (1, N, N, N), float32.  With two channels (the option
``field.grid_channels=2``) the second is the signed distance to the spheres' surfaces,

    s = clip(min_i (|x − c_i| − r_i) / DISTANCE_SCALE, −1, 1),   DISTANCE_SCALE = 0.25 (≈ 5 voxels),

exact at every node within 0.25 of a surface: the clearance a link point has, to a fraction of a
voxel, where the occupancy says only "inside, outside, or within half a voxel of the surface".
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from lorentz.train.files import read_json

from robotics.common.errors import SceneError  # one error type for every scene file

WORKSPACE_BOX = (-0.75, 0.75)
VOXELS = 32
LINK_RADIUS = 0.08
BASE_SEGMENT = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.5))
RADIUS_RANGE = (0.08, 0.18)
DISTANCE_SCALE = 0.25


@dataclass(frozen=True)
class Sphere:
    center: tuple[float, float, float]
    radius: float


@dataclass(frozen=True)
class SphereScene:
    spheres: tuple[Sphere, ...]
    name: str = ""

    @property
    def centers(self) -> np.ndarray:
        """(S, 3) float64."""
        return np.array([s.center for s in self.spheres], dtype=np.float64).reshape(-1, 3)

    @property
    def radii(self) -> np.ndarray:
        """(S,) float64."""
        return np.array([s.radius for s in self.spheres], dtype=np.float64)

    def to_dict(self) -> dict:
        return {"spheres": [{"center": list(s.center), "radius": s.radius} for s in self.spheres]}


def t1() -> SphereScene:
    """The paper's training scene: (0.07, 0.28, 0.29), r = 0.16 and (0.10, −0.09, −0.16), r = 0.09."""
    return SphereScene((Sphere((0.07, 0.28, 0.29), 0.16), Sphere((0.10, -0.09, -0.16), 0.09)), name="T1")


BUILTIN = {"T1": t1}


def base_clearance(center: np.ndarray, radius: float) -> float:
    """Signed distance between a sphere and the fixed base capsule (negative: they touch)."""
    a, b = np.array(BASE_SEGMENT[0]), np.array(BASE_SEGMENT[1])
    t = np.clip(np.dot(center - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(center - (a + t * (b - a))) - radius - LINK_RADIUS)


def _number(v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SceneError(f"{what} must be a finite number, got {v!r}")
    return float(v)


def scene_from_dict(data, source: str = "scene") -> SphereScene:
    """Validate and build a scene from the file's JSON object."""
    if not isinstance(data, dict) or "spheres" not in data:
        raise SceneError(f"{source}: expected an object {{\"spheres\": [...]}}")
    extra = set(data) - {"spheres", "name"}
    if extra:
        raise SceneError(f"{source}: unknown keys {sorted(extra)} (a scene has 'spheres')")
    if not isinstance(data["spheres"], list):
        raise SceneError(f"{source}: 'spheres' must be a list")
    lo, hi = WORKSPACE_BOX
    spheres = []
    for k, s in enumerate(data["spheres"]):
        where = f"{source}: sphere {k}"
        if not isinstance(s, dict) or set(s) != {"center", "radius"}:
            raise SceneError(f"{where} must be an object with exactly 'center' and 'radius'")
        c = s["center"]
        if not isinstance(c, list) or len(c) != 3:
            raise SceneError(f"{where}: center must be a list of 3 numbers")
        center = tuple(_number(v, f"{where} center") for v in c)
        radius = _number(s["radius"], f"{where} radius")
        if radius <= 0:
            raise SceneError(f"{where}: radius must be > 0, got {radius}")
        if not all(lo <= v <= hi for v in center):
            raise SceneError(f"{where}: center {list(center)} is outside the workspace box [{lo}, {hi}]^3")
        if base_clearance(np.array(center), radius) <= 0:
            raise SceneError(f"{where} touches the arm's fixed base column (0,0,0)-(0,0,0.5): every "
                             "configuration would collide")
        spheres.append(Sphere(center, radius))
    name = data.get("name", "")
    return SphereScene(tuple(spheres), name=name if isinstance(name, str) else "")


def load_scene(path: str | os.PathLike) -> SphereScene:
    """Read a scene JSON file (SceneError on anything unusable)."""
    path = Path(path)
    scene = scene_from_dict(read_json(path, "scene file", SceneError), str(path))
    return SphereScene(scene.spheres, name=scene.name or path.stem)


def resolve_scene(text: str) -> SphereScene:
    """A built-in scene name (``T1``) or a path to a scene file."""
    if text in BUILTIN:
        return BUILTIN[text]()
    return load_scene(text)


def grid_axis(n: int = VOXELS, box: tuple[float, float] = WORKSPACE_BOX) -> np.ndarray:
    """Node coordinates of one axis: (n,)."""
    return np.linspace(box[0], box[1], n)


def voxelize(scene: SphereScene, n: int = VOXELS, box: tuple[float, float] = WORKSPACE_BOX,
             channels: int = 1) -> torch.Tensor:
    """The scene on the voxel grid (channels, n, n, n) float32: its anti-aliased occupancy, and with
    ``channels`` = 2 its clipped signed distance (see the module doc)."""
    if channels not in (1, 2):
        raise ValueError(f"a scene grid has 1 channel (occupancy) or 2 (occupancy, signed distance), not {channels}")
    ax = grid_axis(n, box)
    h = (box[1] - box[0]) / (n - 1)
    X = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), axis=-1)  # (n, n, n, 3)
    v = np.zeros((n, n, n))
    s = np.full((n, n, n), np.inf)  # signed distance to the union's surface (exact outside it)
    for c, r in zip(scene.centers, scene.radii):
        d = np.linalg.norm(X - c, axis=-1)
        v = np.maximum(v, np.clip((r - d) / h + 0.5, 0.0, 1.0))
        s = np.minimum(s, d - r)
    out = [v] if channels == 1 else [v, np.clip(s / DISTANCE_SCALE, -1.0, 1.0)]
    return torch.from_numpy(np.stack(out)).float()


def scene_grid(scene: SphereScene, cfg) -> torch.Tensor:
    """The grid a field with FieldConfig ``cfg`` reads for ``scene``: ``voxelize`` at its cube and
    channels (training, the suite, ``plan6d`` and the benchmarks all encode a scene through this)."""
    if len(set(cfg.grid_shape)) != 1:
        raise ValueError("manipulator6d voxelizes to a cube")
    return voxelize(scene, cfg.grid_shape[0], cfg.box, cfg.grid_channels)


# ---------------------------------------------------------------------------------------------
# seeded scene generators (the zero-shot levels draw from these)

BASE_MARGIN = 0.02


def random_sphere(rng: np.random.Generator, radius_range: tuple[float, float] = RADIUS_RANGE,
                  radius: float | None = None) -> Sphere:
    """A sphere wholly inside the box and clear of the base column by BASE_MARGIN."""
    lo, hi = WORKSPACE_BOX
    for _ in range(10_000):
        r = float(rng.uniform(*radius_range)) if radius is None else float(radius)
        c = rng.uniform(lo + r, hi - r, size=3)
        if base_clearance(c, r) > BASE_MARGIN:
            return Sphere(tuple(float(v) for v in c), r)
    raise RuntimeError("could not place a sphere clear of the base")


def perturbed(scene: SphereScene, rng: np.random.Generator, amount: float) -> SphereScene:
    """Each center moved by U(−amount, amount) per axis (redrawn until inside the box and clear
    of the base), radii kept."""
    lo, hi = WORKSPACE_BOX
    out = []
    for s in scene.spheres:
        for _ in range(10_000):
            c = np.array(s.center) + rng.uniform(-amount, amount, size=3)
            if np.all(c >= lo) and np.all(c <= hi) and base_clearance(c, s.radius) > BASE_MARGIN:
                break
        else:
            raise RuntimeError("could not perturb a sphere inside the box")
        out.append(Sphere(tuple(float(v) for v in c), s.radius))
    return SphereScene(tuple(out))


def level_scene(level: str, rng: np.random.Generator) -> SphereScene:
    """A scene of a suite level (``robotics.manipulator6d.suite``): L0 is T1; L1 moves T1's spheres
    (``perturbed``, 0.15); L2 has 2 random spheres, L3 1–6; L4 and L5 the same with radii in
    [0.05, 0.20]."""
    if level == "L0":
        return t1()
    if level == "L1":
        return perturbed(t1(), rng, 0.15)
    if level == "L2":
        return SphereScene(tuple(random_sphere(rng) for _ in range(2)))
    if level == "L3":
        return SphereScene(tuple(random_sphere(rng) for _ in range(int(rng.integers(1, 7)))))
    if level == "L4":
        return SphereScene(tuple(random_sphere(rng, (0.05, 0.20)) for _ in range(2)))
    if level == "L5":
        return SphereScene(tuple(random_sphere(rng, (0.05, 0.20)) for _ in range(int(rng.integers(1, 7)))))
    raise ValueError(f"unknown level {level!r}")
