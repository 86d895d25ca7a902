"""Analytic reference spacetimes in sympy, in several coordinate forms, and their sampling.

Every reference here is static and spherically symmetric, written in coordinates
(t, r, angles) as

    ds² = A(r) dt² + 2 B(r) dt dr + C(r) dr² + r² dΩ²_{d−2},

and on the Cartesian grid (t, x¹, …, x^{d−1}) of the toolkit, with r = |x| and x̂ = x/r, as

    G_tt = A,   G_ti = B x̂_i,   G_ij = C x̂_i x̂_j + (δ_ij − x̂_i x̂_j)

(since dr = x̂·dx and r² dΩ² = |dx|² − dr²).  The forms:

  name                  d  A               B              C                 parameters
  btz                   3  −(r²/ℓ² − M)    0              1/(r²/ℓ² − M)     M, l
  btz-ef                3  −(r²/ℓ² − M)    1              0                 M, l   (ingoing Eddington–Finkelstein)
  schwarzschild         4  −(1 − 2M/r)     0              1/(1 − 2M/r)      M
  schwarzschild-pg      4  −(1 − 2M/r)     √(2M/r)        1                 M      (Painlevé–Gullstrand)
  schwarzschild-ks      4  −(1 − 2M/r)     2M/r           1 + 2M/r          M      (Kerr–Schild, ingoing)
  reissner-nordstrom    4  −f, f = 1 − 2M/r + Q²/r²   0   1/f               M, Q
  minkowski             n  −1              0              1                 n (dimension, default 4)

From the (t, r, angles) form sympy derives, once per form (``functools.lru_cache``): the
horizon radii (positive roots of g^{rr} = A/(AC − B²), checked against the roots of G_tt),
G_tt at the centre (the limit r → 0⁺, None where it is not finite), the Ricci scalar R and
the Kretschmann scalar K = R_abcd R^abcd.  Known values: BTZ r_h = ℓ√M, g_tt(0) = M,
R = −6/ℓ², K = 12/ℓ⁴; Schwarzschild r_s = 2M, R = 0, K = 48M²/r⁶ in every form;
Reissner–Nordström r± = M ± √(M² − Q²).

A reference is named ``form:key=value,…``, e.g. ``schwarzschild-ks:M=0.15`` or
``btz-ef:M=0.5,l=1``; omitted parameters take the defaults below.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import sympy as sp

r_sym = sp.Symbol("r", positive=True)
t_sym = sp.Symbol("t", real=True)
PARAM_SYMBOLS = {"M": sp.Symbol("M", positive=True), "l": sp.Symbol("l", positive=True),
                 "Q": sp.Symbol("Q", positive=True)}


class ReferenceError(ValueError):
    """An unknown reference name or parameter; the message is one line for the user."""


@dataclass(frozen=True)
class Form:
    name: str
    dimension: int | None  # None: taken from the parameter n
    params: tuple[str, ...]
    defaults: tuple[tuple[str, float], ...]
    radial: Callable[[dict], tuple[sp.Expr, sp.Expr, sp.Expr]]  # symbols -> (A, B, C)
    description: str


def _btz_f(s):
    return r_sym**2 / s["l"] ** 2 - s["M"]


def _sch_f(s):
    return 1 - 2 * s["M"] / r_sym


def _rn_f(s):
    return 1 - 2 * s["M"] / r_sym + s["Q"] ** 2 / r_sym**2


FORMS: dict[str, Form] = {f.name: f for f in [
    Form("btz", 3, ("M", "l"), (("M", 0.25), ("l", 1.0)),
         lambda s: (-_btz_f(s), sp.Integer(0), 1 / _btz_f(s)), "BTZ, static (Schwarzschild-like) coordinates"),
    Form("btz-ef", 3, ("M", "l"), (("M", 0.25), ("l", 1.0)),
         lambda s: (-_btz_f(s), sp.Integer(1), sp.Integer(0)), "BTZ, ingoing Eddington–Finkelstein coordinates"),
    Form("schwarzschild", 4, ("M",), (("M", 0.15),),
         lambda s: (-_sch_f(s), sp.Integer(0), 1 / _sch_f(s)), "Schwarzschild, static coordinates"),
    Form("schwarzschild-pg", 4, ("M",), (("M", 0.15),),
         lambda s: (-_sch_f(s), sp.sqrt(2 * s["M"] / r_sym), sp.Integer(1)),
         "Schwarzschild, Painlevé–Gullstrand coordinates"),
    Form("schwarzschild-ks", 4, ("M",), (("M", 0.15),),
         lambda s: (-_sch_f(s), 2 * s["M"] / r_sym, 1 + 2 * s["M"] / r_sym),
         "Schwarzschild, ingoing Kerr–Schild coordinates"),
    Form("reissner-nordstrom", 4, ("M", "Q"), (("M", 0.25), ("Q", 0.2)),
         lambda s: (-_rn_f(s), sp.Integer(0), 1 / _rn_f(s)), "Reissner–Nordström, static coordinates"),
    Form("minkowski", None, ("n",), (("n", 4.0),),
         lambda s: (sp.Integer(-1), sp.Integer(0), sp.Integer(1)), "Minkowski, inertial coordinates"),
]}
ALIASES = {"btz-static": "btz", "schwarzschild-static": "schwarzschild", "rn": "reissner-nordstrom",
           "reissner-nordstrom-static": "reissner-nordstrom", "kerr-schild": "schwarzschild-ks",
           "painleve-gullstrand": "schwarzschild-pg"}


# ---------------------------------------------------------------- symbolic derivations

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


@dataclass(frozen=True)
class Derivation:
    """Symbolic facts of one form (expressions in r and the parameter symbols)."""

    A: sp.Expr
    B: sp.Expr
    C: sp.Expr
    g_rr_inverse: sp.Expr  # g^{rr}
    horizons: tuple[sp.Expr, ...]  # positive roots of g^{rr}
    g_tt_roots: tuple[sp.Expr, ...]  # positive roots of G_tt
    g_tt_center: sp.Expr | None  # lim_{r→0⁺} G_tt, None if not finite
    ricci: sp.Expr
    kretschmann: sp.Expr
    regular_at_origin: bool  # the Cartesian G has a limit at r = 0


def _positive_roots(expr: sp.Expr) -> tuple[sp.Expr, ...]:
    num = sp.numer(sp.together(expr))
    if not num.has(r_sym):
        return ()
    return tuple(sorted(sp.solve(num, r_sym), key=sp.default_sort_key))


@lru_cache(maxsize=None)
def derive(form_name: str, dimension: int) -> Derivation:
    form = FORMS[form_name]
    A, B, C = (sp.sympify(e) for e in form.radial(PARAM_SYMBOLS))
    g, coords = spherical_metric(A, B, C, dimension)
    R, K = curvature_scalars(g, coords)
    grr = sp.simplify(A / (A * C - B**2))
    lim = sp.limit(A, r_sym, 0, "+")
    center = lim if lim.is_finite else None
    regular = bool(center is not None and sp.limit(B, r_sym, 0, "+") == 0 and sp.limit(C, r_sym, 0, "+") == 1)
    return Derivation(A, B, C, grr, _positive_roots(grr), _positive_roots(A), center, R, K, regular)


@lru_cache(maxsize=None)
def cartesian_metric(form_name: str, dimension: int) -> tuple[sp.Matrix, list[sp.Symbol]]:
    """The Cartesian G as a sympy Matrix in (t, x1, …) (for checks against the spherical form)."""
    der = derive(form_name, dimension)
    xs = list(sp.symbols(f"x1:{dimension}", real=True))
    rr = sp.sqrt(sum(x**2 for x in xs))
    sub = {r_sym: rr}
    A, B, C = (e.subs(sub) for e in (der.A, der.B, der.C))
    G = sp.zeros(dimension, dimension)
    G[0, 0] = A
    for i, xi in enumerate(xs, start=1):
        G[0, i] = G[i, 0] = B * xi / rr
        for j, xj in enumerate(xs, start=1):
            G[i, j] = C * xi * xj / rr**2 + (sp.Integer(1 if i == j else 0) - xi * xj / rr**2)
    return G, [t_sym] + xs


@lru_cache(maxsize=None)
def _lambdified(form_name: str, dimension: int, what: str) -> Callable:
    der = derive(form_name, dimension)
    names = [p for p in FORMS[form_name].params if p in PARAM_SYMBOLS]
    args = [r_sym] + [PARAM_SYMBOLS[p] for p in names]
    exprs = {"A": der.A, "B": der.B, "C": der.C, "ricci": der.ricci, "kretschmann": der.kretschmann}
    return sp.lambdify(args, exprs[what], modules="numpy")


# ---------------------------------------------------------------- a reference with values

@dataclass(frozen=True)
class Reference:
    form: str
    params: tuple[tuple[str, float], ...]

    @property
    def name(self) -> str:
        return self.form + ":" + ",".join(f"{k}={v:g}" for k, v in self.params)

    @property
    def values(self) -> dict[str, float]:
        return dict(self.params)

    @property
    def dimension(self) -> int:
        f = FORMS[self.form]
        return f.dimension if f.dimension is not None else int(self.values["n"])

    @property
    def derivation(self) -> Derivation:
        return derive(self.form, self.dimension)

    def _subs(self) -> dict:
        return {PARAM_SYMBOLS[k]: sp.nsimplify(v) if float(v).is_integer() else sp.Float(v, 17)
                for k, v in self.params if k in PARAM_SYMBOLS}

    def _num(self, e: sp.Expr) -> float | None:
        v = complex(sp.N(e.subs(self._subs()), 17))
        return v.real if abs(v.imag) <= 1e-12 * max(1.0, abs(v.real)) and math.isfinite(v.real) else None

    def horizons(self) -> list[float]:
        """Horizon radii, ascending (real positive roots of g^{rr} at these parameters)."""
        vals = [self._num(h) for h in self.derivation.horizons]
        return sorted(v for v in vals if v is not None and v > 0)

    def g_tt_center(self) -> float | None:
        c = self.derivation.g_tt_center
        return None if c is None else self._num(c)

    def _radial(self, what: str, r: np.ndarray, **override) -> np.ndarray:
        fn = _lambdified(self.form, self.dimension, what)
        vals = {**self.values, **override}
        names = [p for p in FORMS[self.form].params if p in PARAM_SYMBOLS]
        out = fn(r, *[vals[p] for p in names])
        return np.broadcast_to(np.asarray(out, dtype=np.float64), np.broadcast(r, *[vals[p] for p in names]).shape)

    def ricci(self, r: np.ndarray, **override) -> np.ndarray:
        return self._radial("ricci", np.asarray(r, dtype=np.float64), **override)

    def kretschmann(self, r: np.ndarray, **override) -> np.ndarray:
        return self._radial("kretschmann", np.asarray(r, dtype=np.float64), **override)

    def metric(self, x: np.ndarray, **override) -> np.ndarray:
        """G: (..., d, d) float64 at Cartesian points x: (..., d), time first.

        Parameters may be overridden by arrays broadcastable to x[..., 0] (e.g. M(t) for a
        deliberately time-dependent field).  At r = 0 the value is the limit where one
        exists (Minkowski) and NaN otherwise."""
        x = np.asarray(x, dtype=np.float64)
        d = self.dimension
        if x.shape[-1] != d:
            raise ValueError(f"{self.name} is {d}-dimensional; points have {x.shape[-1]} coordinates")
        xs = x[..., 1:]
        r = np.linalg.norm(xs, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            A, B, C = (self._radial(k, r, **override) for k in "ABC")
            n = xs / r[..., None]
        if self.derivation.regular_at_origin:
            n = np.where(r[..., None] > 0, n, 0.0)
        G = np.empty(x.shape[:-1] + (d, d))
        G[..., 0, 0] = A
        G[..., 0, 1:] = B[..., None] * n
        G[..., 1:, 0] = G[..., 0, 1:]
        nn = n[..., :, None] * n[..., None, :]
        G[..., 1:, 1:] = (C[..., None, None] - 1.0) * nn + np.eye(d - 1)
        return G


def parse_reference(text: str) -> Reference:
    """'schwarzschild-ks:M=0.15' → Reference; ReferenceError for unknown names or parameters."""
    name, _, rest = text.strip().partition(":")
    name = ALIASES.get(name.lower(), name.lower())
    if name not in FORMS:
        raise ReferenceError(f"unknown reference {text.split(':')[0]!r}; known: {', '.join(sorted(FORMS))}")
    form = FORMS[name]
    values = dict(form.defaults)
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq:
            raise ReferenceError(f"reference parameter {item!r} is not key=value")
        if key not in form.params:
            raise ReferenceError(f"{name} has no parameter {key!r}; it takes {', '.join(form.params)}")
        try:
            values[key] = float(val)
        except ValueError:
            raise ReferenceError(f"cannot read {val.strip()!r} as a number for {name} parameter {key}") from None
        if not math.isfinite(values[key]):
            raise ReferenceError(f"{name} parameter {key} must be finite")
    if "l" in values and not values["l"] > 0:
        raise ReferenceError(f"{name} needs l > 0")
    if name.startswith("schwarzschild") and values["M"] < 0:
        raise ReferenceError(f"{name} needs M >= 0")
    if "n" in values and not (values["n"].is_integer() and values["n"] >= 2):
        raise ReferenceError(f"{name} needs an integer dimension n >= 2")
    return Reference(name, tuple((k, values[k]) for k in form.params))


def looks_like_reference(text: str) -> bool:
    name = text.strip().partition(":")[0].lower()
    return ALIASES.get(name, name) in FORMS
