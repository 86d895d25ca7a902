"""Rerun recording of an analysis: ``python -m analysis.horizon SOURCE --rerun OUT.rrd``.

One ``rr.RecordingStream`` (application id ``lorentz-analysis``); per time slice k of the
sampled field, on the sequence timeline ``slice``:

  profile/slice          ``BarChart`` of the slice's G_tt(r) (angular medians), ``abscissa`` r
  slice/t, slice/g_tt_center, slice/horizon_r   ``Scalars`` (horizon: the outermost crossing)
  maps/g_tt              ``Image`` of G_tt over (x¹, x²), SymLog colours, and ``maps/g_tt_values`` (Tensor)
  maps/signature         ``Image`` of the number of negative eigenvalues of G (grey 1 = Lorentzian,
                         blue 0, red ≥ 2, black degenerate) and ``maps/negative_eigenvalues`` (Tensor)
  maps/cross_radial, maps/cross_tangential      ``Tensor`` of |G_t·x̂| and |G_t − (G_t·x̂)x̂|

and static: ``profile/over_time`` (median over slices), ``profile/fit/<k>`` (each fitted
model's G_tt(r) over its fitted range), ``verdict`` (a Markdown summary) and a blueprint.  Image rows
run from the top of the box down (x² descending), columns along x¹.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lorentz.viz.colours import symlog_rgb

SIGNATURE_COLORS = {0: (60, 110, 220), 1: (200, 200, 200)}
MANY_NEGATIVE, DEGENERATE = (220, 50, 40), (0, 0, 0)


def signature_rgb(neg: np.ndarray, degenerate: np.ndarray) -> np.ndarray:
    """Colours (..., 3) uint8 of negative-eigenvalue counts."""
    out = np.empty(neg.shape + (3,), dtype=np.uint8)
    out[:] = MANY_NEGATIVE
    for k, c in SIGNATURE_COLORS.items():
        out[neg == k] = c
    out[degenerate] = DEGENERATE
    return out


def image_rows(values: np.ndarray) -> np.ndarray:
    """(N1, N2, …) indexed [i1, i2] → image order (rows x² descending, columns x¹ ascending)."""
    return np.ascontiguousarray(np.swapaxes(values, 0, 1)[::-1])


def summary_markdown(result: dict, source: str) -> str:
    sig, st, ct = result.get("signature") or {}, result.get("static") or {}, result.get("cross_terms") or {}
    rows = [("verdict", result.get("verdict")), ("genuine horizon", result.get("genuine_horizon")),
            ("black-hole horizon on every slice", result.get("black_hole_horizon")),
            ("horizons", ", ".join(f"{x.get('kind')} {x.get('r_median'):.4g}" for x in result.get("horizon_surfaces") or []
                                   if x.get("kind") != "marginal")),
            ("static limit", result.get("static_limit")), ("G_tt(0)", result.get("g_tt_center")),
            ("G_tt far", result.get("g_tt_far")), ("signature violations", f"{sig.get('violations')} / {sig.get('points')}"),
            ("stationary", st.get("is_stationary")), ("static", st.get("is_static")), ("twist", st.get("twist")),
            ("largest local change", st.get("max_local_change")),
            ("max |G_ti|", ct.get("max_abs")), ("anisotropy", (result.get("symmetry") or {}).get("anisotropy"))]
    lines = [f"# Analysis of `{source}`", "", "| quantity | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in rows]
    if st.get("reason"):
        lines += ["", f"staticity: {st['reason']}"]
    note = (result.get("clamp") or {}).get("note")
    if note:
        lines += ["", f"clamp: {note}"]
    return "\n".join(lines)


def log_analysis(result: dict, sf, path: str | Path, source: str = "", spawn: bool = False,
                 connect: str | None = None) -> Path:
    """Write the recording of ``result`` (``analysis.horizon.analyse``) for SampledField ``sf``."""
    import rerun as rr
    import rerun.blueprint as rrb

    from analysis.figures import cross_parts, signature_counts
    from analysis.fits import fit_curves
    from analysis.profiles import g_tt_profiles, plane_of

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("lorentz-analysis")
    sinks = [rr.FileSink(str(path))]
    if spawn:
        rec.spawn(connect=False, hide_welcome_screen=True)
        sinks.append(rr.GrpcSink())
    if connect:
        sinks.append(rr.GrpcSink(connect))
    rec.set_sinks(*sinks)
    rec.send_recording_name(f"analysis of {source or path.stem}")
    prof = g_tt_profiles(sf)
    r = np.asarray(prof["r"], dtype=np.float64)
    widths = np.full_like(r, 0.9 * float(prof.get("bin_width", r[1] - r[0] if len(r) > 1 else 1.0)))
    rec.log("verdict", rr.TextDocument(summary_markdown(result, source), media_type=rr.MediaType.MARKDOWN), static=True)
    rec.log("profile/over_time", rr.BarChart(np.asarray(prof["g_tt_over_time"]), abscissa=r, widths=widths,
                                             color=(200, 200, 200)), static=True)
    fits = fit_curves(result, r)
    for k, (label, rf, gf) in enumerate(fits):
        fw = np.full_like(rf, 0.9 * (rf[1] - rf[0]) if len(rf) > 1 else 1.0)
        rec.log(f"profile/fit/{k}", rr.BarChart(gf, abscissa=rf, widths=fw, color=(230, 120, 20)), static=True)
    per = result.get("per_slice") or prof["per_slice"]
    for k, t in enumerate(sf.times):
        rec.set_time("slice", sequence=k)
        rec.log("profile/slice", rr.BarChart(np.asarray(prof["g_tt"][k]), abscissa=r, widths=widths))
        rec.log("slice/t", rr.Scalars(float(t)))
        rec.log("slice/g_tt_center", rr.Scalars(float(prof["g_tt"][k][0])))
        hs = per[k].get("horizons") if k < len(per) else None
        if hs:
            rec.log("slice/horizon_r", rr.Scalars(float(hs[-1])))
        if sf.d >= 3:
            _, _, G, X, _ = plane_of(sf, k)
            gtt = G[..., 0, 0]
            neg, deg = signature_counts(G)
            radial, tangential = cross_parts(G, X)
            rec.log("maps/g_tt", rr.Image(symlog_rgb(image_rows(gtt))))
            rec.log("maps/g_tt_values", rr.Tensor(image_rows(gtt), dim_names=("row", "column")))
            rec.log("maps/signature", rr.Image(signature_rgb(image_rows(neg), image_rows(deg))))
            rec.log("maps/negative_eigenvalues", rr.Tensor(image_rows(neg).astype(np.int32), dim_names=("row", "column")))
            rec.log("maps/cross_radial", rr.Tensor(image_rows(radial), dim_names=("row", "column")))
            rec.log("maps/cross_tangential", rr.Tensor(image_rows(tangential), dim_names=("row", "column")))
    profiles = [rrb.BarChartView(name="G_tt(r): median over time", origin="/profile/over_time")]
    profiles += [rrb.BarChartView(name=label, origin=f"/profile/fit/{k}") for k, (label, _, _) in enumerate(fits)]
    views = [rrb.BarChartView(name="G_tt(r) of the slice", origin="/profile/slice"), rrb.Tabs(*profiles),
             rrb.TimeSeriesView(name="per slice: t, G_tt(0), horizon", origin="/slice")]
    maps = []
    if sf.d >= 3:
        maps = [rrb.Spatial2DView(name="G_tt over (x¹, x²)", origin="/maps", contents=["+ /maps/g_tt"]),
                rrb.Spatial2DView(name="signature (negative eigenvalues)", origin="/maps", contents=["+ /maps/signature"]),
                rrb.TensorView(name="radial cross term", origin="/maps/cross_radial"),
                rrb.TensorView(name="tangential cross term", origin="/maps/cross_tangential")]
    text = rrb.TextDocumentView(name="verdict", origin="/verdict")
    right = rrb.Vertical(rrb.Grid(*maps), text, row_shares=[3, 1]) if maps else text
    rec.send_blueprint(rrb.Blueprint(rrb.Horizontal(rrb.Vertical(*views), right)))
    rec.flush()
    rec.disconnect()
    return path
