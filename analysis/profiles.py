"""Radial G_tt profiles, their sign changes, horizon radii and the verdict.

Radial bins.  The nodes of one time slice are binned by spatial radius r in shells of the
grid spacing h: bin k holds (k − ½)h ≤ r < (k + ½)h, up to the radius r_max of the largest
ball inside the box (so every shell is complete).  A bin's radius is the (lower) median r of its
nodes and its value the median of G_tt over them (the angular median; the angular mean is
reported too).  Where G_tt is monotone in r across a shell (a spherically symmetric field)
the median is read at the lower-median node by radius, so the profile points are exact
samples (r, G_tt(r)), also for shells with an even node count.

Sign changes.  A profile value counts as zero when |f| ≤ τ = max(rel_tol·median|f|, 1e-12);
signs are read on the non-zero values only, so noise around zero or a double root that only
touches zero (f ≤ 0 on both sides) is not a crossing but a *touch*.  Each crossing is
located below the grid spacing as the root of a local cubic spline (scipy) through the
profile points around the bracket.

Verdicts from the sequence of signs from the centre outwards:
  (+, −) black_hole       (−, +, −) shell_flip        (−) no_horizon
  (−, +) inverted_horizon (+, −, +) inverted_shell    (+) g_tt_positive_everywhere
  ≥ 3 crossings multiple_crossings                    no non-zero value: degenerate
and, over time, time_dependent when the per-slice verdicts differ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.sampled import SampledField

PATTERNS = {(1, -1): "black_hole", (-1, 1, -1): "shell_flip", (-1,): "no_horizon", (-1, 1): "inverted_horizon",
            (1, -1, 1): "inverted_shell", (1,): "g_tt_positive_everywhere", (): "degenerate"}
VERDICTS = tuple(PATTERNS.values()) + ("multiple_crossings", "time_dependent")
REL_TOL = 2e-3
ABS_TOL = 1e-12
FAR_RANGE = (0.85, 0.95)  # far region, as fractions of r_max


@dataclass(frozen=True)
class RadialBins:
    labels: np.ndarray  # (N_1, …, N_{d−1}) int: bin of each node, −1 outside r_max
    r: np.ndarray  # (B,) lower-median node radius per bin, strictly increasing
    counts: np.ndarray  # (B,) nodes per bin
    width: float  # h
    order: np.ndarray  # flat node indices sorted by (bin, r) (nodes inside r_max only)
    starts: np.ndarray  # (B,) start of each bin in ``order``

    def median(self, values: np.ndarray) -> np.ndarray:
        """Per-bin median of values: (..., N_1, …, N_{d−1}) → (..., B).

        Where the values are monotone in r across a bin (a spherically symmetric quantity)
        the median is taken at the lower-median node by radius, which is then the value at
        the bin radius ``r`` exactly, also for an even count; elsewhere it is np.median."""
        lead = values.shape[: values.ndim - self.labels.ndim]
        flat = values.reshape(lead + (-1,))[..., self.order]
        ends = np.append(self.starts[1:], flat.shape[-1])
        out = np.empty(lead + (len(self.starts),))
        for b, (a, e) in enumerate(zip(self.starts, ends)):
            v = flat[..., a:e]
            dv = np.diff(v, axis=-1)
            eps = 64 * np.finfo(np.float64).eps * np.abs(v).max(axis=-1, keepdims=True)  # ties up to rounding
            mono = np.all(dv >= -eps, axis=-1) | np.all(dv <= eps, axis=-1)
            out[..., b] = np.where(mono, v[..., (e - a - 1) // 2], np.median(v, axis=-1))
        return out

    def mean(self, values: np.ndarray) -> np.ndarray:
        lead = values.shape[: values.ndim - self.labels.ndim]
        flat = values.reshape(lead + (-1,))[..., self.order]
        return np.add.reduceat(flat, self.starts, axis=-1) / self.counts


def radial_bins(sf: SampledField) -> RadialBins:
    h = sf.spatial_spacing
    r = sf.radius()
    k = np.floor(r / h + 0.5).astype(np.int64)
    k[r > sf.r_max * (1 + 1e-12)] = -1
    used = np.unique(k[k >= 0])
    labels = np.full(k.shape, -1, dtype=np.int64)
    remap = np.full(int(k.max()) + 1 if k.max() >= 0 else 1, -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    labels[k >= 0] = remap[k[k >= 0]]
    flat, rf = labels.ravel(), r.ravel()
    inside = np.flatnonzero(flat >= 0)
    order = inside[np.lexsort((rf[inside], flat[inside]))]
    counts = np.bincount(flat[inside], minlength=len(used))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    return RadialBins(labels, rf[order][starts + (counts - 1) // 2], counts, h, order, starts)


@dataclass(frozen=True)
class Crossing:
    r: float  # located radius
    inside: int  # sign of G_tt just inside
    bracket: tuple[float, float]  # profile radii of the last value of one sign and the first of the other


@dataclass(frozen=True)
class SignReading:
    verdict: str
    signs: tuple[int, ...]  # signs of the runs of non-zero values, centre outwards
    crossings: tuple[Crossing, ...]
    touches: tuple[float, ...]  # radii where f comes within τ of zero without changing sign
    tolerance: float

    @property
    def horizons(self) -> list[float]:
        return sorted(c.r for c in self.crossings)

    def to_dict(self) -> dict:
        return {"verdict": self.verdict, "horizons": self.horizons, "signs": list(self.signs),
                "touches": list(self.touches), "sign_changes": len(self.crossings), "tolerance": self.tolerance,
                "crossings": [{"r": c.r, "inside_sign": c.inside, "bracket": list(c.bracket)} for c in self.crossings]}


def zero_tolerance(f: np.ndarray, rel_tol: float = REL_TOL, abs_tol: float = ABS_TOL) -> float:
    return float(max(abs_tol, rel_tol * np.median(np.abs(f))))


def locate_root(r: np.ndarray, f: np.ndarray, i: int, j: int) -> float:
    """Root of the profile between r[i] and r[j] (f[i], f[j] of opposite sign, i < j):
    a cubic spline through the points i−2 … j+2, its root in [r_i, r_j] nearest to the
    linear interpolation; the linear interpolation itself if the spline has none there."""
    ks = [k for k in range(i, j) if f[k] == 0 or np.sign(f[k]) != np.sign(f[k + 1])]
    k = ks[len(ks) // 2]
    linear = float(r[k] if f[k] == 0 else r[k] - f[k] * (r[k + 1] - r[k]) / (f[k + 1] - f[k]))
    lo, hi = max(0, i - 2), min(len(r), j + 3)
    if hi - lo >= 4:
        from scipy.interpolate import CubicSpline

        roots = CubicSpline(r[lo:hi], f[lo:hi]).roots(extrapolate=False)
        roots = roots[(roots >= r[i]) & (roots <= r[j])]
        if len(roots):
            return float(roots[np.argmin(np.abs(roots - linear))])
    return linear


def read_signs(r: np.ndarray, f: np.ndarray, rel_tol: float = REL_TOL) -> SignReading:
    """Sign pattern, crossings, touches and verdict of a radial profile f(r): (B,)."""
    tol = zero_tolerance(f, rel_tol)
    cls = np.where(f > tol, 1, np.where(f < -tol, -1, 0))
    nz = np.flatnonzero(cls)
    crossings, signs = [], []
    for a, b in zip(nz[:-1], nz[1:]):
        if cls[a] != cls[b]:
            crossings.append(Crossing(locate_root(r, f, int(a), int(b)), int(cls[a]), (float(r[a]), float(r[b]))))
    for k in nz:
        if not signs or signs[-1] != cls[k]:
            signs.append(int(cls[k]))
    touches = []
    zero_runs = np.split(np.flatnonzero(cls == 0), np.flatnonzero(np.diff(np.flatnonzero(cls == 0)) > 1) + 1)
    for run in zero_runs:
        if len(run) == 0:
            continue
        before = cls[run[0] - 1] if run[0] > 0 else 0
        after = cls[run[-1] + 1] if run[-1] + 1 < len(cls) else 0
        if before == 0 or after == 0 or before == after:
            touches.append(float(r[run[np.argmin(np.abs(f[run]))]]))
    verdict = PATTERNS.get(tuple(signs), "multiple_crossings")
    return SignReading(verdict, tuple(signs), tuple(crossings), tuple(touches), tol)


def far_value(r: np.ndarray, f: np.ndarray, r_max: float) -> tuple[float, tuple[float, float]]:
    """Median of f over the far region r ∈ [0.85, 0.95]·r_max (the nearest bin to 0.9 r_max if empty)."""
    lo, hi = FAR_RANGE[0] * r_max, FAR_RANGE[1] * r_max
    sel = (r >= lo) & (r <= hi)
    if not sel.any():
        sel = np.abs(r - 0.9 * r_max) == np.abs(r - 0.9 * r_max).min()
    return float(np.median(f[sel])), (lo, hi)


def g_tt_profiles(sf: SampledField, rel_tol: float = REL_TOL, bins: RadialBins | None = None) -> dict:
    """Per-slice and over-time G_tt profiles with their sign readings.

    Returns a dict with r (B,), g_tt (T, B) angular medians, g_tt_mean (T, B), g_tt_over_time
    (B,) = median over slices, per_slice [{t, verdict, horizons, …}], over_time (reading),
    verdict, horizons, g_tt_center (+ its radius), g_tt_far (+ its range)."""
    bins = radial_bins(sf) if bins is None else bins
    gtt = sf.G[..., 0, 0]  # (T, N_1, …)
    med, mean = bins.median(gtt), bins.mean(gtt)
    over = np.median(med, axis=0)
    per_slice = []
    for t, f in zip(sf.times, med):
        rd = read_signs(bins.r, f, rel_tol)
        per_slice.append({"t": float(t), **rd.to_dict(), "g_tt_center": float(f[0]),
                          "g_tt_far": far_value(bins.r, f, sf.r_max)[0]})
    ot = read_signs(bins.r, over, rel_tol)
    kinds = {p["verdict"] for p in per_slice}
    verdict = "time_dependent" if len(kinds) > 1 else ot.verdict if kinds == {ot.verdict} else next(iter(kinds))
    far, far_range = far_value(bins.r, over, sf.r_max)
    return {"r": bins.r, "counts": bins.counts, "g_tt": med, "g_tt_mean": mean, "g_tt_over_time": over,
            "per_slice": per_slice, "over_time": ot.to_dict(), "verdict": verdict, "horizons": ot.horizons,
            "g_tt_center": float(over[0]), "g_tt_center_r": float(bins.r[0]), "g_tt_far": far,
            "far_range": list(far_range), "bin_width": bins.width}


def plane_of(sf: SampledField, t_index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str]:
    """(x¹, x², G on the plane (N1, N2, d, d), spatial x (N1, N2, d−1), description) at slice t_index;
    further spatial coordinates at their node nearest 0."""
    d = sf.d
    G = sf.G[t_index]
    idx, fixed = [], []
    for k in range(3, d):
        j = int(np.argmin(np.abs(sf.axes[k])))
        idx.append(j)
        fixed.append(f"x{k} = {sf.axes[k][j]:.3g}")
    for j in idx:
        G = G[:, :, j]
    x1, x2 = sf.axes[1], sf.axes[2]
    X = np.stack(np.meshgrid(x1, x2, indexing="ij"), -1)
    if d > 3:
        X = np.concatenate([X, np.broadcast_to(np.array([sf.axes[k][j] for k, j in zip(range(3, d), idx)]),
                                               X.shape[:2] + (d - 3,))], -1)
    what = f"t = {sf.times[t_index]:.3g}" + (", " + ", ".join(fixed) if fixed else "")
    return x1, x2, G, X, what
