"""Symbolic references: closed-form horizons, centre values and curvature scalars in every
coordinate form; the Cartesian embedding against the (t, r, angles) form; the lambdified
sampler against the sympy Cartesian matrix; limits between forms; the truth (horizon kinds,
static limits, verdicts) against closed-form radii; bad names and parameters."""

import json
import math

import numpy as np
import pytest
import sympy as sp
import torch

from analysis.reference_common import radial_kinds, verdict_of
from analysis.references import (FORMS, PARAM_SYMBOLS, ReferenceError, cartesian_metric, derive, looks_like_reference,
                                 parse_reference, r_sym, spherical_metric)

torch.set_num_threads(1)
M, L, Q = PARAM_SYMBOLS["M"], PARAM_SYMBOLS["l"], PARAM_SYMBOLS["Q"]


def zero(e) -> bool:
    return sp.simplify(e) == 0


@pytest.mark.parametrize("form", ["btz", "btz-ef"])
def test_btz_closed_forms(form):
    der = derive(form, 3)
    assert len(der.horizons) == 1 and zero(der.horizons[0] - L * sp.sqrt(M))
    assert zero(der.g_tt_center - M)
    assert zero(der.ricci + 6 / L**2)
    assert zero(der.kretschmann - 12 / L**4)


@pytest.mark.parametrize("form", ["schwarzschild", "schwarzschild-pg", "schwarzschild-ks"])
def test_schwarzschild_closed_forms(form):
    der = derive(form, 4)
    assert len(der.horizons) == 1 and zero(der.horizons[0] - 2 * M)
    assert der.g_tt_center is None  # G_tt → +∞ at r → 0
    assert zero(der.ricci)
    assert zero(der.kretschmann - 48 * M**2 / r_sym**6)


def test_reissner_nordstrom_two_horizons():
    der = derive("reissner-nordstrom", 4)
    expected = {M - sp.sqrt(M**2 - Q**2), M + sp.sqrt(M**2 - Q**2)}
    assert len(der.horizons) == 2
    assert all(any(zero(h - e) for e in expected) for h in der.horizons)
    assert zero(der.ricci)
    assert zero(der.kretschmann - (48 * M**2 / r_sym**6 - 96 * M * Q**2 / r_sym**7 + 56 * Q**4 / r_sym**8))
    ref = parse_reference("rn:M=0.3,Q=0.28")
    s = math.sqrt(0.09 - 0.28**2)
    assert ref.horizons() == pytest.approx([0.3 - s, 0.3 + s], rel=1e-14)
    assert parse_reference("rn:M=0.2,Q=0.3").horizons() == []  # Q > M: no horizon


def test_charged_btz_closed_forms_and_its_q_zero_limit_is_btz():
    """f = r²/ℓ² − M − (Q²/2) ln(r/ℓ): R = −f'' − 2f'/r = −6/ℓ² + Q²/(2r²), K = f''² + 2f'²/r²; both
    horizons are roots of f (the Lambert W branches 0 and −1), and Q = 0 is BTZ."""
    der = derive("btz-charged", 3)
    assert zero(der.ricci - (-6 / L**2 + Q**2 / (2 * r_sym**2)))
    assert zero(der.kretschmann - (12 / L**4 - 2 * Q**2 / (L**2 * r_sym**2) + 3 * Q**4 / (4 * r_sym**4)))
    assert any(h.has(sp.LambertW) for h in der.horizons)
    ref = parse_reference("btz-charged:M=0.41,Q=0.68,l=1")
    f = lambda r: r**2 - 0.41 - 0.68**2 / 2 * math.log(r)  # noqa: E731
    inner, outer = ref.horizons()
    assert abs(f(inner)) < 1e-14 and abs(f(outer)) < 1e-14 and inner < 0.68 / 2 < outer
    assert [h["kind"] for h in ref.truth()["horizons"]] == ["inner", "black_hole"]
    assert ref.truth()["verdict"] == "charged_black_hole"
    x = np.random.default_rng(3).uniform(-0.9, 0.9, (6, 3))
    for form in ("btz-charged", "btz-charged-ef"):
        base = "btz" if form == "btz-charged" else "btz-ef"
        np.testing.assert_allclose(parse_reference(f"{form}:M=0.3,Q=0,l=0.8").metric(x),
                                   parse_reference(f"{base}:M=0.3,l=0.8").metric(x), rtol=1e-14, atol=1e-15)
    assert parse_reference("btz-charged:M=0.3,Q=0,l=0.8").horizons() == pytest.approx([0.8 * math.sqrt(0.3)], rel=1e-14)
    assert parse_reference("btz-charged:M=0.1,Q=0.9").horizons() == []  # f > 0 at its minimum r = Q/2: no horizon


@pytest.mark.parametrize("n", [3, 4])
def test_minkowski_is_flat(n):
    der = derive("minkowski", n)
    assert der.horizons == () and der.g_tt_center == -1 and der.ricci == 0 and der.kretschmann == 0
    assert der.regular_at_origin
    G = parse_reference(f"minkowski:n={n}").metric(np.zeros((2, n)))
    assert np.array_equal(G, np.broadcast_to(np.diag([-1.0] + [1.0] * (n - 1)), (2, n, n)))


def _embedding(d: int):
    """(t, r, angles) → (t, x): the forward map, matching spherical_metric's dθ₁² + sin²θ₁ dθ₂²."""
    _, coords = spherical_metric(sp.Integer(-1), sp.Integer(0), sp.Integer(1), d)
    t, r, *ang = coords
    if d == 3:
        xs = [r * sp.cos(ang[0]), r * sp.sin(ang[0])]
    else:
        xs = [r * sp.sin(ang[0]) * sp.cos(ang[1]), r * sp.sin(ang[0]) * sp.sin(ang[1]), r * sp.cos(ang[0])]
    return coords, [t] + xs


@pytest.mark.parametrize("form,d,params", [("btz", 3, {M: 0.25, L: 1.0}), ("btz-ef", 3, {M: 0.5, L: 0.8}),
                                           ("btz-charged", 3, {M: 0.41, Q: 0.68, L: 1.0}),
                                           ("schwarzschild-pg", 4, {M: 0.15}), ("schwarzschild-ks", 4, {M: 0.15}),
                                           ("reissner-nordstrom", 4, {M: 0.3, Q: 0.28}),
                                           ("reissner-nordstrom-ks", 4, {M: 0.3, Q: 0.28}), ("de-sitter-pg", 3, {L: 0.8}),
                                           ("schwarzschild-de-sitter-ks", 4, {M: 0.1, L: 0.9})])
def test_cartesian_metric_is_the_pullback_of_the_spherical_form(form, d, params):
    der = derive(form, d)
    g_sph, _ = spherical_metric(der.A, der.B, der.C, d)
    coords, X = _embedding(d)
    Gc, cc = cartesian_metric(form, d)
    J = sp.Matrix([[sp.diff(Xi, c) for c in coords] for Xi in X])  # ∂x/∂(t, r, θ)
    point = dict(zip(coords, [0.3, 0.62, 0.7, 1.1][:d]))
    xval = {c: float(Xi.subs(point)) for c, Xi in zip(cc, X)}
    Gnum = np.array(Gc.subs(xval).subs(params).evalf(), dtype=float)
    Jnum = np.array(J.subs(point).evalf(), dtype=float)
    pulled = Jnum.T @ Gnum @ Jnum
    want = np.array(g_sph.subs(point).subs(params).evalf(), dtype=float)
    np.testing.assert_allclose(pulled, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["btz:M=0.25,l=1", "btz-ef:M=0.5,l=0.8", "schwarzschild:M=0.15",
                                  "schwarzschild-pg:M=0.15", "schwarzschild-ks:M=0.15", "rn:M=0.3,Q=0.28",
                                  "rn-ks:M=0.3,Q=0.28", "de-sitter:l=0.8", "de-sitter-pg:l=0.8,n=3", "sds:M=0.1,l=0.9",
                                  "sds-ks:M=0.1,l=0.9"])
def test_lambdified_metric_matches_sympy_cartesian(name):
    ref = parse_reference(name)
    d = ref.dimension
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.9, 0.9, (5, d))
    G = ref.metric(x)
    Gc, cc = cartesian_metric(ref.form, d)
    subs = {PARAM_SYMBOLS[k]: v for k, v in ref.params if k in PARAM_SYMBOLS}
    f = sp.lambdify(cc, Gc.subs(subs), "numpy")
    for xi, Gi in zip(x, G):
        np.testing.assert_allclose(Gi, np.array(f(*xi), dtype=float), rtol=1e-13, atol=1e-13)
        np.testing.assert_array_equal(Gi, Gi.T)


def test_numbers_from_parameters():
    assert parse_reference("btz-ef:M=0.5,l=1").horizons() == pytest.approx([math.sqrt(0.5)], rel=1e-15)
    assert parse_reference("btz:M=0.25,l=2").horizons() == pytest.approx([1.0], rel=1e-15)
    assert parse_reference("btz:M=0.25,l=2").g_tt_center() == pytest.approx(0.25, rel=1e-15)
    assert parse_reference("btz:M=-1").horizons() == []  # AdS3: no horizon
    assert parse_reference("schwarzschild-ks:M=0.15").horizons() == pytest.approx([0.3], rel=1e-15)
    ref = parse_reference("schwarzschild-ks:M=0.15")
    r = np.array([0.4, 0.7])
    np.testing.assert_allclose(ref.kretschmann(r), 48 * 0.15**2 / r**6, rtol=1e-14)
    np.testing.assert_array_equal(ref.ricci(r), [0.0, 0.0])
    np.testing.assert_allclose(parse_reference("btz:l=0.5").ricci(r), [-24.0, -24.0], rtol=1e-15)


def test_names_aliases_and_defaults():
    assert set(FORMS) == {"btz", "btz-charged", "btz-charged-ef", "btz-ef", "btz-rotating", "de-sitter", "de-sitter-pg", "kerr", "kerr-ks", "minkowski",
                          "reissner-nordstrom", "reissner-nordstrom-ks", "schwarzschild", "schwarzschild-boosted",
                          "schwarzschild-de-sitter", "schwarzschild-de-sitter-ks", "schwarzschild-isotropic",
                          "schwarzschild-ks", "schwarzschild-pg", "vaidya", "vaidya-ks"}
    assert all(FORMS[k].description for k in FORMS)
    assert looks_like_reference("kerr-ks:a=0.05") and looks_like_reference(" sds-ks") and looks_like_reference("rn-ks:Q=0")
    assert not looks_like_reference("runs/field.npz") and not looks_like_reference("kerr-newman")
    assert parse_reference("de-sitter").values == {"l": 0.8, "n": 4.0} and parse_reference("de-sitter:n=3").dimension == 3
    assert parse_reference("sds").values == {"M": 0.1, "l": 0.9} and parse_reference("rn-ks").values == {"M": 0.25, "Q": 0.2}
    assert parse_reference("schwarzschild-ks:M=0.15").name == "schwarzschild-ks:M=0.15"
    assert parse_reference("rn").form == "reissner-nordstrom"
    assert parse_reference("kerr-schild").form == "schwarzschild-ks"
    assert parse_reference("btz").values == {"M": 0.25, "l": 1.0}
    assert parse_reference("minkowski:n=3").dimension == 3


@pytest.mark.parametrize("text,fragment", [
    ("kerr-newman:M=1", "unknown reference"), ("btz:Z=1", "no parameter 'Z'"), ("btz:M=abc", "cannot read 'abc'"),
    ("btz:M", "not key=value"), ("btz:l=0", "l > 0"), ("schwarzschild:M=-0.1", "M >= 0"),
    ("minkowski:n=2.5", "integer dimension"), ("btz:M=inf", "finite"), ("de-sitter:n=5", "n = 3 or 4"),
    ("de-sitter-pg:l=-1", "l > 0"), ("rn-ks:M=-0.2", "M >= 0"), ("sds:M=-0.1", "M >= 0"), ("sds-ks:Q=1", "no parameter 'Q'")])
def test_bad_reference_names(text, fragment):
    with pytest.raises(ReferenceError, match=fragment.replace("(", r"\(")) as e:
        parse_reference(text)
    assert "\n" not in str(e.value)


# ---------------------------------------------------------------- the new (A, B, C) forms

@pytest.mark.parametrize("form,n", [("de-sitter", 4), ("de-sitter-pg", 4), ("de-sitter", 3), ("de-sitter-pg", 3)])
def test_de_sitter_closed_forms(form, n):
    """Maximally symmetric: R_abcd = (g_ac g_bd − g_ad g_bc)/ℓ², so R = n(n − 1)/ℓ² (12/ℓ² in 4D)
    and K = 2n(n − 1)/ℓ⁴ (24/ℓ⁴ in 4D); the horizon r = ℓ; regular at the origin with G_tt(0) = −1."""
    der = derive(form, n)
    assert len(der.horizons) == 1 and zero(der.horizons[0] - L)
    assert zero(der.ricci - n * (n - 1) / L**2)
    assert zero(der.kretschmann - 2 * n * (n - 1) / L**4)
    assert der.regular_at_origin and zero(der.g_tt_center + 1)
    ref = parse_reference(f"{form}:l=0.8,n={n}")
    np.testing.assert_array_equal(ref.metric(np.zeros((1, n)))[0], np.diag([-1.0] + [1.0] * (n - 1)))


def _sds_roots(m: float, l: float) -> tuple[float, float]:
    """(r_b, r_c): the positive roots of r³ − ℓ²r + 2Mℓ² = 0 (f = 0 times −rℓ²) by the trigonometric
    formula r_k = (2ℓ/√3) cos(⅓ arccos(−3√3 M/ℓ) − 2πk/3), k = 1 (black hole), 0 (cosmological)."""
    phi = math.acos(-3 * math.sqrt(3) * m / l) / 3
    return tuple(2 * l / math.sqrt(3) * math.cos(phi - 2 * math.pi * k / 3) for k in (1, 0))


@pytest.mark.parametrize("form", ["schwarzschild-de-sitter", "schwarzschild-de-sitter-ks"])
def test_schwarzschild_de_sitter_closed_forms(form):
    der = derive(form, 4)
    assert zero(der.ricci - 12 / L**2)
    assert zero(der.kretschmann - (48 * M**2 / r_sym**6 + 24 / L**4))
    ref = parse_reference(f"{form}:M=0.1,l=0.9")
    assert ref.horizons() == pytest.approx(list(_sds_roots(0.1, 0.9)), rel=1e-13)


def test_reissner_nordstrom_kerr_schild_closed_forms():
    der = derive("reissner-nordstrom-ks", 4)
    assert zero(der.ricci)
    assert zero(der.kretschmann - (48 * M**2 / r_sym**6 - 96 * M * Q**2 / r_sym**7 + 56 * Q**4 / r_sym**8))
    s = math.sqrt(0.09 - 0.28**2)
    assert parse_reference("rn-ks:M=0.3,Q=0.28").horizons() == pytest.approx([0.3 - s, 0.3 + s], rel=1e-14)


@pytest.mark.parametrize("a,b", [("rn-ks:M=0.2,Q=0", "schwarzschild-ks:M=0.2"), ("rn:M=0.2,Q=0", "schwarzschild:M=0.2"),
                                 ("sds:M=0,l=0.9", "de-sitter:l=0.9"), ("sds-ks:M=0.15,l=1e8", "schwarzschild-ks:M=0.15")])
def test_limits_between_forms(a, b):
    """Q = 0 is Schwarzschild, M = 0 is de Sitter, ℓ → ∞ (1e8: r²/ℓ² ≤ 1e-16) is Schwarzschild."""
    x = np.random.default_rng(3).uniform(-0.9, 0.9, (64, 4))
    np.testing.assert_allclose(parse_reference(a).metric(x), parse_reference(b).metric(x), rtol=1e-12, atol=1e-12)


SQ = math.sqrt(0.09 - 0.28**2)
SDS = _sds_roots(0.1, 0.9)


@pytest.mark.parametrize("name,kinds,radii,static,verdict", [
    ("btz:M=0.25,l=2", ["black_hole"], [1.0], [1.0], "black_hole"),
    ("btz-ef:M=0.5,l=1", ["black_hole"], [math.sqrt(0.5)], [math.sqrt(0.5)], "black_hole"),
    ("btz:M=-1", [], [], [], "no_horizon"),
    ("schwarzschild:M=0.15", ["black_hole"], [0.3], [0.3], "black_hole"),
    ("schwarzschild-pg:M=0.15", ["black_hole"], [0.3], [0.3], "black_hole"),
    ("schwarzschild-ks:M=0.2", ["black_hole"], [0.4], [0.4], "black_hole"),
    ("rn:M=0.3,Q=0.28", ["inner", "black_hole"], [0.3 - SQ, 0.3 + SQ], [0.3 - SQ, 0.3 + SQ], "charged_black_hole"),
    ("rn-ks:M=0.3,Q=0.28", ["inner", "black_hole"], [0.3 - SQ, 0.3 + SQ], [0.3 - SQ, 0.3 + SQ], "charged_black_hole"),
    ("rn:M=0.2,Q=0.2", ["black_hole"], [0.2], [], "black_hole"),  # extremal: G_tt = −(1 − M/r)² only touches 0
    ("rn-ks:M=0.2,Q=0.3", [], [], [], "no_horizon"),
    ("de-sitter:l=0.8", ["cosmological"], [0.8], [0.8], "cosmological_horizon"),
    ("de-sitter-pg:l=0.7,n=3", ["cosmological"], [0.7], [0.7], "cosmological_horizon"),
    ("sds:M=0.1,l=0.9", ["black_hole", "cosmological"], list(SDS), list(SDS), "black_hole_and_cosmological_horizon"),
    ("sds-ks:M=0.1,l=0.9", ["black_hole", "cosmological"], list(SDS), list(SDS), "black_hole_and_cosmological_horizon"),
    ("sds:M=0,l=0.9", ["cosmological"], [0.9], [0.9], "cosmological_horizon"),
    ("sds:M=0.2,l=0.9", [], [], [], "no_horizon"),  # 27M² > ℓ²: f < 0 for every r > 0
    ("minkowski:n=3", [], [], [], "no_horizon"),
])
def test_truth_of_the_spherical_forms(name, kinds, radii, static, verdict):
    ref = parse_reference(name)
    D = ref.dimension - 1
    n = np.random.default_rng(0).normal(size=(50, D))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    for t in (0.0, 0.7):  # static: the same on every slice
        tr = ref.truth(t)
        assert [h["kind"] for h in tr["horizons"]] == kinds and tr["verdict"] == verdict
        for surf, want in [*zip(tr["horizons"], radii), *zip(tr["static_limit"], static)]:
            np.testing.assert_array_equal(surf["centre"], np.zeros(D))
            np.testing.assert_allclose(surf["radius"](n), np.full(50, want), rtol=1e-13)
        assert len(tr["static_limit"]) == len(static)
    assert ref.time_dependent is False
    facts = json.loads(json.dumps(ref.facts()))
    assert facts["verdict"] == verdict and facts["dimension"] == D + 1 and facts["time_dependent"] is False
    assert [h["kind"] for h in facts["horizons"]] == kinds
    assert [h["r_median"] for h in facts["horizons"]] == pytest.approx(radii, rel=1e-13)
    assert [s["r_max"] for s in facts["static_limit"]] == pytest.approx(static, rel=1e-13)


def test_extremal_horizon_is_marked_degenerate():
    (h,) = parse_reference("rn:M=0.2,Q=0.2").truth()["horizons"]
    assert h["degenerate"] is True
    assert "degenerate" not in parse_reference("rn:M=0.3,Q=0.28").truth()["horizons"][1]


def test_facts_curvature_strings_are_the_closed_forms():
    facts = parse_reference("sds-ks:M=0.1,l=0.9").facts()
    names = {"M": M, "l": L, "r": r_sym, "Q": Q}
    assert zero(sp.sympify(facts["kretschmann"], locals=names) - (48 * M**2 / r_sym**6 + 24 / L**4))
    assert zero(sp.sympify(facts["ricci"], locals=names) - 12 / L**2)
    assert facts["g_tt_center"] is None and facts["regular_at_origin"] is False
    ds = parse_reference("de-sitter-pg").facts()
    assert ds["g_tt_center"] == -1.0 and ds["regular_at_origin"] is True


def test_radial_kinds_reads_the_sign_of_g_rr_outwards():
    """Outgoing Painlevé–Gullstrand Schwarzschild (B = −√(2M/r) < 0): g^{rr} = 1 − 2M/r goes − → +
    at 2M, a white hole; a + → − root with a − → + root outside it is inner, without one cosmological."""
    m = 0.15
    grr = lambda r: 1 - 2 * m / r  # noqa: E731
    assert radial_kinds([0.3], grr, lambda r: -math.sqrt(2 * m / r)) == [(0.3, "white_hole", False)]
    assert radial_kinds([0.3], grr, lambda r: math.sqrt(2 * m / r)) == [(0.3, "black_hole", False)]
    rn = lambda r: (1 - 0.1 / r) * (1 - 0.4 / r)  # noqa: E731  (+ inside 0.1, − between, + outside 0.4)
    assert radial_kinds([0.1, 0.4], rn, lambda r: 0.0) == [(0.1, "inner", False), (0.4, "black_hole", False)]
    ds = lambda r: 1 - r**2  # noqa: E731
    assert radial_kinds([1.0], ds, lambda r: 0.0) == [(1.0, "cosmological", False)]
    assert verdict_of(["white_hole"]) == "white_hole" and verdict_of([]) == "no_horizon"
    assert verdict_of(["black_hole", "cosmological"]) == "black_hole_and_cosmological_horizon"
    assert verdict_of(["inner", "black_hole"]) == "charged_black_hole" and verdict_of(["cosmological"]) == "cosmological_horizon"
