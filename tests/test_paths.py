import dataclasses

import pytest
import torch

from lorentz.train.checkpoint import build_field
from lorentz.geometry.cost import path_costs
from lorentz.spacetime.paths import PathConfig, ingoing_paths, outgoing_paths
from lorentz.spacetime.regime import btz3d


def gen(seed=0):
    return torch.Generator().manual_seed(seed)


@pytest.mark.parametrize("n", [3, 4])
def test_ingoing_outgoing_endpoints(n):
    cfg = PathConfig()
    pin = ingoing_paths(500, n, cfg, gen())
    pout = outgoing_paths(500, n, cfg, gen(1))
    assert pin.shape == pout.shape == (500, cfg.segments + 1, n)
    r = lambda p: p[..., 1:].norm(dim=-1)
    assert (r(pin[:, 0]) > 0.5).all() and (r(pin[:, -1]) < 0.25).all()
    assert (r(pout[:, 0]) < 0.25).all() and (r(pout[:, -1]) > 0.5).all()
    for p in (pin, pout):  # time rises by `duration` on every path, inside [−1, 1]
        assert torch.allclose(p[:, -1, 0] - p[:, 0, 0], torch.full((500,), cfg.duration, dtype=torch.float64))
        assert (p.abs() <= 1.0 + 1e-12).all()


def test_time_modes_and_bent_shape():
    c = PathConfig(time="constant")
    p = ingoing_paths(100, 3, c, gen())
    assert torch.equal(p[:, 0, 0], p[:, -1, 0])
    b = PathConfig(shape="bent", bend=0.3)
    q = ingoing_paths(100, 3, b, gen())
    s = ingoing_paths(100, 3, PathConfig(), gen())
    assert torch.allclose(q[:, 0], s[:, 0]) and torch.allclose(q[:, -1], s[:, -1])
    assert (q[:, 8] - s[:, 8]).abs().amax() > 0.01
    rnd = ingoing_paths(400, 3, PathConfig(time="random"), gen())
    dt = rnd[:, -1, 0] - rnd[:, 0, 0]
    assert (dt < 0).any() and (dt > 0).any() and (rnd[..., 0].abs() <= 1 + 1e-12).all()


@pytest.mark.parametrize("pc", [PathConfig(radius="spacetime"), PathConfig(time="random")], ids=["spacetime-r", "random-t"])
def test_mirror_image_path_sets_cannot_be_separated(pc):
    """With r over all coordinates, or with no arrow of time, outgoing = reversed ingoing in
    distribution: for ANY field the expected costs agree (ratio 1 within sampling error)."""
    cfg = dataclasses.replace(btz3d(), train=dataclasses.replace(btz3d().train, seed=3))
    field = build_field(cfg).eval()
    with torch.no_grad():  # give the field some structure, so the equality is not trivial
        field.head[-1].weight.mul_(20)
    with torch.no_grad():
        fmap = field.encode()
        metric = lambda x: field(x, fmap)
        cin = path_costs(metric, ingoing_paths(4000, 3, pc, gen(5)))
        cout = path_costs(metric, outgoing_paths(4000, 3, pc, gen(6)))
    ratio = float(cout.mean() / cin.mean())
    se = float((cin.std() / cin.mean() ** 2 * cout.mean()) / 4000**0.5 * 2**0.5)
    assert abs(ratio - 1.0) < max(4 * se, 0.03), (ratio, se)


def test_bad_path_config():
    for kw in (dict(radius="x"), dict(time="backwards"), dict(r_inner=0.6), dict(duration=0.0)):
        with pytest.raises(ValueError):
            PathConfig(**kw)


def test_arrow_of_time_breaks_the_mirror_symmetry():
    """Control for the test above: the same field does tell the default (spatial r, rising t)
    sets apart (measured 1.071 for this seeded field)."""
    cfg = dataclasses.replace(btz3d(), train=dataclasses.replace(btz3d().train, seed=3))
    field = build_field(cfg).eval()
    with torch.no_grad():
        field.head[-1].weight.mul_(20)
        fmap = field.encode()
        metric = lambda x: field(x, fmap)
        cin = path_costs(metric, ingoing_paths(4000, 3, PathConfig(), gen(5)))
        cout = path_costs(metric, outgoing_paths(4000, 3, PathConfig(), gen(6)))
    assert abs(float(cout.mean() / cin.mean()) - 1.0) > 0.05
