"""Horizons as physics defines them, against fields whose truth is known in closed form.

One battery runs over every reference family (each carries its exact horizons, static limit and
verdict: ``truth(t)``): every expected horizon is found as a counted surface of the right kind,
pointwise within a quarter of the grid spacing (a wider, stated bound where the chart is singular
on the horizon), the static limit G_tt = 0 where it differs from the horizon, and the field's
verdict.  Then: convergence of the horizon as the grid refines (its order), noise on every
component, two implementations agreeing (covariant against 3+1 expansions; grid against live
evaluation), horizon areas in closed form (Kerr 4π(r₊² + a²)), a white hole, and the surface
derivatives against finite differences.
"""

import math

import numpy as np
import pytest

from analysis.expansions import expansions, expansions_3p1
from analysis.horizons import trapped_surfaces
from analysis.references import parse_reference
from analysis.sampled import SampledField, grid_axes, sample_reference
from analysis.slicing import LiveGeometry, SliceGeometry
from analysis.surfaces import StarSurface, basis, directions
from analysis.validate import analyse_horizons
from analysis.verdicts import counted

QUARTER = 0.25


def reference_field(name: str, res: int, times=(0.0,)):
    ref = parse_reference(name)
    axes = grid_axes(ref.dimension, resolution=res, times=list(times), include_origin=ref.regular_at_origin)
    return ref, sample_reference(ref, axes)


def worst_error(surface: dict, truth: dict) -> float:
    """Largest |distance from the true centre − true radius| over the surface's points."""
    u = surface["_y"] - truth["centre"]
    r = np.linalg.norm(u, axis=-1)
    return float(np.abs(r - truth["radius"](u / r[:, None])).max())


def matches(surfaces: list[dict], truth: dict, h: float) -> float:
    """The smallest worst error, in grid spacings, of a counted surface of the truth's kind."""
    errs = [worst_error(s, truth) / h for s in counted(surfaces) if s["kind"] == truth["kind"]]
    return min(errs) if errs else math.inf


# (name, resolution, times, bound on the horizon error in grid spacings, horizons the grid cannot resolve)
FAMILIES = [
    ("schwarzschild-ks:M=0.15", 32, (0.0,), QUARTER, ()),
    ("schwarzschild-pg:M=0.15", 32, (0.0,), QUARTER, ()),
    ("schwarzschild:M=0.15", 32, (0.0,), QUARTER, ()),  # static chart: the null surface
    ("reissner-nordstrom-ks:M=0.4,Q=0.38", 32, (0.0,), QUARTER, ()),  # r₋ = 0.275, r₊ = 0.525
    ("kerr-ks:M=0.25,a=0.1", 32, (0.0,), QUARTER, ("inner",)),  # r₋ = 0.021 lies at the ring singularity
    ("kerr-ks:M=0.25,a=0.3", 32, (0.0,), QUARTER, ()),  # super-extremal: no horizon, a torus of G_tt > 0
    ("btz-ef:M=0.25,l=1", 64, (0.0,), QUARTER, ()),  # null slices
    ("btz:M=0.25,l=1", 64, (0.0,), QUARTER, ()),
    ("btz-rotating:M=0.5,J=0.4,l=1", 64, (0.0,), QUARTER, ()),
    ("btz-charged:M=0.41,Q=0.68,l=1", 64, (0.0,), QUARTER, ()),  # r₋ = 0.203, r₊ = 0.500
    ("btz-charged-ef:M=0.41,Q=0.68,l=1", 64, (0.0,), QUARTER, ()),
    ("btz-charged:M=0.357,Q=0.427,l=1", 64, (0.0,), QUARTER, ()),  # r₋ = 0.020 < 1.5 h: found from the static limit
    ("de-sitter:l=0.8", 32, (0.0,), QUARTER, ()),
    ("de-sitter-pg:l=0.8", 32, (0.0,), QUARTER, ()),
    ("schwarzschild-de-sitter:M=0.1,l=0.9", 32, (0.0,), QUARTER, ()),
    ("schwarzschild-de-sitter-ks:M=0.1,l=0.9", 32, (0.0,), QUARTER, ()),
    ("vaidya:M0=0.15,M1=0.2", 32, (-1.0, 0.0, 1.0), QUARTER, ()),  # null slices, M(v)
    ("vaidya-ks:M0=0.15,M1=0.2", 32, (-1.0, 0.0, 1.0), QUARTER, ()),
    ("schwarzschild-boosted:M=0.15,v=0.3", 32, (-1.0, 0.0, 1.0), QUARTER, ()),  # moves: the centre follows it
    ("schwarzschild-isotropic:M=0.6", 32, (0.0,), QUARTER, ()),  # time-symmetric: the throat ρ = M/2
    ("minkowski:n=4", 17, (0.0,), QUARTER, ()),
]


@pytest.fixture(scope="module")
def analysed():
    cache = {}

    def get(name, res, times):
        key = (name, res, times)
        if key not in cache:
            ref, sf = reference_field(name, res, times)
            cache[key] = (ref, sf, analyse_horizons(sf, ref.metric, known_stationary=not ref.time_dependent))
        return cache[key]
    return get


@pytest.mark.parametrize("name,res,times,bound,unresolvable", FAMILIES, ids=[f[0].split(":")[0] for f in FAMILIES])
def test_every_family_has_its_closed_form_horizons_and_verdict(analysed, name, res, times, bound, unresolvable):
    ref, sf, hz = analysed(name, res, times)
    h = sf.spatial_spacing
    assert hz["verdict"] == ref.truth(0.0)["verdict"], (hz["verdict"], [p["verdict"] for p in hz["per_slice"]])
    for p in hz["per_slice"]:
        truth = ref.truth(p["t"])
        for t in truth["horizons"]:
            if t["kind"] in unresolvable:
                continue
            assert matches(p["horizon_surfaces"], t, h) <= bound, (p["t"], t["kind"], p["horizons"])
        n_expected = len([t for t in truth["horizons"] if t["kind"] not in unresolvable])
        assert len(counted(p["horizon_surfaces"])) >= n_expected
    assert hz["black_hole_horizon"] is any(t["kind"] == "black_hole" for t in ref.truth(0.0)["horizons"])
    # the static limit G_tt = 0, apart from the horizons: each expected surface's median radius within h/4
    p = hz["per_slice"][len(hz["per_slice"]) // 2]
    expected = ref.facts()["static_limit"] if not ref.time_dependent else []
    for e in expected:
        got = [x["r_median"] for x in p["static_limit_surfaces"]]
        assert got and min(abs(g - e["r_median"]) for g in got) <= QUARTER * h, (e, got)


def test_the_ergosurface_of_kerr_is_the_static_limit_not_the_horizon(analysed):
    ref, sf, hz = analysed("kerr-ks:M=0.25,a=0.1", 32, (0.0,))
    h = sf.spatial_spacing
    M, a = 0.25, 0.1
    r_plus = M + math.sqrt(M * M - a * a)
    outer = hz["static_limit_surfaces"][-1]
    assert outer["r_max"] == pytest.approx(math.sqrt(4 * M * M + a * a), abs=QUARTER * h)  # equator
    assert outer["r_min"] == pytest.approx(r_plus, abs=QUARTER * h)  # poles: it touches the horizon
    bh = [s for s in counted(hz["horizon_surfaces"]) if s["kind"] == "black_hole"][0]
    assert bh["r_max"] < outer["r_max"] - 0.01  # the horizon lies inside the ergosurface on the equator
    assert hz["stationarity"]["is_stationary"] and hz["stationarity"]["rotating"]
    assert abs(hz["stationarity"]["rotation_axis"][2]) > 0.99  # about z
    assert bh["area"] == pytest.approx(4 * math.pi * (r_plus**2 + a * a), rel=5e-3)


def test_boyer_lindquist_kerr_needs_the_live_field():
    """In Boyer–Lindquist coordinates g_rr and g^φφ have poles on the horizon.  Read from the grid, the
    null surface is found (within half a spacing) but flagged unresolved, so it does not count and no
    black hole is claimed; read from the metric itself (as a checkpoint is), it is the r₊ spheroid."""
    ref, sf = reference_field("kerr:M=0.25,a=0.1", 32)
    truth = ref.truth(0.0)["horizons"][0]
    h = sf.spatial_spacing
    grid = analyse_horizons(sf, ref.metric, known_stationary=True)
    cand = [s for s in grid["horizon_surfaces"] if s["method"] == "null_surface"]
    assert cand and not cand[0]["resolved"] and worst_error(cand[0], truth) <= 0.5 * h
    assert grid["black_hole_horizon"] is False and grid["verdict"] == "unresolved_horizon"
    live = analyse_horizons(sf, ref.metric, live=True, known_stationary=True)
    assert live["verdict"] == "rotating_black_hole"
    assert matches(live["horizon_surfaces"], truth, h) <= 0.05


def test_areas_in_closed_form(analysed):
    _, _, hz = analysed("schwarzschild-ks:M=0.15", 32, (0.0,))
    assert hz["horizon_surfaces"][0]["area"] == pytest.approx(4 * math.pi * 0.3**2, rel=5e-3)
    _, _, hz = analysed("btz-ef:M=0.25,l=1", 64, (0.0,))
    assert hz["horizon_surfaces"][0]["area"] == pytest.approx(2 * math.pi * 0.5, rel=1e-3)  # a length in 2+1
    _, _, hz = analysed("schwarzschild-isotropic:M=0.6", 32, (0.0,))
    assert hz["horizon_surfaces"][0]["area"] == pytest.approx(4 * math.pi * (2 * 0.6) ** 2, rel=5e-3)  # r_areal = 2M


def test_the_moving_hole_is_found_about_its_own_centre(analysed):
    ref, sf, hz = analysed("schwarzschild-boosted:M=0.15,v=0.3", 32, (-1.0, 0.0, 1.0))
    for p in hz["per_slice"]:
        assert p["centre"][0] == pytest.approx(0.3 * p["t"], abs=0.25 * sf.spatial_spacing)
    assert hz["stationarity"]["is_stationary"] is False and hz["stationarity"]["centre_drift"] > 0.5


def test_horizon_converges_as_the_grid_refines():
    """Kerr–Schild Kerr on one slice at 12, 16, 24 nodes per axis: the error falls at least as h²
    (measured order printed by the assertion message)."""
    errs, hs = [], []
    for res in (12, 16, 24):
        ref, sf = reference_field("kerr-ks:M=0.25,a=0.1", res)
        geom = SliceGeometry(sf.G[0], np.zeros_like(sf.G[0]), sf.axes[1:], 0.0)
        found = [s for s in trapped_surfaces(geom, np.zeros(3)) if s["kind"] == "black_hole"]
        errs.append(worst_error(found[0], ref.truth(0.0)["horizons"][0]))
        hs.append(sf.spatial_spacing)
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert errs[0] > errs[1] > errs[2] and order >= 2.0, (errs, order)


def test_noise_on_every_component():
    """Schwarzschild–KS with symmetric noise of 1e-4 on every component of G at every node."""
    ref, sf = reference_field("schwarzschild-ks:M=0.15", 32, (-0.5, 0.0, 0.5))
    rng = np.random.default_rng(1)
    noise = 1e-4 * rng.normal(size=sf.G.shape)
    noisy = SampledField(sf.G + 0.5 * (noise + np.swapaxes(noise, -1, -2)), sf.axes, sf.signature)
    hz = analyse_horizons(noisy)
    h = sf.spatial_spacing
    assert hz["verdict"] == "black_hole" and hz["stationarity"]["is_stationary"] and hz["stationarity"]["is_static"]
    for p in hz["per_slice"]:
        assert matches(p["horizon_surfaces"], ref.truth(0.0)["horizons"][0], h) <= QUARTER


def test_a_white_hole_is_past_trapped():
    """Painlevé–Gullstrand with t → −t (outgoing shift): θ_in = 0 at r = 2M, anti-trapped inside."""
    ref, sf = reference_field("schwarzschild-pg:M=0.15", 32)
    G = sf.G.copy()
    G[..., 0, 1:] *= -1.0
    G[..., 1:, 0] *= -1.0
    hz = analyse_horizons(SampledField(G, sf.axes, sf.signature), known_stationary=True)
    kinds = {s["kind"] for s in counted(hz["horizon_surfaces"])}
    assert hz["verdict"] == "white_hole" and kinds == {"white_hole"}
    assert hz["horizons"][0] == pytest.approx(0.3, abs=QUARTER * sf.spatial_spacing)


@pytest.mark.parametrize("name", ["schwarzschild-pg:M=0.15", "schwarzschild-ks:M=0.15", "kerr-ks:M=0.25,a=0.1"])
def test_covariant_and_3p1_expansions_agree(name):
    """Two implementations: θ of the t = const 2-surface from the spacetime metric, and
    Θ = ±D·s + K_ss − K of the 3+1 split — the same sign everywhere on spheres, so the same roots."""
    ref = parse_reference(name)
    geom = LiveGeometry(ref.metric, grid_axes(4, resolution=8, slices=1)[1:], 0.0, delta=1e-5)
    surf = StarSurface(np.zeros(3), 3, 0, directions(3, 40))
    for r in np.linspace(0.2, 0.8, 13):
        sp = surf.points(np.array([r * surf.basis.constant]))
        pg = geom.at(sp.y)
        a, b = expansions(pg, sp), expansions_3p1(pg, sp)
        assert a[2].all() and b[2].all()
        for x, y in zip(a[:2], b[:2]):
            big = np.abs(x) > 1e-6
            assert np.all(np.sign(x[big]) == np.sign(y[big])), (name, r)
    if name.startswith("schwarzschild-pg"):  # the closed form Θ_out = (2/r)(1 − √(2M/r))
        sp = surf.points(np.array([0.6 * surf.basis.constant]))
        assert expansions_3p1(geom.at(sp.y), sp)[0] == pytest.approx((2 / 0.6) * (1 - math.sqrt(0.3 / 0.6)), rel=1e-6)


def test_live_and_grid_geometry_find_the_same_horizon():
    ref, sf = reference_field("kerr-ks:M=0.25,a=0.1", 32)
    grid = SliceGeometry(sf.G[0], np.zeros_like(sf.G[0]), sf.axes[1:], 0.0)
    live = LiveGeometry(ref.metric, sf.axes[1:], 0.0, delta=1e-5)
    a = [s for s in trapped_surfaces(grid, np.zeros(3)) if s["kind"] == "black_hole"][0]
    b = [s for s in trapped_surfaces(live, np.zeros(3)) if s["kind"] == "black_hole"][0]
    assert a["r_median"] == pytest.approx(b["r_median"], abs=0.05 * sf.spatial_spacing)
    assert worst_error(b, ref.truth(0.0)["horizons"][0]) < 1e-3 * sf.spatial_spacing  # exact evaluation


def test_root_displacement_is_the_newton_step_in_cells():
    """eq = |y − c₀|² − R² on spheres about c₀: ∂_ρ eq = 2ρ exactly (central differences of a
    quadratic), so the Newton step is |ρ² − R²| / (2ρ h) at every point, in float64 to rounding."""
    from analysis.horizons import root_displacement

    h, R, c0 = 0.05, 0.4, np.array([0.1, -0.05, 0.02])
    geom = LiveGeometry(lambda x: None, tuple(np.linspace(-1, 1, 41) for _ in range(3)), 0.0)
    assert geom.h == pytest.approx(h)

    def eq(sp):
        return ((sp.y - c0) ** 2).sum(-1) - R**2, np.ones(len(sp.y), dtype=bool)

    surf = StarSurface(c0, 3, 4, directions(3, 60))
    for rho in (R + 0.3 * h, R - 1.7 * h, R):
        a = surf.basis.sphere(rho)
        v, _ = eq(surf.points(a))
        np.testing.assert_allclose(root_displacement(geom, surf, a, eq, v), abs(rho**2 - R**2) / (2 * rho * h),
                                   rtol=1e-9, atol=1e-12)
    far = surf.basis.sphere(0.98)  # the surface scaled outwards leaves the box: no slope there
    assert np.isnan(root_displacement(geom, surf, far, eq, eq(surf.points(far))[0])).any()


def test_on_a_live_field_a_surface_converges_only_as_a_root():
    """On exact (live) geometry a surface also needs every pointwise Newton step ≤ CONVERGED cells;
    on a grid the scaled residual alone decides (interpolation error allows outliers there)."""
    from analysis.horizons import CONVERGED, converged

    solved = {"residual_p90": 0.02, "residual_max": 0.16, "root_displacement_max": 0.72}  # a half-solved one
    assert converged(solved, exact=False) and not converged(solved, exact=True)
    assert converged({**solved, "root_displacement_max": 0.9 * CONVERGED}, exact=True)
    assert not converged({**solved, "residual_p90": 0.6, "root_displacement_max": 0.0}, exact=True)


def test_the_jacobian_reads_each_point_set_once():
    """The Levenberg–Marquardt Jacobian perturbs h, ∇h and ∇∇h; only the h step moves the points,
    so a live field is evaluated for 2 point sets, not 1 + D + D(D+1)/2 = 10 (D = 3), and the
    Jacobian is the same as without the memo of recent points."""
    ref = parse_reference("schwarzschild-pg:M=0.15")
    calls = []

    def metric(x):
        calls.append(len(x))
        return ref.metric(x)

    geom = LiveGeometry(metric, grid_axes(4, resolution=8, slices=1)[1:], 0.0, delta=1e-5)
    surf = StarSurface(np.zeros(3), 3, 4, directions(3, 60))
    a = surf.basis.sphere(0.4)

    def residual(sp):
        return expansions_3p1(geom.at(sp.y), sp)[0]

    r0 = residual(surf.points(a))
    J = surf.jacobian(residual, a, r0, 1e-6)
    assert len(calls) == 2
    fresh = LiveGeometry(ref.metric, geom.axes, 0.0, delta=1e-5)
    fresh._recent.size = 0  # no memo: every perturbation evaluates the field again
    J0 = surf.jacobian(lambda sp: expansions_3p1(fresh.at(sp.y), sp)[0], a, r0, 1e-6)
    np.testing.assert_array_equal(J, J0)


@pytest.mark.parametrize("D,degree", [(2, 8), (3, 6)])
def test_surface_derivatives_against_finite_differences(D, degree):
    b = basis(D, degree)
    n = directions(D, 2000)
    V = b.values(n)
    assert np.abs(V.T @ V / len(n) - np.eye(b.size)).max() < 5e-3  # orthonormal on the sphere (quadrature)
    rng = np.random.default_rng(0)
    a = b.sphere(0.5) + 0.02 * rng.normal(size=b.size)
    c = np.array([0.1, -0.05, 0.02][:D])
    sp = StarSurface(c, D, degree, directions(D, 9)).points(a)

    def F(y):
        u = y - c
        r = np.linalg.norm(u, axis=-1)
        return r - b.values(u / r[:, None]) @ a

    eye, e1, e2 = np.eye(D), 1e-6, 1e-4
    assert np.abs(F(sp.y)).max() < 1e-14
    grad = lambda y: np.stack([(F(y + e1 * eye[i]) - F(y - e1 * eye[i])) / (2 * e1) for i in range(D)], -1)  # noqa: E731
    np.testing.assert_allclose(grad(sp.y), sp.dF, atol=1e-8)
    hess = np.stack([(grad(sp.y + e2 * eye[j]) - grad(sp.y - e2 * eye[j])) / (2 * e2) for j in range(D)], -1)
    np.testing.assert_allclose(hess, sp.ddF, atol=2e-4 * np.abs(sp.ddF).max())


def rotating_shell(w, res: int = 64) -> SampledField:
    """A stationary 2+1 field with no horizon and G_tt > 0 on a ring r ≈ 0.5 where w(φ) allows it:
    G_tt = −1 + 2.5 s w, G_ti = 2 s φ̂_i, G_ij = δ_ij, s = exp(−((r − 0.5)/0.1)²).  det G = G_tt − 4s² < 0
    everywhere; g^{rr} = 1, so no circle is null, and the slices are flat with a rotating shift
    (K_rr = K = 0), so θ = 1/r > 0: nothing is trapped."""
    axes = grid_axes(3, resolution=res, times=[0.0])
    X, Y = np.meshgrid(axes[1], axes[2], indexing="ij")
    r, phi = np.hypot(X, Y), np.arctan2(Y, X)
    s = np.exp(-(((r - 0.5) / 0.1) ** 2))
    G = np.zeros((1,) + r.shape + (3, 3))
    G[0, ..., 0, 0] = -1.0 + 2.5 * s * w(phi)
    G[0, ..., 0, 1], G[0, ..., 0, 2] = -2 * s * np.sin(phi), 2 * s * np.cos(phi)
    G[0, ..., 1:, 0] = G[0, ..., 0, 1:]
    G[0, ..., 1, 1] = G[0, ..., 2, 2] = 1.0
    return SampledField(G, axes, (-1, 1, 1))


def test_a_closed_g_tt_shell_is_a_shell_flip_and_an_open_one_an_ergoregion():
    """A G_tt > 0 ring about the centre with no horizon is the paper's shell flip; the same ring broken
    open (as super-extremal Kerr's torus misses the poles) encloses nothing: an ergoregion."""
    closed = analyse_horizons(rotating_shell(lambda phi: np.ones_like(phi)), known_stationary=True)
    assert closed["verdict"] == "shell_flip" and closed["g_tt_signs"] == [-1, 1, -1]
    assert closed["g_tt_negative_rays"] == 0.0 and not counted(closed["horizon_surfaces"])
    assert [x["r_median"] for x in closed["static_limit_surfaces"]] == pytest.approx([0.404, 0.596], abs=0.01)
    broken = analyse_horizons(rotating_shell(lambda phi: np.clip(1.5 * (1 - np.sin(phi)), 0, 1)), known_stationary=True)
    # G_tt > 0 only where 2.5 w > 1, i.e. sin φ < 0.733: a C open about φ = π/2 (24% of the angles), whose
    # centroid (0, −0.18) lies in its hole; the rays from there through the gap never meet G_tt > 0
    assert broken["verdict"] == "ergoregion" and 0.1 < broken["g_tt_negative_rays"] < 0.3
    assert broken["centre"] == pytest.approx([0.0, -0.18], abs=0.02)
    assert not counted(broken["horizon_surfaces"]) and not broken["black_hole_horizon"]


def test_a_null_surface_has_g_tt_at_least_zero_on_it(analysed):
    """∂_t is tangent to a time-independent null surface, so G_tt ≥ 0 on it: 0 on a static horizon
    (Schwarzschild's static chart), > 0 on Kerr's (inside the ergosurface).  A null surface with G_tt
    more than 1.5 grid spacings of its slope below 0 contradicts its definition and does not count."""
    for name, res in (("schwarzschild:M=0.15", 32), ("kerr-ks:M=0.25,a=0.1", 32), ("btz-charged:M=0.41,Q=0.68,l=1", 64)):
        _, sf, hz = analysed(name, res, (0.0,))
        nulls = [s for s in counted(hz["horizon_surfaces"]) if "null_surface" in s["method"]]
        assert nulls, name
        for s in nulls:
            assert s["g_tt_consistent"] and s["g_tt_deficit"] <= QUARTER, (name, s["kind"], s["g_tt_deficit"])
        if name.startswith("kerr"):
            assert min(s["g_tt_min"] for s in nulls if s["kind"] == "black_hole") > 0
    from analysis.verdicts import slice_verdict
    _, _, hz = analysed("btz-charged:M=0.41,Q=0.68,l=1", 64, (0.0,))
    surfaces = [dict(s) for s in hz["horizon_surfaces"]]
    assert slice_verdict(surfaces, [1, -1], False, True) == "charged_black_hole"
    for s in surfaces:
        if s["kind"] == "inner":
            s["g_tt_consistent"] = False
    assert slice_verdict(surfaces, [1, -1], False, True) == "black_hole"


def test_an_inner_horizon_below_the_finders_reach_is_the_static_limit_of_a_static_field():
    """Charged BTZ with r₋ = 0.020 < 1.5 h (the finders' smallest radius): the static field's G_tt = 0
    surface there is its Killing horizon, counted as ``inner`` (method static_limit), so the verdict is
    charged_black_hole, not black_hole.  The rule adds nothing where a finder already has the surface,
    where no black hole is counted outside it, or where G_tt > 0 inside it."""
    from analysis.validate import static_limit_horizons

    ref, sf = reference_field("btz-charged:M=0.357,Q=0.427,l=1", 64)
    hz = analyse_horizons(sf, ref.metric, known_stationary=True)
    h = sf.spatial_spacing
    inner = [s for s in counted(hz["horizon_surfaces"]) if s["kind"] == "inner"]
    assert hz["verdict"] == "charged_black_hole" and [s["method"] for s in inner] == ["static_limit"]
    assert inner[0]["r_median"] == pytest.approx(ref.horizons()[0], abs=QUARTER * h) and inner[0]["r_median"] < 1.5 * h
    bh = {"kind": "black_hole", "r_median": 0.55, "converged": True, "resolved": True}
    sl = {"r_median": 0.02, "r_min": 0.02, "r_max": 0.02, "inside_sign": -1}
    c = np.zeros(2)
    assert len(static_limit_horizons([bh], [sl], c, h)) == 1
    assert static_limit_horizons([], [sl], c, h) == []  # no black hole outside
    assert static_limit_horizons([bh], [{**sl, "inside_sign": 1}], c, h) == []  # G_tt > 0 inside
    found = {"kind": "inner", "r_median": 0.03, "converged": True, "resolved": True}
    assert static_limit_horizons([bh, found], [sl], c, h) == []  # a finder has it (within h)


def test_an_outer_killing_horizon_from_the_static_limit_and_its_orientation():
    """G_tt > 0 inside a G_tt = 0 surface of a static field that no finder matches: a black hole when the
    light cones there tip inward (future), a white hole when outward (past).  The orientation is read as
    null_surfaces reads it: ingoing Eddington–Finkelstein BTZ is future, its time reverse past."""
    from analysis.validate import static_limit_horizons, static_limit_orientation

    for name, flip, want in (("btz-ef:M=0.25,l=1", 1.0, "future"), ("btz-ef:M=0.25,l=1", -1.0, "past")):
        ref = parse_reference(name)
        metric = lambda x, ref=ref, flip=flip: ref.metric(x) * np.where(  # noqa: E731
            (np.arange(3)[:, None] == 0) ^ (np.arange(3)[None, :] == 0), flip, 1.0)
        geom = LiveGeometry(metric, grid_axes(3, resolution=16, slices=1)[1:], 0.0)
        sl = [{"r_median": 0.5, "r_min": 0.5, "r_max": 0.5, "inside_sign": 1}]
        static_limit_orientation(geom, sl, np.zeros(2))
        assert sl[0]["orientation"] == want, (flip, sl)
        found = static_limit_horizons([], sl, np.zeros(2), 0.03)
        assert [s["kind"] for s in found] == ["black_hole" if want == "future" else "white_hole"]
        assert static_limit_horizons([{"kind": "black_hole", "r_median": 0.51}], sl, np.zeros(2), 0.03) == []
