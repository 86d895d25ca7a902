"""The statements that decide the paper's claim, as functions (numpy, float64).

Conventions: signature (−, +, …, +), time first; G = E η E with E = exp(H̃) symmetric, the
eigenvalues μ of H̃ within (−L, L) (the Cartan clamp), so |det G| = exp(2 tr H̃) = exp(2 Σ μ).
Write G = [[g, bᵀ], [b, S]]: g = G_tt, b = G_ti (n−1,), S the spatial block (n−1, n−1).

* Cofactor expansion along the time row and column (exact for every S, singular or not):
      det G = g·det S − bᵀ adj(S) b,
  so where g = 0, det G = −bᵀ adj(S) b, and adj(S) = det(S)·S⁻¹ gives
      |det G| ≤ ‖adj S‖₂ |b|² = |det S| ‖S⁻¹‖₂ |b|²,   |b| ≥ sqrt(|det G| / (|det S| ‖S⁻¹‖₂)).
  A field with |det G| > 0 therefore cannot have g = 0 and b = 0 at one point.
* Where g = 0, G e_0 = (0, b), so |b| = |G e_0| ≥ σ_min(G) = 1/‖E⁻¹ η E⁻¹‖₂ ≥ exp(2 min μ) > exp(−2L).
* Where g = 0, with λ the eigenvalues of E and p_k = (e_0·u_k)² their weights in e_0: g = 0 reads
  Σ p λ² = 2 (Σ p λ)², which by Kantorovich's inequality (Σpλ²/(Σpλ)² ≤ (1+κ)²/(4κ), κ = λmax/λmin)
  needs κ ≥ 3 + 2√2: max μ − min μ ≥ ln(3 + 2√2) = 2 asinh 1 ≈ 1.763.  So G_tt cannot vanish where
  the clamp bound is L ≤ asinh 1 ≈ 0.881.  With two eigenvalues λ1 < λ2 in play (b in one plane)
  |b| = λ1·λ2 ≥ (3 + 2√2) exp(−2L): the smallest cross term a crossing can have under the clamp
  (a numerical minimisation over all spectra and frames in n = 2, 3, 4 finds the same value).
"""

from __future__ import annotations

import math

import numpy as np

KAPPA = 3.0 + 2.0 * math.sqrt(2.0)  # the least eigenvalue ratio of E at a G_tt = 0 point
MIN_SPREAD = math.log(KAPPA)  # = 2 asinh(1): the least max μ − min μ there
MIN_CLAMP = math.asinh(1.0)  # G_tt = 0 needs L > asinh 1 ≈ 0.8814


def blocks(G: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(g (...), b (..., n−1), S (..., n−1, n−1)) of G: (..., n, n)."""
    G = np.asarray(G, dtype=np.float64)
    return G[..., 0, 0], G[..., 0, 1:], G[..., 1:, 1:]


def adjugate(S: np.ndarray) -> np.ndarray:
    """adj(S): (..., k, k), the transposed cofactor matrix, from the (k−1)-minors themselves (so it is
    defined for a singular S too; adj of a 1 × 1 matrix is 1)."""
    S = np.asarray(S, dtype=np.float64)
    k = S.shape[-1]
    out = np.empty_like(S)
    if k == 1:
        out[...] = 1.0
        return out
    idx = np.arange(k)
    for i in range(k):
        for j in range(k):
            minor = S[..., idx != i, :][..., :, idx != j]
            out[..., j, i] = (-1.0) ** (i + j) * np.linalg.det(minor)
    return out


def cofactor_expansion(G: np.ndarray) -> np.ndarray:
    """g·det S − bᵀ adj(S) b: (...) for G: (..., n, n); equals det G."""
    g, b, S = blocks(G)
    return g * np.linalg.det(S) - np.einsum("...i,...ij,...j->...", b, adjugate(S), b)


def crossing_terms(G: np.ndarray, mu: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The quantities of the G_tt = 0 theorem at points where G_tt ≈ 0: G (..., n, n), μ (..., n) the
    eigenvalues of H̃ (optional; then |det G| = exp(2 Σ μ), else |det G| numerically).

    Keys (each (...) unless said): g, g_relative (|g|/max|G_μν|), b (..., n−1), b_norm, det_G, det_G_numeric, det_S, inv_S_norm
    (‖S⁻¹‖₂ = 1/σ_min(S)), bound (sqrt(|det G|/(|det S|‖S⁻¹‖₂)), ratio (|b|/bound ≥ 1), sigma_min
    (σ_min(G), also ≤ |b|), ratio_sigma (|b|/σ_min(G)), identity_error (|det G − g det S + bᵀ adj S b|
    relative to Hadamard's bound ∏‖G_μ·‖ on |det G|, the scale of its rounding), mu_spread (max μ − min μ, ≥ ln(3+2√2) at a crossing) when μ is given."""
    G = np.asarray(G, dtype=np.float64)
    g, b, S = blocks(G)
    det_num = np.linalg.det(G)
    det_G = np.exp(2.0 * np.asarray(mu, dtype=np.float64).sum(-1)) if mu is not None else np.abs(det_num)
    sv_S = np.linalg.svd(S, compute_uv=False)
    det_S = np.abs(np.linalg.det(S))
    inv_S = 1.0 / sv_S[..., -1]
    bound = np.sqrt(det_G / (det_S * inv_S))
    b_norm = np.linalg.norm(b, axis=-1)
    sigma_min = np.linalg.svd(G, compute_uv=False)[..., -1]
    out = {"g": g, "g_relative": np.abs(g) / np.abs(G).max((-1, -2)), "b": b, "b_norm": b_norm, "det_G": det_G, "det_G_numeric": det_num, "det_S": det_S,
           "inv_S_norm": inv_S, "bound": bound, "ratio": b_norm / bound, "sigma_min": sigma_min,
           "ratio_sigma": b_norm / sigma_min,
           "identity_error": np.abs(det_num - cofactor_expansion(G)) / np.prod(np.linalg.norm(G, axis=-1), axis=-1)}
    if mu is not None:
        mu = np.asarray(mu, dtype=np.float64)
        out["mu_spread"] = mu.max(-1) - mu.min(-1)
    return out


def clamp_limits(L: float) -> dict[str, float]:
    """What the clamp bound L (|μ| < L) allows at a G_tt = 0 point: the proven floor exp(−2L) of |b|,
    the two-plane minimum (3 + 2√2)·exp(−2L), and whether L exceeds asinh 1 at all."""
    return {"L": float(L), "b_floor": math.exp(-2.0 * L), "b_min": KAPPA * math.exp(-2.0 * L),
            "crossing_possible": bool(L > MIN_CLAMP), "min_spread": MIN_SPREAD}


def clamp_radius(clamp, L: float = MIN_CLAMP) -> float | None:
    """The spatial radius where a radial clamp L(r) = L_f + (L_c − L_f)·σ((r_tr − r)/w) equals L (by
    default asinh 1: no G_tt = 0 crossing lies outside it); None when L(r) never takes the value."""
    if clamp.kind != "radial":
        return None
    s = (L - clamp.L_f) / (clamp.L_c - clamp.L_f) if clamp.L_c > clamp.L_f else float("nan")
    if not 0.0 < s < 1.0:
        return None
    return float(clamp.r_tr - clamp.w * math.log(s / (1.0 - s)))


def paired_segment_costs(metric, paths_in, paths_out) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(c_in (P, K), c_out (P, K) with its segments reversed, tol (P, K)) for paths drawn in pairs (the
    project's generator with the same seed: outgoing path p is ingoing path p with its spatial track
    reversed and the same times).  metric: (..., n) tensor → (..., n, n).  Under a static field with
    G_ti = 0, c_in[p, i] = c_out[p, K−1−i] exactly; tol is the float64 rounding allowance
    2¹⁰·u·(|δ|ᵀ|G||δ|)/sqrt(|δᵀGδ| + ε): the two paths' points agree only to a few ulp (linspace is not
    exactly symmetric), so each quadratic form agrees to a few u·|δ|ᵀ|G||δ| and the square root
    divides that by 2·sqrt(|q| + ε)."""
    import torch

    from lorentz.geometry.cost import midpoints_and_steps, segment_costs

    m_in, d_in = midpoints_and_steps(torch.as_tensor(paths_in, dtype=torch.float64))
    m_out, d_out = midpoints_and_steps(torch.as_tensor(paths_out, dtype=torch.float64))
    with torch.no_grad():
        G_in = metric(m_in)
        c_in = segment_costs(G_in, d_in)
        c_out = segment_costs(metric(m_out), d_out).flip(-1)
        scale = torch.einsum("...i,...ij,...j->...", d_in.abs(), G_in.abs(), d_in.abs())
        tol = 2.0**10 * torch.finfo(torch.float64).eps * scale / c_in  # c_in = sqrt(|q| + ε)
    return c_in.numpy(), c_out.numpy(), tol.numpy()


def pairing_check(field, fmap, n: int, path_cfg, paths: int = 256, seed: int = 0) -> dict:
    """Statement 2 on a learned field: the separation mean(out)/mean(in) of paired fresh worldlines
    (one seed for both sets: outgoing p = ingoing p with its spatial track reversed) under the field
    frozen at t = 0, G(0, x) (its static part; the field itself when it is static), and under that
    field with its cross terms b = G_ti edited: all removed (the theorem: exactly 1), only the radial
    part b·r̂ kept, only the tangential part b − (b·r̂)r̂ kept.  field: a MetricField, fmap its feature
    map, path_cfg the run's PathConfig.  Returns {paths, frozen, no_cross, radial_only, tangential_only,
    no_cross_pair_gap (max relative |c_out − c_in| per pair without cross terms)}."""
    import torch

    from lorentz.geometry.cost import path_costs
    from lorentz.spacetime.paths import ingoing_paths, outgoing_paths

    pin = ingoing_paths(paths, n, path_cfg, torch.Generator().manual_seed(seed))
    pout = outgoing_paths(paths, n, path_cfg, torch.Generator().manual_seed(seed))

    def metric(keep: str):
        def G_of(x):
            x = x.clone()
            x[..., 0] = 0.0
            G = field(x, fmap).clone()
            if keep == "all":
                return G
            b = G[..., 0, 1:]
            rhat = x[..., 1:] / x[..., 1:].norm(dim=-1, keepdim=True).clamp_min(1e-300)
            radial = (b * rhat).sum(-1, keepdim=True) * rhat
            b = {"none": torch.zeros_like(b), "radial": radial, "tangential": b - radial}[keep]
            G[..., 0, 1:] = b
            G[..., 1:, 0] = b
            return G
        return G_of

    out = {"paths": paths}
    with torch.no_grad():
        for key, keep in (("frozen", "all"), ("no_cross", "none"), ("radial_only", "radial"),
                          ("tangential_only", "tangential")):
            c_in, c_out = path_costs(metric(keep), pin), path_costs(metric(keep), pout)
            out[key] = float(c_out.mean() / c_in.mean())
            if keep == "none":
                out["no_cross_pair_gap"] = float(((c_out - c_in).abs() / c_in).max())
    return out


def least_cross_term(n: int, L: float, trace_floor: float | None = 0.0, starts: int = 40, seed: int = 0) -> dict:
    """Numerically, the least |b| at a G_tt = 0 point over all H̃ with eigenvalues in [−L, L] (and tr H̃ ≥
    trace_floor: the project's t_0 > 0 makes tr H̃ > 0, so |det G| > 1; None: no trace condition).
    SLSQP from ``starts`` random frames and spectra; H̃ = Q diag(μ) Qᵀ, Q = expm(skew).  Returns
    {n, L, b_min, mu (at the minimum), det_G, G (n × n), kappa_bound (3+2√2)e^{−2L}}."""
    from scipy.linalg import expm
    from scipy.optimize import minimize

    eta = np.diag([-1.0] + [1.0] * (n - 1))
    iu = np.triu_indices(n, 1)

    def parts(p):
        A = np.zeros((n, n))
        A[iu] = p[n:]
        Q = expm(A - A.T)
        mu = L * np.tanh(p[:n])
        E = (Q * np.exp(mu)) @ Q.T
        return E @ eta @ E, mu

    rng = np.random.default_rng(seed)
    best = None
    cons = [{"type": "eq", "fun": lambda p: parts(p)[0][0, 0]}]
    if trace_floor is not None:
        cons.append({"type": "ineq", "fun": lambda p: parts(p)[1].sum() - trace_floor})
    for _ in range(starts):
        p0 = rng.normal(size=n + len(iu[0])) * 1.5
        r = minimize(lambda p: np.log(np.sum(parts(p)[0][0, 1:] ** 2)), p0, constraints=cons, method="SLSQP",
                     options={"maxiter": 500, "ftol": 1e-13})
        G, mu = parts(r.x)
        ok = abs(G[0, 0]) < 1e-9 * np.abs(G).max() and (trace_floor is None or mu.sum() >= trace_floor - 1e-9)
        if ok and (best is None or r.fun < best[0]):
            best = (r.fun, mu, G)
    if best is None:
        return {"n": n, "L": L, "b_min": None}
    return {"n": n, "L": float(L), "b_min": float(np.exp(best[0] / 2)), "mu": best[1].tolist(),
            "det_G": float(np.exp(2 * best[1].sum())), "G": best[2].tolist(), "kappa_bound": KAPPA * math.exp(-2 * L)}
