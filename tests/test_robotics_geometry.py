"""Planar scenes, exact collision geometry and rasterization against closed forms.

Tolerances: float64 geometry; closed-form distances agree to 1e-12; a sampled minimum over
N points of a segment of length ℓ may exceed the exact one by at most ℓ/(2(N − 1)).
"""

import math

import numpy as np
import pytest

from robotics.planar2d.collision import (dense_path_collides, inside, path_clearance, path_collides, point_distance,
                                points_in_polygon, segment_distance, segments_within)
from robotics.planar2d.raster import density_grid, node_coordinates
from robotics.planar2d.scene import Circle, Corridor, LShape, Polygon, Rectangle, Scene, Triangle, t1

ATOL = 1e-12


def rect_distance(p, lo, hi):
    """Closed form: distance from points to an axis-aligned box."""
    d = np.maximum(np.maximum(np.asarray(lo) - p, 0.0), p - np.asarray(hi))
    return np.linalg.norm(d, axis=-1)


def rotate(p, ang_deg, about):
    a = math.radians(ang_deg)
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return (np.asarray(p) - about) @ R.T + about


def test_point_distance_circle_and_rectangles_closed_form():
    rng = np.random.default_rng(0)
    p = rng.uniform(-1.5, 1.5, (2000, 2))
    c = Scene((Circle((0.2, -0.1), 0.4),))
    np.testing.assert_allclose(point_distance(c, p), np.maximum(np.linalg.norm(p - [0.2, -0.1], axis=1) - 0.4, 0),
                               atol=ATOL)
    lo, hi = (-0.5, -0.2), (0.3, 0.6)
    r = Scene((Rectangle(lo, hi),))
    np.testing.assert_allclose(point_distance(r, p), rect_distance(p, lo, hi), atol=ATOL)
    # rotated rectangle: rotate the points back into the rectangle's frame
    centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2])
    rr = Scene((Rectangle(lo, hi, 33.0),))
    np.testing.assert_allclose(point_distance(rr, p), rect_distance(rotate(p, -33.0, centre), lo, hi), atol=1e-12)


def test_lshape_and_corridor_are_unions_of_rectangles():
    rng = np.random.default_rng(1)
    p = rng.uniform(-1.5, 1.5, (3000, 2))
    L = LShape((-0.2, -0.3), (0.9, 0.7), 0.2)  # axis-aligned: arms [−.2,.7]×[−.3,−.1] and [−.2,0]×[−.3,.4]
    want = np.minimum(rect_distance(p, (-0.2, -0.3), (0.7, -0.1)), rect_distance(p, (-0.2, -0.3), (0.0, 0.4)))
    np.testing.assert_allclose(point_distance(Scene((L,)), p), want, atol=ATOL)
    assert L.area() == pytest.approx(0.9 * 0.2 + 0.7 * 0.2 - 0.2 * 0.2, abs=1e-12)
    C = Corridor((0.1, 0.2), 1.2, 0.3, 0.1)  # walls [−.5,.7]×[.35,.45] and [−.5,.7]×[−.05,.05]
    want = np.minimum(rect_distance(p, (-0.5, 0.35), (0.7, 0.45)), rect_distance(p, (-0.5, -0.05), (0.7, 0.05)))
    np.testing.assert_allclose(point_distance(Scene((C,)), p), want, atol=ATOL)
    assert C.area() == pytest.approx(2 * 1.2 * 0.1, abs=1e-12)
    assert not inside(Scene((C,)), np.array([0.1, 0.2]))  # the passage is free


def test_point_in_polygon_concave_and_triangle_barycentric():
    V = np.array([[0, 0], [2, 0], [2, 2], [1, 0.5], [0, 2]], dtype=float)  # concave "M"
    assert points_in_polygon(np.array([[0.5, 0.5], [1.5, 0.5]]), V).all()
    assert not points_in_polygon(np.array([[1.0, 1.5], [3.0, 1.0], [-0.1, 0.1]]), V).any()
    rng = np.random.default_rng(2)
    T = np.array([[-0.4, -0.3], [0.8, 0.1], [0.0, 0.9]])
    p = rng.uniform(-1, 1, (4000, 2))
    M = np.column_stack([T[1] - T[0], T[2] - T[0]])
    lam = np.linalg.solve(M, (p - T[0]).T).T
    bary_inside = (lam >= 0).all(1) & (lam.sum(1) <= 1)
    got = inside(Scene((Triangle(tuple(map(tuple, T))),)), p)
    assert np.array_equal(got, bary_inside)


def test_segment_distance_exact_against_dense_sampling():
    """d_exact ≤ min over samples ≤ d_exact + ℓ/(2(N−1)) for every obstacle type."""
    rng = np.random.default_rng(3)
    scenes = [Scene((Circle((0.1, 0.0), 0.35),)), Scene((Rectangle((-0.3, -0.2), (0.4, 0.3), 20.0),)),
              Scene((LShape((-0.5, -0.4), (0.9, 0.8), 0.2, 15.0),)), Scene((Corridor((0, 0), 1.0, 0.3, 0.12, 70.0),)),
              Scene((Polygon(((-0.6, -0.5), (0.7, -0.4), (0.1, 0.0), (0.6, 0.6), (-0.5, 0.5))),))]
    N = 2001
    t = np.linspace(0, 1, N)[:, None, None]
    for sc in scenes:
        a = rng.uniform(-1.5, 1.5, (300, 2))
        b = rng.uniform(-1.5, 1.5, (300, 2))
        exact = segment_distance(sc, a, b)
        samples = a[None] + t * (b - a)[None]
        sampled = point_distance(sc, samples).min(axis=0)
        ell = np.linalg.norm(b - a, axis=1)
        assert np.all(exact <= sampled + ATOL)
        assert np.all(sampled <= exact + ell / (2 * (N - 1)) + ATOL)
        assert np.array_equal(segments_within(sc, a, b, 0.05), exact <= 0.05)  # prefiltered = exact


def test_segments_meet_touching_cases_and_broadcasting():
    """Closed segments meet where they cross, where an endpoint lies on the other (collinear
    touching, examined only where the orientation is exactly 0) and not where collinear ones are
    apart; a broadcast call equals the call on the materialised arrays."""
    from robotics.planar2d.collision import segments_meet

    P = lambda *xy: np.array(xy, dtype=float)
    a, b = P([0, 0], [0, 0], [0, 0], [0, 0], [0, 0]), P([1, 0], [1, 0], [1, 0], [1, 1], [1, 0])
    c, d = P([0.5, -1], [1, 0], [2, 0], [1, 0], [0.5, 0]), P([0.5, 1], [2, 1], [3, 0], [2, 0], [0.7, 0])
    assert segments_meet(a, b, c, d).tolist() == [True, True, False, False, True]
    rng = np.random.default_rng(4)
    g = lambda *s: rng.integers(-2, 3, s + (2,)).astype(float) / 2  # on a grid: many exact zeros
    a, b, c, d = g(7, 1, 1), g(7, 1, 1), g(1, 5, 1), g(1, 1, 4)  # o1 = o(a, b, c) lacks d's axis
    full = [np.broadcast_to(v, (7, 5, 4, 2)) for v in (a, b, c, d)]
    got = segments_meet(a, b, c, d)
    assert got.shape == (7, 5, 4) and 0 < got.sum() < got.size
    assert np.array_equal(got, segments_meet(*full))


def test_path_collision_thin_wall_between_samples_and_dense_check():
    wall = Scene((Rectangle((-0.01, -1.0), (0.01, 1.0)),))
    path = np.array([[-0.5, 0.0], [0.5, 0.0]])  # no vertex anywhere near the wall
    assert path_collides(wall, path)
    assert dense_path_collides(wall, path, step=1e-3)
    assert not dense_path_collides(wall, path, step=0.4)  # a coarse sampling misses what the exact check sees
    around = np.array([[-0.5, 0.0], [-0.5, 1.2], [0.5, 1.2], [0.5, 0.0]])
    assert not path_collides(wall, around)
    assert path_clearance(wall, around) == pytest.approx(0.2, abs=1e-12)
    assert path_collides(wall, around, margin=0.2)  # touching the margin counts
    # batch form (P, K+1, 2)
    four = np.array([[-0.5, 0.0], [-0.2, 0.0], [0.2, 0.0], [0.5, 0.0]])
    assert path_collides(wall, np.stack([four, around, around[[0, 1, 1, 3]]])).tolist() == [True, False, True]


def test_t1_and_scene_helpers():
    s = t1()
    assert [ob.radius for ob in s.obstacles] == [0.3, 0.3]
    assert inside(s, np.array([[0.0, 0.0], [0.6, 0.6], [0.6, 0.31]])).tolist() == [True, True, True]
    assert not inside(s, np.array([1.0, -1.0]))


# --- rasterization ----------------------------------------------------------------------

def test_raster_nodes_and_cell_aligned_rectangle_exact():
    n = 64
    x = node_coordinates(n)
    h = 3.0 / 63
    assert x[0] == -1.5 and x[-1] == 1.5 and np.allclose(np.diff(x), h, atol=1e-15)
    # a rectangle whose sides lie on cell boundaries x_i ± h/2 (offset inward by 1e-9 so that
    # no sub-sample centre is ambiguous): covered cells are exactly 1, all others exactly 0
    i0, i1, j0, j1 = 20, 29, 33, 40
    lo = (x[i0] - h / 2 + 1e-9, x[j0] - h / 2 + 1e-9)
    hi = (x[i1] + h / 2 - 1e-9, x[j1] + h / 2 - 1e-9)
    rho = density_grid(Scene((Rectangle(lo, hi),)), n, supersample=4)
    want = np.zeros((n, n))
    want[i0:i1 + 1, j0:j1 + 1] = 1.0
    np.testing.assert_array_equal(rho, want)


def test_raster_circle_area_and_interior_exterior():
    n, s = 64, 8
    h = 3.0 / 63
    c, r = np.array([0.23, -0.41]), 0.5
    rho = density_grid(Scene((Circle(tuple(c), r),)), n, supersample=s)
    x = node_coordinates(n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    dist = np.hypot(X - c[0], Y - c[1])
    half_diag = h / math.sqrt(2)
    assert np.all(rho[dist < r - half_diag] == 1.0)  # the whole cell is inside
    assert np.all(rho[dist > r + half_diag] == 0.0)  # the whole cell is outside
    # covered area → π r²: the s×s midpoint count errs by at most the sub-cells the
    # boundary crosses, ≤ (4·perimeter/δ + 4) of area δ² each, δ = h/s
    delta = h / s
    bound = (4 * 2 * math.pi * r / delta + 4) * delta**2
    assert abs(rho.sum() * h * h - math.pi * r * r) <= bound
    # and finer sub-sampling gets closer (the estimate converges)
    fine = density_grid(Scene((Circle(tuple(c), r),)), n, supersample=32)
    assert abs(fine.sum() * h * h - math.pi * r * r) < abs(rho.sum() * h * h - math.pi * r * r) + 1e-4


def test_raster_union_not_double_counted():
    a = Scene((Circle((0.0, 0.0), 0.4), Circle((0.0, 0.0), 0.4)))
    b = Scene((Circle((0.0, 0.0), 0.4),))
    np.testing.assert_array_equal(density_grid(a), density_grid(b))
    assert density_grid(a).max() == 1.0
