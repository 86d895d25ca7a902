"""Sympy machinery for the static spherically symmetric references: the (t, r, angles) metric
of an (A, B, C) form and its curvature scalars.

    ds² = A(r) dt² + 2 B(r) dt dr + C(r) dr² + r² dΩ²_{d−2}
"""

from __future__ import annotations

import itertools

import sympy as sp

r_sym = sp.Symbol("r", positive=True)
t_sym = sp.Symbol("t", real=True)


def spherical_metric(A: sp.Expr, B: sp.Expr, C: sp.Expr, d: int) -> tuple[sp.Matrix, list[sp.Symbol]]:
    """The (t, r, angles) metric: (d, d) sympy Matrix and its coordinates."""
    angles = list(sp.symbols(f"theta1:{d - 1}", real=True))
    coords = [t_sym, r_sym] + angles
    g = sp.zeros(d, d)
    g[0, 0], g[0, 1], g[1, 0], g[1, 1] = A, B, B, C
    factor = r_sym**2
    for k, th in enumerate(angles):  # r² dΩ²: dθ₁² + sin²θ₁ dθ₂² + …
        g[2 + k, 2 + k] = factor
        factor = factor * sp.sin(th) ** 2
    return g, coords


def curvature_scalars(g: sp.Matrix, coords: list[sp.Symbol]) -> tuple[sp.Expr, sp.Expr]:
    """(Ricci scalar R, Kretschmann scalar K) of the metric g: (n, n) in the given coordinates.

    Γ^a_bc = ½ g^{ad}(∂_b g_dc + ∂_c g_db − ∂_d g_bc),
    R^a_bcd = ∂_c Γ^a_db − ∂_d Γ^a_cb + Γ^a_ce Γ^e_db − Γ^a_de Γ^e_cb,
    R = g^{bd} R^a_bad,   K = R_abcd R^abcd.
    """
    n = len(coords)
    simp = sp.cancel
    gi = g.inv().applyfunc(simp)
    dg = [[[sp.diff(g[b, c], coords[a]) for c in range(n)] for b in range(n)] for a in range(n)]
    gam = [[[simp(sum(gi[a, e] * (dg[c][e][b] + dg[b][e][c] - dg[e][b][c]) for e in range(n) if gi[a, e] != 0) / 2)
             for c in range(n)] for b in range(n)] for a in range(n)]
    riem: dict[tuple[int, int, int, int], sp.Expr] = {}
    for a, b, c, d in itertools.product(range(n), repeat=4):
        if c >= d:
            continue
        v = (sp.diff(gam[a][d][b], coords[c]) - sp.diff(gam[a][c][b], coords[d])
             + sum(gam[a][c][e] * gam[e][d][b] - gam[a][d][e] * gam[e][c][b] for e in range(n)))
        v = simp(v)
        if v != 0:
            riem[(a, b, c, d)], riem[(a, b, d, c)] = v, -v
    ricci = sp.zeros(n, n)
    for (a, b, c, d), v in riem.items():
        if a == c:
            ricci[b, d] += v
    R = sp.simplify(sum(gi[b, d] * ricci[b, d] for b in range(n) for d in range(n)))
    low: dict = {}
    for (e, b, c, d), v in riem.items():
        for a in range(n):
            if g[a, e] != 0:
                low[(a, b, c, d)] = low.get((a, b, c, d), 0) + g[a, e] * v
    up: dict = {}
    for (a, f, h, k), v in riem.items():
        for b, c, d in itertools.product(range(n), repeat=3):
            w = gi[b, f] * gi[c, h] * gi[d, k]
            if w != 0:
                up[(a, b, c, d)] = up.get((a, b, c, d), 0) + w * v
    K = sp.simplify(sum(v * up.get(key, 0) for key, v in low.items()))
    return R, K
