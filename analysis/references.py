"""Analytic reference spacetimes: the static spherically symmetric (A, B, C) forms in sympy here,
the others (Kerr, rotating BTZ, Vaidya, boosted and isotropic Schwarzschild) in ``spacetimes``;
``parse_reference`` reads the names of both, ``FORMS`` lists both (the catalogue itself, forms,
aliases and ``looks_like_reference``, is in ``reference_forms``, which imports no sympy).

The forms here are written in coordinates (t, r, angles) as

    ds² = A(r) dt² + 2 B(r) dt dr + C(r) dr² + r² dΩ²_{d−2},

and on the Cartesian grid (t, x¹, …, x^{d−1}) of the toolkit, with r = |x| and x̂ = x/r, as

    G_tt = A,   G_ti = B x̂_i,   G_ij = C x̂_i x̂_j + (δ_ij − x̂_i x̂_j)

(since dr = x̂·dx and r² dΩ² = |dx|² − dr²).  The forms (H: the Kerr–Schild profile, where
A = −1 + H, B = H, C = 1 + H, i.e. G = η + H l⊗l with l = (1, x̂)):

  name                        d  A               B              C                 parameters
  btz                         3  −(r²/ℓ² − M)    0              1/(r²/ℓ² − M)     M, l
  btz-ef                      3  −(r²/ℓ² − M)    1              0                 M, l  (ingoing Eddington–Finkelstein)
  btz-charged                 3  −f, f = r²/ℓ² − M − (Q²/2) ln(r/ℓ)   0   1/f     M, Q, l
  btz-charged-ef              3  −f              1              0                 M, Q, l  (ingoing EF)
  schwarzschild               4  −(1 − 2M/r)     0              1/(1 − 2M/r)      M
  schwarzschild-pg            4  −(1 − 2M/r)     √(2M/r)        1                 M     (Painlevé–Gullstrand)
  schwarzschild-ks            4  H = 2M/r (Kerr–Schild, ingoing)                  M
  reissner-nordstrom          4  −f, f = 1 − 2M/r + Q²/r²   0   1/f               M, Q
  reissner-nordstrom-ks       4  H = 2M/r − Q²/r²                                 M, Q
  de-sitter                   n  −f, f = 1 − r²/ℓ²          0   1/f               l, n ∈ {3, 4}
  de-sitter-pg                n  −(1 − r²/ℓ²)    −r/ℓ           1                 l, n  (flat slicing, expanding)
  schwarzschild-de-sitter     4  −f, f = 1 − 2M/r − r²/ℓ²   0   1/f               M, l
  schwarzschild-de-sitter-ks  4  H = 2M/r + r²/ℓ²                                 M, l
  minkowski                   n  −1              0              1                 n (dimension, default 4)

From the (t, r, angles) form sympy derives, once per form: the horizon radii (positive roots of
g^{rr} = A/(AC − B²)), the roots of G_tt, G_tt at the centre (the limit r → 0⁺, None where it is
not finite), the Ricci scalar R and the Kretschmann scalar K = R_abcd R^abcd.  Known values:
BTZ r_h = ℓ√M, g_tt(0) = M, R = −6/ℓ², K = 12/ℓ⁴; Schwarzschild r_s = 2M, R = 0, K = 48M²/r⁶
in every form; Reissner–Nordström r± = M ± √(M² − Q²), K = 48M²/r⁶ − 96MQ²/r⁷ + 56Q⁴/r⁸;
charged BTZ (ℓ = 1) r± = exp(−2M/Q² − W_k(−(4/Q²) e^{−4M/Q²})/2) (Lambert W, k = −1 outer, 0 inner;
two horizons while f at its minimum r = Qℓ/2 is negative), R = −6/ℓ² + Q²/(2r²),
K = f''² + 2f'²/r² = 12/ℓ⁴ − 2Q²/(ℓ²r²) + 3Q⁴/(4r⁴);
de Sitter r = ℓ, R = 12/ℓ², K = 24/ℓ⁴ (d = 4; 6/ℓ², 12/ℓ⁴ for d = 3); Schwarzschild–de Sitter
R = 12/ℓ², K = 48M²/r⁶ + 24/ℓ⁴.

Truth (``Reference.truth``, format in ``reference_common``): the g^{rr} roots read with the sign
of g^{rr} outwards (− → + black_hole, or white_hole where B < 0; + → − inner when a − → + root
lies outside, else cosmological), the static limit at the roots of A across which A changes
sign, and the verdict from the kinds (``reference_common.verdict_of``).

A reference is named ``form:key=value,…``, e.g. ``schwarzschild-ks:M=0.15`` or
``btz-ef:M=0.5,l=1``; omitted parameters take the defaults below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import sympy as sp

from analysis.reference_common import (ReferenceError, radial_kinds, read_values, NamedForm, sign_change_roots,
                               sphere, truth_facts, verdict_of)
from analysis.reference_forms import ALIASES, FORMS, SPHERICAL_FORMS, looks_like_reference
from analysis.spacetimes import SPACETIMES, Spacetime, make_spacetime
from analysis.symbolic import curvature_scalars, r_sym, spherical_metric, t_sym

__all__ = ["FORMS", "PARAM_SYMBOLS", "Reference", "ReferenceError", "SPHERICAL_FORMS", "cartesian_metric",
           "curvature_scalars", "derive", "looks_like_reference", "parse_reference", "r_sym", "spherical_metric",
           "t_sym"]

PARAM_SYMBOLS = {"M": sp.Symbol("M", positive=True), "l": sp.Symbol("l", positive=True),
                 "Q": sp.Symbol("Q", positive=True)}


# ---------------------------------------------------------------- symbolic derivations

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
    """Candidate roots in r of the numerator (``Reference._positive`` keeps the real positive ones).
    sympy's solve gives the principal branch of a Lambert W only (a log in f, charged BTZ): the
    W_{−1} branch is added beside it."""
    num = sp.numer(sp.together(expr))
    if not num.has(r_sym):
        return ()
    roots = list(sp.solve(num, r_sym))
    roots += [e.replace(sp.LambertW, lambda x, k=0: sp.LambertW(x, -1)) for e in roots if e.has(sp.LambertW)]
    return tuple(sorted(roots, key=sp.default_sort_key))


@lru_cache(maxsize=None)
def radial_derivation(form_name: str) -> tuple:
    """(A, B, C, g^{rr}, its positive roots, G_tt's positive roots, G_tt(0⁺) or None, regular at r = 0):
    everything but the curvature, which needs the dimension and takes longer."""
    A, B, C = (sp.sympify(e) for e in SPHERICAL_FORMS[form_name].radial({**PARAM_SYMBOLS, "r": r_sym}))
    grr = sp.simplify(A / (A * C - B**2))
    lim = sp.limit(A, r_sym, 0, "+")
    center = lim if lim.is_finite else None
    regular = bool(center is not None and sp.limit(B, r_sym, 0, "+") == 0 and sp.limit(C, r_sym, 0, "+") == 1)
    return A, B, C, grr, _positive_roots(grr), _positive_roots(A), center, regular


@lru_cache(maxsize=None)
def derive(form_name: str, dimension: int) -> Derivation:
    A, B, C, grr, horizons, tt_roots, center, regular = radial_derivation(form_name)
    g, coords = spherical_metric(A, B, C, dimension)
    R, K = curvature_scalars(g, coords)
    return Derivation(A, B, C, grr, horizons, tt_roots, center, R, K, regular)


@lru_cache(maxsize=None)
def cartesian_metric(form_name: str, dimension: int) -> tuple[sp.Matrix, list[sp.Symbol]]:
    """The Cartesian G as a sympy Matrix in (t, x1, …) (for checks against the spherical form)."""
    A, B, C = radial_derivation(form_name)[:3]
    xs = list(sp.symbols(f"x1:{dimension}", real=True))
    rr = sp.sqrt(sum(x**2 for x in xs))
    sub = {r_sym: rr}
    A, B, C = (e.subs(sub) for e in (A, B, C))
    G = sp.zeros(dimension, dimension)
    G[0, 0] = A
    for i, xi in enumerate(xs, start=1):
        G[0, i] = G[i, 0] = B * xi / rr
        for j, xj in enumerate(xs, start=1):
            G[i, j] = C * xi * xj / rr**2 + (sp.Integer(1 if i == j else 0) - xi * xj / rr**2)
    return G, [t_sym] + xs


def _param_names(form_name: str) -> list[str]:
    return [p for p in SPHERICAL_FORMS[form_name].params if p in PARAM_SYMBOLS]


@lru_cache(maxsize=None)
def _lambdified(form_name: str, dimension: int, what: str) -> Callable:
    args = [r_sym] + [PARAM_SYMBOLS[p] for p in _param_names(form_name)]
    if what in ("ricci", "kretschmann"):
        der = derive(form_name, dimension)
        expr = der.ricci if what == "ricci" else der.kretschmann
    else:
        expr = dict(zip(("A", "B", "C", "grr"), radial_derivation(form_name)[:4]))[what]
    return sp.lambdify(args, expr, modules="numpy")


def _distinct(values: list[float], rtol: float = 1e-12) -> list[float]:
    out: list[float] = []
    for v in sorted(values):
        if not out or v - out[-1] > rtol * max(1.0, abs(v)):
            out.append(v)
    return out


# ---------------------------------------------------------------- a reference with values

@dataclass(frozen=True)
class Reference(NamedForm):
    """A static spherical (A, B, C) form at parameter values; the metric is the same on every slice."""

    form: str
    params: tuple[tuple[str, float], ...]

    time_dependent = False

    @property
    def dimension(self) -> int:
        f = SPHERICAL_FORMS[self.form]
        return f.dimension if f.dimension is not None else int(self.values["n"])

    @property
    def derivation(self) -> Derivation:
        return derive(self.form, self.dimension)

    @property
    def regular_at_origin(self) -> bool:
        """The Cartesian G has a limit at r = 0, so a grid may put a node there."""
        return radial_derivation(self.form)[7]

    def _subs(self) -> dict:
        return {PARAM_SYMBOLS[k]: sp.nsimplify(v) if float(v).is_integer() else sp.Float(v, 17)
                for k, v in self.params if k in PARAM_SYMBOLS}

    def _num(self, e: sp.Expr) -> float | None:
        v = complex(sp.N(e.subs(self._subs()), 17))
        return v.real if abs(v.imag) <= 1e-12 * max(1.0, abs(v.real)) and math.isfinite(v.real) else None

    def _positive(self, exprs, what: str) -> list[float]:
        """The real positive values of the root expressions that are roots of ``what`` itself: a
        root of the numerator that a cancelled factor of r put there (r → 0 of r·f, e.g. SdS at
        M = 0) leaves |what| at the scale of its neighbours, not 1e-8 of it."""
        nums = [self._num(h) for h in exprs]
        vals = [v for v in nums if v is not None and v > 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            f = lambda r: np.abs(self._radial(what, np.asarray([r, r / 2, 2 * r])))  # noqa: E731
            if any(self._undefined(h) for h in exprs):  # a closed form singular at these values (Q = 0 in a
                vals += self._scanned_roots(what)        # Lambert W): its limit, by bracketing the function
            return _distinct([v for v in vals if (a := f(v))[0] <= 1e-8 * max(1.0, a[1], a[2])])

    def _undefined(self, e: sp.Expr) -> bool:
        """Whether the expression has no finite value at these parameters (e.g. 1/Q² at Q = 0)."""
        v = e.subs(self._subs())
        return bool(v.has(sp.zoo, sp.nan, sp.oo, -sp.oo))

    def _scanned_roots(self, what: str) -> list[float]:
        """Sign changes of ``what`` on a geometric grid of r ∈ [1e-6, 1e3], refined by brentq."""
        from scipy.optimize import brentq

        r = np.geomspace(1e-6, 1e3, 6001)
        v = self._radial(what, r)
        out = []
        for k in np.flatnonzero(np.isfinite(v[:-1]) & np.isfinite(v[1:]) & (np.sign(v[:-1]) * np.sign(v[1:]) < 0)):
            out.append(float(brentq(lambda x: float(self._radial(what, np.asarray(x))), r[k], r[k + 1], xtol=1e-15,
                                    rtol=4 * np.finfo(float).eps)))
        return out

    def horizons(self) -> list[float]:
        """The distinct real positive roots of g^{rr} at these parameters, ascending."""
        return self._positive(radial_derivation(self.form)[4], "grr")

    def g_tt_roots(self) -> list[float]:
        """The distinct real positive roots of G_tt = A at these parameters, ascending."""
        return self._positive(radial_derivation(self.form)[5], "A")

    def g_tt_center(self) -> float | None:
        c = radial_derivation(self.form)[6]
        return None if c is None else self._num(c)

    def _radial(self, what: str, r: np.ndarray, **override) -> np.ndarray:
        fn = _lambdified(self.form, self.dimension, what)
        vals = {**self.values, **override}
        names = _param_names(self.form)
        out = fn(r, *[vals[p] for p in names])
        return np.broadcast_to(np.asarray(out, dtype=np.float64), np.broadcast(r, *[vals[p] for p in names]).shape)

    def ricci(self, r: np.ndarray, **override) -> np.ndarray:
        """R at radii r (any shape)."""
        return self._radial("ricci", np.asarray(r, dtype=np.float64), **override)

    def kretschmann(self, r: np.ndarray, **override) -> np.ndarray:
        """K at radii r (any shape)."""
        return self._radial("kretschmann", np.asarray(r, dtype=np.float64), **override)

    def invariants(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R, K): (...) at Cartesian points x: (..., d) (the interface of ``spacetimes``)."""
        r = np.linalg.norm(np.asarray(x, dtype=np.float64)[..., 1:], axis=-1)
        return self.ricci(r), self.kretschmann(r)

    def truth(self, t: float = 0.0) -> dict:
        """Horizons, static limit and verdict (the same on every slice t); spheres about the origin."""
        D = self.dimension - 1
        with np.errstate(divide="ignore", invalid="ignore"):
            kinds = radial_kinds(self.horizons(), lambda r: self._radial("grr", r),
                                 lambda r: float(self._radial("B", np.asarray(r))))
            static = sign_change_roots(self.g_tt_roots(), lambda r: self._radial("A", r))
        return {"horizons": [sphere(r, D, kind=k, **({"degenerate": True} if deg else {})) for r, k, deg in kinds],
                "static_limit": [sphere(r, D) for r in static],
                "verdict": verdict_of([k for _, k, _ in kinds])}

    def facts(self) -> dict:
        """JSON-ready: name, description, dimension, time_dependent, regular_at_origin, horizons
        [{kind, r_median, r_min, r_max, centre}], static_limit [{r_median, r_min, r_max, centre}],
        verdict, horizons_exact, g_tt_center (+ _exact), ricci, kretschmann (sympy strings)."""
        der = self.derivation
        return truth_facts(self, SPHERICAL_FORMS[self.form].description, str(der.ricci), str(der.kretschmann),
                           [str(h) for h in der.horizons], self.g_tt_center(),
                           None if der.g_tt_center is None else str(der.g_tt_center))

    def metric(self, x: np.ndarray, **override) -> np.ndarray:
        """G: (..., d, d) float64 at Cartesian points x: (..., d), time first.

        Parameters may be overridden by arrays broadcastable to x[..., 0] (e.g. M(t) for a
        deliberately time-dependent field).  At r = 0 the value is the limit where one
        exists (Minkowski, de Sitter) and NaN otherwise."""
        x = np.asarray(x, dtype=np.float64)
        d = self.dimension
        if x.shape[-1] != d:
            raise ValueError(f"{self.name} is {d}-dimensional; points have {x.shape[-1]} coordinates")
        xs = x[..., 1:]
        r = np.linalg.norm(xs, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            A, B, C = (self._radial(k, r, **override) for k in "ABC")
            n = xs / r[..., None]
        if self.regular_at_origin:
            n = np.where(r[..., None] > 0, n, 0.0)
        G = np.empty(x.shape[:-1] + (d, d))
        G[..., 0, 0] = A
        G[..., 0, 1:] = B[..., None] * n
        G[..., 1:, 0] = G[..., 0, 1:]
        nn = n[..., :, None] * n[..., None, :]
        G[..., 1:, 1:] = (C[..., None, None] - 1.0) * nn + np.eye(d - 1)
        return G


def parse_reference(text: str) -> Reference | Spacetime:
    """'schwarzschild-ks:M=0.15' → Reference, 'kerr-ks:a=0.1' → spacetimes.Spacetime;
    ReferenceError (one line) for unknown names or bad parameters."""
    head, _, rest = text.strip().partition(":")
    name = ALIASES.get(head.strip().lower(), head.strip().lower())
    if name in SPACETIMES:
        return make_spacetime(name, rest)
    if name not in SPHERICAL_FORMS:
        raise ReferenceError(f"unknown reference {head.strip()!r}; known: {', '.join(FORMS)}")
    form = SPHERICAL_FORMS[name]
    values = read_values(form, rest)
    if "l" in values and not values["l"] > 0:
        raise ReferenceError(f"{name} needs l > 0")
    if name.startswith(("schwarzschild", "reissner-nordstrom")) and values["M"] < 0:
        raise ReferenceError(f"{name} needs M >= 0")
    if "n" in values and not (values["n"].is_integer() and values["n"] >= 2):
        raise ReferenceError(f"{name} needs an integer dimension n >= 2")
    if name.startswith("de-sitter") and values["n"] not in (3.0, 4.0):
        raise ReferenceError(f"{name} needs n = 3 or 4")
    return Reference(name, tuple((k, values[k]) for k in form.params))
