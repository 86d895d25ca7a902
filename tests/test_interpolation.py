"""multilinear_interpolate (bi-, tri-, quadrilinear) against scipy's RegularGridInterpolator.

The interpolant of fmap: (C, N_0, …, N_{d−1}) on the box [lo, hi]^d is checked for
  * values at random points, at grid nodes (cell boundaries), on the faces and corners of the
    box, and outside it (clamped to the box);
  * the gradient w.r.t. the points, against the analytic per-cell gradient
        ∂f/∂x_a = (f(x with x_a → upper node of its cell) − f(x with x_a → lower node))·(N_a − 1)/(hi − lo)
    (exact for a function that is linear in each coordinate on the cell), evaluated by scipy,
    and against central finite differences inside cells;
  * the gradient w.r.t. the feature map: the interpolant is linear in fmap, so its Jacobian
    column for node j is scipy's interpolant of the one-hot grid e_j.
Reference arithmetic is float64; float64 tolerance 1e-12, float32 tolerance 2e-6 (relative to
the feature scale 1).
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
from scipy.interpolate import RegularGridInterpolator

from lorentz.field.encoders import multilinear_interpolate

torch.set_num_threads(1)

TOL64 = 1e-12
TOL32 = 2e-6

SHAPES = {2: (5, 7), 3: (4, 6, 5), 4: (4, 5, 3, 6)}
BOXES = [(-1.0, 1.0), (0.0, 2.5)]


def axes_of(shape, lo, hi):
    return [np.linspace(lo, hi, n) for n in shape]


def scipy_interp(fmap: torch.Tensor, x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """(P, C) by RegularGridInterpolator (linear) at x clipped to the box."""
    vals = np.moveaxis(fmap.detach().double().numpy(), 0, -1)  # (N_0, …, C)
    rgi = RegularGridInterpolator(axes_of(fmap.shape[1:], lo, hi), vals, method="linear")
    return rgi(np.clip(x, lo, hi))


def random_fmap(shape, C, seed, dtype=torch.float64) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.randn(C, *shape, generator=g, dtype=torch.float64).to(dtype)


def special_points(shape, lo, hi, seed) -> np.ndarray:
    """Nodes (cell boundaries), box corners, points on faces and outside the box."""
    rng = np.random.default_rng(seed)
    d = len(shape)
    ax = axes_of(shape, lo, hi)
    nodes = np.stack([rng.choice(a, 40) for a in ax], -1)  # every coordinate a node
    corners = np.array([[lo if (c >> a) & 1 == 0 else hi for a in range(d)] for c in range(2**d)])
    faces = rng.uniform(lo, hi, (40, d))
    faces[np.arange(40), rng.integers(0, d, 40)] = rng.choice([lo, hi], 40)
    mixed = rng.uniform(lo, hi, (40, d))  # some coordinates on nodes, the rest inside cells
    pick = rng.random((40, d)) < 0.5
    mixed[pick] = np.stack([rng.choice(a, 40) for a in ax], -1)[pick]
    span = hi - lo
    outside = rng.uniform(lo - 0.5 * span, hi + 0.5 * span, (40, d))
    return np.concatenate([nodes, corners, faces, mixed, outside])


@pytest.mark.parametrize("d", [2, 3, 4])
@pytest.mark.parametrize("box", BOXES)
def test_values_match_scipy_float64(d, box):
    lo, hi = box
    shape = SHAPES[d]
    fmap = random_fmap(shape, 3, seed=d)
    rng = np.random.default_rng(10 + d)
    x = np.concatenate([rng.uniform(lo, hi, (500, d)), special_points(shape, lo, hi, d)])
    ours = multilinear_interpolate(fmap, torch.from_numpy(x), lo, hi).numpy()
    np.testing.assert_allclose(ours, scipy_interp(fmap, x, lo, hi), rtol=0, atol=TOL64)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_values_match_scipy_float32(d):
    shape = SHAPES[d]
    fmap = random_fmap(shape, 4, seed=20 + d, dtype=torch.float32)
    rng = np.random.default_rng(30 + d)
    x = np.concatenate([rng.uniform(-1, 1, (500, d)), special_points(shape, -1.0, 1.0, d)])
    ours = multilinear_interpolate(fmap, torch.from_numpy(x).float(), -1.0, 1.0)
    assert ours.dtype == torch.float32
    np.testing.assert_allclose(ours.double().numpy(), scipy_interp(fmap, x.astype(np.float32).astype(np.float64), -1, 1),
                               rtol=0, atol=TOL32)


def test_nodes_reproduce_the_grid_exactly():
    """At a node the interpolant is the node's value (all weights 0 or 1)."""
    shape = SHAPES[4]
    fmap = random_fmap(shape, 2, seed=5)
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), -1).reshape(-1, 4)
    x = -1.0 + 2.0 * idx / (np.array(shape) - 1)
    ours = multilinear_interpolate(fmap, torch.from_numpy(x), -1.0, 1.0)
    expect = fmap.reshape(2, -1).T
    torch.testing.assert_close(ours, expect, rtol=0, atol=TOL64)


def test_batch_shape_and_errors():
    fmap = random_fmap(SHAPES[3], 5, seed=1)
    x = torch.zeros(2, 3, 7, 3, dtype=torch.float64)
    assert multilinear_interpolate(fmap, x, -1, 1).shape == (2, 3, 7, 5)
    with pytest.raises(ValueError, match="coordinates"):
        multilinear_interpolate(fmap, torch.zeros(4, 2, dtype=torch.float64), -1, 1)


def cell_gradient(fmap, x: np.ndarray, lo, hi, weights: np.ndarray) -> np.ndarray:
    """Analytic ∂/∂x of Σ_c w_c f_c(x) for x strictly inside the box: (P, d).

    The cell of coordinate a is [node i, node i+1] with i = min(floor(u_a), N_a − 2) — at a
    node the cell on the upper side (the right derivative), at the top face the last cell."""
    shape = np.array(fmap.shape[1:])
    h = (hi - lo) / (shape - 1)
    u = ((x - lo) / (hi - lo)) * (shape - 1)  # the cell index as the implementation rounds it
    i0 = np.minimum(np.floor(u), shape - 2)
    grads = []
    for a in range(x.shape[1]):
        up, down = x.copy(), x.copy()
        up[:, a] = lo + (i0[:, a] + 1) * h[a]
        down[:, a] = lo + i0[:, a] * h[a]
        grads.append(((scipy_interp(fmap, up, lo, hi) - scipy_interp(fmap, down, lo, hi)) @ weights) / h[a])
    return np.stack(grads, -1)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_point_gradient_matches_analytic_cell_gradient(d):
    lo, hi = -1.0, 1.0
    shape = SHAPES[d]
    fmap = random_fmap(shape, 3, seed=40 + d)
    w = np.array([0.7, -1.3, 0.4])
    rng = np.random.default_rng(50 + d)
    inside = rng.uniform(lo, hi, (300, d))
    sp = special_points(shape, lo, hi, 60 + d)
    sp = sp[np.all((sp >= lo) & (sp <= hi), axis=1)]  # nodes, faces, corners (box included)
    x = np.concatenate([inside, sp])
    xt = torch.from_numpy(x).requires_grad_(True)
    (multilinear_interpolate(fmap, xt, lo, hi) @ torch.from_numpy(w)).sum().backward()
    np.testing.assert_allclose(xt.grad.numpy(), cell_gradient(fmap, x, lo, hi, w), rtol=0, atol=1e-10)


@pytest.mark.parametrize("d", [2, 4])
def test_point_gradient_matches_finite_differences_inside_cells(d):
    lo, hi = -1.0, 1.0
    shape = SHAPES[d]
    fmap = random_fmap(shape, 2, seed=70 + d)
    rng = np.random.default_rng(80 + d)
    x = rng.uniform(lo, hi, (200, d))
    h = (hi - lo) / (np.array(shape) - 1)
    frac = ((x - lo) / h) % 1.0
    x = x[np.all((frac > 1e-3) & (frac < 1 - 1e-3), axis=1)]  # keep off cell boundaries
    xt = torch.from_numpy(x).requires_grad_(True)
    multilinear_interpolate(fmap, xt, lo, hi).sum().backward()
    eps = 1e-6
    fd = np.stack([(scipy_interp(fmap, x + eps * np.eye(d)[a], lo, hi).sum(-1)
                    - scipy_interp(fmap, x - eps * np.eye(d)[a], lo, hi).sum(-1)) / (2 * eps) for a in range(d)], -1)
    np.testing.assert_allclose(xt.grad.numpy(), fd, rtol=0, atol=1e-7)


def test_point_gradient_is_zero_outside_the_box_and_one_sided_on_its_faces():
    """Clamped coordinates do not move the value; on the faces lo and hi the derivative is the
    one of the boundary cell, in full (no tie splitting at the clamp)."""
    fmap = random_fmap((6,), 1, seed=3)
    x = torch.tensor([[-1.4], [-1.0], [1.0], [1.7]], dtype=torch.float64, requires_grad=True)
    multilinear_interpolate(fmap, x, -1.0, 1.0).sum().backward()
    f = fmap[0]
    slope = (f[1:] - f[:-1]) / (2.0 / 5)
    torch.testing.assert_close(x.grad[:, 0], torch.stack([torch.zeros(()), slope[0], slope[-1], torch.zeros(())]),
                               rtol=0, atol=TOL64)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_feature_map_gradient_is_scipy_interpolant_of_one_hot_grids(d):
    lo, hi = -1.0, 1.0
    shape = (3, 4, 3, 3)[:d] if d == 4 else SHAPES[d]
    C = 2
    fmap = random_fmap(shape, C, seed=90 + d).requires_grad_(True)
    rng = np.random.default_rng(100 + d)
    x = np.concatenate([rng.uniform(lo, hi, (60, d)), special_points(shape, lo, hi, 110 + d)[:80]])
    cot = torch.from_numpy(rng.standard_normal((len(x), C)))
    (multilinear_interpolate(fmap, torch.from_numpy(x), lo, hi) * cot).sum().backward()
    nodes = int(np.prod(shape))
    W = np.empty((len(x), nodes))  # W[p, j] = interpolation weight of node j at x_p
    for j in range(nodes):
        onehot = torch.zeros(1, nodes, dtype=torch.float64)
        onehot[0, j] = 1.0
        W[:, j] = scipy_interp(onehot.reshape(1, *shape), x, lo, hi)[:, 0]
    expect = (cot.numpy().T @ W).reshape(C, *shape)
    np.testing.assert_allclose(fmap.grad.numpy(), expect, rtol=0, atol=TOL64)


def test_gradcheck_quadrilinear():
    """torch.autograd.gradcheck in both arguments at points off cell boundaries."""
    fmap = random_fmap((3, 4, 3, 4), 2, seed=7).requires_grad_(True)
    g = torch.Generator().manual_seed(8)
    x = (torch.rand(6, 4, generator=g, dtype=torch.float64) * 1.8 - 0.9).requires_grad_(True)
    assert torch.autograd.gradcheck(lambda f, p: multilinear_interpolate(f, p, -1.0, 1.0), (fmap, x))


@pytest.mark.parametrize("path", ["csr", "compiled"])
@pytest.mark.parametrize("d", [2, 3, 4, 6])
def test_sparse_product_and_corner_gathers_agree(d, path, monkeypatch):
    """Two implementations: points without gradient go through one CSR product W @ F (``COMPILED`` off) or
    the compiled loops (training's path, ``lorentz.field.compiled_interpolation``), points with one through the
    2^d corner gathers; the same values and the same feature-map gradient, to float64 rounding, inside, on
    nodes and faces, and outside the box (clamped)."""
    import lorentz.field.compiled_interpolation as ci
    import lorentz.field.encoders as enc

    monkeypatch.setattr(enc, "COMPILED", path == "compiled")
    calls = []
    real = ci.CompiledInterpolation.apply
    monkeypatch.setattr(ci.CompiledInterpolation, "apply", lambda *a: calls.append(1) or real(*a))
    shape = {2: (5, 7), 3: (4, 5, 3), 4: (3, 4, 3, 4), 6: (3, 2, 3, 2, 3, 2)}[d]
    rng = np.random.default_rng(200 + d)
    x = np.concatenate([rng.uniform(-1.3, 1.3, (300, d)), special_points(shape, -1.0, 1.0, 210 + d)[:100]])
    cot = torch.from_numpy(rng.standard_normal((len(x), 3)))
    grads, values = [], []
    for with_grad in (False, True):
        fmap = random_fmap(shape, 3, seed=220 + d).requires_grad_(True)
        xt = torch.from_numpy(x).requires_grad_(with_grad)
        v = multilinear_interpolate(fmap, xt, -1.0, 1.0)
        (v * cot).sum().backward()
        values.append(v.detach())
        grads.append(fmap.grad)
    torch.testing.assert_close(values[0], values[1], rtol=0, atol=TOL64)
    torch.testing.assert_close(grads[0], grads[1], rtol=0, atol=TOL64)
    assert len(calls) == (1 if path == "compiled" else 0)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_the_compiled_loops_agree_with_the_gathers_in_float32(d, monkeypatch):
    """Training's float32 maps: the compiled loops' values and feature-map gradient against the gathers' to
    float32 rounding (TOL32 relative to the feature scale; the loops form u in float64)."""
    import lorentz.field.encoders as enc

    shape = SHAPES[d]
    rng = np.random.default_rng(260 + d)
    x = torch.from_numpy(np.concatenate([rng.uniform(-1.3, 1.3, (300, d)),
                                         special_points(shape, -1.0, 1.0, 270 + d)[:100]])).float()
    cot = torch.from_numpy(rng.standard_normal((len(x), 3))).float()
    out = {}
    for compiled in (True, False):
        monkeypatch.setattr(enc, "COMPILED", compiled)
        monkeypatch.setattr(enc, "SPARSE_PRODUCT", False)
        monkeypatch.setattr(enc, "GRID_SAMPLE", False)
        fmap = random_fmap(shape, 3, seed=280 + d, dtype=torch.float32).requires_grad_(True)
        v = multilinear_interpolate(fmap, x, -1.0, 1.0)
        (v * cot).sum().backward()
        out[compiled] = (v.detach(), fmap.grad)
    for a, b in zip(out[True], out[False]):
        torch.testing.assert_close(a, b, rtol=0, atol=TOL32 * max(1.0, float(b.abs().max())))


def test_a_dispatch_mode_without_sparse_support_falls_back_to_the_gathers(monkeypatch):
    """Under FlopCounterMode (a TorchDispatchMode, which cannot take CSR tensors and does not see the compiled
    loops) the interpolation takes the corner gathers and gives the same values as outside it."""
    from torch.utils.flop_counter import FlopCounterMode

    fmap = random_fmap(SHAPES[3], 3, seed=9)
    x = torch.from_numpy(np.random.default_rng(9).uniform(-1, 1, (50, 3)))
    plain = multilinear_interpolate(fmap, x, -1.0, 1.0)
    with FlopCounterMode(display=False):
        counted = multilinear_interpolate(fmap, x, -1.0, 1.0)
    torch.testing.assert_close(counted, plain, rtol=0, atol=TOL64)
    # training's call (a gradient to the map): under the mode the gathers, which it counts, not the compiled loops
    import lorentz.field.compiled_interpolation as ci

    calls = []
    real = ci.CompiledInterpolation.apply
    monkeypatch.setattr(ci.CompiledInterpolation, "apply", lambda *a: calls.append(1) or real(*a))
    fmap.requires_grad_(True)
    plain = multilinear_interpolate(fmap, x, -1.0, 1.0)
    assert calls == [1]
    with FlopCounterMode(display=False):
        counted = multilinear_interpolate(fmap, x, -1.0, 1.0)
    assert calls == [1]
    torch.testing.assert_close(counted, plain, rtol=0, atol=TOL64)


@pytest.mark.parametrize("d", [2, 3])
def test_grid_sample_agrees_with_the_corner_gathers(d, monkeypatch):
    """A third implementation, torch's grid_sample (the 2D training path; 3D where no gradient reaches
    the feature map): the same values and feature-map gradient as the gathers, to float64 rounding,
    inside, on nodes and faces, and outside the box (clamped); a point without gradient takes it unless the
    feature map needs a gradient (training takes the compiled loops there, or with them off the CSR product in 3D)."""
    import lorentz.field.encoders as enc

    shape = {2: (5, 7), 3: (4, 5, 3)}[d]
    rng = np.random.default_rng(300 + d)
    x = torch.from_numpy(np.concatenate([rng.uniform(-1.3, 1.3, (300, d)),
                                         special_points(shape, -1.0, 1.0, 310 + d)[:100]]))
    cot = torch.from_numpy(rng.standard_normal((len(x), 3)))
    out = {}
    for path in ("grid_sample", "gathers"):
        fmap = random_fmap(shape, 3, seed=320 + d).requires_grad_(True)
        v = enc._grid_sample(fmap, x, -1.0, 1.0) if path == "grid_sample" else \
            multilinear_interpolate(fmap, x.clone().requires_grad_(True), -1.0, 1.0)
        (v * cot).sum().backward()
        out[path] = (v.detach(), fmap.grad)
    for a, b in zip(out["grid_sample"], out["gathers"]):
        torch.testing.assert_close(a, b, rtol=0, atol=TOL64)
    calls = []
    real = enc._grid_sample
    monkeypatch.setattr(enc, "_grid_sample", lambda *a: calls.append(1) or real(*a))
    multilinear_interpolate(random_fmap(shape, 3, seed=1), x, -1.0, 1.0)
    assert calls == [1]
    multilinear_interpolate(random_fmap(shape, 3, seed=1).requires_grad_(True), x, -1.0, 1.0)
    assert calls == [1]  # the compiled loops
    monkeypatch.setattr(enc, "COMPILED", False)
    multilinear_interpolate(random_fmap(shape, 3, seed=1).requires_grad_(True), x, -1.0, 1.0)
    assert calls == ([1, 1] if d == 2 else [1])
    with torch.no_grad():
        multilinear_interpolate(random_fmap(shape, 3, seed=1).requires_grad_(True), x, -1.0, 1.0)
    assert calls == ([1, 1, 1] if d == 2 else [1, 1])


@pytest.mark.parametrize("d", [2, 3])
def test_points_with_a_gradient_take_grid_sample_off_the_faces(d, monkeypatch):
    """Refinement's ∂G/∂x: a batch of points that need a gradient, none on a face of the box, takes
    grid_sample, with the gathers' values and point gradients to float64 rounding (inside, on
    interior nodes, outside the box); a batch with a point on a face takes the gathers, whose
    gradient there is the boundary cell's, in full (grid_sample's border clamp would stop it)."""
    import lorentz.field.encoders as enc

    shape = {2: (5, 7), 3: (4, 5, 3)}[d]
    fmap = random_fmap(shape, 3, seed=330 + d)
    rng = np.random.default_rng(340 + d)
    sp = special_points(shape, -1.0, 1.0, 350 + d)
    off_faces = sp[~np.any(np.isin(sp, (-1.0, 1.0)), axis=1)]
    x = np.concatenate([rng.uniform(-1.3, 1.3, (200, d)), off_faces])
    cot = torch.from_numpy(rng.standard_normal((len(x), 3)))
    calls = []
    real = enc._grid_sample
    monkeypatch.setattr(enc, "_grid_sample", lambda *a: calls.append(1) or real(*a))
    out = {}
    for path in ("grid_sample", "gathers"):
        monkeypatch.setattr(enc, "GRID_SAMPLE", path == "grid_sample")
        xt = torch.from_numpy(x).requires_grad_(True)
        v = multilinear_interpolate(fmap, xt, -1.0, 1.0)
        (v * cot).sum().backward()
        out[path] = (v.detach(), xt.grad)
    assert calls == [1]
    for a, b in zip(out["grid_sample"], out["gathers"]):
        torch.testing.assert_close(a, b, rtol=0, atol=1e-12)
    monkeypatch.setattr(enc, "GRID_SAMPLE", True)
    face = np.concatenate([x, [[1.0] + [0.1] * (d - 1)]])
    multilinear_interpolate(fmap, torch.from_numpy(face).requires_grad_(True), -1.0, 1.0)
    assert calls == [1]  # the gathers
