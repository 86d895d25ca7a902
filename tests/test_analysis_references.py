"""Symbolic references: closed-form horizons, centre values and curvature scalars in every
coordinate form; the Cartesian embedding against the (t, r, angles) form; the lambdified
sampler against the sympy Cartesian matrix; bad names and parameters."""

import math

import numpy as np
import pytest
import sympy as sp
import torch

from analysis.references import (PARAM_SYMBOLS, ReferenceError, cartesian_metric, derive, parse_reference,
                                 r_sym, spherical_metric)

torch.set_num_threads(1)
M, L, Q = PARAM_SYMBOLS["M"], PARAM_SYMBOLS["l"], PARAM_SYMBOLS["Q"]


def zero(e) -> bool:
    return sp.simplify(e) == 0


@pytest.mark.parametrize("form", ["btz", "btz-ef"])
def test_btz_closed_forms(form):
    der = derive(form, 3)
    assert len(der.horizons) == 1 and zero(der.horizons[0] - L * sp.sqrt(M))
    assert der.g_tt_roots == der.horizons
    assert zero(der.g_tt_center - M)
    assert zero(der.ricci + 6 / L**2)
    assert zero(der.kretschmann - 12 / L**4)


@pytest.mark.parametrize("form", ["schwarzschild", "schwarzschild-pg", "schwarzschild-ks"])
def test_schwarzschild_closed_forms(form):
    der = derive(form, 4)
    assert len(der.horizons) == 1 and zero(der.horizons[0] - 2 * M)
    assert der.g_tt_roots == der.horizons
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
                                           ("schwarzschild-pg", 4, {M: 0.15}), ("schwarzschild-ks", 4, {M: 0.15}),
                                           ("reissner-nordstrom", 4, {M: 0.3, Q: 0.28})])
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
                                  "schwarzschild-pg:M=0.15", "schwarzschild-ks:M=0.15", "rn:M=0.3,Q=0.28"])
def test_lambdified_metric_matches_sympy_cartesian(name):
    ref = parse_reference(name)
    d = ref.dimension
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.9, 0.9, (5, d))
    G = ref.metric(x)
    Gc, cc = cartesian_metric(ref.form, d)
    subs = {PARAM_SYMBOLS[k]: v for k, v in ref.params}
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
    assert parse_reference("schwarzschild-ks:M=0.15").name == "schwarzschild-ks:M=0.15"
    assert parse_reference("rn").form == "reissner-nordstrom"
    assert parse_reference("kerr-schild").form == "schwarzschild-ks"
    assert parse_reference("btz").values == {"M": 0.25, "l": 1.0}
    assert parse_reference("minkowski:n=3").dimension == 3


@pytest.mark.parametrize("text,fragment", [
    ("kerr:M=1", "unknown reference"), ("btz:Z=1", "no parameter 'Z'"), ("btz:M=abc", "cannot read 'abc'"),
    ("btz:M", "not key=value"), ("btz:l=0", "l > 0"), ("schwarzschild:M=-0.1", "M >= 0"),
    ("minkowski:n=2.5", "integer dimension"), ("btz:M=inf", "finite")])
def test_bad_reference_names(text, fragment):
    with pytest.raises(ReferenceError, match=fragment.replace("(", r"\(")):
        parse_reference(text)


def test_derivations_are_cached():
    derive("btz", 3)
    hits = derive.cache_info().hits
    derive("btz", 3)
    assert derive.cache_info().hits == hits + 1
