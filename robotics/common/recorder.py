"""The Rerun recorder of a Riemannian configuration space (the planar 2D regime and the 6D arm's
joint-space field): what ``lorentz.viz.recording.TrainingRecorder`` records, and

  field/plane/value     ``Image`` of ½·log det G over (x⁰, x¹) (viridis; the other coordinates
                        0), its float64 ``Tensor`` and the rubber sheet
  field/plane/ellipses  unit-cost ellipses {δ : δᵀ G_ab δ = s²} of the plane block, one s for all
  field/plane/paths     a few positive (blue) and negative (red) paths, in pixels
  paths                 the same paths in 3D (first 3 axes; zero-padded below 3)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from lorentz.viz.colours import sequential_rgb
from lorentz.viz.plot_geometry import ellipse_strips, plane_points, to_pixels
from lorentz.viz.recording import TrainingRecorder, evaluate_G, recorder_options

ELLIPSE_COLOR = (20, 20, 20)


class PlanarRecorder(TrainingRecorder):
    """The training recording of a Riemannian field: the (x⁰, x¹) plane with ``ellipses`` ×
    ``ellipses`` unit-cost ellipses."""

    def __init__(self, path: str | Path, cfg: Any, task: Any = None, ellipses: int = 12, **kw):
        super().__init__(path, cfg, task=task, **kw)
        self.ellipses = ellipses

    def log_field(self, field, fmap: torch.Tensor) -> None:
        import rerun as rr

        if self.n < 2:
            return
        res, k = self.resolution, self.ellipses
        G = evaluate_G(field, fmap, plane_points(self.n, (0, 1), self.lo, self.hi, res))
        values = 0.5 * np.linalg.slogdet(G)[1]
        self.log_plane(values, sequential_rgb(values))
        xe = plane_points(self.n, (0, 1), self.lo, self.hi, k)
        Ge = evaluate_G(field, fmap, xe)[..., :2, :2].reshape(-1, 2, 2)
        strips = ellipse_strips(Ge, xe[..., :2].reshape(-1, 2), 0.45 * (self.hi - self.lo) / k)
        self.rec.log("field/plane/ellipses", rr.LineStrips2D(to_pixels(strips, self.lo, self.hi, res),
                                                             colors=[ELLIPSE_COLOR], radii=0.15))

    def log_paths(self, strips: list[np.ndarray], colors: list, labels: list[str]) -> None:
        import rerun as rr

        if self.n >= 2:
            pix = [to_pixels(s[:, :2], self.lo, self.hi, self.resolution) for s in strips]
            self.rec.log("field/plane/paths", rr.LineStrips2D(pix, colors=colors, radii=0.25, labels=labels,
                                                              show_labels=False, draw_order=10.0), static=True)
        super().log_paths(strips, colors, labels)

    def field_views(self) -> list:
        import rerun.blueprint as rrb

        return [rrb.Spatial2DView(name="½ log det G and unit-cost ellipses", origin="/field/plane")] if self.n >= 2 else []

    def extra_tabs(self) -> list:
        import rerun.blueprint as rrb

        return [rrb.Spatial3DView(name="rubber sheet", origin="/field/surface")] if self.n >= 2 else []


def recorder_factory(out_dir: Path, cfg: Any, options: dict) -> PlanarRecorder | None:
    """DIR/train.rrd of a Riemannian run unless options['rerun'] is False."""
    kw = recorder_options(options)
    return None if kw is None else PlanarRecorder(Path(out_dir) / "train.rrd", cfg, **kw)
