"""Horizon surfaces on one time slice: marginally trapped surfaces and null (Killing) surfaces.

Both finders work as AHFinderDirect does — a star-shaped surface r = h(n) about a centre, the
horizon equation at collocation points on it, solved for the coefficients of h — with the
equation of ``analysis.expansions``:

* ``trapped_surfaces``: θ_out = 0 (marginally outer trapped, MOTS) and θ_in = 0 (marginally
  past-trapped) surfaces of S = {t = t_k, F = 0}, from the metric and its first derivatives on
  the slice (∂_t g included): the 3+1 expansions where the slice is spacelike on S, the
  covariant ones (``expansions.expansions``) where it is not (null slices).  Valid on spacelike and null slices; where t is not a time function
  or S is not spacelike the equation is undefined and no surface is accepted there.
* ``null_surfaces``: time-independent surfaces with g^{μν}∂_μF∂_νF = 0, the Killing horizons of a
  stationary field, in any chart (static charts included).

Search: the equation's mean over directions on spheres of radius ρ about the centre (ρ from 1.5 h
to the largest ball inside the box, step h/2) brackets each root; from the bracketing sphere the
full surface is solved by Levenberg–Marquardt on the harmonic
coefficients of h (degree 8 on the circle, 6 on the sphere), with a Jacobian built from
finite differences in the local values (h, ∇h, ∇∇h) at each point.  The residual is scaled by the
equation's radial slope times h, so a residual of 1 is the value the equation takes one grid
spacing off the root; a surface is accepted when its largest residual on a second, denser set of
directions is below ``ACCEPT`` (3), it lies inside the box, and at every point the Newton step to
the root along the ray, |eq / ∂_ρ eq| with the slope measured there (``root_displacement``), is
below ``ACCEPT`` cells too: the bracket's slope is one number for the whole surface, and where the
equation is steep without vanishing (a core where θ ∝ 1/α) it made surfaces on which eq keeps its
sign pass.  A surface is ``converged`` when the 90th percentile of the residual is below 0.5 and
its largest value below 1.5, and on a live field (evaluated where asked, no interpolation error)
also every Newton step below 0.5 cells.  Each
surface reports ``resolution`` = max h·|∂g|_F/|g|_F on it (of g^{ij} for null surfaces): above 0.5 (``resolved`` false) the
metric changes by more than half its size across one cell and the surface is not trusted (it does
not count towards a verdict) — unless the geometry is read from the live field (a checkpoint),
which is exact where evaluated.  ``g_tt_min``/``g_tt_max`` on the surface: a time-independent null
surface has ∂_t tangent to it, so G_tt ≥ 0 there (∂_t cannot be timelike on a null surface).  A null
surface's ``g_tt_deficit`` is the largest −G_tt/(h·|∇G_tt|) on it — how many grid spacings of radial
displacement it would take to reach G_tt ≥ 0; above ``CONVERGED_MAX`` (``g_tt_consistent`` false) the
surface contradicts its own definition and does not count.  The area (length in 2+1) is measured with the interpolated spatial
metric; it is None where that disagrees with the inverse of the interpolated inverse metric by
more than 5% (a chart singular on the surface, e.g. static coordinates).

Kinds, from the signs of the equation just inside and just outside the surface (the surface
scaled about its centre by ∓ one grid spacing) and of the other expansion on it:

  θ_out = 0, θ_in < 0, θ_out < 0 inside, > 0 outside     black_hole   (future, outer)
  θ_out = 0, θ_in < 0, θ_out > 0 inside, < 0 outside     inner (a black hole outside it) or
                                                         cosmological (a contracting patch)
  θ_in = 0, θ_out > 0, θ_in > 0 inside, < 0 outside      white_hole   (past, anti-trapped inside)
  θ_in = 0, θ_out > 0, θ_in < 0 inside, > 0 outside      cosmological (anti-trapped outside)
  θ_out = θ_in = 0 on one surface                        bifurcate: the time-symmetric slice of
                                                         a static hole (its kind from θ_out)
  null, g^{FF} < 0 inside, > 0 outside                   black_hole (orientation < 0 or
                                                         time-symmetric chart) / white_hole (> 0)
  null, g^{FF} > 0 inside, < 0 outside                   inner when a black-hole null surface
                                                         lies outside it, else cosmological
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.expansions import expansions, expansions_3p1, null_condition
from analysis import structure
from analysis.slicing import PointGeometry, SliceGeometry, inverse
from analysis.surfaces import StarSurface, SurfacePoints, centroid, directions, induced_area, radius_stats

ACCEPT = 3.0  # largest scaled residual (in grid spacings of radial displacement) of an accepted surface
CONVERGED = 0.5  # 90th percentile of the scaled residual on a converged surface …
CONVERGED_MAX = 1.5  # … and its largest value (a few grid-aligned outliers allowed; a chart singular on the
                     # horizon or a spurious surface exceeds it)
RESOLVED = 0.5  # largest h·|∂g|/|g| on a resolved surface (the metric changes by less than half per cell)
STALL, STALL_WINDOW = 1e-3, 3  # a fit whose |r|² fell by < 0.1% over its last 3 accepted steps has stalled
SAME = 1.0  # surfaces closer than this many grid spacings (median radius and centre) are one


@dataclass(frozen=True)
class FinderOptions:
    degree: int | None = None  # harmonic degree of h: 8 (D = 2), 6 (D = 3)
    directions: int | None = None  # collocation directions: 64 (D = 2), 240 (D = 3)
    scan_directions: int | None = None  # directions on the scanning spheres: 32 / 64
    max_candidates: int = 6  # roots tried per equation, outermost first

    def resolved(self, D: int) -> "FinderOptions":
        return FinderOptions(self.degree or (8 if D == 2 else 6), self.directions or (64 if D == 2 else 240),
                             self.scan_directions or (32 if D == 2 else 64), self.max_candidates)


# ---------------------------------------------------------------- the equations

def _stacked(sps: list[SurfacePoints]) -> SurfacePoints:
    """Surfaces sampled at the same points, their arrays stacked along the points' axis."""
    return SurfacePoints(*(np.concatenate([getattr(s, f) for s in sps]) for f in ("n", "h", "y", "dF", "ddF")))


def _tiled(a: np.ndarray, copies: int) -> np.ndarray:
    return np.concatenate([a] * copies)


def _theta(geom: SliceGeometry, which: int):
    """θ_out (which = 0) or θ_in (1): the 3+1 expansions where the slice is spacelike on the whole
    surface, the covariant ones otherwise (null slices).  ``eq.same_points(sps)`` is the equation
    on several surfaces through the same points (a Jacobian's ∇h and ∇∇h columns): one geometry,
    one stacked evaluation, the same values as ``eq`` on each."""
    def eq(sp):
        pg = geom.at(sp.y)
        out, inn, valid = expansions_3p1(pg, sp)
        if not valid.all():
            out, inn, valid = expansions(pg, sp)
        return (out, inn)[which], valid

    def same_points(sps):
        pg = geom.at(sps[0].y)
        C, P = len(sps), len(sps[0].h)
        stacked = PointGeometry(*(_tiled(x, C) for x in (pg.g, pg.ginv, pg.dg, pg.christoffel)))
        out, inn, valid = expansions_3p1(stacked, _stacked(sps))
        res = []
        for c, sp in enumerate(sps):
            o, i, v = out[c * P:(c + 1) * P], inn[c * P:(c + 1) * P], valid[c * P:(c + 1) * P]
            if not v.all():
                o, i, v = expansions(pg, sp)
            res.append(((o, i)[which], v))
        return res

    eq.same_points = same_points
    return eq


def _null(geom: SliceGeometry):
    def eq(sp):
        phi, _, valid = null_condition(geom.inverse_at(sp.y), sp.dF)
        return phi, valid

    def same_points(sps):
        P = len(sps[0].h)
        phi, _, valid = null_condition(_tiled(geom.inverse_at(sps[0].y), len(sps)), _stacked(sps).dF)
        return [(phi[c * P:(c + 1) * P], valid[c * P:(c + 1) * P]) for c in range(len(sps))]

    eq.same_points = same_points
    return eq


def ball_radius(geom: SliceGeometry, centre: np.ndarray) -> float:
    """Radius of the largest ball about centre inside the grid, less one spacing."""
    return structure.ball_radius(geom.axes, centre) - geom.h


def sphere_scan(geom: SliceGeometry, centre: np.ndarray, eq, radii: np.ndarray, count: int) -> np.ndarray:
    """Mean of the equation over ``count`` directions on each sphere about centre: (R,);
    NaN where any point is invalid."""
    D = geom.D
    n = directions(D, count)
    R = len(radii)
    surf = StarSurface(centre, D, 0, np.tile(n, (R, 1)))  # every sphere at once
    h = np.repeat(radii, len(n))
    sp = surf.points_from(h, np.zeros((len(h), D)), np.zeros((len(h), D, D)))
    v, valid = eq(sp)
    ok = (valid & geom.inside(sp.y)).reshape(R, len(n)).all(-1)
    return np.where(ok, v.reshape(R, len(n)).mean(-1), np.nan)


def _brackets(radii: np.ndarray, f: np.ndarray) -> list[tuple[int, int]]:
    """Index pairs (i, i+1) of consecutive valid scan values of opposite sign, outermost first."""
    out = []
    for i in range(len(f) - 1):
        a, b = f[i], f[i + 1]
        if not (np.isfinite(a) and np.isfinite(b) and a != 0 and np.sign(a) != np.sign(b)):
            continue
        # a clean crossing: the neighbours (where valid) keep the signs of the bracket
        if i > 0 and not (np.isfinite(f[i - 1]) and np.sign(f[i - 1]) == np.sign(a)):
            continue
        if i + 2 < len(f) and not (np.isfinite(f[i + 2]) and np.sign(f[i + 2]) == np.sign(b)):
            continue
        out.append((i, i + 1))
    return out[::-1]


def solve_surface(geom: SliceGeometry, centre: np.ndarray, eq, rho0: float, slope: float,
                  opts: FinderOptions) -> dict | None:
    """The star-shaped surface about centre on which eq = 0, started from the sphere rho0;
    None if it does not converge inside the box within ``ACCEPT``."""
    D, h = geom.D, geom.h
    scale = max(abs(slope) * h, 1e-300)
    surf = StarSurface(centre, D, opts.degree, directions(D, opts.directions))
    big = 10.0

    def scaled(v, valid, sp):
        r = v / scale
        r[~valid | ~geom.inside(sp.y)] = big
        return np.clip(r, -big, big)

    def residual(sp):
        if not (sp.h > 0.5 * h).all():
            return np.full(len(sp.h), big)
        return scaled(*eq(sp), sp)

    def same_points(sps):  # surfaces through the same points: one evaluation of the equation
        if not (sps[0].h > 0.5 * h).all():
            return [np.full(len(sp.h), big) for sp in sps]
        return [scaled(v, valid, sp) for (v, valid), sp in zip(eq.same_points(sps), sps)]

    a = levenberg_marquardt(surf, residual, surf.basis.sphere(rho0), step=1e-6 * max(rho0, h),
                            same_points=same_points if hasattr(eq, "same_points") else None)
    if a is None:
        return None
    check = StarSurface(centre, D, opts.degree, directions(D, 2 * opts.directions + 1))
    sp = check.points(a)
    if not (sp.h > 0.5 * h).all() or not geom.inside(sp.y).all():
        return None
    v, valid = eq(sp)
    if not valid.all():
        return None
    r = np.abs(v / scale)
    res = float(r.max())
    if not np.isfinite(res) or res > ACCEPT:
        return None
    steps = root_displacement(geom, check, a, eq, v)
    steps = steps[~np.isnan(steps)]
    newton = float(steps.max()) if steps.size else np.inf
    if newton > ACCEPT:
        return None
    return {"a": a, "check": check, "points": sp, "residual_max": res, "residual_p90": float(np.quantile(r, 0.9)),
            "scale": scale, "root_displacement_max": newton}


def root_displacement(geom: SliceGeometry, check: StarSurface, a: np.ndarray, eq, v: np.ndarray) -> np.ndarray:
    """|eq / ∂_ρ eq| at each point of the surface, in grid spacings: the Newton step to the root along
    the point's ray, with the slope ∂_ρ eq measured there (the surface scaled about its centre so that
    it moves by ±h/2).  NaN where the scaled points are invalid or outside the box.

    The residual test of ``solve_surface`` divides by the slope of the bracketing scan — one number
    for the whole surface.  Where the equation is steep but does not vanish (deep inside a core
    where θ ∝ 1/α with the lapse α → 0) a surface on which |eq| is everywhere small against that
    slope passes it, though eq keeps its sign across it at many points; such a surface moves with
    the search centre and with rounding.  At a root the local Newton step is a small fraction of a
    cell at every point."""
    rho = check.points(a).h
    f = 0.5 * geom.h / float(np.median(rho))
    vals = []
    for s in (1.0 - f, 1.0 + f):
        sp = check.points(a * s)
        w, valid = eq(sp)
        vals.append(np.where(valid & geom.inside(sp.y), w, np.nan))
    slope = (vals[1] - vals[0]) / (2.0 * f * rho)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.abs(v / slope) / geom.h
    return np.where(np.isfinite(slope), step, np.nan)


def levenberg_marquardt(surf: StarSurface, residual, a: np.ndarray, step: float, iterations: int = 40,
                        tol: float = 1e-10, stall: float = STALL, window: int = STALL_WINDOW,
                        same_points=None) -> np.ndarray | None:
    """Minimise |r(a)|² (r: pointwise residuals on the surface) by Levenberg–Marquardt with the
    local-structure Jacobian of ``StarSurface.jacobian``; None if it breaks down.

    A rejected step raises the damping λ by ν and doubles ν (ν = 4 after every accepted step;
    Nielsen's rule), so a search that cannot improve reaches λ = 10⁸ in a few trials rather than
    the ~25 that a fixed factor takes from λ = 10⁻⁹.  It also stops as soon as the damped step is
    below the convergence tolerance (|δa| ≤ tol·|a|): a smaller step would end it as converged
    if accepted, so the trials that would follow change a by less than tol.  And it stops a fit
    that has stalled: |r|² fell by less than ``stall`` (a fraction) over the last ``window``
    accepted steps.  A fit that converges to a root falls by orders of magnitude a step; one that
    crawls along a valley of |r|² ≫ 0 (no root there) would otherwise take all its iterations.
    ``same_points`` (optional): the residuals of several surfaces through the same points at once,
    for the Jacobian's columns that keep the points (``StarSurface.jacobian``)."""
    r = residual(surf.points(a))
    cost, lam = float(r @ r), 1e-3
    costs = [cost]
    for _ in range(iterations):
        J = surf.jacobian(residual, a, r, step, same_points)
        A, g = J.T @ J, J.T @ r
        improved, nu = False, 4.0
        while lam < 1e8:
            try:
                da = -np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-12), g)
            except np.linalg.LinAlgError:
                return None
            if np.abs(da).max() <= tol * np.abs(a).max():
                break
            r_new = residual(surf.points(a + da))
            c_new = float(r_new @ r_new)
            if np.isfinite(c_new) and c_new < cost:
                a, r, lam, improved = a + da, r_new, max(lam / 3, 1e-9), True
                done = cost - c_new <= tol * max(cost, 1e-300) or np.abs(da).max() <= tol * np.abs(a).max()
                cost = c_new
                break
            lam, nu = lam * nu, 2.0 * nu
        costs.append(cost)
        if len(costs) > window and costs[-1 - window] - cost <= stall * costs[-1 - window]:
            break
        if not improved or done or cost < 1e-24:
            break
    return a if np.all(np.isfinite(a)) else None


def _signs_off(geom: SliceGeometry, check: StarSurface, a: np.ndarray, eq, eps: float) -> tuple[int, int]:
    """Median sign of eq on the surface scaled by (1 − eps) and (1 + eps) about its centre."""
    out = []
    for f in (1 - eps, 1 + eps):
        sp = check.points(a * f)
        v, valid = eq(sp)
        ok = valid & geom.inside(sp.y)
        out.append(int(np.sign(np.median(v[ok]))) if ok.any() else 0)
    return out[0], out[1]


def _describe(geom: SliceGeometry, found: dict, method: str, condition: str) -> dict:
    sp, check = found["points"], found["check"]
    c = centroid(check.centre, sp.n, sp.h)
    pg = geom.at(sp.y)
    if method == "trapped_surface":  # h·|∂g|/|g| of the metric the equation reads
        dgn = np.linalg.norm(pg.dg[:, 1:], axis=(-1, -2)).max(axis=-1)
        resolution = float((geom.h * dgn / np.linalg.norm(pg.g, axis=(-1, -2))).max())
    else:  # … of the spatial inverse metric g^{ij}, by differences of half a cell along each axis
        gi = geom.inverse_at(sp.y)[:, 1:, 1:]
        steps = [np.linalg.norm((geom.inverse_at(sp.y + 0.5 * geom.h * e) - geom.inverse_at(sp.y - 0.5 * geom.h * e))
                                [:, 1:, 1:], axis=(-1, -2)) for e in np.eye(geom.D)]
        resolution = float((np.max(steps, axis=0) / np.linalg.norm(gi, axis=(-1, -2))).max())
    regular = inverse(geom.inverse_at(sp.y))[:, 1:, 1:]
    chart_ok = bool(np.abs(regular - pg.g[:, 1:, 1:]).max() <= 0.05 * np.abs(pg.g[:, 1:, 1:]).max())
    area = None
    if chart_ok:
        fine = StarSurface(check.centre, geom.D, check.basis.degree, directions(geom.D, 512 if geom.D == 2 else 1500))
        fp = fine.points(found["a"])
        area = induced_area(fp.y, fp.n, lambda y: geom.at(y).g[:, 1:, 1:])
    g_tt = pg.g[:, 0, 0]
    extra = {}
    if method == "null_surface":  # ∂_t is tangent to a time-independent null surface: G_tt ≥ 0 on it
        slope = np.linalg.norm(pg.dg[:, 1:, 0, 0], axis=-1)
        deficit = np.maximum(-g_tt, 0.0) / np.maximum(geom.h * slope, np.finfo(float).tiny)
        extra = {"g_tt_deficit": float(deficit.max()), "g_tt_consistent": bool(deficit.max() <= CONVERGED_MAX)}
    return {"method": method, "condition": condition, **radius_stats(sp.y, c), "centre": c, "area": area, **extra,
            "residual_max": found["residual_max"], "residual_p90": found["residual_p90"],
            "converged": converged(found, getattr(geom, "exact", False)),
            "root_displacement_max": found["root_displacement_max"], "resolution": resolution,
            "resolved": bool(getattr(geom, "exact", False) or resolution <= RESOLVED),
            "g_tt_min": float(g_tt.min()), "g_tt_max": float(g_tt.max()), "_n": sp.n, "_y": sp.y}


def converged(found: dict, exact: bool) -> bool:
    """The scaled residual's 90th percentile ≤ CONVERGED and its largest value ≤ CONVERGED_MAX; on a
    geometry evaluated where asked (``exact``: a checkpoint's live field) also the largest pointwise
    Newton step to the root ≤ CONVERGED cells.  There no interpolation error limits the solve.
    Measured on learned checkpoints (README, "Accuracy"): the horizons that persist under a 10⁻¹²
    perturbation of G take steps of 0 to 0.2 cells; the surfaces that Levenberg–Marquardt leaves
    half-solved in a core where G_tt ~ 10²–10⁴ take 0.7–2.9 cells at a few points, and they appear
    or vanish with a shift of the search centre by a sixteenth of a cell."""
    ok = found["residual_p90"] <= CONVERGED and found["residual_max"] <= CONVERGED_MAX
    return bool(ok and (not exact or found["root_displacement_max"] <= CONVERGED))


def _dedupe(surfaces: list[dict], h: float) -> list[dict]:
    out: list[dict] = []
    for s in surfaces:
        same = [o for o in out if abs(o["r_median"] - s["r_median"]) <= SAME * h
                and np.linalg.norm(o["centre"] - s["centre"]) <= SAME * h]
        if same:
            o = same[0]
            if s["condition"] != o["condition"] and "expansion" in s["condition"] + o["condition"]:
                o["bifurcate"] = True
                o.setdefault("conditions", [o["condition"]]).append(s["condition"])
            continue
        out.append(s)
    return sorted(out, key=lambda s: -s["r_median"])


def _candidates(geom, centre, eq, opts):
    h = geom.h
    rmax = ball_radius(geom, centre)
    radii = np.arange(1.5 * h, rmax + 1e-12, 0.5 * h)
    if len(radii) < 2:
        return []
    f = sphere_scan(geom, centre, eq, radii, opts.scan_directions)
    out = []
    for i, j in _brackets(radii, f)[: opts.max_candidates]:
        a, b = f[i], f[j]
        rho0 = radii[i] if a == 0 else radii[i] - a * (radii[j] - radii[i]) / (b - a)
        out.append((float(rho0), (b - a) / (radii[j] - radii[i])))
    return out


def trapped_surfaces(geom: SliceGeometry, centre: np.ndarray, opts: FinderOptions = FinderOptions()) -> list[dict]:
    """Marginally trapped surfaces (θ_out = 0 or θ_in = 0) on the slice, outermost first."""
    opts = opts.resolved(geom.D)
    found = []
    eqs = {"expansion_out": _theta(geom, 0), "expansion_in": _theta(geom, 1)}
    for cond, eq in eqs.items():
        for rho0, slope in _candidates(geom, centre, eq, opts):
            sol = solve_surface(geom, centre, eq, rho0, slope, opts)
            if sol is None:
                continue
            s = _describe(geom, sol, "trapped_surface", cond)
            eps = float(np.clip(geom.h / s["r_median"], 0.02, 0.3))
            s["inside_sign"], s["outside_sign"] = _signs_off(geom, sol["check"], sol["a"], eq, eps)
            other = eqs["expansion_in" if cond == "expansion_out" else "expansion_out"]
            v, valid = other(sol["points"])
            s["other_expansion"] = float(np.median(v[valid])) / sol["scale"] if valid.any() else None
            found.append(s)
    surfaces = _dedupe(found, geom.h)
    for k, s in enumerate(surfaces):
        s.setdefault("bifurcate", False)
        s["kind"] = _trapped_kind(s, any(o["kind"] == "black_hole" for o in surfaces[:k]))
    return surfaces


def _trapped_kind(s: dict, black_hole_outside: bool) -> str:
    inside, outside = s["inside_sign"], s["outside_sign"]
    other = s.get("other_expansion")
    if s["condition"] == "expansion_out" or s.get("bifurcate"):
        if s.get("bifurcate") or (other is not None and other < 0):
            if inside < 0 < outside:
                return "black_hole"
            if inside > 0 > outside:  # trapped outside: inside a black hole, or a contracting cosmology
                return "inner" if black_hole_outside else "cosmological"
    if s["condition"] == "expansion_in" and other is not None and other > 0:
        if inside > 0 > outside:
            return "white_hole"
        if inside < 0 < outside:
            return "cosmological"
    return "marginal"


def null_surfaces(geom: SliceGeometry, centre: np.ndarray, opts: FinderOptions = FinderOptions()) -> list[dict]:
    """Null (Killing-horizon) surfaces g^{FF} = 0 of a stationary field, outermost first."""
    opts = opts.resolved(geom.D)
    eq = _null(geom)
    found = []
    for rho0, slope in _candidates(geom, centre, eq, opts):
        sol = solve_surface(geom, centre, eq, rho0, slope, opts)
        if sol is None:
            continue
        s = _describe(geom, sol, "null_surface", "null")
        eps = float(np.clip(geom.h / s["r_median"], 0.02, 0.3))
        s["inside_sign"], s["outside_sign"] = _signs_off(geom, sol["check"], sol["a"], eq, eps)
        _, orient, valid = null_condition(geom.inverse_at(sol["points"].y), sol["points"].dF)
        o = float(np.median(orient[valid])) if valid.any() else 0.0
        s["orientation"] = "future" if o < -1e-6 else "past" if o > 1e-6 else "time_symmetric"
        s["bifurcate"] = s["orientation"] == "time_symmetric"
        found.append(s)
    surfaces = _dedupe(found, geom.h)
    for k, s in enumerate(surfaces):
        if s["inside_sign"] < 0 < s["outside_sign"]:
            s["kind"] = "white_hole" if s["orientation"] == "past" else "black_hole"
        elif s["inside_sign"] > 0 > s["outside_sign"]:
            outer_bh = any(o["inside_sign"] < 0 < o["outside_sign"] for o in surfaces[:k])
            s["kind"] = "inner" if outer_bh else "cosmological"
        else:
            s["kind"] = "marginal"
    return surfaces
