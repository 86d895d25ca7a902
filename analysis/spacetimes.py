"""Reference spacetimes that are not static spherical (A, B, C) forms, in closed form on the
Cartesian grid (t, x, y[, z]) of the toolkit, each with the exact truth a horizon validator must
reproduce (``reference_common`` describes the truth dictionary).  Signature (−, +, +, …).

Kerr (M, a; BL radius r, c = cos θ = z/r, Σ = r² + a²c², Δ = r² − 2Mr + a²).  r(x) is the
positive root of r⁴ − (|x|² − a²) r² − a² z² = 0, the same function of the grid point in both
charts below (x² + y² = (r² + a²) sin²θ, z = r cos θ); its gradient (differentiate the quartic)
is ∂r = (r x, r y, (r² + a²) z / r) / Σ.
  kerr-ks   ingoing Kerr–Schild: G = η + H l⊗l, H = 2Mr³/(r⁴ + a²z²),
            l = (1, (rx + ay)/(r² + a²), (ry − ax)/(r² + a²), z/r), null for η and for G.
  kerr      Boyer–Lindquist (t, r, θ, φ) on the grid by x + iy = √(r² + a²) sin θ e^{iφ},
            z = r cos θ.  With the flat oblate-spheroidal identity Σ/(r² + a²) dr² + Σ dθ²
            + (r² + a²) sin²θ dφ² = |dx|² and sin²θ ∂φ = e/(r² + a²), e = (−y, x, 0), the
            pull-back of the BL components is, regular on the axis,
              G_tt = −1 + 2Mr/Σ,   G_ti = −2Mar e_i / (Σ(r² + a²)),
              G_ij = δ_ij + 2MrΣ/(Δ(r² + a²)) ∂_i r ∂_j r + 2Ma²r/(Σ(r² + a²)²) e_i e_j
            (g_rr = Σ/Δ is singular on the horizon Δ = 0).
  Truth: horizons r± = M ± √(M² − a²), the spheroids ρ_xy²/(r±² + a²) + z²/r±² = 1, so along n
  R = [(1 − n_z²)/(r±² + a²) + n_z²/r±²]^{−1/2} (outer black_hole, inner r₋ for a ≠ 0).  Static
  limit: the outer ergosurface r_E(θ) = M + √(M² − a²c²), i.e. H = 1, r⁴ − 2Mr³ + a²z² = 0.
  Along n, with z = R n_z, eliminating a²z² between it and the quartic gives R² = 2r² − 2Mr + a²
  and q(r) = r³(r − 2M) + a² n_z² (2r² − 2Mr + a²) = 0, solved by brentq on [r₊, 2M]
  (q(r₊) = −a²r₊²(1 − n_z²) ≤ 0 ≤ q(2M)); equal to r₊ at the poles, √(4M² + a²) (BL r = 2M)
  on the equator.  |a| = M: one degenerate horizon r = M; |a| > M: no horizon, and the
  ergoregion is a torus about the ring singularity, not a surface about the centre, so the
  truth lists none.  Verdict rotating_black_hole (black_hole for a = 0, ergoregion for |a| > M:
  ∂_t spacelike in a region that encloses neither a horizon nor the centre).
  R = 0, K = 48M² Re (r + i a c)^{−6} = 48M²(r⁶ − 15a²r⁴c² + 15a⁴r²c⁴ − a⁶c⁶)/(r² + a²c²)⁶.

btz-rotating (M, J, l), ingoing: ds² = (M − r²/ℓ²) dv² + 2 dv dr − J dv dφ + r² dφ² with t = v,
  dr = x̂·dx, r dφ = φ̂·dx: G_tt = M − r²/ℓ², G_ti = x̂_i − (J/2) φ̂_i/r, G_ij = φ̂_i φ̂_j
  (det G = −1).  g^{rr} = r²/ℓ² − M + J²/(4r²), so r±² = (Mℓ²/2)(1 ± √(1 − J²/(M²ℓ²)));
  static limit r = √M ℓ; R = −6/ℓ², K = 12/ℓ⁴; verdict rotating_black_hole (black_hole at J = 0).

vaidya (M0, M1), ingoing Eddington–Finkelstein with t = v (the slices t = const are null):
  ds² = −(1 − 2M(v)/r) dv² + 2 dv dr + r² dΩ², M(v) = α + βv, α = (M0 + M1)/2, β = (M1 − M0)/2
  (M0 at v = −1, M1 at v = +1, linear everywhere): G_tt = −(1 − 2M/r), G_ti = x̂_i,
  G_ij = δ_ij − x̂_i x̂_j.  Apparent horizon and static limit r = 2M(t); R = 0, K = 48M(v)²/r⁶.
vaidya-ks (M0, M1): the same spacetime with v = t + r, so −dv² + 2 dv dr = −dt² + dr² and
  ds² = −dt² + |dx|² + (2M(v)/r)(dt + dr)², G = η + H l⊗l, H = 2M(t + r)/r, l = (1, x̂).
  g^{ab}∂_a r ∂_b r = 1 − H, so the marginally trapped sphere of the slice t is r = 2M(t + r):
  r = 2α + 2β(t + r) ⇒ r = 2(α + βt)/(1 − 2β) (needs β < ½); G_tt = −1 + 2β + 2(α + βt)/r
  vanishes on the same sphere.  K = 48M(t + r)²/r⁶.  Verdicts dynamical_black_hole (black_hole
  when M0 = M1, which is also when the reference is not time dependent).

schwarzschild-boosted (M, v): the rest-frame Kerr–Schild metric η + (2M/r') l'⊗l', l' = (1, x̂'),
  at x' = Λx, t' = γ(t − vx), x' = γ(x − vt); η is boost invariant, so G = η + H l⊗l with
  l_μ = l'_ν Λ^ν_μ = (γ(1 − v x̂'_x), γ(x̂'_x − v), x̂'_y, x̂'_z).  Truth on the slice t: the event
  horizon r' = 2M is a Killing horizon, so its section γ²(x − vt)² + y² + z² = 4M² is marginally
  trapped: centre (vt, 0, 0), R(n) = 2M/s with s = √(γ²n_x² + n_y² + n_z²).  Along n from the
  centre r' = Rs and x̂'_x = γn_x/s, so G_tt = −1 + 2Mγ²(1 − vγn_x/s)²/(Rs) decreases from +∞
  to −1 and vanishes once, at R = 2Mγ²(1 − vγn_x/s)²/s (inside the horizon ahead of the hole:
  (1 − v)/(1 + v) times the horizon radius 2M/γ at n = x̂).  K = 48M²/r'⁶; verdict dynamical_black_hole (black_hole
  at v = 0).

schwarzschild-isotropic (M): ψ = 1 + M/2ρ, ρ = |x|: G_tt = −((1 − M/2ρ)/ψ)², G_ij = ψ⁴ δ_ij;
  areal radius r = ρψ² (g_tt = −(1 − 2M/r)).  The slice t = 0 is time symmetric and its minimal
  sphere ρ = M/2 (the bifurcation surface) is the apparent horizon; G_tt only touches zero there,
  so there is no static limit surface.  K = 48M²/r⁶; verdict black_hole.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from analysis.reference_common import FormSpec, ReferenceError, read_values, NamedForm, sphere, truth_facts

ERGO_XTOL = 1e-14  # brentq tolerance on the BL radius of the ergosurface


def _eta(shape: tuple[int, ...], d: int) -> np.ndarray:
    return np.broadcast_to(np.diag([-1.0] + [1.0] * (d - 1)), shape + (d, d)).copy()


def _kerr_schild(H: np.ndarray, l: np.ndarray) -> np.ndarray:
    """η + H l⊗l: H (...), l (..., d) → (..., d, d)."""
    return _eta(H.shape, l.shape[-1]) + H[..., None, None] * (l[..., :, None] * l[..., None, :])


def _radial(xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(r: (...), x̂: (..., D)) of spatial points xs: (..., D)."""
    r = np.linalg.norm(xs, axis=-1)
    return r, xs / r[..., None]


def kerr_radius(xs: np.ndarray, a: float) -> np.ndarray:
    """BL r: (...) at spatial points xs: (..., 3), the positive root of r⁴ − (|x|² − a²)r² − a²z² = 0:
    r² = (w + √(w² + 4a²z²))/2 for w = |x|² − a² ≥ 0, and 2a²z²/(√(w² + 4a²z²) − w) for w < 0
    (the same number without cancellation)."""
    z = xs[..., 2]
    w = np.sum(xs * xs, axis=-1) - a * a
    s = np.sqrt(w * w + 4 * a * a * z * z)
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = np.where(w >= 0, 0.5 * (w + s), 2 * a * a * z * z / (s - w))
    return np.sqrt(r2)


def kerr_kretschmann(r: np.ndarray, z: np.ndarray, M: float, a: float) -> np.ndarray:
    """K = 48M²(r⁶ − 15r⁴u² + 15r²u⁴ − u⁶)/(r² + u²)⁶ with u = a z/r = a cos θ."""
    u2 = (a * z / r) ** 2
    r2 = r * r
    return 48 * M * M * (r2**3 - 15 * r2 * r2 * u2 + 15 * r2 * u2 * u2 - u2**3) / (r2 + u2) ** 6


@dataclass(frozen=True)
class Spacetime(NamedForm):
    """A closed-form reference: ``metric(x: (..., d)) → G: (..., d, d)`` float64, time first.
    Every subclass defines ``_metric``, ``_kretschmann`` and ``truth(t) → dict`` (the exact
    horizons, static limit and verdict on the slice at time t)."""

    form: str
    params: tuple[tuple[str, float], ...]

    SPEC: ClassVar[FormSpec]
    RICCI: ClassVar[str] = "0"
    KRETSCHMANN: ClassVar[str]
    HORIZONS_EXACT: ClassVar[tuple[str, ...]]
    regular_at_origin: ClassVar[bool] = False  # no spacetime here is finite at the spatial origin

    @property
    def dimension(self) -> int:
        return self.SPEC.dimension

    @property
    def time_dependent(self) -> bool:
        return False

    @classmethod
    def check(cls, v: dict[str, float]) -> None:
        """Raise ReferenceError (one line) for parameters outside the family."""
        if v.get("M", 0.0) < 0:
            raise ReferenceError(f"{cls.SPEC.name} needs M >= 0")

    def metric(self, x: np.ndarray) -> np.ndarray:
        """G: (..., d, d) float64 at Cartesian points x: (..., d); NaN or ±inf where singular."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape[-1] != self.dimension:
            raise ValueError(f"{self.name} is {self.dimension}-dimensional; points have {x.shape[-1]} coordinates")
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._metric(x, **self.values)

    def ricci(self, x: np.ndarray) -> np.ndarray:
        """R: (...) at points x: (..., d) (every spacetime here has a constant Ricci scalar)."""
        return np.full(np.asarray(x).shape[:-1], self._ricci_value())

    def _ricci_value(self) -> float:
        return 0.0

    def kretschmann(self, x: np.ndarray) -> np.ndarray:
        """K = R_abcd R^abcd: (...) at points x: (..., d)."""
        x = np.asarray(x, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._kretschmann(x, **self.values)

    def invariants(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R, K) at Cartesian points x: (..., d)."""
        return self.ricci(x), self.kretschmann(x)

    def facts(self) -> dict:
        """JSON-ready summary at t = 0 (``reference_common.truth_facts``)."""
        return truth_facts(self, self.SPEC.description, self.RICCI, self.KRETSCHMANN, list(self.HORIZONS_EXACT))


# ---------------------------------------------------------------- Kerr

def spheroid(r_h: float, a: float, **extra) -> dict:
    """The surface of BL radius r_h about the origin: R(n) = [(1 − n_z²)/(r_h² + a²) + n_z²/r_h²]^{−1/2}."""
    def radius(n, r_h=r_h, a=a):
        nz2 = np.asarray(n)[:, 2] ** 2
        return 1.0 / np.sqrt((1 - nz2) / (r_h**2 + a * a) + nz2 / r_h**2)
    return {**extra, "centre": np.zeros(3), "radius": radius}


def ergosurface_radius(n: np.ndarray, M: float, a: float) -> np.ndarray:
    """Euclidean radius (P,) of the outer ergosurface (G_tt = 0) along unit directions n: (P, 3)."""
    from scipy.optimize import brentq

    r_p = M + np.sqrt(M * M - a * a)
    if a == 0:
        return np.full(len(n), 2 * M)
    nz2, inverse = np.unique(np.asarray(n)[:, 2] ** 2, return_inverse=True)
    r = np.array([brentq(lambda r, c=c: r**3 * (r - 2 * M) + a * a * c * (2 * r * r - 2 * M * r + a * a),
                         r_p, 2 * M, xtol=ERGO_XTOL) for c in nz2])
    return np.sqrt(2 * r * r - 2 * M * r + a * a)[inverse.ravel()]


def kerr_truth(M: float, a: float) -> dict:
    a = abs(a)
    if M == 0:
        return {"horizons": [], "static_limit": [], "verdict": "no_horizon"}
    if a > M:  # a naked ring singularity; G_tt > 0 on a torus about it (no surface about the centre)
        return {"horizons": [], "static_limit": [], "verdict": "ergoregion"}
    root = np.sqrt(M * M - a * a)
    r_p, r_m = M + root, M - root
    horizons = [spheroid(r_p, a, kind="black_hole", **({"degenerate": True} if root == 0 else {}))]
    if a > 0 and root > 0:
        horizons.append(spheroid(r_m, a, kind="inner"))
    static = {"centre": np.zeros(3), "radius": lambda n, M=M, a=a: ergosurface_radius(n, M, a)}
    return {"horizons": horizons, "static_limit": [static], "verdict": "rotating_black_hole" if a > 0 else "black_hole"}


class _Kerr(Spacetime):
    KRETSCHMANN = "48*M**2*(r**6 - 15*a**2*r**4*c**2 + 15*a**4*r**2*c**4 - a**6*c**6)/(r**2 + a**2*c**2)**6 (BL r, c = z/r)"
    HORIZONS_EXACT = ("r+ = M + sqrt(M**2 - a**2)", "r- = M - sqrt(M**2 - a**2)")

    def truth(self, t: float = 0.0) -> dict:
        return kerr_truth(self.values["M"], self.values["a"])

    def _kretschmann(self, x, M, a):
        xs = x[..., 1:]
        return kerr_kretschmann(kerr_radius(xs, a), xs[..., 2], M, a)


class KerrKS(_Kerr):
    SPEC = FormSpec("kerr-ks", 4, ("M", "a"), (("M", 0.25), ("a", 0.1)), "Kerr, ingoing Kerr–Schild coordinates")

    def _metric(self, x, M, a):
        xs = x[..., 1:]
        X, Y, Z = xs[..., 0], xs[..., 1], xs[..., 2]
        r = kerr_radius(xs, a)
        H = 2 * M * r**3 / (r**4 + a * a * Z * Z)
        q = r * r + a * a
        l = np.stack([np.ones_like(r), (r * X + a * Y) / q, (r * Y - a * X) / q, Z / r], -1)
        return _kerr_schild(H, l)


class KerrBL(_Kerr):
    SPEC = FormSpec("kerr", 4, ("M", "a"), (("M", 0.25), ("a", 0.1)),
                    "Kerr, Boyer–Lindquist coordinates on the oblate-spheroidal Cartesian grid")

    def _metric(self, x, M, a):
        xs = x[..., 1:]
        X, Y, Z = xs[..., 0], xs[..., 1], xs[..., 2]
        r = kerr_radius(xs, a)
        q = r * r + a * a
        sig = r * r + (a * Z / r) ** 2
        delta = r * r - 2 * M * r + a * a
        dr = np.stack([r * X, r * Y, q * Z / r], -1) / sig[..., None]
        e = np.stack([-Y, X, np.zeros_like(X)], -1)
        G = np.empty(x.shape[:-1] + (4, 4))
        G[..., 0, 0] = -1 + 2 * M * r / sig
        G[..., 0, 1:] = (-2 * M * a * r / (sig * q))[..., None] * e
        G[..., 1:, 0] = G[..., 0, 1:]
        G[..., 1:, 1:] = (np.eye(3) + (2 * M * r * sig / (delta * q))[..., None, None] * (dr[..., :, None] * dr[..., None, :])
                          + (2 * M * a * a * r / (sig * q * q))[..., None, None] * (e[..., :, None] * e[..., None, :]))
        return G


# ---------------------------------------------------------------- BTZ

class BTZRotating(Spacetime):
    SPEC = FormSpec("btz-rotating", 3, ("M", "J", "l"), (("M", 0.5), ("J", 0.4), ("l", 1.0)),
                    "rotating BTZ, ingoing coordinates")
    RICCI = "-6/l**2"
    KRETSCHMANN = "12/l**4"
    HORIZONS_EXACT = ("r+**2 = M*l**2*(1 + sqrt(1 - J**2/(M*l)**2))/2", "r-**2 = M*l**2*(1 - sqrt(1 - J**2/(M*l)**2))/2")

    @classmethod
    def check(cls, v):
        if not v["l"] > 0:
            raise ReferenceError("btz-rotating needs l > 0")
        if not abs(v["J"]) <= v["M"] * v["l"]:
            raise ReferenceError("btz-rotating needs |J| <= M*l (M >= 0)")

    def _metric(self, x, M, J, l):
        r, n = _radial(x[..., 1:])
        phi = np.stack([-n[..., 1], n[..., 0]], -1)
        G = np.empty(x.shape[:-1] + (3, 3))
        G[..., 0, 0] = M - r * r / l**2
        G[..., 0, 1:] = n - (0.5 * J / r)[..., None] * phi
        G[..., 1:, 0] = G[..., 0, 1:]
        G[..., 1:, 1:] = phi[..., :, None] * phi[..., None, :]
        return G

    def _ricci_value(self):
        return -6 / self.values["l"] ** 2

    def _kretschmann(self, x, M, J, l):
        return np.full(x.shape[:-1], 12 / l**4)

    def truth(self, t: float = 0.0) -> dict:
        M, J, l = (self.values[k] for k in ("M", "J", "l"))
        if M == 0:
            return {"horizons": [], "static_limit": [], "verdict": "no_horizon"}
        root = np.sqrt(max(0.0, 1 - (J / (M * l)) ** 2))
        r_p, r_m = np.sqrt(M * l * l / 2 * (1 + root)), np.sqrt(M * l * l / 2 * (1 - root))
        horizons = [sphere(r_p, 2, kind="black_hole", **({"degenerate": True} if root == 0 else {}))]
        if J != 0 and root > 0:
            horizons.append(sphere(r_m, 2, kind="inner"))
        return {"horizons": horizons, "static_limit": [sphere(np.sqrt(M) * l, 2)],
                "verdict": "rotating_black_hole" if J != 0 else "black_hole"}


# ---------------------------------------------------------------- Vaidya

class _Vaidya(Spacetime):
    RICCI = "0"

    @property
    def alpha_beta(self) -> tuple[float, float]:
        """M(v) = α + βv."""
        M0, M1 = self.values["M0"], self.values["M1"]
        return 0.5 * (M0 + M1), 0.5 * (M1 - M0)

    def mass(self, v: np.ndarray | float) -> np.ndarray:
        a, b = self.alpha_beta
        return a + b * np.asarray(v, dtype=np.float64)

    @property
    def time_dependent(self) -> bool:
        return self.values["M0"] != self.values["M1"]

    @classmethod
    def check(cls, v):
        if v["M0"] < 0 or v["M1"] < 0:
            raise ReferenceError(f"{cls.SPEC.name} needs M0 >= 0 and M1 >= 0")

    def _sphere_truth(self, r_h: float) -> dict:
        if not r_h > 0:
            return {"horizons": [], "static_limit": [], "verdict": "no_horizon"}
        return {"horizons": [sphere(r_h, 3, kind="black_hole")], "static_limit": [sphere(r_h, 3)],
                "verdict": "dynamical_black_hole" if self.time_dependent else "black_hole"}


class Vaidya(_Vaidya):
    SPEC = FormSpec("vaidya", 4, ("M0", "M1"), (("M0", 0.15), ("M1", 0.2)),
                    "ingoing Vaidya, Eddington–Finkelstein coordinates (t = v), M(v) linear")
    KRETSCHMANN = "48*M(t)**2/r**6"
    HORIZONS_EXACT = ("r = 2*M(t), M(v) = (M0 + M1)/2 + (M1 - M0)*v/2",)

    def _metric(self, x, M0, M1):
        r, n = _radial(x[..., 1:])
        G = np.empty(x.shape[:-1] + (4, 4))
        G[..., 0, 0] = -(1 - 2 * self.mass(x[..., 0]) / r)
        G[..., 0, 1:] = n
        G[..., 1:, 0] = n
        G[..., 1:, 1:] = np.eye(3) - n[..., :, None] * n[..., None, :]
        return G

    def _kretschmann(self, x, M0, M1):
        return 48 * self.mass(x[..., 0]) ** 2 / np.sum(x[..., 1:] ** 2, axis=-1) ** 3

    def truth(self, t: float = 0.0) -> dict:
        return self._sphere_truth(2 * float(self.mass(t)))


class VaidyaKS(_Vaidya):
    SPEC = FormSpec("vaidya-ks", 4, ("M0", "M1"), (("M0", 0.15), ("M1", 0.2)),
                    "ingoing Vaidya, Kerr–Schild slicing t = v − r, M(v) linear")
    KRETSCHMANN = "48*M(t + r)**2/r**6"
    HORIZONS_EXACT = ("r = 2*(alpha + beta*t)/(1 - 2*beta), alpha = (M0 + M1)/2, beta = (M1 - M0)/2",)

    @classmethod
    def check(cls, v):
        super().check(v)
        if not v["M1"] - v["M0"] < 1:
            raise ReferenceError("vaidya-ks needs M1 - M0 < 1 (dM/dv < 1/2)")

    def _metric(self, x, M0, M1):
        r, n = _radial(x[..., 1:])
        H = 2 * self.mass(x[..., 0] + r) / r
        return _kerr_schild(H, np.concatenate([np.ones_like(r)[..., None], n], -1))

    def _kretschmann(self, x, M0, M1):
        r = np.linalg.norm(x[..., 1:], axis=-1)
        return 48 * self.mass(x[..., 0] + r) ** 2 / r**6

    def truth(self, t: float = 0.0) -> dict:
        a, b = self.alpha_beta
        return self._sphere_truth(2 * (a + b * t) / (1 - 2 * b))


# ---------------------------------------------------------------- boosted and isotropic Schwarzschild

class SchwarzschildBoosted(Spacetime):
    SPEC = FormSpec("schwarzschild-boosted", 4, ("M", "v"), (("M", 0.15), ("v", 0.3)),
                    "Schwarzschild, Kerr–Schild form boosted to velocity v along x")
    KRETSCHMANN = "48*M**2/r'**6, r'**2 = gamma**2*(x - v*t)**2 + y**2 + z**2"
    HORIZONS_EXACT = ("gamma**2*(x - v*t)**2 + y**2 + z**2 = 4*M**2",)

    @classmethod
    def check(cls, v):
        super().check(v)
        if not abs(v["v"]) < 1:
            raise ReferenceError("schwarzschild-boosted needs |v| < 1")

    @property
    def time_dependent(self) -> bool:
        return self.values["v"] != 0

    @property
    def gamma(self) -> float:
        return 1 / np.sqrt(1 - self.values["v"] ** 2)

    def rest_frame(self, x: np.ndarray) -> np.ndarray:
        """x' = Λx: (..., 4), t' = γ(t − vx), x' = γ(x − vt)."""
        g, v = self.gamma, self.values["v"]
        out = x.copy()
        out[..., 0] = g * (x[..., 0] - v * x[..., 1])
        out[..., 1] = g * (x[..., 1] - v * x[..., 0])
        return out

    def _metric(self, x, M, v):
        g = self.gamma
        r, n = _radial(self.rest_frame(x)[..., 1:])
        l = np.stack([g * (1 - v * n[..., 0]), g * (n[..., 0] - v), n[..., 1], n[..., 2]], -1)
        return _kerr_schild(2 * M / r, l)

    def _kretschmann(self, x, M, v):
        return 48 * M * M / np.sum(self.rest_frame(x)[..., 1:] ** 2, axis=-1) ** 3

    def truth(self, t: float = 0.0) -> dict:
        M, v, g = self.values["M"], self.values["v"], self.gamma
        if M == 0:
            return {"horizons": [], "static_limit": [], "verdict": "no_horizon"}
        centre = np.array([v * t, 0.0, 0.0])

        def s_of(n):
            n = np.asarray(n)
            return np.sqrt(g * g * n[:, 0] ** 2 + n[:, 1] ** 2 + n[:, 2] ** 2)

        def static(n):
            s = s_of(n)
            return 2 * M * g * g * (1 - v * g * np.asarray(n)[:, 0] / s) ** 2 / s

        return {"horizons": [{"kind": "black_hole", "centre": centre, "radius": lambda n: 2 * M / s_of(n)}],
                "static_limit": [{"centre": centre.copy(), "radius": static}],
                "verdict": "dynamical_black_hole" if v != 0 else "black_hole"}


class SchwarzschildIsotropic(Spacetime):
    SPEC = FormSpec("schwarzschild-isotropic", 4, ("M",), (("M", 0.15),), "Schwarzschild, isotropic coordinates")
    KRETSCHMANN = "48*M**2/r**6, r = rho*(1 + M/(2*rho))**2"
    HORIZONS_EXACT = ("rho = M/2",)

    def _metric(self, x, M):
        rho = np.linalg.norm(x[..., 1:], axis=-1)
        psi = 1 + M / (2 * rho)
        G = np.zeros(x.shape[:-1] + (4, 4))
        G[..., 0, 0] = -((1 - M / (2 * rho)) / psi) ** 2
        G[..., 1:, 1:] = (psi**4)[..., None, None] * np.eye(3)
        return G

    def _kretschmann(self, x, M):
        rho = np.linalg.norm(x[..., 1:], axis=-1)
        return 48 * M * M / (rho * (1 + M / (2 * rho)) ** 2) ** 6

    def truth(self, t: float = 0.0) -> dict:
        M = self.values["M"]
        if M == 0:
            return {"horizons": [], "static_limit": [], "verdict": "no_horizon"}
        return {"horizons": [sphere(M / 2, 3, kind="black_hole")], "static_limit": [], "verdict": "black_hole"}


# ---------------------------------------------------------------- registry

SPACETIMES: dict[str, type[Spacetime]] = {c.SPEC.name: c for c in [
    KerrKS, KerrBL, BTZRotating, Vaidya, VaidyaKS, SchwarzschildBoosted, SchwarzschildIsotropic]}
SPACETIME_FORMS: dict[str, FormSpec] = {k: c.SPEC for k, c in SPACETIMES.items()}


def make_spacetime(name: str, rest: str) -> Spacetime:
    """The spacetime ``name`` (a key of SPACETIMES) with parameters 'k=v,…' (defaults otherwise)."""
    cls = SPACETIMES[name]
    values = read_values(cls.SPEC, rest)
    cls.check(values)
    return cls(name, tuple((k, values[k]) for k in cls.SPEC.params))
