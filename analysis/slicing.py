"""One time slice of a sampled spacetime: the metric, its first derivatives and their interpolation.

On the slice t = t_k of a field sampled on a grid (t, x¹, …, x^D), D = d − 1, this module holds

    g_μν        (N_1, …, N_D, d, d)      the metric at the nodes
    ∂_α g_μν    (d, N_1, …, N_D, d, d)   α = 0: the time derivative (given by the caller: finite
                                          differences between slices, the live field at t ± δ,
                                          or zero for a stationary field); α ≥ 1: spatial,
                                          fourth-order central differences (second order at the
                                          two nodes nearest each face)

and interpolates both at arbitrary spatial points with cubic B-splines (``scipy.ndimage``), after the
split g = e^L g̃ with e^L = |g|_F/√d: the splines carry g̃, L and their derivatives, and
∂g = e^L(∂g̃ + g̃ ∂L), so a conformal pole (isotropic Schwarzschild's ψ⁴ → ∞ at ρ → 0) sits in the
smooth log L instead of ringing through the splines of g.
``LiveGeometry`` has the same interface for a field given as a function (a checkpoint): it
evaluates g and its derivatives (central differences, t included) exactly where asked, so a
learned field whose features are sharper than any grid is read at its own resolution.  Every
horizon finder reads the geometry through ``.at(y)``.  The inverse metric
is interpolated separately (``inverse_at``): where a chart is singular on a horizon (static
coordinates, g_rr → ∞) the inverse g^{ij} stays smooth, and null surfaces are read from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SPLINE_ORDER = 3


def inverse(a: np.ndarray) -> np.ndarray:
    """a⁻¹ for a stack of matrices (..., n, n); NaN where a matrix is exactly singular (a degenerate
    node of a learned field is a finding for the checks, not a crash)."""
    try:
        return np.linalg.inv(a)
    except np.linalg.LinAlgError:
        out = np.full(a.shape, np.nan)
        ok = np.abs(np.linalg.det(a)) > 0
        out[ok] = np.linalg.inv(a[ok])
        return out


def derivative(a: np.ndarray, coords: np.ndarray, axis: int) -> np.ndarray:
    """∂a/∂x along ``axis``: fourth-order central differences on a uniform axis (second order at
    the two outermost nodes on each side), ``np.gradient`` (second order) on a non-uniform one."""
    n = len(coords)
    if n < 2:
        return np.zeros_like(a)
    step = np.diff(coords)
    if n < 5 or not np.allclose(step, step[0], rtol=1e-9, atol=0):
        return np.gradient(a, coords, axis=axis, edge_order=2 if n >= 3 else 1)
    h = float(step[0])
    out = np.gradient(a, h, axis=axis, edge_order=2)
    a = np.moveaxis(a, axis, 0)
    o = np.moveaxis(out, axis, 0)
    o[2:-2] = (a[:-4] - 8.0 * a[1:-3] + 8.0 * a[3:-1] - a[4:]) / (12.0 * h)
    return out


def spatial_derivatives(G: np.ndarray, axes: tuple[np.ndarray, ...]) -> np.ndarray:
    """∂_i G for i = 1 … D on one slice: G (N_1, …, N_D, d, d) → (D, N_1, …, N_D, d, d)."""
    return np.stack([derivative(G, a, i) for i, a in enumerate(axes)])


class _RecentPoints:
    """The last few results of a point query, by the exact bytes of the points: the finders ask for
    the same points again (a Jacobian that perturbs only ∇h or ∇∇h of a surface keeps its points),
    and a learned field is costly to evaluate.  Results are shared, so callers do not modify them."""

    def __init__(self, size: int = 8):
        self.size, self._items = size, {}

    def get(self, y: np.ndarray, compute):
        y = np.ascontiguousarray(y, dtype=np.float64)
        if self.size < 1:
            return compute(y)
        key = (y.shape, y.tobytes())
        hit = self._items.pop(key, None)
        if hit is None:
            hit = compute(y)
            if len(self._items) >= self.size:
                self._items.pop(next(iter(self._items)))
        self._items[key] = hit  # most recent last
        return hit


def _unique(d: int) -> tuple[np.ndarray, np.ndarray]:
    iu = np.triu_indices(d)
    return iu[0], iu[1]


def _symmetric(flat: np.ndarray, d: int) -> np.ndarray:
    """(..., d(d+1)/2) upper-triangle values → (..., d, d) symmetric."""
    i, j = _unique(d)
    out = np.empty(flat.shape[:-1] + (d, d))
    out[..., i, j] = flat
    out[..., j, i] = flat
    return out


class Interpolant:
    """Channels c on a spatial grid, cubic-spline interpolated at points.

    values: (C, N_1, …, N_D); axes: D increasing coordinate arrays.  ``__call__(y: (P, D))``
    returns (P, C); points outside the grid are clamped to its faces (``valid`` says which
    points are inside)."""

    def __init__(self, values: np.ndarray, axes: tuple[np.ndarray, ...], order: int = SPLINE_ORDER):
        from scipy import ndimage  # loaded where a field is read, not for a command's --help

        self.axes = tuple(np.asarray(a, dtype=np.float64) for a in axes)
        self.order = order if min(len(a) for a in self.axes) > order else 1
        if self.order > 1:
            self.coeffs = np.empty(values.shape)
            for k, c in enumerate(values):  # written in place: one copy of the channels at a time
                ndimage.spline_filter(c, order=self.order, mode="nearest", output=self.coeffs[k])
        else:
            self.coeffs = np.asarray(values, dtype=np.float64)
        self.lo = np.array([a[0] for a in self.axes])
        self.hi = np.array([a[-1] for a in self.axes])

    def index(self, y: np.ndarray) -> np.ndarray:
        """Fractional node indices (D, P) of points y: (P, D)."""
        return np.stack([np.interp(y[:, k], a, np.arange(len(a), dtype=np.float64)) for k, a in enumerate(self.axes)])

    def valid(self, y: np.ndarray, margin: float = 0.0) -> np.ndarray:
        return np.all((y >= self.lo + margin) & (y <= self.hi - margin), axis=-1)

    def __call__(self, y: np.ndarray) -> np.ndarray:
        from scipy import ndimage

        idx = self.index(np.asarray(y, dtype=np.float64).reshape(-1, len(self.axes)))
        return np.stack([ndimage.map_coordinates(c, idx, order=self.order, mode="nearest", prefilter=False)
                         for c in self.coeffs], axis=-1)


@dataclass
class PointGeometry:
    """The geometry at P points: g (P, d, d), g⁻¹ (P, d, d), ∂_α g_μν (P, d, d, d) [α first],
    Γ^λ_μν (P, d, d, d) [λ first]."""

    g: np.ndarray
    ginv: np.ndarray
    dg: np.ndarray
    christoffel: np.ndarray


def christoffel(ginv: np.ndarray, dg: np.ndarray) -> np.ndarray:
    """Γ^λ_μν = ½ g^{λκ}(∂_μ g_κν + ∂_ν g_κμ − ∂_κ g_μν): ginv (P, d, d), dg (P, d, d, d) [α, μ, ν]
    → (P, d, d, d) [λ, μ, ν]."""
    low = 0.5 * (np.einsum("pmkn->pkmn", dg) + np.einsum("pnkm->pkmn", dg) - dg)  # Γ_{κ μν}
    return np.einsum("plk,pkmn->plmn", ginv, low)


class SliceGeometry:
    """The slice t = t_k: interpolated g_μν and ∂_α g_μν, and the interpolated inverse metric.

    G: (N_1, …, N_D, d, d) on the spatial ``axes``; dG_dt: same shape (∂_t G on the slice)."""

    def __init__(self, G: np.ndarray, dG_dt: np.ndarray, axes: tuple[np.ndarray, ...], t: float = 0.0):
        d = G.shape[-1]
        self.d, self.D, self.t = d, d - 1, float(t)
        self.axes = tuple(np.asarray(a, dtype=np.float64) for a in axes)
        self.h = float(max(np.diff(a).max() for a in self.axes))
        i, j = _unique(d)
        self._m = m = len(i)
        # the split g = e^L g̃ with e^L = |g|_F / √d (Frobenius norm, never 0 for a metric): a conformal
        # pole such as isotropic Schwarzschild's ψ⁴ goes into the smooth log L, not into the splines of g
        norm2 = np.maximum(np.einsum("...ij,...ij->...", G, G), 1e-300)
        L = 0.5 * np.log(norm2 / d)
        w = np.exp(-L)
        g = np.moveaxis(G[..., i, j], -1, 0) * w  # (m, N…): g̃, the independent components only
        self._static = not np.any(dG_dt)
        width = m + 1  # g̃ and L
        blocks = 1 + (0 if self._static else 1) + self.D
        channels = np.empty((blocks * width,) + g.shape[1:])  # filled block by block, no concatenated copies
        channels[:m], channels[m] = g, L
        b = 1
        if not self._static:  # ∂_t L = (g : ∂_t g) / |g|²_F, ∂_t g̃ = e^{−L} ∂_t g − g̃ ∂_t L
            dL = np.einsum("...ij,...ij->...", G, dG_dt) / norm2
            channels[width + m] = dL
            channels[width: width + m] = np.moveaxis(dG_dt[..., i, j], -1, 0) * w - g * dL
            b = 2
        for k, a in enumerate(self.axes):
            channels[(b + k) * width: (b + k) * width + m] = derivative(g, a, k + 1)
            channels[(b + k) * width + m] = derivative(L, a, k)
        self._interp = Interpolant(channels, self.axes)
        del channels, norm2
        self._width = width
        self._G = G
        self._inverse: Interpolant | None = None
        self._recent = _RecentPoints()

    @property
    def grid_G(self) -> np.ndarray:
        return self._G

    def inside(self, y: np.ndarray, margin: float = 0.0) -> np.ndarray:
        return self._interp.valid(y, margin)

    def at(self, y: np.ndarray) -> PointGeometry:
        """The geometry at spatial points y: (P, D): g = e^L g̃, ∂g = e^L (∂g̃ + g̃ ∂L)."""
        return self._recent.get(y, self._at)

    def _at(self, y: np.ndarray) -> PointGeometry:
        v = self._interp(y)
        d, m, w = self.d, self._m, self._width
        e = np.exp(v[:, m])[:, None, None]
        gt = _symmetric(v[:, :m], d)
        blocks = [v[:, w * (a + 1): w * (a + 2)] for a in range(d - 1 if self._static else d)]
        dg = [e * (_symmetric(b[:, :m], d) + gt * b[:, m, None, None]) for b in blocks]
        if self._static:  # ∂_t g = 0 was not interpolated
            dg = [np.zeros_like(gt)] + dg
        g = e * gt
        with np.errstate(all="ignore"):
            ginv = inverse(g)
        dg = np.stack(dg, axis=1)
        return PointGeometry(g, ginv, dg, christoffel(ginv, dg))

    def inverse_at(self, y: np.ndarray) -> np.ndarray:
        """g^{μν}: (P, d, d) interpolated from its node values (smooth where G has a pole)."""
        if self._inverse is None:
            d = self.d
            i, j = _unique(d)
            with np.errstate(all="ignore"):
                inv = inverse(self._G)
            inv = np.where(np.isfinite(inv), inv, 0.0)
            self._inverse = Interpolant(np.moveaxis(inv[..., i, j], -1, 0), self.axes)
        return _symmetric(self._inverse(y), self.d)

    def g_tt_at(self, y: np.ndarray) -> np.ndarray:
        """G_tt: (P,) at spatial points y: (P, D)."""
        v = self._interp(y)
        return np.exp(v[:, self._m]) * v[:, 0]


class LiveGeometry:
    """The slice t = t_k of a field given as a function (a checkpoint's MetricField, an analytic
    reference): g and its first derivatives evaluated exactly where asked, derivatives by central
    differences of step ``delta`` in every coordinate (t included).  Same interface as
    ``SliceGeometry``; ``axes`` give the box and the grid spacing h the finders scan with.

    metric: (P, d) points (t first) → (P, d, d) float64."""

    exact = True  # evaluated where asked: no grid resolution limit

    def __init__(self, metric, axes: tuple[np.ndarray, ...], t: float, delta: float = 1e-3):
        self.metric, self.t, self.delta = metric, float(t), float(delta)
        self.axes = tuple(np.asarray(a, dtype=np.float64) for a in axes)
        self.D = len(self.axes)
        self.d = self.D + 1
        self.h = float(max(np.diff(a).max() for a in self.axes))
        self.lo = np.array([a[0] for a in self.axes])
        self.hi = np.array([a[-1] for a in self.axes])
        self._recent = _RecentPoints()

    def _points(self, y: np.ndarray) -> np.ndarray:
        y = np.asarray(y, dtype=np.float64).reshape(-1, self.D)
        return np.column_stack([np.full(len(y), self.t), y])

    def inside(self, y: np.ndarray, margin: float = 0.0) -> np.ndarray:
        return np.all((y >= self.lo + margin) & (y <= self.hi - margin), axis=-1)

    def at(self, y: np.ndarray) -> PointGeometry:
        """g, its inverse, ∂g and the Christoffel symbols at spatial points y: (P, D)."""
        return self._recent.get(y, self._at)

    def _at(self, y: np.ndarray) -> PointGeometry:
        X = self._points(y)
        P, d, dl = len(X), self.d, self.delta
        shifted = [X]
        for a in range(d):
            for s in (1.0, -1.0):
                Xa = X.copy()
                Xa[:, a] += s * dl
                shifted.append(Xa)
        G = self.metric(np.concatenate(shifted)).reshape(2 * d + 1, P, d, d)
        dg = np.stack([(G[1 + 2 * a] - G[2 + 2 * a]) / (2 * dl) for a in range(d)], axis=1)
        g = G[0]
        with np.errstate(all="ignore"):
            ginv = inverse(g)
        return PointGeometry(g, ginv, dg, christoffel(ginv, dg))

    def inverse_at(self, y: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            return inverse(self.metric(self._points(y)))

    def g_tt_at(self, y: np.ndarray) -> np.ndarray:
        return self.metric(self._points(y))[:, 0, 0]
