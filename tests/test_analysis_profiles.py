"""Radial profiles, sign readings and verdicts against analytic references: exact profile
values, horizons within a stated fraction of the grid spacing h, two horizons, a double root
that only touches zero, every verdict pattern, and time dependence."""

import numpy as np
import pytest
import torch

from analysis.profiles import g_tt_profiles, radial_bins, read_signs
from analysis.references import parse_reference
from analysis.sampled import SampledField, grid_axes, grid_points, sample_reference

torch.set_num_threads(1)


def ref_field(name: str, res: int, slices: int = 1) -> SampledField:
    ref = parse_reference(name)
    return sample_reference(ref, grid_axes(ref.dimension, resolution=res, slices=slices,
                                           include_origin=ref.derivation.regular_at_origin))


def test_bins_are_complete_shells_and_medians_exact():
    sf = ref_field("btz:M=0.25,l=1", 48)
    bins = radial_bins(sf)
    r = sf.radius()
    assert np.all(np.diff(bins.r) > 0) and bins.counts.sum() == (r <= sf.r_max).sum()
    # G_tt = M − r² is monotone in r: the angular median is G_tt at the bin radius exactly
    np.testing.assert_allclose(bins.median(sf.G[0, ..., 0, 0]), 0.25 - bins.r**2, rtol=0, atol=1e-15)
    # a quantity that is not radial gets the plain median
    x = sf.spatial_points()[..., 0]
    flat, ends = x.ravel()[bins.order], np.append(bins.starts[1:], bins.order.size)
    np.testing.assert_array_equal(bins.median(x), [np.median(flat[a:b]) for a, b in zip(bins.starts, ends)])


# (reference, resolution, allowed |r_found − r_exact| / h for each horizon, innermost first)
HORIZON_CASES = [
    ("btz:M=0.25,l=1", 64, [1e-9]),  # G_tt quadratic in r: the spline through exact samples is exact
    ("btz-ef:M=0.5,l=1", 64, [1e-9]),
    ("btz-ef:M=0.3,l=0.7", 40, [1e-9]),
    ("schwarzschild:M=0.15", 32, [0.01]),
    ("schwarzschild-pg:M=0.15", 32, [0.01]),
    ("schwarzschild-ks:M=0.15", 32, [0.01]),
    ("schwarzschild-ks:M=0.2", 24, [0.01]),
    # the inner horizon sits 4 h from the 1/r² pole of G_tt
    ("rn:M=0.3,Q=0.28", 40, [0.1, 0.01]),
]


@pytest.mark.parametrize("name,res,fraction", HORIZON_CASES)
def test_horizons_within_a_fraction_of_the_grid_spacing(name, res, fraction):
    ref = parse_reference(name)
    sf = ref_field(name, res)
    prof = g_tt_profiles(sf)
    exact = ref.horizons()
    assert prof["verdict"] == ("black_hole" if len(exact) == 1 else "shell_flip")
    assert len(prof["horizons"]) == len(exact)
    h = sf.spatial_spacing
    for found, want, frac in zip(prof["horizons"], exact, fraction):
        assert abs(found - want) <= frac * h, (found, want, h)


def test_minkowski_has_no_horizon():
    prof = g_tt_profiles(ref_field("minkowski:n=3", 33))
    assert prof["verdict"] == "no_horizon" and prof["horizons"] == [] and prof["g_tt_center"] == -1.0
    assert prof["g_tt_center_r"] == 0.0 and prof["g_tt_far"] == -1.0


def test_centre_and_far_values():
    sf = ref_field("btz:M=0.25,l=1", 64)
    prof = g_tt_profiles(sf)
    r0 = sf.radius().min()
    assert prof["g_tt_center_r"] == pytest.approx(r0, rel=1e-14)
    assert prof["g_tt_center"] == pytest.approx(0.25 - r0**2, rel=1e-13)
    r = prof["r"]
    far = np.median(0.25 - r[(r >= 0.85) & (r <= 0.95)] ** 2)
    assert prof["g_tt_far"] == pytest.approx(far, rel=1e-13)


def synthetic(gtt_of_r_t, res=41, times=(0.0,), d=3) -> SampledField:
    """A diagonal field with spatial part δ_ij and G_tt = gtt_of_r_t(r, t)."""
    axes = (np.asarray(times, dtype=float),) + tuple(np.linspace(-1, 1, res) for _ in range(d - 1))
    x = grid_points(axes)
    r = np.linalg.norm(x[..., 1:], axis=-1)
    G = np.zeros(x.shape[:-1] + (d, d))
    G[..., 0, 0] = gtt_of_r_t(r, x[..., 0])
    for i in range(1, d):
        G[..., i, i] = 1.0
    return SampledField(G, axes, (-1,) + (1,) * (d - 1))


def test_double_root_that_only_touches_zero_is_not_a_crossing():
    noise = np.random.default_rng(3).normal(scale=1e-6, size=(1, 201, 201))
    sf = synthetic(lambda r, t: -(r - 0.5) ** 2 + noise, res=201)
    prof = g_tt_profiles(sf)
    assert prof["verdict"] == "no_horizon" and prof["horizons"] == []
    assert prof["over_time"]["touches"] == [pytest.approx(0.5, abs=sf.spatial_spacing)]


def test_a_double_root_lifted_by_noise_is_a_touch():
    r = np.linspace(0.0, 1.0, 101)
    f = -(r - 0.5) ** 2 + 1e-6  # noise of 1e-6 lifts the double root above zero at r = 0.5
    rd = read_signs(r, f)
    assert rd.verdict == "no_horizon" and rd.crossings == () and rd.touches == (0.5,)
    raw = read_signs(r, f, rel_tol=0.0)  # without the tolerance: two spurious crossings
    assert raw.verdict == "shell_flip" and len(raw.crossings) == 2


def test_exact_double_root_on_a_bin():
    r = np.linspace(0, 1, 21)
    rd = read_signs(r, -(r - 0.5) ** 2)
    assert rd.verdict == "no_horizon" and rd.touches == (0.5,) and rd.crossings == ()


@pytest.mark.parametrize("f,verdict,crossings", [
    (lambda r: 0.3 - r, "black_hole", [0.3]),
    (lambda r: -(r - 0.2) * (r - 0.6), "shell_flip", [0.2, 0.6]),
    (lambda r: -1.0 - r, "no_horizon", []),
    (lambda r: r - 0.4, "inverted_horizon", [0.4]),
    (lambda r: (r - 0.2) * (r - 0.6), "inverted_shell", [0.2, 0.6]),
    (lambda r: 1.0 + r, "g_tt_positive_everywhere", []),
    (lambda r: np.cos(9 * np.pi * r), "multiple_crossings", [(2 * k + 1) / 18 for k in range(9)]),
    (lambda r: 0.0 * r, "degenerate", []),
])
def test_every_pattern(f, verdict, crossings):
    r = np.linspace(0.0, 1.0, 101)
    rd = read_signs(r, f(r))
    assert rd.verdict == verdict
    np.testing.assert_allclose(rd.horizons, crossings, atol=1e-6)


def test_inside_sign_of_crossings():
    r = np.linspace(0.0, 1.0, 51)
    rd = read_signs(r, -(r - 0.2) * (r - 0.6))
    assert [c.inside for c in rd.crossings] == [-1, 1]


def test_time_dependence_is_time_dependent():
    # M(t) = 0.25 t: a horizon at r = √M for t > 0, none for t < 0
    sf = synthetic(lambda r, t: 0.25 * t - r**2, times=(-1.0, -0.5, 0.5, 1.0))
    prof = g_tt_profiles(sf)
    assert [p["verdict"] for p in prof["per_slice"]] == ["no_horizon", "no_horizon", "black_hole", "black_hole"]
    assert prof["verdict"] == "time_dependent"
    h = sf.spatial_spacing
    assert abs(prof["per_slice"][2]["horizons"][0] - np.sqrt(0.125)) < 1e-6 * h
    assert abs(prof["per_slice"][3]["horizons"][0] - 0.5) < 1e-6 * h


def test_same_verdict_over_time_keeps_the_verdict():
    sf = synthetic(lambda r, t: 0.25 * (1 + 0.2 * t) - r**2, times=(-1.0, 0.0, 1.0))
    prof = g_tt_profiles(sf)
    assert prof["verdict"] == "black_hole"
    np.testing.assert_allclose([p["horizons"][0] for p in prof["per_slice"]],
                               np.sqrt([0.2, 0.25, 0.3]), atol=1e-6 * sf.spatial_spacing)
