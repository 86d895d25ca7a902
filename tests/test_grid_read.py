"""Multilinear reads of a node grid with their point gradient (lorentz.field.grid_read).

Facts checked: the read and its gradient equal torch's grid_sample (d = 2, 3, border padding,
align_corners) and the engine's multilinear_interpolate (d = 1 … 4), float64 to 1e-12; an affine
function of the point is read exactly, with its constant gradient; points outside the box read the
faces with no gradient along the clamped axes; gradcheck; bad shapes are refused.
"""

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from lorentz.field.encoders import multilinear_interpolate
from lorentz.field.grid_read import Grids, grid_read, read_grids, successor_rows

torch.set_num_threads(1)


def _case(shape, channels=4, count=300, seed=0, margin=0.0):
    g = torch.Generator().manual_seed(seed)
    d = len(shape)
    values = torch.rand(channels, *shape, dtype=torch.float64, generator=g)
    lo = torch.linspace(-1.0, 0.5, d, dtype=torch.float64)
    hi = lo + torch.linspace(1.5, 2.5, d, dtype=torch.float64)
    x = lo - margin + (hi - lo + 2 * margin) * torch.rand(count, d, dtype=torch.float64, generator=g)
    return values, lo, hi, x


@pytest.mark.parametrize("shape", [(5, 7), (4, 6, 5)], ids=["2d", "3d"])
def test_the_read_and_its_gradient_are_grid_samples(shape):
    values, lo, hi, x = _case(shape, margin=0.2)  # a fifth of the points outside: the faces
    d = len(shape)
    x.requires_grad_(True)
    mine = grid_read(values.reshape(values.shape[0], -1), x, lo, hi, shape).T
    grid = (2 * (x - lo) / (hi - lo) - 1).flip(-1)  # grid_sample's coordinates: last axis first, in [−1, 1]
    ref = F.grid_sample(values.unsqueeze(0), grid.reshape(1, -1, *([1] * (d - 1)), d), mode="bilinear",
                        padding_mode="border", align_corners=True).reshape(values.shape[0], -1)
    torch.testing.assert_close(mine, ref, rtol=0, atol=1e-12)
    w = torch.rand_like(ref)
    (g_mine,) = torch.autograd.grad((mine * w).sum(), x)
    (g_ref,) = torch.autograd.grad((ref * w).sum(), x)
    torch.testing.assert_close(g_mine, g_ref, rtol=0, atol=1e-11)


@pytest.mark.parametrize("shape", [(6,), (4, 5), (3, 4, 5), (3, 3, 4, 3)], ids=["1d", "2d", "3d", "4d"])
def test_the_read_is_multilinear_interpolation(shape):
    values, lo, hi, x = _case(shape, channels=3)
    mine = grid_read(values.reshape(3, -1), x, lo, hi, shape)
    u = (x - lo) / (hi - lo)  # the unit box
    torch.testing.assert_close(mine, multilinear_interpolate(values, u, 0.0, 1.0), rtol=0, atol=1e-12)


def test_an_affine_function_is_read_exactly_with_its_gradient_and_the_faces_outside():
    shape = (4, 5, 3)
    lo, hi = torch.tensor([-1.0, 0.0, 2.0], dtype=torch.float64), torch.tensor([1.0, 2.0, 3.0], dtype=torch.float64)
    axes = [torch.linspace(float(a), float(b), n, dtype=torch.float64) for a, b, n in zip(lo, hi, shape)]
    nodes = torch.stack(torch.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    A = torch.tensor([[0.5, -2.0, 3.0], [1.0, 0.0, -1.5]], dtype=torch.float64)
    values = (nodes @ A.T + torch.tensor([0.3, -0.7], dtype=torch.float64)).T.contiguous()  # (2, ΠN)
    x = (lo + (hi - lo) * torch.rand(200, 3, dtype=torch.float64, generator=torch.Generator().manual_seed(1)))
    x.requires_grad_(True)
    v = grid_read(values, x, lo, hi, shape)
    torch.testing.assert_close(v, x.detach() @ A.T + torch.tensor([0.3, -0.7], dtype=torch.float64),
                               rtol=0, atol=1e-12)
    for c in range(2):
        (g,) = torch.autograd.grad(v[:, c].sum(), x, retain_graph=True)
        torch.testing.assert_close(g, A[c].expand_as(g), rtol=0, atol=1e-12)
    # outside on axis 0 only: the face's value, no gradient along axis 0, the others' kept
    out = torch.tensor([[1.7, 1.0, 2.5], [-3.0, 0.5, 2.2]], dtype=torch.float64, requires_grad=True)
    face = out.detach().clone()
    face[:, 0] = face[:, 0].clamp(-1.0, 1.0)
    v = grid_read(values, out, lo, hi, shape)
    torch.testing.assert_close(v, face @ A.T + torch.tensor([0.3, -0.7], dtype=torch.float64), rtol=0, atol=1e-12)
    (g,) = torch.autograd.grad(v[:, 0].sum(), out)
    torch.testing.assert_close(g, torch.tensor([[0.0, -2.0, 3.0]] * 2, dtype=torch.float64), rtol=0, atol=1e-12)


def test_gradcheck_and_float32_values():
    values, lo, hi, x = _case((4, 4, 5), channels=2, count=6, seed=3)
    x.requires_grad_(True)
    flat = values.reshape(2, -1)
    assert torch.autograd.gradcheck(lambda p: grid_read(flat, p, lo, hi, (4, 4, 5)), (x,), eps=1e-6, atol=1e-7)
    v32 = grid_read(flat.float(), x, lo, hi, (4, 4, 5))
    assert v32.dtype == torch.float32
    torch.testing.assert_close(v32.double(), grid_read(flat, x, lo, hi, (4, 4, 5)), rtol=0, atol=1e-6)


def test_grids_side_by_side_read_as_each_alone():
    """read_grids over two grids in one buffer, each point in the grid it is given, equals each grid's own
    read, values and gradients (float64, 0: the same arithmetic)."""
    a, lo_a, hi_a, x = _case((4, 6, 5), channels=3, count=80, seed=4, margin=0.1)
    b, lo_b, hi_b, _ = _case((7, 3, 4), channels=3, count=1, seed=5)
    grids = Grids.of([(lo_a, hi_a, (4, 6, 5)), (lo_b, hi_b, (7, 3, 4))])
    rows_ab = torch.cat([successor_rows(a.reshape(3, -1)), successor_rows(b.reshape(3, -1))])
    which = torch.arange(80) % 2
    v, dv = read_grids(rows_ab, x, grids, which, gradient=True)
    for k, (vals, lo, hi, shape) in enumerate(((a, lo_a, hi_a, (4, 6, 5)), (b, lo_b, hi_b, (7, 3, 4)))):
        rows = which == k
        alone, dalone = read_grids(successor_rows(vals.reshape(3, -1)), x[rows], Grids.of([(lo, hi, shape)]), None,
                                   gradient=True)
        torch.testing.assert_close(v[rows], alone, rtol=0, atol=0)
        torch.testing.assert_close(dv[rows], dalone, rtol=0, atol=0)


def test_successor_rows_hold_each_node_and_the_next():
    values = torch.arange(12.0).reshape(2, 6)  # 2 channels, 6 nodes
    rows = successor_rows(values)
    assert rows.shape == (6, 4)
    torch.testing.assert_close(rows[2], torch.tensor([2.0, 8.0, 3.0, 9.0]), rtol=0, atol=0)
    torch.testing.assert_close(rows[5], torch.tensor([5.0, 11.0, 5.0, 11.0]), rtol=0, atol=0)  # the last: itself


def test_bad_shapes_are_refused():
    values, lo, hi, x = _case((4, 4, 5), channels=2, count=3)
    with pytest.raises(ValueError, match="values"):
        grid_read(values, x, lo, hi, (4, 4, 5))  # not flattened
    with pytest.raises(ValueError, match="points"):
        grid_read(values.reshape(2, -1), x[:, :2], lo, hi, (4, 4, 5))
    with pytest.raises(ValueError, match="2 or more"):
        grid_read(torch.zeros(2, 5, dtype=torch.float64), x[:, :2], lo[:2], hi[:2], (1, 5))
