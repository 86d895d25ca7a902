"""The horizon analysis of a sampled field: per slice, then for the field.

For every slice t_k:
  1. ∂_t G on the slice: from the field itself at t_k ± δ (a checkpoint or an analytic
     reference), else central differences between neighbouring slices (a sampled ``.npz``), else
     zero when there is one slice (K from stationarity: said so in ``time_derivative``);
  2. the structure centre (``structure.structure_centre``);
  3. the trapped surfaces (``horizons.trapped_surfaces``) about it, read from the grid
     (cubic splines) or, for a checkpoint, from the live field itself; where an outermost
     black-hole horizon is found away from the starting centre the search is repeated about its
     centroid, which becomes the slice's centre;
  4. the static limit G_tt = 0 and the sign pattern of G_tt about the centre;
  5. the twist of ξ = G_tμ.
Then the field: stationary (pointwise change), null surfaces on the median-over-time field when
it is stationary (in any chart: static charts are read this way), static (stationary and
twist-free), verdicts per slice and for the field (``verdicts``), and the horizons of the
median-over-time field.
"""

from __future__ import annotations

import numpy as np

from analysis.expansions import null_condition
from analysis.horizons import FinderOptions, null_surfaces, trapped_surfaces
from analysis.sampled import SampledField, grid_points
from analysis.slicing import LiveGeometry, SliceGeometry
from analysis.stationarity import STATIONARY_TOL, TWIST_TOL, local_change, twist
from analysis.structure import static_limit_surfaces, structure_centre
from analysis.surfaces import directions
from analysis.verdicts import counted, field_verdict, genuine, has_black_hole, slice_verdict

SPHERICAL_TOL = 0.05  # median anisotropy of a spherically symmetric field
TIME_STEP = 1e-3  # δ of the live time derivative, in units of the box


def time_derivatives(sf: SampledField, metric=None, delta: float = TIME_STEP):
    """(k → ∂_t G on slice k: (N…, d, d), description)."""
    if metric is not None:
        spatial = grid_points((np.zeros(1),) + tuple(sf.axes[1:]))[0]
        shape = spatial.shape[:-1]
        d = sf.d

        def at(k):
            X = spatial.reshape(-1, d).copy()
            X[:, 0] = sf.times[k] + delta
            Gp = metric(X)
            X[:, 0] = sf.times[k] - delta
            return ((Gp - metric(X)) / (2 * delta)).reshape(shape + (d, d))
        return at, f"the field itself at t ± {delta:g}"
    if len(sf.times) >= 2:
        t = sf.times

        def between(k, rows=slice(None)):  # second order inside (non-uniform spacing allowed), first order at the ends
            G = sf.G[:, rows]  # rows: a block of the first spatial axis (node by node: the same values)
            if k == 0:
                return (G[1] - G[0]) / (t[1] - t[0])
            if k == len(t) - 1:
                return (G[k] - G[k - 1]) / (t[k] - t[k - 1])
            a, b = t[k] - t[k - 1], t[k + 1] - t[k]
            return (a * a * G[k + 1] - b * b * G[k - 1] + (b * b - a * a) * G[k]) / (a * b * (a + b))
        return between, "finite differences between the sampled slices"
    return (lambda k: np.zeros_like(sf.G[0])), "zero: one slice, K from stationarity (assumed)"


def _median_dt(sf: SampledField, part, rows: int = 8) -> np.ndarray:
    """The median over slices of ∂_t G, node by node: part(k, rows) is slice k's ∂_t G on a block of
    the first spatial axis; taken ``rows`` nodes at a time, so that the slices' ∂_t G are never all held."""
    out = np.empty(sf.G.shape[1:])
    for s in range(0, out.shape[0], rows):
        b = slice(s, s + rows)
        out[b] = np.median(np.stack([part(k, b) for k in range(len(sf.times))]), axis=0)
    return out


def _public(s: dict) -> dict:
    keep = ("kind", "method", "condition", "r_median", "r_min", "r_max", "area", "centre", "residual_max", "residual_p90",
            "root_displacement_max", "converged", "resolution", "resolved", "bifurcate", "orientation", "inside_sign",
            "outside_sign", "g_tt_min", "g_tt_max", "g_tt_deficit", "g_tt_consistent")
    return {k: s[k] for k in keep if k in s} | {"_y": s.get("_y"), "_n": s.get("_n")}


def merge(surfaces: list[dict], h: float) -> list[dict]:
    """Trapped and null surfaces at the same place (median radius and centre within h) are one
    (the reading that counts is kept, else the one with the smaller residual); kinds re-read with all of them (a surface trapped outside with a black hole outside it is an
    inner horizon), outermost first."""
    out: list[dict] = []
    for s in sorted(surfaces, key=lambda s: -s["r_median"]):
        same = [o for o in out if abs(o["r_median"] - s["r_median"]) <= h
                and np.linalg.norm(np.asarray(o["centre"]) - np.asarray(s["centre"])) <= h]
        if same:
            o = same[0]
            method = o["method"] if s["method"] in o["method"] else o["method"] + "+" + s["method"]
            counts, counted_o = bool(counted([s])), bool(counted([o]))
            if counts > counted_o or (counts == counted_o and s["kind"] != "marginal"
                                      and (o["kind"] == "marginal" or s["residual_max"] < o["residual_max"])):
                o.clear()
                o.update(s)  # the reading that counts, else the better converged of the two readings
            o["method"] = method
            continue
        out.append(dict(s))
    for k, s in enumerate(out):
        if s["kind"] == "cosmological" and s.get("inside_sign", 0) > 0 > s.get("outside_sign", 0):
            if any(o["kind"] == "black_hole" for o in counted(out[:k])):
                s["kind"] = "inner"
    return out


def _limit_directions(D: int) -> np.ndarray:
    """The directions the static limit is read along (``structure.static_limit_surfaces``' default count)."""
    return directions(D, 64 if D == 2 else 200)


def static_limit_orientation(geom, static_limit: list[dict], centre: np.ndarray) -> None:
    """Add to each static-limit surface (in place) ``orientation``: future / past / time_symmetric, the
    median sign of −g^{ti}∂_iF for F = |x − c| − r_median (as ``horizons.null_surfaces`` orients a null
    surface), read from the slice geometry ``geom``."""
    n = _limit_directions(len(centre))
    for x in static_limit:
        _, orient, valid = null_condition(geom.inverse_at(np.asarray(centre)[None] + x["r_median"] * n), n)
        o = float(np.median(orient[valid])) if valid.any() else 0.0
        x["orientation"] = "future" if o < -1e-6 else "past" if o > 1e-6 else "time_symmetric"


def static_limit_horizons(surfaces: list[dict], static_limit: list[dict], centre: np.ndarray, h: float) -> list[dict]:
    """Killing horizons of a static field that the finders do not resolve, from its static limit.

    For a static field (stationary, ξ = ∂_t hypersurface-orthogonal) the surface where ξ turns null,
    G_tt = 0, is a Killing horizon.  A G_tt = 0 surface that no counted surface matches within h (below
    the finders' smallest radius, 1.5 h, or where G changes by orders of magnitude within a cell) is
    returned with method ``static_limit``: ``inner`` when G_tt < 0 inside it and a counted black-hole
    horizon lies outside it (Reissner–Nordström's r₋ pattern); ``black_hole`` (``white_hole``) when
    G_tt > 0 inside it and its orientation (``static_limit_orientation``) is future or time-symmetric
    (past).  Its radii are the static limit's, its points that radius along ``surfaces.directions``."""
    c = counted(surfaces)
    n = _limit_directions(len(centre))
    out = []
    for x in sorted(static_limit, key=lambda x: -x["r_median"]):
        if any(abs(s["r_median"] - x["r_median"]) <= h for s in c + out):
            continue
        bh = [s["r_median"] for s in c + out if s["kind"] == "black_hole"]
        if x.get("inside_sign") == -1 and bh and x["r_median"] < max(bh) - h:
            kind = "inner"
        elif x.get("inside_sign") == 1 and x.get("orientation") in ("future", "time_symmetric", "past"):
            kind = "white_hole" if x["orientation"] == "past" else "black_hole"
        else:
            continue
        out.append({"kind": kind, "method": "static_limit", "condition": "G_tt = 0 of a static field",
                    "r_median": x["r_median"], "r_min": x["r_min"], "r_max": x["r_max"], "centre": np.asarray(centre),
                    "area": None, "residual_max": 0.0, "residual_p90": 0.0, "converged": True, "resolution": None,
                    "resolved": True, "bifurcate": False, "orientation": x.get("orientation"),
                    "_n": n, "_y": np.asarray(centre)[None] + x["r_median"] * n})
    return out


def _geometry(sf, k, G, dG, live_metric):
    axes = tuple(sf.axes[1:])
    if live_metric is not None:
        return LiveGeometry(live_metric, axes, float(sf.times[k]))
    return SliceGeometry(G, dG, axes, float(sf.times[k]))


def _surfaces_about(geom, centre, finder, opts, extra_starts=()):
    """The finder's surfaces about ``centre``; where it finds no black hole there, the other starts
    (the grid origin, the node of largest G_tt) are tried; re-centred on the hole it finds."""
    found = finder(geom, centre, opts)
    for start in extra_starts:
        if any(s["kind"] == "black_hole" for s in counted(found)):
            break
        if np.linalg.norm(start - centre) <= 0.25 * geom.h:  # the same start (a start a cell away can
            continue                                          # bracket a surface the first one missed)
        other = finder(geom, start, opts)
        if any(s["kind"] == "black_hole" for s in counted(other)):
            found, centre = other, start
    bh = [s for s in counted(found) if s["kind"] == "black_hole"]
    if bh and np.linalg.norm(bh[0]["centre"] - centre) > 0.25 * geom.h:
        again = finder(geom, bh[0]["centre"], opts)
        if any(s["kind"] == "black_hole" for s in counted(again)):
            return again, bh[0]["centre"], "centroid of the outermost black-hole horizon"
    if bh:
        return found, bh[0]["centre"], "centroid of the outermost black-hole horizon"
    return found, centre, None


def _starts(sf, g_tt: np.ndarray) -> tuple[np.ndarray, ...]:
    """Second and third starts of the search: the grid origin and the node of largest G_tt."""
    idx = np.unravel_index(int(np.argmax(g_tt)), g_tt.shape)
    return np.zeros(sf.d - 1), np.array([a[i] for a, i in zip(sf.axes[1:], idx)])


def _radii(surfaces: list[dict]) -> list[float]:
    return sorted(s["r_median"] for s in counted(surfaces))


def analyse_horizons(sf: SampledField, metric=None, live: bool = False, stationary_tol: float = STATIONARY_TOL,
                     opts: FinderOptions = FinderOptions(), known_stationary: bool | None = None,
                     symmetry=None) -> dict:
    """The horizon part of the validator's result (see the README's schema lorentz-horizon/2).

    metric: (P, d) → (P, d, d), the field as a function (time derivatives from it; with ``live``
    the finders read it directly instead of the grid).  ``known_stationary``: an analytic
    reference that does not depend on t (True) — used when there is one slice.  ``symmetry``:
    centre → the symmetry check about it (``checks.symmetry_check``) or None; its median
    anisotropy ≤ SPHERICAL_TOL makes the field spherically symmetric about its centre."""
    T, h = len(sf.times), sf.spatial_spacing
    dt_of, dt_how = time_derivatives(sf, metric)
    change = local_change(sf.G)
    stationary = known_stationary if T < 2 else change["max_local_change"] <= stationary_tol
    if T >= 2 and known_stationary is False:
        stationary = False
    live_metric = metric if live else None
    identical = T > 1 and change["max_local_change"] == 0.0 and known_stationary is not False
    # ∂_t G of every slice is kept for the median field only where it is costly to recompute (from the
    # field as a function) or read once; between sampled slices it is recomputed from G a block at a time
    slices, dGs, keep = [], [], metric is not None or identical or T == 1
    from tqdm import tqdm

    # a bar per slice on a terminal (disable=None: none in a pipe or a log), gone when done
    for k in tqdm(range(T), desc="horizons: time slices", unit="slice", disable=None, leave=False):
        if identical and k > 0:  # G is the same on every slice: its reading is too (t aside)
            slices.append({**slices[0], "t": float(sf.times[k])})
            continue
        dG = dt_of(k)
        if keep:
            dGs.append(dG)
        geom = _geometry(sf, k, sf.G[k], dG, live_metric)
        c0, cmethod = structure_centre(sf.G[k, ..., 0, 0], sf.axes[1:])
        trapped, centre, how = _surfaces_about(geom, c0, trapped_surfaces, opts, _starts(sf, sf.G[k, ..., 0, 0]))
        exact = getattr(geom, "exact", False)
        sl = static_limit_surfaces(sf.G[k, ..., 0, 0], sf.axes[1:], centre, g_tt_at=geom.g_tt_at if exact else None)
        if stationary:  # orientation matters only for a static field's Killing horizons (static_limit_horizons)
            static_limit_orientation(geom, sl["surfaces"], centre)
        dG_nodes = None
        if exact:  # the metric's derivatives at the nodes from the live field
            nodes = grid_points(tuple(sf.axes[1:])).reshape(-1, sf.d - 1)
            dG_nodes = np.moveaxis(geom.at(nodes).dg, 1, 0).reshape((sf.d,) + sf.G.shape[1:])
        slices.append({"t": float(sf.times[k]), "centre": centre, "centre_method": how or cmethod,
                       "trapped": [_public(s) for s in trapped], "static_limit_reading": sl,
                       "twist": twist(sf.G[k], dG, sf.axes[1:], centre, dG_nodes)})
        del geom, dG  # before the next slice's are built
    # the median-over-time field
    Gm = np.median(sf.G, axis=0)
    if T == 1 or identical:  # the median of equal slices is the slice
        dGm = dGs[0]
    else:
        dGm = _median_dt(sf, (lambda k, b: dGs[k][b]) if dGs else dt_of)
    del dGs
    k0 = int(np.argmin(np.abs(sf.times)))
    geom_m = _geometry(sf, k0, Gm, dGm, live_metric if stationary else None)
    c0, cmethod = structure_centre(Gm[..., 0, 0], sf.axes[1:])
    if identical or T == 1:  # the median field is the slice already read
        trapped_m, centre_m, how = slices[0]["trapped"], slices[0]["centre"], slices[0]["centre_method"]
    else:
        trapped_m, centre_m, how = _surfaces_about(geom_m, c0, trapped_surfaces, opts, _starts(sf, Gm[..., 0, 0]))
    null_m = []
    if stationary:
        null_m, centre_n, how_n = _surfaces_about(geom_m, centre_m, null_surfaces, opts, _starts(sf, Gm[..., 0, 0]))
        if how_n:
            centre_m, how = centre_n, how_n
    null_m = [_public(s) for s in null_m]
    twists = [s["twist"]["twist"] for s in slices]
    tw = float(np.median(twists))
    static = None if stationary is None else bool(stationary and tw <= TWIST_TOL)
    rotating = bool(stationary) and tw > TWIST_TOL
    sym = symmetry(centre_m) if symmetry is not None else None
    spherical = None if sym is None else sym["anisotropy"] <= SPHERICAL_TOL
    per_slice = []
    for s in slices:
        surfaces = merge(s["trapped"] + null_m, h)
        sl = s.pop("static_limit_reading")
        if static:
            surfaces = sorted(surfaces + static_limit_horizons(surfaces, sl["surfaces"], s["centre"], h),
                              key=lambda x: -x["r_median"])
        verdict = slice_verdict(surfaces, sl["signs"], rotating, spherical, sl["rays_negative"], stationary)
        per_slice.append({**{k: v for k, v in s.items() if k != "trapped"}, "verdict": verdict,
                          "horizons": _radii(surfaces), "horizon_surfaces": surfaces,
                          "black_hole_horizon": has_black_hole(surfaces),
                          "static_limit": [x["r_median"] for x in sl["surfaces"]],
                          "static_limit_surfaces": sl["surfaces"], "g_tt_signs": sl["signs"],
                          "g_tt_negative_rays": sl["rays_negative"]})
    median_surfaces = merge([_public(s) for s in trapped_m] + null_m, h)
    exact_m = getattr(geom_m, "exact", False)  # a stationary live field: its median is any slice, read exactly
    sl_m = static_limit_surfaces(Gm[..., 0, 0], sf.axes[1:], centre_m, g_tt_at=geom_m.g_tt_at if exact_m else None,
                                 order=1 if live else 3)
    if static:
        static_limit_orientation(geom_m, sl_m["surfaces"], centre_m)
        median_surfaces = sorted(median_surfaces + static_limit_horizons(median_surfaces, sl_m["surfaces"], centre_m, h),
                                 key=lambda x: -x["r_median"])
    verdicts = [p["verdict"] for p in per_slice]
    bhs = [p["black_hole_horizon"] for p in per_slice]
    verdict = field_verdict(verdicts, bhs, stationary, static)
    centres = np.array([p["centre"] for p in per_slice])
    radii = [p["horizons"] for p in per_slice]
    spread = None
    if all(len(r) == len(radii[0]) for r in radii) and radii[0]:
        arr = np.array(radii)
        spread = (arr.max(0) - arr.min(0)).tolist()
    return {
        "verdict": verdict, "verdict_over_time": slice_verdict(median_surfaces, sl_m["signs"], rotating, spherical,
                                                               sl_m["rays_negative"], stationary),
        "horizons": _radii(median_surfaces), "horizon_surfaces": median_surfaces,
        "static_limit": [x["r_median"] for x in sl_m["surfaces"]], "static_limit_surfaces": sl_m["surfaces"],
        "g_tt_signs": sl_m["signs"], "g_tt_negative_rays": sl_m["rays_negative"], "centre": centre_m, "centre_method": how or cmethod,
        "black_hole_horizon": bool(bhs and all(bhs)), "symmetry": sym, "spherical": spherical,
        "per_slice": per_slice,
        "stationarity": {"is_stationary": stationary, "tolerance": stationary_tol, **change,
                         "horizon_spread": spread, "centre_drift": float(np.linalg.norm(centres - centres[0], axis=-1).max()),
                         "twist": tw, "twist_tolerance": TWIST_TOL, "twist_per_slice": twists,
                         "is_static": static, "rotating": rotating,
                         "rotation_axis": slices[k0]["twist"]["axis"] if rotating else None,
                         "time_derivative": dt_how, "geometry": "live field" if live else "grid (cubic splines)"},
    }


def genuine_horizon(result: dict, violations: int) -> tuple[bool, str]:
    st = result["stationarity"]
    reason = None
    if st["is_static"] is None:
        reason = "staticity unknown (one slice of a field that is not known to be stationary)"
    elif not st["is_static"]:
        reason = "the field is not static"
    return genuine(result["verdict"], [p["verdict"] for p in result["per_slice"]], violations, reason)
