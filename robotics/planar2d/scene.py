"""Planar scenes: obstacles in the 3 × 3 world [−1.5, 1.5]², and their JSON files.

Every obstacle is a closed set described either as a disk (``circles()``: (centre, radius)
pairs) or as a union of simple polygons (``polygons()``: arrays (V, 2), counter-clockwise).
The exact geometry on these two primitives lives in ``robotics.planar2d.collision``.

Obstacle types and their JSON form (angles in degrees, counter-clockwise, about the centre
for rectangles, about the corner for L-shapes):

  {"type": "circle",    "center": [x, y], "radius": r}
  {"type": "rectangle", "min": [x0, y0], "max": [x1, y1], "angle_deg": θ}      (θ optional, 0)
  {"type": "l_shape",   "corner": [x, y], "lengths": [a, b], "thickness": t, "angle_deg": θ}
        two arms of width t from the corner, along the rotated +x (length a) and +y (length b)
  {"type": "corridor",  "center": [x, y], "length": ℓ, "gap": g, "wall": w, "angle_deg": θ}
        two parallel walls ℓ × w along the rotated x axis, a free passage of width g between
  {"type": "triangle",  "vertices": [[x, y], [x, y], [x, y]]}
  {"type": "polygon",   "vertices": [[x, y], …]}      a simple polygon, ≥ 3 vertices

A scene file is ``{"obstacles": [...], "name": "..."}`` (name optional).  Anything else gets
one ``SceneError`` whose message names the file, the obstacle and the problem.  Limits: at most
``MAX_OBSTACLES`` obstacles and ``MAX_VERTICES`` vertices per polygon.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import numpy as np

from lorentz.train.files import read_json, write_text_atomic

from robotics.common.errors import SceneError

WORLD = (-1.5, 1.5)
MAX_OBSTACLES = 1000  # the raster tests every obstacle at every cell
MAX_VERTICES = 10_000  # per polygon


def _rotation(angle_deg: float) -> np.ndarray:
    a = math.radians(angle_deg)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _place(local: np.ndarray, origin: tuple[float, float], angle_deg: float) -> np.ndarray:
    """Rotate local vertices (V, 2) by angle about the local origin, then translate."""
    return local @ _rotation(angle_deg).T + np.asarray(origin, dtype=np.float64)


def polygon_area(V: np.ndarray) -> float:
    """Signed shoelace area of vertices (V, 2); > 0 counter-clockwise."""
    x, y = V[:, 0], V[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _ccw(V: np.ndarray) -> np.ndarray:
    return V if polygon_area(V) > 0 else V[::-1].copy()


def check_simple(V: np.ndarray) -> None:
    """Raise ValueError unless V (V, 2) is a simple polygon with non-zero area.

    Simplicity is GEOS's segment-intersection test (``shapely``), O(V log V): a hand-written pair
    test was quadratic (2,000 vertices took 30 s)."""
    from shapely import LinearRing, Polygon as ShapelyPolygon
    from shapely.validation import explain_validity

    n = len(V)
    if n < 3:
        raise ValueError("a polygon needs at least 3 vertices")
    if n > MAX_VERTICES:
        raise ValueError(f"a polygon has at most {MAX_VERTICES} vertices, got {n}")
    if not np.all(np.isfinite(V)):
        raise ValueError("vertices must be finite numbers")
    same = np.all(V == np.roll(V, -1, axis=0), axis=1)
    if same.any():
        i = int(np.argmax(same))
        raise ValueError(f"vertices {i} and {(i + 1) % n} coincide")
    if np.linalg.matrix_rank(V - V[0], tol=1e-12) < 2:  # all on one line
        raise ValueError("the polygon has zero area")
    if not LinearRing(V).is_simple:
        raise ValueError(f"its edges cross: the polygon is not simple ({explain_validity(ShapelyPolygon(V))})")
    if abs(polygon_area(V)) < 1e-12:
        raise ValueError("the polygon has zero area")


@dataclass(frozen=True)
class Circle:
    center: tuple[float, float]
    radius: float
    type = "circle"

    def __post_init__(self):
        if not self.radius > 0:
            raise ValueError("radius must be > 0")

    def circles(self) -> list[tuple[np.ndarray, float]]:
        return [(np.asarray(self.center, dtype=np.float64), float(self.radius))]

    def polygons(self) -> list[np.ndarray]:
        return []

    def area(self) -> float:
        return math.pi * self.radius**2

    def perimeter(self) -> float:
        return 2 * math.pi * self.radius

    def to_json(self) -> dict:
        return {"type": self.type, "center": list(self.center), "radius": self.radius}


@dataclass(frozen=True)
class PolygonObstacle:
    """Base of the polygonal shapes: subclasses give ``local_polygons``."""

    def circles(self) -> list[tuple[np.ndarray, float]]:
        return []

    def area(self) -> float:
        return sum(polygon_area(V) for V in self.polygons())

    def perimeter(self) -> float:
        return sum(float(np.linalg.norm(V - np.roll(V, -1, axis=0), axis=1).sum()) for V in self.polygons())


@dataclass(frozen=True)
class Rectangle(PolygonObstacle):
    min: tuple[float, float]
    max: tuple[float, float]
    angle_deg: float = 0.0
    type = "rectangle"

    def __post_init__(self):
        if not (self.min[0] < self.max[0] and self.min[1] < self.max[1]):
            raise ValueError("min must be below max on both axes")

    def polygons(self) -> list[np.ndarray]:
        (x0, y0), (x1, y1) = self.min, self.max
        c = ((x0 + x1) / 2, (y0 + y1) / 2)
        hx, hy = (x1 - x0) / 2, (y1 - y0) / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return [_place(local, c, self.angle_deg)]

    def to_json(self) -> dict:
        out = {"type": self.type, "min": list(self.min), "max": list(self.max)}
        if self.angle_deg:
            out["angle_deg"] = self.angle_deg
        return out


@dataclass(frozen=True)
class LShape(PolygonObstacle):
    corner: tuple[float, float]
    lengths: tuple[float, float]
    thickness: float
    angle_deg: float = 0.0
    type = "l_shape"

    def __post_init__(self):
        a, b = self.lengths
        if not self.thickness > 0:
            raise ValueError("thickness must be > 0")
        if not (a > self.thickness and b > self.thickness):
            raise ValueError("both lengths must exceed the thickness")

    def polygons(self) -> list[np.ndarray]:
        (a, b), t = self.lengths, self.thickness
        local = np.array([[0, 0], [a, 0], [a, t], [t, t], [t, b], [0, b]], dtype=np.float64)
        return [_place(local, self.corner, self.angle_deg)]

    def to_json(self) -> dict:
        return {"type": self.type, "corner": list(self.corner), "lengths": list(self.lengths),
                "thickness": self.thickness, "angle_deg": self.angle_deg}


@dataclass(frozen=True)
class Corridor(PolygonObstacle):
    center: tuple[float, float]
    length: float
    gap: float
    wall: float
    angle_deg: float = 0.0
    type = "corridor"

    def __post_init__(self):
        if not (self.length > 0 and self.gap > 0 and self.wall > 0):
            raise ValueError("length, gap and wall must be > 0")

    def polygons(self) -> list[np.ndarray]:
        h, g, w = self.length / 2, self.gap / 2, self.wall
        walls = []
        for y0, y1 in ((g, g + w), (-g - w, -g)):
            local = np.array([[-h, y0], [h, y0], [h, y1], [-h, y1]])
            walls.append(_place(local, self.center, self.angle_deg))
        return walls

    def to_json(self) -> dict:
        return {"type": self.type, "center": list(self.center), "length": self.length, "gap": self.gap,
                "wall": self.wall, "angle_deg": self.angle_deg}


@dataclass(frozen=True)
class Polygon(PolygonObstacle):
    vertices: tuple[tuple[float, float], ...]
    type = "polygon"

    def __post_init__(self):
        check_simple(np.asarray(self.vertices, dtype=np.float64).reshape(-1, 2))

    def polygons(self) -> list[np.ndarray]:
        return [_ccw(np.asarray(self.vertices, dtype=np.float64))]

    def to_json(self) -> dict:
        return {"type": self.type, "vertices": [list(v) for v in self.vertices]}


@dataclass(frozen=True)
class Triangle(Polygon):
    type = "triangle"

    def __post_init__(self):
        if len(self.vertices) != 3:
            raise ValueError("a triangle has exactly 3 vertices")
        super().__post_init__()


Obstacle = Union[Circle, Rectangle, LShape, Corridor, Polygon, Triangle]


@dataclass(frozen=True)
class Scene:
    obstacles: tuple[Obstacle, ...]
    name: str = ""

    def circles(self) -> list[tuple[np.ndarray, float]]:
        return [c for ob in self.obstacles for c in ob.circles()]

    def polygons(self) -> list[np.ndarray]:
        return [V for ob in self.obstacles for V in ob.polygons()]

    def to_json(self) -> dict:
        out: dict[str, Any] = {"obstacles": [ob.to_json() for ob in self.obstacles]}
        if self.name:
            out["name"] = self.name
        return out

    def kinds(self) -> list[str]:
        return [ob.type for ob in self.obstacles]


# --- JSON reading -------------------------------------------------------------------------

def _point(v: Any, what: str) -> tuple[float, float]:
    if not (isinstance(v, (list, tuple)) and len(v) == 2):
        raise ValueError(f"{what} must be [x, y]")
    return (_number(v[0], what), _number(v[1], what))


def _number(v: Any, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{what} must be a finite number, got {json.dumps(v)}")
    return float(v)


def _vertices(v: Any) -> tuple[tuple[float, float], ...]:
    if not isinstance(v, list):
        raise ValueError("vertices must be a list of [x, y]")
    return tuple(_point(p, f"vertex {i}") for i, p in enumerate(v))


SCHEMAS: dict[str, tuple[type, dict[str, Any], dict[str, Any]]] = {
    # type: (class, required {key: reader}, optional {key: reader})
    "circle": (Circle, {"center": _point, "radius": _number}, {}),
    "rectangle": (Rectangle, {"min": _point, "max": _point}, {"angle_deg": _number}),
    "l_shape": (LShape, {"corner": _point, "lengths": _point, "thickness": _number}, {"angle_deg": _number}),
    "corridor": (Corridor, {"center": _point, "length": _number, "gap": _number, "wall": _number},
                 {"angle_deg": _number}),
    "triangle": (Triangle, {"vertices": lambda v, w: _vertices(v)}, {}),
    "polygon": (Polygon, {"vertices": lambda v, w: _vertices(v)}, {}),
}


def obstacle_from_json(d: Any) -> Obstacle:
    if not isinstance(d, dict):
        raise ValueError("must be an object with a \"type\"")
    kind = d.get("type")
    if kind not in SCHEMAS:
        raise ValueError(f"unknown type {json.dumps(kind)}; known: {', '.join(SCHEMAS)}")
    cls, required, optional = SCHEMAS[kind]
    unknown = set(d) - set(required) - set(optional) - {"type"}
    if unknown:
        raise ValueError(f"({kind}) unknown keys {sorted(unknown)}")
    kwargs = {}
    for key, read in required.items():
        if key not in d:
            raise ValueError(f"({kind}) missing \"{key}\"")
        kwargs[key] = read(d[key], key)
    for key, read in optional.items():
        if key in d:
            kwargs[key] = read(d[key], key)
    try:
        return cls(**kwargs)
    except ValueError as e:
        raise ValueError(f"({kind}) {e}") from None


def scene_from_json(data: Any, source: str = "scene") -> Scene:
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene is a JSON object {{\"obstacles\": [...]}}")
    unknown = set(data) - {"obstacles", "name"}
    if unknown:
        raise SceneError(f"{source}: unknown keys {sorted(unknown)} (a scene has \"obstacles\" and \"name\")")
    obs = data.get("obstacles")
    if not isinstance(obs, list):
        raise SceneError(f"{source}: \"obstacles\" must be a list")
    name = data.get("name", "")
    if not isinstance(name, str):
        raise SceneError(f"{source}: \"name\" must be a string")
    if len(obs) > MAX_OBSTACLES:
        raise SceneError(f"{source}: a scene has at most {MAX_OBSTACLES} obstacles, got {len(obs)}")
    out = []
    for i, d in enumerate(obs):
        try:
            out.append(obstacle_from_json(d))
        except ValueError as e:
            raise SceneError(f"{source}: obstacle {i} {e}") from None
    return Scene(tuple(out), name)


def read_scene(path: str | Path) -> Scene:
    """Scene from a JSON file; SceneError (one line) for anything unusable."""
    return scene_from_json(read_json(path, "scene file", SceneError), str(path))


def write_scene(scene: Scene, path: str | Path) -> Path:
    return write_text_atomic(Path(path), json.dumps(scene.to_json(), indent=2) + "\n")


def t1() -> Scene:
    """The paper's training scene: circles of radius 0.3 at (0, 0) and (0.6, 0.6)."""
    return Scene((Circle((0.0, 0.0), 0.3), Circle((0.6, 0.6), 0.3)), "T1")


BUILTIN = {"T1": t1}


def load_scene(spec: str) -> Scene:
    """A built-in scene by name (T1), a scene as JSON text, or a JSON file path."""
    if spec in BUILTIN:
        return BUILTIN[spec]()
    if spec.lstrip().startswith("{"):
        try:
            data = json.loads(spec)
        except json.JSONDecodeError as e:
            raise SceneError(f"inline scene: not valid JSON ({e.msg} at column {e.colno})") from None
        return scene_from_json(data, "inline scene")
    return read_scene(spec)


def scene_spec(spec: str) -> str:
    """What a run configuration stores for --scene: a built-in name as is, a file as its
    compact JSON text (validated)."""
    if spec in BUILTIN:
        return spec
    return json.dumps(load_scene(spec).to_json(), separators=(",", ":"))


def check_in_world(point: np.ndarray, what: str, world: tuple[float, float] = WORLD) -> None:
    lo, hi = world
    p = np.asarray(point, dtype=np.float64)
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be two finite numbers x,y")
    if np.any(p < lo) or np.any(p > hi):
        raise ValueError(f"{what} ({p[0]:g}, {p[1]:g}) is outside the world [{lo:g}, {hi:g}]²")
