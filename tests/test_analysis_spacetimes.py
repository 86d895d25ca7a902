"""Closed-form spacetimes (analysis.spacetimes): limits to the spherical forms, second
implementations (BL pull-back by the literal Jacobian, boost matrices, Vaidya's v = t + r),
curvature from fourth-order finite differences of the metric against the closed forms,
Lorentzian signature of every form, the truth surfaces against their defining equations,
parameter errors, and sampling of time-dependent references."""

import json
import math

import numpy as np
import pytest
import torch
from scipy.optimize import brentq

from analysis.curvature import curvature_scalars
from analysis.reference_common import KINDS, VERDICTS, fact_directions
from analysis.references import FORMS, ReferenceError, parse_reference
from analysis.sampled import FieldError, grid_axes, sample_reference
from analysis.spacetimes import Spacetime

torch.set_num_threads(1)
RNG = np.random.default_rng(7)


def points(d: int, n: int, r_lo: float, r_hi: float, t: float | None = None, seed: int = 0) -> np.ndarray:
    """(n, d): times uniform in [−1, 1] (or t), spatial radii uniform in [r_lo, r_hi], random directions."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, d - 1))
    u *= (rng.uniform(r_lo, r_hi, n) / np.linalg.norm(u, axis=1))[:, None]
    tt = rng.uniform(-1, 1, n) if t is None else np.full(n, t)
    return np.concatenate([tt[:, None], u], 1)


def unit(n: int, D: int = 3, seed: int = 1) -> np.ndarray:
    u = np.random.default_rng(seed).normal(size=(n, D))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def fd_invariants(metric, x: np.ndarray, h: float = 2e-3) -> tuple[np.ndarray, np.ndarray]:
    """(R, K) at x: (P, d) from fourth-order central differences of metric (x ± h, ± 2h; mixed
    second derivatives as the first-derivative stencil applied twice), through
    analysis.curvature.curvature_scalars (itself tested against sympy)."""
    P, d = x.shape
    E = np.eye(d) * h
    w1 = [(-2, 1 / 12), (-1, -8 / 12), (1, 8 / 12), (2, -1 / 12)]
    g = metric(x)
    dg, ddg = np.empty((d, P, d, d)), np.empty((d, d, P, d, d))
    for a in range(d):
        dg[a] = sum(w * metric(x + k * E[a]) for k, w in w1) / h
        ddg[a, a] = (-metric(x + 2 * E[a]) + 16 * metric(x + E[a]) - 30 * g + 16 * metric(x - E[a])
                     - metric(x - 2 * E[a])) / (12 * h * h)
        for b in range(a):
            ddg[a, b] = ddg[b, a] = sum(wa * wb * metric(x + ka * E[a] + kb * E[b])
                                        for ka, wa in w1 for kb, wb in w1) / (h * h)
    return curvature_scalars(g, dg, ddg)


def grad_norm(G: np.ndarray, df: np.ndarray) -> np.ndarray:
    """g^{μν} ∂_μf ∂_νf with g^{μν} = np.linalg.inv(G): G (P, d, d), df (P, d)."""
    return np.einsum("pi,pij,pj->p", df, np.linalg.inv(G), df)


def fd_grad(f, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """∂_μ f: (P, d) by central differences of the scalar function f: (P, d) → (P,)."""
    return np.stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(x.shape[1])], -1)


def bl_r(x: np.ndarray, a: float) -> np.ndarray:
    """The Boyer–Lindquist radius at grid points x: (P, 4) from x²+y² = (r²+a²) sin²θ, z = r cos θ:
    r² = ½(w + √(w² + 4a²z²)), w = |x|² − a² (written here independently of the module)."""
    w = np.sum(x[:, 1:] ** 2, axis=1) - a * a
    return np.sqrt(0.5 * (w + np.sqrt(w * w + 4 * a * a * x[:, 3] ** 2)))


# ---------------------------------------------------------------- Kerr

def test_kerr_with_a_zero_is_schwarzschild():
    x = points(4, 200, 0.05, 0.95)
    np.testing.assert_allclose(parse_reference("kerr-ks:M=0.25,a=0").metric(x),
                               parse_reference("schwarzschild-ks:M=0.25").metric(x), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(parse_reference("kerr:M=0.25,a=0").metric(x),
                               parse_reference("schwarzschild:M=0.25").metric(x), rtol=1e-12, atol=1e-12)


def test_kerr_schild_vector_is_null_and_the_metric_has_unit_determinant():
    """G − η = H l⊗l with l_t = 1: l = (G − η)[t, :]/H, H = (G − η)[t, t]; l is null for η and for
    g = G⁻¹, det G = det η = −1, and l_i is the closed form of the module docstring."""
    M, a = 0.25, 0.1
    x = points(4, 100, 0.15, 0.95)
    G = parse_reference(f"kerr-ks:M={M},a={a}").metric(x)
    dG = G - np.diag([-1.0, 1, 1, 1])
    H = dG[:, 0, 0]
    l = dG[:, 0, :] / H[:, None]
    np.testing.assert_allclose(dG, H[:, None, None] * l[:, :, None] * l[:, None, :], rtol=1e-12, atol=1e-14)
    eta = np.diag([-1.0, 1, 1, 1])
    np.testing.assert_allclose(np.einsum("pi,ij,pj->p", l, eta, l), 0, atol=1e-13)
    np.testing.assert_allclose(grad_norm(G, l), 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(G), -1.0, rtol=1e-12)
    r = bl_r(x, a)
    X, Y, Z = x[:, 1], x[:, 2], x[:, 3]
    np.testing.assert_allclose(H, 2 * M * r**3 / (r**4 + a * a * Z * Z), rtol=1e-12)
    np.testing.assert_allclose(l[:, 1:], np.stack([(r * X + a * Y) / (r * r + a * a), (r * Y - a * X) / (r * r + a * a),
                                                   Z / r], -1), rtol=1e-11, atol=1e-13)


@pytest.mark.parametrize("form", ["kerr-ks", "kerr"])
def test_both_kerr_charts_are_the_same_spacetime(form):
    """The scalars r and cos θ = z/r of the grid point have g^{μν}∂r∂r = Δ/Σ and
    g^{μν}∂c∂c = sin²θ/Σ (BL g^{rr} = Δ/Σ, g^{θθ} = 1/Σ) in both charts."""
    M, a = 0.25, 0.1
    ref = parse_reference(f"{form}:M={M},a={a}")
    x = points(4, 60, 0.2, 0.95, seed=2)
    r = bl_r(x, a)
    keep = np.abs(r - (M + math.sqrt(M * M - a * a))) > 0.02  # the BL chart's g_rr diverges on the horizon
    x, r = x[keep], r[keep]
    G = ref.metric(x)
    c = x[:, 3] / r
    sig, delta = r * r + a * a * c * c, r * r - 2 * M * r + a * a
    np.testing.assert_allclose(grad_norm(G, fd_grad(lambda y: bl_r(y, a), x)), delta / sig, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(grad_norm(G, fd_grad(lambda y: y[:, 3] / bl_r(y, a), x)), (1 - c * c) / sig,
                               rtol=1e-7, atol=1e-9)


def test_kerr_boyer_lindquist_is_the_pullback_by_the_jacobian():
    """G = Jᵀ g_BL J with J = ∂(t, r, θ, φ)/∂(t, x, y, z), the inverse of the forward map's
    Jacobian x = √(r² + a²) sin θ cos φ, y = √(r² + a²) sin θ sin φ, z = r cos θ."""
    M, a = 0.25, 0.1
    x = points(4, 40, 0.6, 0.95, seed=3)
    r = bl_r(x, a)
    th, ph = np.arccos(x[:, 3] / r), np.arctan2(x[:, 2], x[:, 1])
    q, s, c = np.sqrt(r * r + a * a), np.sin(th), np.cos(th)
    sig, delta = r * r + a * a * c * c, r * r - 2 * M * r + a * a
    fwd = np.zeros((len(x), 4, 4))
    fwd[:, 0, 0] = 1
    fwd[:, 1, 1:] = np.stack([r / q * s * np.cos(ph), q * c * np.cos(ph), -q * s * np.sin(ph)], -1)
    fwd[:, 2, 1:] = np.stack([r / q * s * np.sin(ph), q * c * np.sin(ph), q * s * np.cos(ph)], -1)
    fwd[:, 3, 1:] = np.stack([c, -r * s, np.zeros_like(r)], -1)
    J = np.linalg.inv(fwd)
    g = np.zeros((len(x), 4, 4))
    g[:, 0, 0] = -(1 - 2 * M * r / sig)
    g[:, 0, 3] = g[:, 3, 0] = -2 * M * a * r * s * s / sig
    g[:, 1, 1], g[:, 2, 2] = sig / delta, sig
    g[:, 3, 3] = (r * r + a * a + 2 * M * a * a * r * s * s / sig) * s * s
    want = np.einsum("pai,pab,pbj->pij", J, g, J)
    np.testing.assert_allclose(parse_reference(f"kerr:M={M},a={a}").metric(x), want, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("form,r_lo", [("kerr-ks", 0.2), ("kerr", 0.62)])
def test_kerr_curvature_by_finite_differences(form, r_lo):
    """R = 0 and K = 48M² Re (r + ia cos θ)^{−6} (through the horizon in the Kerr–Schild chart)."""
    ref = parse_reference(f"{form}:M=0.25,a=0.1")
    x = points(4, 6, r_lo, 0.9, seed=4)
    R, K = fd_invariants(ref.metric, x)
    r = bl_r(x, 0.1)
    want = 48 * 0.25**2 * np.real((r + 1j * 0.1 * x[:, 3] / r) ** -6.0)
    np.testing.assert_allclose(ref.kretschmann(x), want, rtol=1e-12)
    np.testing.assert_allclose(K, want, rtol=1e-6)
    np.testing.assert_allclose(R, 0, atol=1e-6 * np.abs(want).max())
    np.testing.assert_array_equal(ref.ricci(x), np.zeros(len(x)))


def test_kerr_truth_surfaces():
    M, a = 0.25, 0.1
    ref = parse_reference(f"kerr-ks:M={M},a={a}")
    tr = ref.truth(0.3)
    assert [h["kind"] for h in tr["horizons"]] == ["black_hole", "inner"] and tr["verdict"] == "rotating_black_hole"
    n = fact_directions(3, 400)
    for h, r_h in zip(tr["horizons"], (M + math.sqrt(M * M - a * a), M - math.sqrt(M * M - a * a))):
        y = np.concatenate([np.zeros((len(n), 1)), h["radius"](n)[:, None] * n], 1)
        np.testing.assert_allclose(bl_r(y, a), r_h, rtol=1e-12)  # on the surface Δ = 0
    (sl,) = tr["static_limit"]
    R_sl = sl["radius"](n)
    y = np.concatenate([np.zeros((len(n), 1)), R_sl[:, None] * n], 1)
    np.testing.assert_allclose(ref.metric(y)[:, 0, 0], 0, atol=1e-11)  # G_tt = 0 on it …
    inside, outside = (ref.metric(np.concatenate([y[:, :1], f * y[:, 1:]], 1))[:, 0, 0] for f in (0.999, 1.001))
    assert np.all(inside > 0) and np.all(outside < 0)  # … and changes sign across it
    R_h = tr["horizons"][0]["radius"](n)
    assert np.all(R_h <= R_sl * (1 + 1e-12))
    poles, equator = np.array([[0, 0, 1.0], [0, 0, -1.0]]), unit(20, seed=5) * np.array([1, 1, 0])
    equator /= np.linalg.norm(equator, axis=1, keepdims=True)
    np.testing.assert_allclose(sl["radius"](poles), M + math.sqrt(M * M - a * a), rtol=1e-12)
    np.testing.assert_allclose(tr["horizons"][0]["radius"](poles), M + math.sqrt(M * M - a * a), rtol=1e-14)
    np.testing.assert_allclose(sl["radius"](equator), math.sqrt(4 * M * M + a * a), rtol=1e-12)  # BL r = 2M
    np.testing.assert_allclose(tr["horizons"][0]["radius"](equator), math.sqrt((M + math.sqrt(M * M - a * a))**2 + a * a),
                               rtol=1e-14)


def test_kerr_truth_at_the_edges_of_the_family():
    t0 = parse_reference("kerr:M=0.25,a=0").truth()
    assert [h["kind"] for h in t0["horizons"]] == ["black_hole"] and t0["verdict"] == "black_hole"
    np.testing.assert_allclose(t0["static_limit"][0]["radius"](unit(5)), 0.5, rtol=1e-15)
    ext = parse_reference("kerr-ks:M=0.2,a=-0.2").truth()
    assert [(h["kind"], h.get("degenerate")) for h in ext["horizons"]] == [("black_hole", True)]
    np.testing.assert_allclose(ext["horizons"][0]["radius"](np.array([[0, 0, 1.0]])), 0.2, rtol=1e-15)
    naked = parse_reference("kerr-ks:M=0.1,a=0.2").truth()
    assert naked == {"horizons": [], "static_limit": [], "verdict": "ergoregion"}


# ---------------------------------------------------------------- BTZ

def test_rotating_btz():
    M, J, l = 0.5, 0.4, 1.0
    x = points(3, 100, 0.1, 0.95)
    np.testing.assert_allclose(parse_reference("btz-rotating:M=0.5,J=0,l=1").metric(x),
                               parse_reference("btz-ef:M=0.5,l=1").metric(x), rtol=1e-13, atol=1e-13)
    ref = parse_reference(f"btz-rotating:M={M},J={J},l={l}")
    G = ref.metric(x)
    np.testing.assert_allclose(np.linalg.det(G), -1.0, rtol=1e-11)
    r = np.linalg.norm(x[:, 1:], axis=1)
    dr = np.concatenate([np.zeros((len(x), 1)), x[:, 1:] / r[:, None]], 1)
    np.testing.assert_allclose(grad_norm(G, dr), r * r / l**2 - M + J * J / (4 * r * r), rtol=1e-10, atol=1e-12)
    tr = ref.truth()
    root = math.sqrt(1 - (J / (M * l)) ** 2)
    r_p, r_m = math.sqrt(M * l * l / 2 * (1 + root)), math.sqrt(M * l * l / 2 * (1 - root))
    assert [h["kind"] for h in tr["horizons"]] == ["black_hole", "inner"] and tr["verdict"] == "rotating_black_hole"
    n = unit(30, D=2)
    np.testing.assert_allclose(tr["horizons"][0]["radius"](n), r_p, rtol=1e-14)
    np.testing.assert_allclose(tr["horizons"][1]["radius"](n), r_m, rtol=1e-14)
    np.testing.assert_allclose(tr["static_limit"][0]["radius"](n), math.sqrt(M) * l, rtol=1e-14)
    for rh in (r_p, r_m):  # g^{μν}∂r∂r = 0 on both horizons
        y = np.concatenate([np.zeros((30, 1)), rh * n], 1)
        np.testing.assert_allclose(grad_norm(ref.metric(y), np.concatenate([np.zeros((30, 1)), n], 1)), 0, atol=1e-12)
    xs = points(3, 5, 0.3, 0.9, seed=6)
    R, K = fd_invariants(ref.metric, xs)
    np.testing.assert_allclose(R, -6 / l**2, rtol=1e-6)
    np.testing.assert_allclose(K, 12 / l**4, rtol=1e-6)
    np.testing.assert_array_equal(ref.invariants(xs)[1], np.full(5, 12.0))


# ---------------------------------------------------------------- Vaidya

def test_vaidya_with_constant_mass_is_schwarzschild():
    """Ingoing EF Schwarzschild, −(1 − 2M/r)dv² + 2dv dr + r²dΩ², on the grid: G_tt = −(1 − 2M/r),
    G_ti = x̂_i, G_ij = δ_ij − x̂_i x̂_j (no dr² term); vaidya-ks with M0 = M1 is schwarzschild-ks."""
    x = points(4, 100, 0.05, 0.95)
    r = np.linalg.norm(x[:, 1:], axis=1)
    n = x[:, 1:] / r[:, None]
    want = np.zeros((len(x), 4, 4))
    want[:, 0, 0] = -(1 - 0.4 / r)
    want[:, 0, 1:] = want[:, 1:, 0] = n
    want[:, 1:, 1:] = np.eye(3) - n[:, :, None] * n[:, None, :]
    ref = parse_reference("vaidya:M0=0.2,M1=0.2")
    np.testing.assert_allclose(ref.metric(x), want, rtol=1e-14, atol=1e-15)
    assert not ref.time_dependent and ref.truth(0.4)["verdict"] == "black_hole"
    np.testing.assert_allclose(parse_reference("vaidya-ks:M0=0.2,M1=0.2").metric(x),
                               parse_reference("schwarzschild-ks:M=0.2").metric(x), rtol=1e-13, atol=1e-14)


def test_vaidya_kerr_schild_is_the_eddington_finkelstein_form_at_v_equal_t_plus_r():
    """(v, x) = (t + |x|, x): J = ∂(v, x)/∂(t, x) = [[1, x̂ᵀ], [0, I]], G_KS(t, x) = Jᵀ G_EF(t + r, x) J."""
    x = points(4, 100, 0.05, 0.95)
    r = np.linalg.norm(x[:, 1:], axis=1)
    J = np.tile(np.eye(4), (len(x), 1, 1))
    J[:, 0, 1:] = x[:, 1:] / r[:, None]
    xv = x.copy()
    xv[:, 0] += r
    want = np.einsum("pai,pab,pbj->pij", J, parse_reference("vaidya:M0=0.1,M1=0.3").metric(xv), J)
    np.testing.assert_allclose(parse_reference("vaidya-ks:M0=0.1,M1=0.3").metric(x), want, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("form", ["vaidya", "vaidya-ks"])
def test_vaidya_curvature_and_truth(form):
    M0, M1 = 0.15, 0.25
    ref = parse_reference(f"{form}:M0={M0},M1={M1}")
    alpha, beta = (M0 + M1) / 2, (M1 - M0) / 2
    assert ref.time_dependent
    x = points(4, 6, 0.3, 0.9, seed=8)
    r = np.linalg.norm(x[:, 1:], axis=1)
    v = x[:, 0] + (r if form == "vaidya-ks" else 0)
    want = 48 * (alpha + beta * v) ** 2 / r**6
    R, K = fd_invariants(ref.metric, x)
    np.testing.assert_allclose(ref.kretschmann(x), want, rtol=1e-13)
    np.testing.assert_allclose(K, want, rtol=1e-6)
    np.testing.assert_allclose(R, 0, atol=1e-6 * want.max())
    n = unit(40)
    for t in (-0.8, 0.0, 0.6):
        tr = ref.truth(t)
        assert [h["kind"] for h in tr["horizons"]] == ["black_hole"] and tr["verdict"] == "dynamical_black_hole"
        r_h = 2 * (alpha + beta * t) / (1 - 2 * beta) if form == "vaidya-ks" else 2 * (alpha + beta * t)
        np.testing.assert_allclose(tr["horizons"][0]["radius"](n), r_h, rtol=1e-14)
        np.testing.assert_allclose(tr["static_limit"][0]["radius"](n), r_h, rtol=1e-14)
        # the sphere is marginally trapped: g^{μν}∂r∂r = 1 − 2M(v)/r vanishes on it, > 0 outside, < 0 inside
        dr = np.concatenate([np.zeros((40, 1)), n], 1)
        for f, sign in ((1.0, 0), (1.05, 1), (0.95, -1)):
            y = np.concatenate([np.full((40, 1), t), f * r_h * n], 1)
            q = grad_norm(ref.metric(y), dr)
            assert np.all(np.abs(q) < 1e-12) if sign == 0 else np.all(np.sign(q) == sign)
            assert np.all(np.abs(ref.metric(y)[:, 0, 0]) < 1e-12) if sign == 0 else True


def test_vaidya_without_mass_on_a_slice_has_no_horizon():
    assert parse_reference("vaidya:M0=0,M1=0.2").truth(-1.0)["verdict"] == "no_horizon"
    assert parse_reference("vaidya-ks:M0=0.2,M1=0").truth(1.0)["horizons"] == []


# ---------------------------------------------------------------- boosted and isotropic Schwarzschild

def boost(v: float) -> np.ndarray:
    """Λ = ∂x'/∂x for t' = γ(t − vx), x' = γ(x − vt)."""
    g = 1 / math.sqrt(1 - v * v)
    L = np.eye(4)
    L[:2, :2] = [[g, -g * v], [-g * v, g]]
    return L


def test_boosted_schwarzschild_is_the_boosted_rest_frame_metric():
    M, v = 0.15, 0.3
    x = points(4, 100, 0.05, 0.95)
    np.testing.assert_allclose(parse_reference(f"schwarzschild-boosted:M={M},v=0").metric(x),
                               parse_reference(f"schwarzschild-ks:M={M}").metric(x), rtol=1e-13, atol=1e-14)
    L = boost(v)
    xp = x @ L.T
    want = np.einsum("ai,pab,bj->pij", L, parse_reference(f"schwarzschild-ks:M={M}").metric(xp), L)
    ref = parse_reference(f"schwarzschild-boosted:M={M},v={v}")
    np.testing.assert_allclose(ref.metric(x), want, rtol=1e-12, atol=1e-13)
    R, K = fd_invariants(ref.metric, points(4, 5, 0.4, 0.8, seed=9))
    xs = points(4, 5, 0.4, 0.8, seed=9)
    rp = np.linalg.norm((xs @ L.T)[:, 1:], axis=1)
    np.testing.assert_allclose(K, 48 * M * M / rp**6, rtol=1e-6)
    np.testing.assert_allclose(ref.kretschmann(xs), 48 * M * M / rp**6, rtol=1e-13)
    np.testing.assert_allclose(R, 0, atol=1e-6 * K.max())


def test_boosted_schwarzschild_truth():
    M, v = 0.15, 0.3
    g = 1 / math.sqrt(1 - v * v)
    ref = parse_reference(f"schwarzschild-boosted:M={M},v={v}")
    n = fact_directions(3, 200)
    for t in (-0.5, 0.0, 0.4):
        tr = ref.truth(t)
        assert tr["verdict"] == "dynamical_black_hole" and [h["kind"] for h in tr["horizons"]] == ["black_hole"]
        (h,), (sl,) = tr["horizons"], tr["static_limit"]
        np.testing.assert_array_equal(h["centre"], [v * t, 0, 0])
        R = h["radius"](n)
        np.testing.assert_allclose(R, 2 * M / np.sqrt(g * g * n[:, 0] ** 2 + n[:, 1] ** 2 + n[:, 2] ** 2), rtol=1e-14)
        y = np.concatenate([np.full((len(n), 1), t), h["centre"] + R[:, None] * n], 1)
        yp = y @ boost(v).T  # rest frame: on the horizon r' = 2M, and g^{μν}∂r'∂r' = 1 − 2M/r' = 0
        np.testing.assert_allclose(np.linalg.norm(yp[:, 1:], axis=1), 2 * M, rtol=1e-13)
        rp = lambda z: np.linalg.norm((z @ boost(v).T)[:, 1:], axis=1)  # noqa: E731
        np.testing.assert_allclose(grad_norm(ref.metric(y), fd_grad(rp, y)), 0, atol=1e-8)
        # a second implementation of the static limit: brentq on the metric's own G_tt along each ray
        c = h["centre"]
        gtt = lambda s, k: ref.metric(np.array([[t, *(c + s * n[k])]]))[0, 0, 0]  # noqa: E731
        want = [brentq(gtt, 1e-3, 5.0, args=(k,), xtol=1e-14) for k in range(0, len(n), 23)]
        np.testing.assert_allclose(sl["radius"](n[::23]), want, rtol=1e-11)
    ahead = tr["static_limit"][0]["radius"](np.array([[1.0, 0, 0]]))[0]
    assert ahead == pytest.approx((1 - v) / (1 + v) * 2 * M / g, rel=1e-14)  # inside the horizon, ahead of the hole


def test_isotropic_schwarzschild():
    """r = ρ(1 + M/2ρ)²: the areal radius √G_yy ρ and g_tt = −(1 − 2M/r) of Schwarzschild; the whole
    G is the static Schwarzschild metric pulled back by the radial map x ↦ x r(ρ)/ρ, on both sheets."""
    M = 0.15
    ref = parse_reference(f"schwarzschild-isotropic:M={M}")
    x = np.concatenate([points(4, 60, M / 2 + 0.01, 0.95), points(4, 60, 0.01, M / 2 - 0.01, seed=1)])
    rho = np.linalg.norm(x[:, 1:], axis=1)
    r = rho * (1 + M / (2 * rho)) ** 2
    G = ref.metric(x)
    np.testing.assert_allclose(np.sqrt(G[:, 2, 2]) * rho, r, rtol=1e-14)
    np.testing.assert_allclose(G[:, 0, 0], -(1 - 2 * M / r), rtol=1e-12, atol=1e-15)
    u = x[:, 1:] / rho[:, None]
    drdrho = (1 + M / (2 * rho)) * (1 - M / (2 * rho))
    J = np.zeros((len(x), 4, 4))  # ∂(t, X)/∂(t, x), X = x r/ρ
    J[:, 0, 0] = 1
    J[:, 1:, 1:] = (r / rho)[:, None, None] * (np.eye(3) - u[:, :, None] * u[:, None, :]) \
        + drdrho[:, None, None] * u[:, :, None] * u[:, None, :]
    X = np.concatenate([x[:, :1], u * r[:, None]], 1)
    want = np.einsum("pai,pab,pbj->pij", J, parse_reference(f"schwarzschild:M={M}").metric(X), J)
    scale = np.abs(want).max(axis=(1, 2), keepdims=True)  # ψ⁴ reaches ~5e3 near ρ = 0.01
    assert np.all(np.abs(G - want) <= 1e-12 * scale)
    xs = points(4, 5, 0.2, 0.8, seed=10)
    rs = np.linalg.norm(xs[:, 1:], axis=1) * (1 + M / (2 * np.linalg.norm(xs[:, 1:], axis=1))) ** 2
    R, K = fd_invariants(ref.metric, xs)
    np.testing.assert_allclose(K, 48 * M * M / rs**6, rtol=1e-6)
    np.testing.assert_allclose(ref.kretschmann(xs), 48 * M * M / rs**6, rtol=1e-13)
    tr = ref.truth()
    assert tr["verdict"] == "black_hole" and tr["static_limit"] == []
    np.testing.assert_allclose(tr["horizons"][0]["radius"](unit(9)), M / 2, rtol=1e-15)
    rho = np.linspace(0.02, 0.9, 500)  # the throat: r(ρ) is least at ρ = M/2, where G_tt touches 0 from below
    assert abs(rho[np.argmin(rho * (1 + M / (2 * rho)) ** 2)] - M / 2) < 0.9 / 500
    gtt = ref.metric(np.stack([np.zeros_like(rho), rho, 0 * rho, 0 * rho], 1))[:, 0, 0]
    assert np.all(gtt <= 0) and ref.metric(np.array([[0, M / 2, 0, 0]]))[0, 0, 0] == 0


# ---------------------------------------------------------------- every form

ALL = sorted(FORMS) + ["de-sitter:n=3", "de-sitter-pg:n=3", "minkowski:n=3", "kerr:a=-0.2", "btz-rotating:J=-0.5"]


@pytest.mark.parametrize("name", ALL)
def test_every_form_is_lorentzian_at_regular_points(name):
    ref = parse_reference(name)
    d = ref.dimension
    x = points(d, 200, 0.15, 0.95, seed=11)
    G = ref.metric(x)
    assert G.dtype == np.float64 and G.shape == (200, d, d) and np.all(np.isfinite(G))
    np.testing.assert_array_equal(G, np.swapaxes(G, 1, 2))
    assert np.all(np.linalg.det(G) < 0)
    assert np.all(np.sum(np.linalg.eigvalsh(G) < 0, axis=1) == 1)


@pytest.mark.parametrize("name", ALL)
def test_every_truth_and_facts_have_the_documented_format(name):
    ref = parse_reference(name)
    D = ref.dimension - 1
    n = unit(17, D=D)
    for t in (0.0, 0.5):
        tr = ref.truth(t)
        assert set(tr) == {"horizons", "static_limit", "verdict"} and tr["verdict"] in VERDICTS
        for s in tr["horizons"] + tr["static_limit"]:
            assert s["centre"].shape == (D,)
            rad = s["radius"](n)
            assert rad.shape == (17,) and np.all(np.isfinite(rad)) and np.all(rad > 0)
        assert all(h["kind"] in KINDS for h in tr["horizons"])
    facts = json.loads(json.dumps(ref.facts()))
    assert facts["name"] == ref.name and facts["verdict"] == ref.truth(0.0)["verdict"]
    assert facts["time_dependent"] == ref.time_dependent and facts["dimension"] == ref.dimension
    assert all(h["r_min"] <= h["r_median"] <= h["r_max"] for h in facts["horizons"] + facts["static_limit"])
    assert isinstance(ref.regular_at_origin, bool) and isinstance(facts["kretschmann"], str)


def test_expected_verdicts_of_the_defaults():
    want = {"kerr": "rotating_black_hole", "kerr-ks": "rotating_black_hole", "btz-rotating": "rotating_black_hole",
            "vaidya": "dynamical_black_hole", "vaidya-ks": "dynamical_black_hole",
            "schwarzschild-boosted": "dynamical_black_hole", "schwarzschild-isotropic": "black_hole",
            "de-sitter": "cosmological_horizon", "de-sitter-pg": "cosmological_horizon",
            "schwarzschild-de-sitter": "black_hole_and_cosmological_horizon",
            "schwarzschild-de-sitter-ks": "black_hole_and_cosmological_horizon",
            "reissner-nordstrom-ks": "charged_black_hole"}
    assert {k: parse_reference(k).truth()["verdict"] for k in want} == want
    assert all(isinstance(parse_reference(k), Spacetime) for k in want if k not in ("de-sitter", "de-sitter-pg")
               and not k.startswith(("schwarzschild-de-sitter", "reissner")))


@pytest.mark.parametrize("text,fragment", [
    ("kerr:M=-1", "M >= 0"), ("kerr-ks:b=1", "no parameter 'b'"), ("btz-rotating:J=0.6,M=0.5", r"\|J\| <= M\*l"),
    ("btz-rotating:l=0", "l > 0"), ("schwarzschild-boosted:v=1", r"\|v\| < 1"), ("vaidya:M0=-0.1", "M0 >= 0"),
    ("vaidya-ks:M0=0,M1=1.2", "M1 - M0 < 1"), ("schwarzschild-isotropic:M=-1", "M >= 0"),
    ("kerr:a=nan", "finite"), ("vaidya:M1", "not key=value")])
def test_bad_spacetime_parameters_are_one_line_errors(text, fragment):
    with pytest.raises(ReferenceError, match=fragment) as e:
        parse_reference(text)
    assert "\n" not in str(e.value)


# ---------------------------------------------------------------- sampling

def test_sampling_evaluates_every_slice_of_a_time_dependent_reference():
    ref = parse_reference("vaidya-ks:M0=0.1,M1=0.3")
    axes = grid_axes(4, resolution=8, slices=3, include_origin=False)
    sf = sample_reference(ref, axes, chunk=100)
    assert sf.meta["time_dependent"] is True and sf.meta["reference"] == ref.name
    x = np.array([[axes[0][k], axes[1][2], axes[2][5], axes[3][7]] for k in range(3)])
    np.testing.assert_array_equal(sf.G[:, 2, 5, 7], ref.metric(x))
    assert np.abs(sf.G[2] - sf.G[0]).max() > 1e-3  # the slices differ
    static = sample_reference(parse_reference("kerr-ks"), axes)
    assert static.meta["time_dependent"] is False and np.array_equal(static.G[0], static.G[2])
    xk = np.array([[0.0, axes[1][1], axes[2][3], axes[3][6]]])
    np.testing.assert_array_equal(static.G[1, 1, 3, 6], parse_reference("kerr-ks").metric(xk)[0])


def test_sampling_a_singular_node_is_a_one_line_error():
    with pytest.raises(FieldError, match=r"singular at \d+ grid node\(s\), first at r = 0, t = -1.*even --resolution"):
        sample_reference(parse_reference("vaidya"), grid_axes(4, resolution=5, slices=2))
    with pytest.raises(FieldError, match="kerr-ks:M=0.25,a=0.1 is singular"):  # the disc r = 0, z = 0, ρ < a
        sample_reference(parse_reference("kerr-ks"), grid_axes(4, box=(-0.05, 0.05), resolution=5, slices=1))
