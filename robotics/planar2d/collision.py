"""Exact planar collision geometry on disks and simple polygons (float64 numpy).

For a closed obstacle O and a segment [a, b] the checker computes the Euclidean distance

    d([a, b], O) = min_{p ∈ [a, b], o ∈ O} ‖p − o‖,

exactly for each primitive:
  disk (c, r):      max(0, dist(c, [a, b]) − r)
  simple polygon:   0 if a or b lies inside or the segment meets an edge, else
                    min over edges e of dist([a, b], e) (= min of the four endpoint-to-segment
                    distances, since the segments do not meet)
A polyline collides (with margin m ≥ 0) iff some segment has d ≤ m: touching counts.  This is
exact along the whole continuous path, so no sampling step can let a thin obstacle slip
between samples; ``dense_points`` / ``point_distance`` give the sampled cross-check.

The checker decides pass or fail and builds the oracle's occupancy; it never feeds the
learned planner.
"""

from __future__ import annotations

import numpy as np

from robotics.planar2d.scene import Scene


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """dist(p, [a, b]) for broadcastable p, a, b: (..., 2) → (...).  Written on the two
    coordinates (no einsum, no norm): the suite's occupancy tables call it on 10⁴–10⁵ segments
    per obstacle, where numpy's per-call overhead on the (..., 2) reductions was half its time."""
    px, py, ax, ay = p[..., 0], p[..., 1], a[..., 0], a[..., 1]
    abx, aby = b[..., 0] - ax, b[..., 1] - ay
    den = abx * abx + aby * aby
    t = ((px - ax) * abx + (py - ay) * aby) / np.where(den > 0, den, 1.0)
    t = np.clip(np.where(den > 0, t, 0.0), 0.0, 1.0)
    dx, dy = px - (ax + t * abx), py - (ay + t * aby)
    return np.sqrt(dx * dx + dy * dy)


def segments_meet(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Closed segments [a, b] and [c, d] share a point: broadcastable (..., 2) → bool (...)."""
    o1, o2 = _cross(b - a, c - a), _cross(b - a, d - a)
    o3, o4 = _cross(d - c, a - c), _cross(d - c, b - c)
    meet = (o1 * o2 < 0) & (o3 * o4 < 0)  # proper crossings

    def on(p, q, r):  # r on [p, q], given collinear
        return ((np.minimum(p[..., 0], q[..., 0]) <= r[..., 0]) & (r[..., 0] <= np.maximum(p[..., 0], q[..., 0]))
                & (np.minimum(p[..., 1], q[..., 1]) <= r[..., 1]) & (r[..., 1] <= np.maximum(p[..., 1], q[..., 1])))

    # touching: an endpoint of one on the other, examined only where it is collinear (o = 0, rare)
    for o, (p, q, r) in ((o1, (a, b, c)), (o2, (a, b, d)), (o3, (c, d, a)), (o4, (c, d, b))):
        zero = np.broadcast_to(o == 0, meet.shape)
        if zero.any():
            P, Q, R = (np.broadcast_to(v, zero.shape + (2,))[zero] for v in (p, q, r))
            meet[zero] |= on(P, Q, R)
    return meet


def segment_segment_distance(a, b, c, d) -> np.ndarray:
    """dist([a, b], [c, d]): broadcastable (..., 2) → (...)."""
    dist = np.minimum(np.minimum(point_segment_distance(a, c, d), point_segment_distance(b, c, d)),
                      np.minimum(point_segment_distance(c, a, b), point_segment_distance(d, a, b)))
    return np.where(segments_meet(a, b, c, d), 0.0, dist)


def points_in_polygon(p: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Even–odd rule: p (..., 2) strictly-or-boundary-ambiguous inside polygon V (E, 2) → bool (...).
    Points on the boundary may go either way; the distance functions settle them (distance 0)."""
    x, y = p[..., None, 0], p[..., None, 1]
    x0, y0 = V[:, 0], V[:, 1]
    x1, y1 = np.roll(V[:, 0], -1), np.roll(V[:, 1], -1)
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return (np.count_nonzero(crosses & (x < xc), axis=-1) % 2) == 1


def polygon_point_distance(p: np.ndarray, V: np.ndarray) -> np.ndarray:
    """dist(p, polygon V as a closed region): p (..., 2) → (...), 0 inside."""
    W = np.roll(V, -1, axis=0)
    edge = point_segment_distance(p[..., None, :], V, W).min(axis=-1)
    return np.where(points_in_polygon(p, V), 0.0, edge)


def polygon_segment_distance(a: np.ndarray, b: np.ndarray, V: np.ndarray) -> np.ndarray:
    """dist([a, b], polygon V as a closed region): a, b (S, 2) → (S,)."""
    W = np.roll(V, -1, axis=0)
    edge = segment_segment_distance(a[:, None, :], b[:, None, :], V[None], W[None]).min(axis=-1)
    inside = points_in_polygon(a, V) | points_in_polygon(b, V)
    return np.where(inside, 0.0, edge)


def circle_segment_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray, r: float) -> np.ndarray:
    return np.maximum(point_segment_distance(c, a, b) - r, 0.0)


def point_distance(scene: Scene, p: np.ndarray) -> np.ndarray:
    """Distance from points p (..., 2) to the union of the scene's obstacles (0 inside; inf if none)."""
    p = np.asarray(p, dtype=np.float64)
    d = np.full(p.shape[:-1], np.inf)
    for c, r in scene.circles():
        d = np.minimum(d, np.maximum(np.linalg.norm(p - c, axis=-1) - r, 0.0))
    for V in scene.polygons():
        d = np.minimum(d, polygon_point_distance(p, V))
    return d


def inside(scene: Scene, p: np.ndarray) -> np.ndarray:
    """Points p (..., 2) in the closed union of obstacles → bool (...)."""
    p = np.asarray(p, dtype=np.float64)
    out = np.zeros(p.shape[:-1], dtype=bool)
    for c, r in scene.circles():
        out |= np.einsum("...i,...i->...", p - c, p - c) <= r * r
    for V in scene.polygons():
        box = np.all((p >= V.min(axis=0)) & (p <= V.max(axis=0)), axis=-1)  # only points in the bounding box
        q = p[box]
        out[box] |= points_in_polygon(q, V) | (point_segment_distance(q[:, None, :], V, np.roll(V, -1, 0)).min(-1) == 0)
    return out


def segment_distance(scene: Scene, a: np.ndarray, b: np.ndarray, chunk: int = 200_000) -> np.ndarray:
    """Exact distance from segments [a, b] (..., 2) to the scene's obstacles → (...)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    shape = np.broadcast_shapes(a.shape, b.shape)[:-1]
    a2, b2 = np.broadcast_to(a, shape + (2,)).reshape(-1, 2), np.broadcast_to(b, shape + (2,)).reshape(-1, 2)
    out = np.full(len(a2), np.inf)
    for s in range(0, len(a2), chunk):
        aa, bb = a2[s:s + chunk], b2[s:s + chunk]
        d = out[s:s + chunk]
        for c, r in scene.circles():
            d = np.minimum(d, circle_segment_distance(aa, bb, c, r))
        for V in scene.polygons():
            d = np.minimum(d, polygon_segment_distance(aa, bb, V))
        out[s:s + chunk] = d
    return out.reshape(shape)


def segments_within(scene: Scene, a: np.ndarray, b: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Segments [a, b] (..., 2) with d([a, b], O) ≤ margin for some obstacle O → bool (...).
    Exact; a polygon is only examined for segments that pass within its bounding circle."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    shape = np.broadcast_shapes(a.shape, b.shape)[:-1]
    a2, b2 = np.broadcast_to(a, shape + (2,)).reshape(-1, 2), np.broadcast_to(b, shape + (2,)).reshape(-1, 2)
    hit = np.zeros(len(a2), dtype=bool)
    for c, r in scene.circles():
        hit |= circle_segment_distance(a2, b2, c, r) <= margin
    for V in scene.polygons():
        c = V.mean(axis=0)
        R = np.linalg.norm(V - c, axis=-1).max()
        near = np.nonzero(~hit & (point_segment_distance(c, a2, b2) - R <= margin))[0]
        if len(near):
            hit[near] |= polygon_segment_distance(a2[near], b2[near], V) <= margin
    return hit.reshape(shape)


def path_clearance(scene: Scene, paths: np.ndarray) -> np.ndarray:
    """Exact clearance (min distance to any obstacle) of polylines (..., K+1, 2) → (...)."""
    paths = np.asarray(paths, dtype=np.float64)
    if paths.shape[-2] < 2:
        return point_distance(scene, paths[..., 0, :])
    return segment_distance(scene, paths[..., :-1, :], paths[..., 1:, :]).min(axis=-1)


def path_collides(scene: Scene, paths: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Polylines (..., K+1, 2) come within ``margin`` of an obstacle (touching counts) → bool (...)."""
    paths = np.asarray(paths, dtype=np.float64)
    if paths.shape[-2] < 2:
        return point_distance(scene, paths[..., 0, :]) <= margin
    return segments_within(scene, paths[..., :-1, :], paths[..., 1:, :], margin).any(axis=-1)


def dense_points(path: np.ndarray, step: float) -> np.ndarray:
    """Points along a polyline (K+1, 2) no further than ``step`` apart, vertices included."""
    path = np.asarray(path, dtype=np.float64)
    pts = [path[:1]]
    for p, q in zip(path[:-1], path[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(q - p) / step)))
        t = np.arange(1, k + 1)[:, None] / k
        pts.append(p + t * (q - p))
    return np.concatenate(pts)


def dense_path_collides(scene: Scene, path: np.ndarray, step: float = 1e-3) -> bool:
    """Sampled cross-check of ``path_collides``: some sample within the obstacles."""
    return bool(inside(scene, dense_points(path, step)).any())
