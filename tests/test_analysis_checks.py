"""The checks against analytic references in several coordinate forms: signature (and an
injected violation), cross terms (radial by construction in EF/PG/KS, an injected tangential
term), symmetry (and injected anisotropy), staticity (and time dependence), clamp saturation
(the paper's Table 2 centre values), fits, and curvature by finite differences."""

import math

import numpy as np
import pytest
import sympy as sp
import torch

from analysis.checks import clamp_check, cross_terms, signature_check, symmetry_check
from analysis.curvature import curvature_scalars, field_invariants
from analysis.fits import fit_btz, fit_reissner_nordstrom, fit_schwarzschild, reference_fits
from analysis.profiles import g_tt_profiles, radial_bins
from analysis.references import PARAM_SYMBOLS, cartesian_metric, parse_reference
from analysis.sampled import SampledField, grid_axes, sample_reference
from analysis_fixtures import tiny_checkpoint  # noqa: F401  (fixture)
from lorentz.geometry.clamp import ClampConfig

torch.set_num_threads(1)


def ref_field(name: str, res: int, slices: int = 1) -> SampledField:
    ref = parse_reference(name)
    return sample_reference(ref, grid_axes(ref.dimension, resolution=res, slices=slices,
                                           include_origin=ref.derivation.regular_at_origin))


def replace_G(sf: SampledField, G: np.ndarray, **kw) -> SampledField:
    return SampledField(G, sf.axes, sf.signature, {**sf.meta, **kw.pop("meta", {})}, **kw)


# ---------------------------------------------------------------- signature

@pytest.mark.parametrize("name,res", [("btz:M=0.25", 32), ("btz-ef:M=0.5,l=1", 32), ("schwarzschild:M=0.15", 16),
                                      ("schwarzschild-pg:M=0.15", 16), ("schwarzschild-ks:M=0.15", 16),
                                      ("rn:M=0.3,Q=0.28", 16)])
def test_references_are_lorentzian_everywhere(name, res):
    sf = ref_field(name, res)  # static forms: inside the horizon G_tt > 0 and G_rr < 0, still one negative
    s = signature_check(sf)
    assert s["violations"] == 0 and s["degenerate"] == 0 and s["points"] == int(np.prod(sf.shape))


def test_injected_signature_violation_and_degenerate_points_are_counted():
    sf = ref_field("btz-ef:M=0.5,l=1", 32, slices=2)
    G = sf.G.copy()
    G[1, 3:6, 4:8] = np.diag([-1.0, -2.0, 1.0])  # 12 nodes with two negative eigenvalues
    G[0, 10, 10:13] = np.diag([-1.0, 0.0, 1.0])  # 3 degenerate nodes
    s = signature_check(replace_G(sf, G))
    assert s["violations"] == 12 and s["violation_patterns"] == {"2-1+": 12} and s["degenerate"] == 3


def test_det_identity_on_a_checkpoint(tiny_checkpoint):
    from analysis.sampled import LiveField, sample_live

    live = LiveField(tiny_checkpoint)
    sf = sample_live(live, grid_axes(3, live.box, resolution=9, slices=2))
    s = signature_check(sf)
    assert s["violations"] == 0
    assert s["det_identity"]["max_abs_log_error"] < 1e-9  # float64 assembly: |det G| = exp(2 tr H~)


# ---------------------------------------------------------------- cross terms

def test_cross_terms_are_radial_in_horizon_penetrating_forms():
    for name, radial in [("schwarzschild-ks:M=0.15", lambda r: 0.3 / r), ("schwarzschild-pg:M=0.15",
                                                                         lambda r: np.sqrt(0.3 / r))]:
        sf = ref_field(name, 16)
        bins = radial_bins(sf)
        ct = cross_terms(sf, bins, (0.85, 0.95))
        r = sf.radius()[bins.labels >= 0]
        assert ct["radial_max"] == pytest.approx(radial(r.min()), rel=1e-12)
        assert ct["tangential_max"] < 1e-12
        x = sf.spatial_points()[bins.labels >= 0]
        assert ct["max_abs"] == pytest.approx((radial(r)[:, None] * np.abs(x) / r[:, None]).max(), rel=1e-12)
    sf = ref_field("btz-ef:M=0.5,l=1", 32)
    ct = cross_terms(sf, radial_bins(sf), (0.85, 0.95))
    assert ct["radial_max"] == pytest.approx(1.0, rel=1e-12) and ct["tangential_max"] < 1e-12
    ct = cross_terms(ref_field("btz:M=0.25", 32), radial_bins(ref_field("btz:M=0.25", 32)), (0.85, 0.95))
    assert ct["max_abs"] == 0.0 and ct["radial_max"] == 0.0


def test_injected_tangential_cross_term():
    sf = ref_field("btz:M=0.25", 32)
    x = sf.spatial_points()
    r = np.linalg.norm(x, axis=-1)
    G = sf.G.copy()
    eps = 0.03
    rot = eps * np.stack([-x[..., 1], x[..., 0]], -1) / r[..., None]  # ε·φ̂: tangential, |·| = ε
    G[..., 0, 1:] = rot
    G[..., 1:, 0] = rot
    ct = cross_terms(replace_G(sf, G), radial_bins(sf), (0.85, 0.95))
    assert ct["tangential_max"] == pytest.approx(eps, rel=1e-12) and ct["radial_max"] < 1e-15
    assert ct["far_tangential"] == pytest.approx(eps, rel=1e-12)


# ---------------------------------------------------------------- symmetry

class DirectMetric:
    """A stand-in for a checkpoint: evaluates a reference exactly off the grid."""

    def __init__(self, name):
        self.metric = parse_reference(name).metric


def test_references_are_spherically_symmetric():
    for name, res in [("btz-ef:M=0.5,l=1", 48), ("schwarzschild-ks:M=0.15", 24)]:
        sf = ref_field(name, res)
        interp = symmetry_check(sf, samples=400)
        assert interp["method"] == "interpolation" and interp["anisotropy"] < 3e-3  # multilinear interpolation error
        direct = symmetry_check(sf, DirectMetric(name), samples=400)
        assert direct["method"] == "direct" and direct["anisotropy_max"] < 1e-12


def test_injected_anisotropy_is_seen():
    sf = ref_field("btz-ef:M=0.5,l=1", 48)
    G = sf.G.copy()
    G[..., 1, 1] *= 1.3
    sym = symmetry_check(replace_G(sf, G), samples=400)
    assert sym["anisotropy"] > 0.05


# ---------------------------------------------------------------- stationarity

def test_static_reference_is_stationary_pointwise():
    from analysis.stationarity import local_change

    assert local_change(ref_field("btz:M=0.25", 24, slices=3).G)["max_local_change"] == 0.0
    assert local_change(ref_field("btz:M=0.25", 24, slices=1).G)["max_local_change"] is None


def test_time_dependence_is_a_dynamical_black_hole():
    """BTZ-EF with M(t) = 0.25(1 + t/2): a horizon r = √M(t) on every slice that grows — read from the
    sampled slices alone (∂_t G by differences between them)."""
    from analysis.validate import analyse_horizons

    ref = parse_reference("btz-ef:M=0.25,l=1")
    axes = grid_axes(3, resolution=32, slices=3, include_origin=False)
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1)
    G = ref.metric(x, M=0.25 * (1.0 + 0.5 * x[..., 0]))
    sf = SampledField(G, axes, (-1, 1, 1))
    hz = analyse_horizons(sf)
    h = sf.spatial_spacing
    assert hz["stationarity"]["is_stationary"] is False and hz["stationarity"]["max_local_change"] > 0.05
    assert hz["verdict"] == "dynamical_black_hole" and hz["black_hole_horizon"] is True
    for p, t in zip(hz["per_slice"], axes[0]):
        assert p["horizons"][-1] == pytest.approx(math.sqrt(0.25 * (1 + 0.5 * t)), abs=0.25 * h)
    np.testing.assert_allclose(hz["stationarity"]["horizon_spread"], [math.sqrt(0.375) - math.sqrt(0.125)],
                               atol=0.25 * h)


# ---------------------------------------------------------------- clamp

def clamp_field(g_center: float, clamp: ClampConfig) -> SampledField:
    axes = grid_axes(3, resolution=9, slices=1)
    G = np.broadcast_to(np.diag([-1.0, 1.0, 1.0]), (1, 9, 9, 3, 3)).copy()
    G[0, 4, 4, 0, 0] = g_center
    from lorentz.train.config import to_dict

    return SampledField(G, axes, (-1, 1, 1), {"clamp": to_dict(clamp)})


@pytest.mark.parametrize("w,paper", [(0.08, -14046), (0.04, -70621), (0.02, -151163), (0.01, -154778)])
def test_paper_table2_centre_values_are_the_clamp_ceiling(w, paper):
    clamp = ClampConfig(kind="radial", L_c=6.0, L_f=0.5, r_tr=0.10, w=w)
    c = clamp_check(clamp_field(paper, clamp), paper, 0.0)
    assert c["ceiling"] == pytest.approx(-math.exp(2 * clamp.center_scale()), rel=1e-14)
    assert c["center_relative_gap"] < 0.05 and c["center_at_ceiling"]
    assert "clamp ceiling" in c["note"] and "not geometry" in c["note"]


def test_a_positive_centre_is_not_the_ceiling():
    clamp = ClampConfig()
    c = clamp_check(clamp_field(0.189, clamp), 0.189, 0.0)
    assert not c["center_at_ceiling"] and c["center_relative_gap"] == pytest.approx(1.0, abs=1e-5)


def test_saturated_share():
    sf = clamp_field(-1.0, ClampConfig())
    L = np.full(sf.shape, 2.0)
    mu = np.zeros(sf.shape + (3,))
    mu[0, :3, :, 2] = 1.995  # 27 of 81 nodes within 1% of L
    mu[0, 3, :, 2] = 1.97  # 9 nodes just below
    c = clamp_check(replace_G(sf, sf.G, mu=mu, clamp_L=L), -1.0, 0.0)
    assert c["saturated_share"] == pytest.approx(27 / 81, rel=1e-15)


# ---------------------------------------------------------------- fits

def test_btz_fit_recovers_the_parameters():
    for name in ("btz:M=0.25,l=1", "btz-ef:M=0.5,l=0.8"):
        ref = parse_reference(name)
        sf = ref_field(name, 48)
        prof = g_tt_profiles(sf)
        fit = fit_btz(prof["r"], prof["g_tt_over_time"], prof["horizons"], prof["r"])
        assert fit["params"]["M"] == pytest.approx(ref.values["M"], rel=1e-10)
        assert fit["params"]["l"] == pytest.approx(ref.values["l"], rel=1e-10)
        assert fit["horizons"][0] == pytest.approx(ref.horizons()[0], rel=1e-10)
        assert abs(fit["horizon_minus_crossing"]) < 1e-9 * sf.spatial_spacing
        np.testing.assert_allclose(fit["ricci"], -6 / ref.values["l"] ** 2, rtol=1e-9)
        np.testing.assert_allclose(fit["kretschmann"], 12 / ref.values["l"] ** 4, rtol=1e-9)
        assert fit["relative_residual"] < 1e-10


def test_schwarzschild_and_rn_fits():
    sf = ref_field("schwarzschild-ks:M=0.15", 24)
    prof = g_tt_profiles(sf)
    r, f = prof["r"], prof["g_tt_over_time"]
    sch = fit_schwarzschild(r, f, prof["horizons"], 0.1, r)
    assert sch["params"]["alpha"] == pytest.approx(1.0, rel=1e-9) and sch["params"]["r_s"] == pytest.approx(0.3, rel=1e-9)
    assert sch["relative_residual"] < 1e-9 and sch["horizons"] == [pytest.approx(0.3, rel=1e-9)]
    np.testing.assert_allclose(sch["kretschmann"], 48 * 0.15**2 / r**6, rtol=1e-9)
    assert fit_reissner_nordstrom(r, f, prof["horizons"], 0.1, r)["params"]["Q2"] == pytest.approx(0.0, abs=1e-9)
    ref = parse_reference("rn:M=0.3,Q=0.28")
    prof = g_tt_profiles(ref_field("rn:M=0.3,Q=0.28", 24))
    r, f = prof["r"], prof["g_tt_over_time"]
    # one bin holds the maximum of G_tt, where the angular median is not a sample: fit outside it
    rn = fit_reissner_nordstrom(r, f, prof["horizons"], 0.3, r)
    assert rn["params"]["alpha"] == pytest.approx(1.0, rel=1e-9) and rn["params"]["M"] == pytest.approx(0.3, rel=1e-9)
    assert rn["params"]["Q"] == pytest.approx(0.28, rel=1e-9) and rn["horizons"] == pytest.approx(ref.horizons(), rel=1e-9)
    sch = fit_schwarzschild(r, f, prof["horizons"], 0.3, r)
    assert sch["relative_residual"] > 1e6 * rn["relative_residual"]  # one horizon cannot fit two


# ---------------------------------------------------------------- curvature

def _exact_derivatives(name: str, point: np.ndarray):
    """g, ∂g, ∂∂g at one point from the sympy Cartesian metric (layout of slice_derivatives)."""
    ref = parse_reference(name)
    G, coords = cartesian_metric(ref.form, ref.dimension)
    G = sp.Array(G.subs({PARAM_SYMBOLS[k]: v for k, v in ref.params}))
    dG = sp.derive_by_array(G, coords)  # [a, b, c] = ∂_a g_bc
    ddG = sp.derive_by_array(dG, coords)  # [e, a, b, c] = ∂_e ∂_a g_bc
    g, dg, ddg = (np.array(sp.lambdify(coords, A.tolist(), "numpy")(*point), dtype=float) for A in (G, dG, ddG))
    return g[None], dg[:, None], ddg[:, :, None]


@pytest.mark.parametrize("name,point", [("btz-ef:M=0.5,l=0.8", [0.1, 0.4, -0.3]),
                                        ("schwarzschild-ks:M=0.15", [0.0, 0.3, 0.4, -0.2])])
def test_curvature_contractions_with_exact_derivatives(name, point):
    ref = parse_reference(name)
    R, K = curvature_scalars(*_exact_derivatives(name, np.array(point)))
    r = np.linalg.norm(point[1:])
    assert R[0] == pytest.approx(float(ref.ricci(r)), abs=1e-9 * max(1.0, float(ref.kretschmann(r))))
    assert K[0] == pytest.approx(float(ref.kretschmann(r)), rel=1e-10)


def test_finite_difference_invariants_match_the_references():
    sf = ref_field("btz-ef:M=0.5,l=0.8", 64, slices=3)
    bins = radial_bins(sf)
    inv = field_invariants(sf, bins)
    sel = (bins.r > 0.45) & (bins.r < 0.9)  # the Cartesian EF form is not smooth at r = 0
    np.testing.assert_allclose(inv["ricci"][sel], -6 / 0.64, rtol=3e-3)  # 2nd-order FD at h = 2/63
    np.testing.assert_allclose(inv["kretschmann"][sel], 12 / 0.64**2, rtol=5e-3)
    sf = ref_field("schwarzschild-ks:M=0.15", 32, slices=1)  # one slice: ∂_t = 0, exact for a static field
    bins = radial_bins(sf)
    inv = field_invariants(sf, bins)
    sel = (bins.r > 0.5) & (bins.r < 0.9)
    K = 48 * 0.15**2 / bins.r[sel] ** 6
    np.testing.assert_allclose(inv["kretschmann"][sel], K, rtol=0.06)
    assert np.all(np.abs(inv["ricci"][sel]) < 0.02 * K)
    flat = ref_field("minkowski:n=3", 17)
    inv = field_invariants(flat, radial_bins(flat))
    assert np.all(np.abs(inv["_R"]) < 1e-12) and np.all(np.abs(inv["_K"]) < 1e-12)


# ---------------------------------------------------------------- judgement

def test_genuine_horizon_names_what_failed():
    from analysis.verdicts import genuine

    ok, why = genuine("black_hole", ["black_hole"] * 3, 0, None)
    assert ok
    ok, why = genuine("rotating_black_hole", ["rotating_black_hole"], 0, None)
    assert not ok and "rotates" in why
    ok, why = genuine("black_hole", ["black_hole"], 4, "the field is not static")
    assert not ok and "4 signature violations" in why and "not static" in why
    ok, why = genuine("time_dependent", ["g_tt_flip", "no_horizon"], 0, None)
    assert not ok and "g_tt_flip, no_horizon" in why


def test_unphysical_fits_are_flagged_and_keep_no_curvature():
    """de Sitter's G_tt = −(1 − r²/ℓ²) grows outward: a Schwarzschild fit needs α < 0 or a horizon far
    outside the box; either is flagged, and a flagged fit reports no curvature to compare with."""
    sf = ref_field("de-sitter:l=0.8", 24)
    prof = g_tt_profiles(sf)
    fits = {f["model"]: f for f in reference_fits(
        4, prof["r"], prof["g_tt_over_time"], [], 0.1, prof["r"], sf.r_max)}
    sch = fits["schwarzschild"]
    assert sch["flags"] and sch["valid"] is False and sch["ricci"] is None and sch["kretschmann"] is None
    good = fit_schwarzschild(prof["r"], -(1 - 0.3 / prof["r"]), [0.3], 0.1, prof["r"], 1.0)
    assert good["flags"] == [] and good["valid"] is True and good["kretschmann"] is not None


@pytest.mark.parametrize("model,params,name", [
    ("btz", {"M": 0.3, "l": 0.8, "inv_l2": 1 / 0.64}, "btz:M=0.3,l=0.8"),
    ("schwarzschild", {"alpha": 1.0, "r_s": 0.3, "M": 0.15}, "schwarzschild:M=0.15"),
    ("reissner-nordstrom", {"alpha": 1.0, "M": 0.3, "Q2": 0.28**2, "Q": 0.28}, "reissner-nordstrom:M=0.3,Q=0.28")])
def test_fit_invariants_in_closed_form_agree_with_sympy(model, params, name):
    """Two implementations: the fits' closed-form curvature and the sympy derivation of the reference."""
    from analysis.fits import invariants

    r = np.linspace(0.35, 0.95, 7)
    R, K = invariants(model, params, r)
    ref = parse_reference(name)
    np.testing.assert_allclose(R, ref.ricci(r), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(K, ref.kretschmann(r), rtol=1e-12)
