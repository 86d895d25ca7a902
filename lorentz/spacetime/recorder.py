"""The Rerun recorder of the Lorentzian spacetime regimes (BTZ3D, SCHWARZSCHILD4D): what
``lorentz.viz.recording.TrainingRecorder`` records, and

  field/profile         ``BarChart`` of G_tt(r) on the t = 0 slice, median over directions,
                        with ``abscissa`` r (``probes.radial_profile``: the training probe's rays)
  field/plane/value     ``Image`` of G_tt over (x¹, x²) at t = 0 (n ≥ 3; SymLog colours,
                        red > 0 > blue), its float64 ``Tensor`` and the rubber sheet
  field/plane/horizon   circle r = r_h when the profile crosses zero (cleared otherwise)
  paths                 a few ingoing (blue) and outgoing (red) worldlines drawn at (x¹, x², t)
                        (n ≥ 3) or (x, t) (n = 2), time upwards
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from lorentz.spacetime.probes import first_crossing, radial_profile
from lorentz.viz.colours import symlog_rgb
from lorentz.viz.plot_geometry import circle, plane_points, to_pixels
from lorentz.viz.recording import TrainingRecorder, evaluate_G, recorder_options

HORIZON_COLOR = (250, 250, 250)


class SpacetimeRecorder(TrainingRecorder):
    """The training recording of a Lorentzian field (time first)."""

    def log_field(self, field, fmap: torch.Tensor) -> None:
        import rerun as rr

        r, g = radial_profile(field, fmap)
        rh = first_crossing(r, g)
        r, g = r.numpy(), g.numpy()
        self.rec.log("field/profile", rr.BarChart(g, abscissa=r, widths=np.full_like(r, 0.9 * float(r[1] - r[0]))))
        if self.n < 3:
            return
        res = self.resolution
        values = evaluate_G(field, fmap, plane_points(self.n, (1, 2), self.lo, self.hi, res))[..., 0, 0]
        self.log_plane(values, symlog_rgb(values))
        if rh is None:
            self.rec.log("field/plane/horizon", rr.Clear(recursive=False))
            return
        ring = to_pixels(circle(rh), self.lo, self.hi, res)
        self.rec.log("field/plane/horizon", rr.LineStrips2D([ring], colors=[HORIZON_COLOR], radii=0.3,
                                                             labels=[f"r_h = {rh:.3f}"]))

    def log_paths(self, strips: list[np.ndarray], colors: list, labels: list[str]) -> None:
        import rerun as rr

        if self.n >= 3:  # (x¹, x², t): time drawn upwards
            pts = [s[:, [1, 2, 0]] for s in strips]
            self.rec.log("paths", rr.LineStrips3D(pts, colors=colors, radii=0.006, labels=labels,
                                                  show_labels=False), static=True)
        else:
            pts = [s[:, [1, 0]] * np.array([1.0, -1.0]) for s in strips]  # (x, t) with t up
            self.rec.log("paths", rr.LineStrips2D(pts, colors=colors, radii=0.006, labels=labels,
                                                  show_labels=False), static=True)

    def field_views(self) -> list:
        import rerun.blueprint as rrb

        views = [rrb.BarChartView(name="G_tt(r), t = 0 (median over directions)", origin="/field/profile")]
        if self.n >= 3:
            views.append(rrb.Spatial2DView(name="G_tt over (x¹, x²), t = 0", origin="/field/plane"))
        return views

    def extra_tabs(self) -> list:
        import rerun.blueprint as rrb

        return [rrb.Spatial3DView(name="rubber sheet", origin="/field/surface")] if self.n >= 3 else []

    def paths_view(self):
        import rerun.blueprint as rrb

        if self.n >= 3:
            return rrb.Spatial3DView(name="sampled paths (x¹, x², t)", origin="/paths")
        return rrb.Spatial2DView(name="sampled paths (x, t)", origin="/paths")


def recorder_factory(out_dir: Path, cfg: Any, options: dict) -> SpacetimeRecorder | None:
    """The spacetime regimes' recorder: DIR/train.rrd unless options['rerun'] is False."""
    kw = recorder_options(options)
    return None if kw is None else SpacetimeRecorder(Path(out_dir) / "train.rrd", cfg, **kw)
