"""SampledField: the .npz round trip, every validation path, grids, and sampling a checkpoint."""

import json

import numpy as np
import pytest
import torch

from analysis.references import parse_reference
from analysis.sampled import FieldError, LiveField, SampledField, grid_axes, sample_live, sample_reference
from analysis_fixtures import tiny_checkpoint  # noqa: F401  (fixture)

torch.set_num_threads(1)


def btz_field(res=16, slices=2) -> SampledField:
    return sample_reference(parse_reference("btz-ef:M=0.5,l=1"), grid_axes(3, resolution=res, slices=slices,
                                                                         include_origin=False))


def write_npz(path, **arrays):
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)
    return path


def arrays_of(sf: SampledField) -> dict:
    out = {"G": sf.G, "signature": np.asarray(sf.signature), "meta": np.asarray(json.dumps(sf.meta))}
    out.update({f"axis_{k}": a for k, a in enumerate(sf.axes)})
    return out


def test_round_trip_is_exact(tmp_path):
    sf = btz_field()
    mu = np.random.default_rng(0).normal(size=sf.shape + (3,))
    sf = SampledField(sf.G, sf.axes, sf.signature, {"note": "x", "n": 3}, mu, np.full(sf.shape, 0.5))
    back = SampledField.load(sf.save(tmp_path / "f.npz"))
    assert np.array_equal(back.G, sf.G) and back.G.dtype == np.float64
    assert all(np.array_equal(a, b) for a, b in zip(back.axes, sf.axes))
    assert back.signature == (-1, 1, 1) and back.meta == {"note": "x", "n": 3}
    assert np.array_equal(back.mu, mu) and np.array_equal(back.clamp_L, sf.clamp_L)
    assert not list(tmp_path.glob("*.tmp"))


def test_grid_axes():
    ax = grid_axes(3, resolution=9, slices=3)
    assert np.array_equal(ax[0], [-1.0, 0.0, 1.0]) and 0.0 in ax[1] and len(ax) == 3
    ax = grid_axes(4, resolution=8, times=[0.0])
    assert np.array_equal(ax[0], [0.0]) and 0.0 not in ax[1] and len(ax) == 4
    assert len(grid_axes(3)[1]) == 65 and len(grid_axes(4)[1]) == 33 and len(grid_axes(4, include_origin=False)[1]) == 32


def test_geometry():
    sf = btz_field(res=10)
    h = 2.0 / 9
    assert sf.spatial_spacing == pytest.approx(h, rel=1e-14) and sf.r_max == 1.0
    assert sf.radius().min() == pytest.approx(h / np.sqrt(2), rel=1e-14)


def test_singular_reference_on_a_node_at_the_origin():
    with pytest.raises(FieldError, match="singular.*r = 0.*even --resolution"):
        sample_reference(parse_reference("schwarzschild-ks"), grid_axes(4, resolution=9, slices=1))
    sf = sample_reference(parse_reference("minkowski:n=3"), grid_axes(3, resolution=9, slices=1))
    assert np.array_equal(sf.G[0, 4, 4], np.diag([-1.0, 1.0, 1.0]))


def _bad(tmp_path, name, **arrays):
    return write_npz(tmp_path / name, **arrays)


def test_every_bad_file(tmp_path):
    sf = btz_field()
    good = arrays_of(sf)
    G_asym = sf.G.copy()
    G_asym[0, 3, 3, 0, 1] += 1e-3
    G_nan = sf.G.copy()
    G_nan[1, 2, 5, 1, 1] = np.nan
    cases = {
        "missing G": ({k: v for k, v in good.items() if k != "G"}, "missing key.*G"),
        "missing axis": ({k: v for k, v in good.items() if k != "axis_2"}, "missing key.*axis_2"),
        "extra key": ({**good, "junk": np.zeros(3)}, "unexpected key.*junk"),
        "float32": ({**good, "G": sf.G.astype(np.float32)}, "float64"),
        "bad shape": ({**good, "G": sf.G[..., :2]}, "shape"),
        "axis length": ({**good, "axis_1": good["axis_1"][:-1]}, "axis_1 must be 1-D of length"),
        "decreasing": ({**good, "axis_2": good["axis_2"][::-1]}, "strictly increasing"),
        "no origin": ({**good, "axis_1": good["axis_1"] + 5.0}, "contain the origin"),
        "signature length": ({**good, "signature": np.array([-1, 1])}, "signature must have 3"),
        "riemannian": ({**good, "signature": np.array([1, 1, 1])}, "Lorentzian"),
        "asymmetric": ({**good, "G": G_asym}, "not symmetric"),
        "non-finite": ({**good, "G": G_nan}, "non-finite"),
        "meta not json": ({**good, "meta": np.asarray("{oops")}, "meta is not valid JSON"),
        "meta not object": ({**good, "meta": np.asarray("[1, 2]")}, "meta must be a JSON object"),
        "pickled": ({**good, "meta": np.array([{"a": 1}], dtype=object)}, "pickle"),
        "mu shape": ({**good, "mu": np.zeros(3)}, "mu must be finite with shape"),
        "low-dimensional G": ({**good, "G": np.zeros((3, 3))}, "shape"),
    }
    for name, (arrays, pattern) in cases.items():
        path = write_npz(tmp_path / (name.replace(" ", "_") + ".npz"), **arrays)
        with pytest.raises(FieldError, match=pattern):
            SampledField.load(path)
    (tmp_path / "damaged.npz").write_bytes(b"PK\x03\x04 this is not a zip archive")
    with pytest.raises(FieldError, match="not a readable sampled field"):
        SampledField.load(tmp_path / "damaged.npz")
    with pytest.raises(FieldError, match="no such sampled field"):
        SampledField.load(tmp_path / "absent.npz")
    with pytest.raises(FieldError, match="is a directory"):
        SampledField.load(tmp_path)


def test_in_memory_validation():
    sf = btz_field()
    with pytest.raises(FieldError, match="2 axes were given"):
        SampledField(sf.G, sf.axes[:2], sf.signature)
    with pytest.raises(FieldError, match="clamp_L must be positive"):
        SampledField(sf.G, sf.axes, sf.signature, clamp_L=np.zeros(sf.shape))


def test_sampling_a_checkpoint_is_the_field_in_float64(tiny_checkpoint):
    live = LiveField(tiny_checkpoint)
    axes = grid_axes(3, live.box, resolution=7, slices=3)
    sf = sample_live(live, axes)
    assert sf.G.dtype == np.float64 and sf.shape == (3, 7, 7) and sf.meta["regime"] == "btz3d"
    x = torch.tensor([[axes[0][2], axes[1][1], axes[2][5]]], dtype=torch.float64)
    with torch.no_grad():
        smp = live.field.evaluate(x, live.field.encode())
    # the CNN/MLP run in float32, whose matmul rounding depends on the batch size: float32 tolerances
    np.testing.assert_allclose(sf.G[2, 1, 5], smp.G[0].numpy(), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(sf.mu[2, 1, 5], smp.mu[0].numpy(), rtol=1e-5, atol=1e-6)
    assert sf.clamp_L[2, 1, 5] == pytest.approx(float(smp.L[0]), rel=1e-12)  # L(r) is float64 throughout
    small = LiveField(tiny_checkpoint, chunk=5)
    np.testing.assert_allclose(sample_live(small, axes).G, sf.G, rtol=1e-5, atol=1e-6)
    assert sf.meta["clamp"]["L_c"] == 6.0 and sf.meta["epoch"] == 3
