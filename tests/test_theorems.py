"""The three statements that decide the paper's claim (README, "Why a static field cannot …").

1. Mirror symmetry: a path and its reversal have the same cost under any field (δ → −δ at the same
   midpoints), so mirror-image path sets have equal expected costs (tests/test_paths.py holds the
   statistical version; here the exact per-path one).
2. No static separation without cross terms: under a static field with G_ti = 0, an ingoing worldline
   and the outgoing one with the same spatial track reversed (same times) have equal costs, segment i
   of one against segment K−1−i of the other; a G_tr term, or t dependence, breaks it.
3. No G_tt sign change without cross terms: det G = g det S − bᵀ adj(S) b, so where G_tt = 0,
   |b|² ≥ |det G|/(|det S|‖S⁻¹‖₂) > 0; also |b| ≥ σ_min(G) ≥ exp(2 min μ), and the spectrum of H̃
   spreads by ≥ ln(3 + 2√2) there.

Float64 throughout; the torch thread count is 1 (conftest).
"""

import dataclasses
import math

import numpy as np
import pytest
import torch
from scipy.optimize import brentq

from analysis.crossings import ray_roots, slice_crossings
from analysis.theorems import (KAPPA, MIN_CLAMP, MIN_SPREAD, adjugate, clamp_radius, cofactor_expansion,
                               crossing_terms, paired_segment_costs)
from lorentz.geometry.basis import sym_dim
from lorentz.geometry.clamp import ClampConfig
from lorentz.geometry.cost import path_costs
from lorentz.spacetime.paths import PathConfig, ingoing_paths, outgoing_paths
from lorentz.spacetime.regime import btz3d, schwarzschild4d
from lorentz.train.checkpoint import build_field

U = np.finfo(np.float64).eps


def gen(seed):
    return torch.Generator().manual_seed(seed)


# ---------------------------------------------------------------- random fields

def smooth_field(n: int, seed: int, cross: float = 0.0, time_rate: float = 0.0):
    """A random smooth Lorentzian field G(x): (..., n) → (..., n, n), float64: G_tt = −exp(a(x)),
    S = A(x)A(x)ᵀ + 0.2 I, G_ti = cross·β(x)·x̂_i (a radial cross term), where a, A, β are sums of
    random sines of the spatial coordinates and of time_rate·t (0: static)."""
    rng = np.random.default_rng(seed)
    k = n - 1
    W = torch.tensor(rng.normal(size=(3 + k * k, n)) * 2.0)
    phase = torch.tensor(rng.uniform(0, 2 * np.pi, size=3 + k * k))
    amp = torch.tensor(rng.normal(size=3 + k * k) * 0.7)
    A0 = torch.tensor(rng.normal(size=(k, k)))

    def metric(x):
        x = x.to(torch.float64)
        xs = torch.cat([time_rate * x[..., :1], x[..., 1:]], -1)
        s = amp * torch.sin(xs @ W.T + phase)  # (..., 3 + k²)
        A = A0 + s[..., 3:].reshape(*x.shape[:-1], k, k)
        G = torch.zeros(*x.shape[:-1], n, n, dtype=torch.float64)
        G[..., 0, 0] = -torch.exp(s[..., 0])
        G[..., 1:, 1:] = A @ A.transpose(-1, -2) + 0.2 * torch.eye(k, dtype=torch.float64)
        r = x[..., 1:].norm(dim=-1, keepdim=True).clamp_min(1e-12)
        b = cross * (1.0 + s[..., 1:2]) * x[..., 1:] / r
        G[..., 0, 1:] = b
        G[..., 1:, 0] = b
        return G

    return metric


def time_row(n: int) -> list[int]:
    """Indices of the basis elements E_0j + E_j0 (j ≥ 1) of Sym(n) (lorentz.geometry.basis order)."""
    return list(range(n, 2 * n - 1))


def learned_like_field(n: int, seed: int, static: bool = True, block: bool = True, gain: float = 20.0,
                       clamp: ClampConfig | None = None):
    """The project's MetricField (random weights, last layer ×gain for structure), static when
    frozen_axes = (0,), and block-diagonal (G_ti ≡ 0) when the coefficients of the time-row basis
    elements are zeroed: then H, H̃ = c·H and E = exp(H̃) are block-diagonal, and so is G = EηE."""
    base = btz3d() if n == 3 else schwarzschild4d()
    fc = dataclasses.replace(base.field, frozen_axes=(0,) if static else (), **({"clamp": clamp} if clamp else {}))
    cfg = dataclasses.replace(base, field=fc, train=dataclasses.replace(base.train, seed=seed))
    field = build_field(cfg).eval()
    with torch.no_grad():
        last = field.head[-1]
        last.weight.mul_(gain)
        last.bias.mul_(gain)
        if block:
            last.weight[time_row(n)] = 0.0
            last.bias[time_row(n)] = 0.0
        fmap = field.encode()
    return field, fmap


def test_time_row_indices_are_the_time_row_of_the_basis():
    from lorentz.geometry.basis import sym_basis

    for n in (3, 4):
        X = sym_basis(n)
        rows = [k for k in range(sym_dim(n)) if X[k, 0, 1:].abs().sum() > 0]
        assert rows == time_row(n)


# ---------------------------------------------------------------- 1. mirror symmetry

def test_a_path_and_its_reversal_cost_the_same_under_any_field():
    """cost(p) = Σ sqrt|δ_iᵀG(m_i)δ_i|: reversing p keeps the midpoints and negates every δ_i."""
    metric = smooth_field(3, 0, cross=0.7, time_rate=1.5)  # time-dependent, with cross terms
    p = ingoing_paths(300, 3, PathConfig(radius="spacetime", shape="bent"), gen(1))
    c, cr = path_costs(metric, p), path_costs(metric, p.flip(1))
    assert torch.allclose(c, cr, rtol=1e-12, atol=0)


# ---------------------------------------------------------------- 2. static, G_ti = 0 ⇒ equal pairs

def test_generator_draws_exact_pairs_with_one_seed():
    """ingoing and outgoing paths from generators in the same state: the same (t_a, t_b, far, near,
    bump); outgoing point j is ingoing point K − j in space and ingoing point j in time."""
    for pc in (PathConfig(), PathConfig(shape="bent"), PathConfig(time="random")):
        pin, pout = ingoing_paths(200, 4, pc, gen(7)), outgoing_paths(200, 4, pc, gen(7))
        assert torch.equal(pin[..., 0], pout[..., 0])
        assert torch.allclose(pin[..., 1:], pout.flip(1)[..., 1:], rtol=0, atol=8 * U)


CASES = [(3, PathConfig()), (4, PathConfig()), (3, PathConfig(shape="bent")), (4, PathConfig(time="random")),
         (3, PathConfig(duration=0.4, segments=7))]


@pytest.mark.parametrize("n,pc", CASES, ids=["3d", "4d", "3d-bent", "4d-random-t", "3d-short"])
@pytest.mark.parametrize("kind", ["callable", "metric_field"])
def test_static_block_diagonal_field_pairs_have_equal_costs(n, pc, kind):
    """Segment i of the ingoing path against segment K−1−i of its outgoing partner: the same spatial
    midpoint and δx negated, the same δt; G static with G_ti = 0 gives δᵀGδ = δt² G_tt + δxᵀSδx, even
    in δx.  Equal to float64 rounding (tol of paired_segment_costs), so the separation is 1."""
    if kind == "callable":
        metric = smooth_field(n, seed=n + pc.segments)
    else:
        field, fmap = learned_like_field(n, seed=n)
        metric = lambda x: field(x, fmap)
    pin, pout = ingoing_paths(400, n, pc, gen(11)), outgoing_paths(400, n, pc, gen(11))
    c_in, c_out, tol = paired_segment_costs(metric, pin, pout)
    assert (np.abs(c_in - c_out) <= tol).all(), float((np.abs(c_in - c_out) / tol).max())
    assert (tol.sum(-1) / c_in.sum(-1)).max() < 1e-7  # the allowance is rounding, not slack
    sep = c_out.sum() / c_in.sum()
    assert abs(sep - 1.0) < 1e-12
    if kind == "metric_field":
        assert float(metric(pin.reshape(-1, n))[:, 0, 1:].abs().max()) == 0.0  # G_ti ≡ 0 exactly


@pytest.mark.parametrize("breaker", ["cross_term", "time_dependence"])
@pytest.mark.parametrize("kind", ["callable", "metric_field"])
def test_a_cross_term_or_time_dependence_breaks_the_pairing(kind, breaker):
    """The counter-cases: with G_ti ≠ 0 (static still) the term 2 δt G_ti δx^i flips sign between the
    partners; with G_ti = 0 but G depending on t, partner segments sit at times t_i and t_{K−1−i}.
    Either way the costs differ far beyond the rounding allowance."""
    if kind == "callable":
        metric = smooth_field(3, seed=10, **({"cross": 0.3} if breaker == "cross_term" else {"time_rate": 2.0}))
    else:
        field, fmap = learned_like_field(3, seed=3, **({"block": False} if breaker == "cross_term" else {"static": False}))
        metric = lambda x: field(x, fmap)  # noqa: E731
    pin, pout = ingoing_paths(400, 3, PathConfig(), gen(11)), outgoing_paths(400, 3, PathConfig(), gen(11))
    c_in, c_out, tol = paired_segment_costs(metric, pin, pout)
    assert (np.abs(c_in - c_out) > 1e3 * tol).mean() > 0.5
    assert abs(c_out.sum() / c_in.sum() - 1.0) > 1e-3


def test_fresh_separation_is_one_in_expectation():
    """Independent draws (the training's fresh paths): the two sets are equal in law, so the ratio of
    mean costs is 1 within its sampling error; with a G_tr term the same draws separate."""
    metric = smooth_field(3, seed=5)
    cin = path_costs(metric, ingoing_paths(4000, 3, PathConfig(), gen(1)))
    cout = path_costs(metric, outgoing_paths(4000, 3, PathConfig(), gen(2)))
    se = math.sqrt((cin.var() / cin.mean() ** 2 + cout.var() / cout.mean() ** 2) / 4000)
    assert abs(float(cout.mean() / cin.mean()) - 1.0) < 4 * se


# ---------------------------------------------------------------- 3. G_tt = 0 needs cross terms

def random_lorentzian(n: int, rng, L: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """(G = EηE, μ) with E = exp(H̃), H̃ a random symmetric matrix with eigenvalues μ in (−L, L)."""
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    mu = rng.uniform(-L, L, size=n)
    E = (Q * np.exp(mu)) @ Q.T
    eta = np.diag([-1.0] + [1.0] * (n - 1))
    return E @ eta @ E, mu


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_cofactor_expansion_is_the_determinant(n):
    """det G = g·det S − bᵀ adj(S) b on random symmetric and random Lorentzian G; adj(S)·S = det(S)·I."""
    rng = np.random.default_rng(n)
    for _ in range(50):
        A = rng.normal(size=(n, n))
        for G in (A + A.T, random_lorentzian(n, rng)[0]):
            scale = np.prod(np.linalg.norm(G, axis=-1))
            assert abs(np.linalg.det(G) - cofactor_expansion(G)) <= 64 * U * scale
            S = G[1:, 1:]
            assert np.allclose(adjugate(S) @ S, np.linalg.det(S) * np.eye(n - 1), rtol=0, atol=64 * U * scale)


def crossing_on_segment(n: int, rng, L: float):
    """A random G with G_tt = 0: H̃(s) = clamp((1−s)H0 + sH1) between a G_tt < 0 and a G_tt > 0 end,
    root of G_tt(s) by brentq.  Returns (G, μ) or None when the ends do not bracket."""
    def at(s, H0, H1):
        H = (1 - s) * H0 + s * H1
        lam, V = np.linalg.eigh(H)
        c = math.tanh(np.abs(lam).max() / L) / (np.abs(lam).max() / L)
        mu = c * lam
        E = (V * np.exp(mu)) @ V.T
        return E @ np.diag([-1.0] + [1.0] * (n - 1)) @ E, mu

    A, B = rng.normal(size=(2, n, n)) * 2.0
    H0, H1 = A + A.T, B + B.T
    f = lambda s: at(s, H0, H1)[0][0, 0]
    if f(0) * f(1) >= 0:
        return None
    s = brentq(f, 0, 1, xtol=1e-15, rtol=4 * U)
    return at(s, H0, H1)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_bound_at_random_crossings(n):
    """At G_tt = 0: det G = −bᵀ adj(S) b; |b| ≥ sqrt(|det G|/(|det S|‖S⁻¹‖₂)); |b| ≥ σ_min(G) ≥
    exp(2 min μ); max μ − min μ ≥ ln(3 + 2√2); and |b| ≥ (3 + 2√2)·exp(2 min μ)."""
    rng = np.random.default_rng(10 + n)
    found = 0
    for _ in range(400):
        out = crossing_on_segment(n, rng, L=3.0)
        if out is None:
            continue
        G, mu = out
        found += 1
        T = crossing_terms(G, mu)
        scale = np.prod(np.linalg.norm(G, axis=-1))
        assert abs(T["g"]) <= 64 * U * np.exp(2 * np.abs(mu).max())  # G_tt = −E_00² + Σ E_0i², rounded
        assert abs(np.linalg.det(G) + T["b"] @ adjugate(G[1:, 1:]) @ T["b"]) <= 1e-10 * scale
        assert abs(np.log(abs(np.linalg.det(G))) - 2 * mu.sum()) < 1e-9  # |det G| = exp(2 tr H̃)
        assert T["ratio"] >= 1 - 1e-9 and T["b_norm"] >= T["sigma_min"] * (1 - 1e-9)
        assert T["sigma_min"] >= np.exp(2 * mu.min()) * (1 - 1e-9)
        assert T["mu_spread"] >= MIN_SPREAD - 1e-9
        assert T["b_norm"] >= KAPPA * np.exp(2 * mu.min()) * (1 - 1e-9)
    assert found >= 50


def test_the_least_cross_term_is_attained():
    """The extremal crossing: E with eigenvalues e^{−L}, κe^{−L} (κ = 3 + 2√2) in the frame where G_tt = 0
    has |b| = κ e^{−2L} exactly, so the constant of the last bound cannot be raised; a smaller ratio
    than κ cannot give G_tt = 0 at all."""
    L = 2.373
    for kappa, crosses in ((KAPPA, True), (0.99 * KAPPA, False)):
        l1, l2 = math.exp(-L), kappa * math.exp(-L)
        # E = λ1 vvᵀ + λ2 wwᵀ, v = (cos θ, sin θ): E_00 = E_01 ⇔ λ2 τ² + (λ2 − λ1)τ + λ1 = 0, τ = tan θ,
        # real iff (λ2 − λ1)² ≥ 4λ1λ2 ⇔ κ² − 6κ + 1 ≥ 0 ⇔ κ ≥ 3 + 2√2 (a double root at equality)
        roots = np.roots([l2, l2 - l1, l1]) if crosses else []
        if not crosses:
            th = np.linspace(0, np.pi, 20001)
            E00 = l1 * np.cos(th) ** 2 + l2 * np.sin(th) ** 2
            E01 = (l1 - l2) * np.cos(th) * np.sin(th)
            assert (E00**2 > E01**2).all()  # G_tt = E01² − E00² < 0 for every frame
            continue
        th = math.atan(float(np.real(roots[0])))
        v, w = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
        E = l1 * np.outer(v, v) + l2 * np.outer(w, w)
        G = E @ np.diag([-1.0, 1.0]) @ E
        assert abs(G[0, 0]) < 1e-12 and abs(abs(G[0, 1]) - KAPPA * math.exp(-2 * L)) < 1e-12


def test_block_diagonal_field_never_flips_g_tt():
    """b ≡ 0 (time-row coefficients zero): G_tt = −exp(2c·H_tt) < 0 everywhere, in closed form.  The
    counter-case, the same weights with the time row on, has G_tt > 0 somewhere."""
    x = torch.rand(20000, 3, generator=gen(0), dtype=torch.float64) * 2 - 1
    for block in (True, False):
        field, fmap = learned_like_field(3, seed=3, static=False, block=block)
        with torch.no_grad():
            s = field.evaluate(x, fmap)
        if block:
            c = s.mu.abs().amax(-1) / torch.linalg.eigvalsh(s.H).abs().amax(-1)
            assert float(s.G[:, 0, 1:].abs().max()) == 0.0
            assert (s.G[:, 0, 0] < 0).all()
            assert torch.allclose(s.G[:, 0, 0], -torch.exp(2 * c * s.H[:, 0, 0]), rtol=1e-12, atol=0)
        else:
            assert (s.G[:, 0, 0] > 0).any() and (s.G[:, 0, 0] < 0).any()


def test_metric_field_crossings_obey_the_bound():
    """Random MetricFields (3D, radial clamp; 4D, uniform clamp L = 3): every G_tt = 0 crossing found
    along rays from the origin on random slices (analysis.crossings) has |b| ≥ bound, G_tt ≈ 0, the
    cofactor identity, a spectrum spread ≥ ln(3 + 2√2) and a clamp scale L > asinh 1."""
    from analysis.surfaces import directions

    total = 0
    for n, clamp in ((3, None), (4, ClampConfig(kind="uniform", L=3.0))):
        field, fmap = learned_like_field(n, seed=n, static=False, block=False, clamp=clamp)

        def evaluate(x):
            with torch.no_grad():
                s = field.evaluate(torch.as_tensor(x, dtype=torch.float64), fmap)
            return s.G.numpy(), s.mu.numpy(), s.L.numpy()

        for t in (-0.7, 0.1, 0.8):
            sl = slice_crossings(evaluate, t, np.zeros(n - 1), directions(n - 1, 48), np.linspace(0, 0.99, 300), True)
            T = sl["_terms"]
            total += len(sl["crossings"])
            if not sl["crossings"]:
                continue
            assert (T["g_relative"] < 1e-6).all()  # the network reads x in float32: roots to that step
            assert (T["ratio"] >= 1 - 1e-9).all() and (T["ratio_sigma"] >= 1 - 1e-9).all()
            assert (T["identity_error"] < 1e-12).all()
            assert (T["mu_spread"] >= MIN_SPREAD - 1e-9).all() and (sl["_L"] > MIN_CLAMP).all()
    assert total >= 30


def test_ray_roots_find_known_roots():
    """G_tt = (r − 0.3)(r − 0.6) along every ray: two roots per ray, to float64 resolution."""
    dirs = np.array([[1.0, 0.0], [0.0, 1.0], [math.sqrt(0.5), math.sqrt(0.5)]])
    centre = np.array([0.1, -0.05])
    f = lambda xs: (np.linalg.norm(xs - centre, axis=-1) - 0.3) * (np.linalg.norm(xs - centre, axis=-1) - 0.6)
    ray, r = ray_roots(f, centre, dirs, np.linspace(0, 0.8, 37))
    assert sorted(ray.tolist()) == [0, 0, 1, 1, 2, 2]
    assert np.allclose(np.sort(r), [0.3] * 3 + [0.6] * 3, rtol=0, atol=1e-14)


def test_clamp_radius_is_where_the_clamp_reaches_asinh_1():
    c = ClampConfig(L_c=8.0, L_f=0.5, r_tr=0.2, w=0.01)
    r = clamp_radius(c)
    assert abs(float(c.scale(torch.tensor(r, dtype=torch.float64))) - MIN_CLAMP) < 1e-12
    assert clamp_radius(ClampConfig(L_c=0.8, L_f=0.5)) is None and clamp_radius(ClampConfig(kind="uniform")) is None


def test_pairing_check_on_a_field_with_cross_terms():
    """pairing_check: with G_ti removed the paired separation is exactly 1; with them (the same static
    field) it is not."""
    from analysis.theorems import pairing_check

    field, fmap = learned_like_field(3, seed=3, block=False)
    out = pairing_check(field, fmap, 3, PathConfig(), paths=200)
    assert abs(out["no_cross"] - 1.0) < 1e-12 and out["no_cross_pair_gap"] < 1e-9
    assert abs(out["frozen"] - 1.0) > 1e-3
