"""Rerun recording of a training run: ``DIR/train.rrd``, optionally streamed live.

``TrainingRecorder`` is what every regime's recording shares; a regime's recorder subclasses it
and draws its own field views (``log_field``), sampled paths (``log_paths``) and their blueprint
views (``field_views`` / ``extra_tabs`` / ``paths_view``):

  lorentz.spacetime.recorder     Lorentzian spacetimes: G_tt(r) profile, G_tt plane, horizon ring
  robotics.common.recorder       Riemannian configuration spaces: ½ log det G, unit-cost ellipses

One ``rr.RecordingStream`` per run (application id ``lorentz``).  Everything is logged on
the sequence timeline ``epoch`` (epochs completed; 0 is the field before training):

  metrics/<key>         ``Scalars``: every finite number of the epoch's metrics dict (loss,
                        mean positive/negative path cost, separation, G_tt centre/far,
                        horizon radius when one exists, clamp saturation, and whatever a
                        regime adds), styled once with static ``SeriesLines`` (``SeriesPoints``
                        for the horizon radius, which exists only at some epochs)
  field/plane/value     ``Image`` of a scalar of G over a coordinate plane (``log_plane``; rows
                        run from the top of the box down)
  field/plane/values    ``Tensor``: the same scalar in float64, shape (rows, columns)
  field/surface         ``Mesh3D`` rubber sheet: height and colour from the plane scalar
  field/scene           the task's scene grid (e.g. an obstacle density), when it has 2 axes
  paths                 a few positive (blue) and negative (red) paths (default: first 3 axes)
  config                ``TextDocument``: the run configuration

The field views are refreshed every ``every`` epochs (default: at most about 40 times per
run, always at the first and last epoch).  A blueprint lays the views out.

Rerun's usage analytics run only inside the Rerun *viewer*, never in this SDK writer; they
are off when the environment variable ``CI`` is set or after ``rerun analytics disable``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import torch

from lorentz.train.config import describe
from lorentz.train.loop import Observer, TrainState
from lorentz.train.warn import warn
from lorentz.viz.plot_geometry import sheet_mesh

APPLICATION_ID = "lorentz"

# Views of the metrics dict: (title, keys); keys a regime adds go to "other metrics".
METRIC_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("loss", ("loss",)),
    ("mean path cost", ("pos_cost", "neg_cost", "eval_pos_cost", "eval_neg_cost")),
    ("separation (neg / pos cost)", ("train_separation", "separation")),
    ("G_tt centre / far", ("g_tt_center", "g_tt_far")),
    ("horizon radius", ("horizon_r",)),
    ("clamp saturation share", ("clamp_saturation",)),
)
LABELS = {
    "loss": "causal contrastive loss", "pos_cost": "positive (ingoing), batch",
    "neg_cost": "negative (outgoing), batch", "eval_pos_cost": "positive, fresh paths",
    "eval_neg_cost": "negative, fresh paths", "train_separation": "batch",
    "separation": "fresh paths", "g_tt_center": "G_tt(0)", "g_tt_far": "G_tt(r ≥ 0.9)",
    "horizon_r": "r_h", "clamp_saturation": "share at L(r)",
}
NOT_PLOTTED = ("epoch",)
AS_POINTS = ("horizon_r",)  # only where a horizon exists: markers, not a line across the gaps
FLUSH_TIMEOUT_S = 5.0
POS_COLOR, NEG_COLOR = (40, 110, 230), (220, 50, 40)


def _finite_numbers(metrics: dict) -> dict[str, float]:
    out = {}
    for k, v in metrics.items():
        if k in NOT_PLOTTED or isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if math.isfinite(float(v)):
            out[k] = float(v)
    return out


def _entity(key: str) -> str:
    return "metrics/" + "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in key)


def evaluate_G(field, fmap: torch.Tensor, x: np.ndarray) -> np.ndarray:
    """G at the points x: (..., n) float64 → (..., n, n) float64 (no gradients)."""
    with torch.no_grad():
        return field.evaluate(torch.from_numpy(np.ascontiguousarray(x)).to(fmap.device), fmap).G.cpu().numpy()


class TrainingRecorder(Observer):
    """Writes ``path`` (an .rrd file) and optionally streams to a viewer (``spawn`` a new one, or
    ``connect`` to the gRPC URL of a running one, e.g. rerun+http://127.0.0.1:9876/proxy).

    On its own it records the metrics, the configuration, the scene and the sampled paths; a
    regime's subclass adds its field views."""

    def __init__(self, path: str | Path, cfg: Any, task: Any = None, spawn: bool = False,
                 connect: str | None = None, every: int | None = None, resolution: int = 48,
                 sample_paths: int = 6):
        self.path, self.cfg, self.task = Path(path), cfg, task
        self.spawn, self.connect = spawn, connect
        epochs = cfg.train.epochs
        self.every = max(1, int(every) if every else math.ceil(epochs / 40))
        self.resolution, self.sample_paths = resolution, sample_paths
        self.n = cfg.field.n
        self.lo, self.hi = (float(b) for b in cfg.field.box)
        self.rec = None
        self._blueprint_sent = False
        self._keys: set[str] = set()  # logged (finite at least once)
        self._seen: set[str] = set()  # numeric metrics, NaN included (e.g. horizon_r before a horizon)
        self._last_view = None

    # -- what a regime's recorder draws (the defaults draw no field view)
    def log_field(self, field, fmap: torch.Tensor) -> None:
        """Log the field views at the current epoch (the time is set)."""

    def log_paths(self, strips: list[np.ndarray], colors: list, labels: list[str]) -> None:
        """Log the sampled paths, static: strips (points, n) float64 each."""
        import rerun as rr

        n = self.n
        pts = [s[:, :3] if n >= 3 else np.concatenate([s, np.zeros((len(s), 3 - n))], -1) for s in strips]
        self.rec.log("paths", rr.LineStrips3D(pts, colors=colors, radii=0.006, labels=labels,
                                              show_labels=False), static=True)

    def field_views(self) -> list:
        """Blueprint views of the field, above the tabs."""
        return []

    def extra_tabs(self) -> list:
        """Blueprint tabs before the paths (e.g. the rubber sheet)."""
        return []

    def paths_view(self):
        import rerun.blueprint as rrb

        return rrb.Spatial3DView(name="sampled paths", origin="/paths")

    # -- helpers for subclasses
    def log_plane(self, values: np.ndarray, rgb: np.ndarray) -> None:
        """A (res, res) plane scalar: its colour image, the float64 values and the rubber sheet."""
        import rerun as rr

        self.rec.log("field/plane/value", rr.Image(rgb, draw_order=0.0))
        self.rec.log("field/plane/values", rr.Tensor(values, dim_names=("row", "column")))
        verts, tris = sheet_mesh(values, self.lo, self.hi)
        self.rec.log("field/surface", rr.Mesh3D(vertex_positions=verts, triangle_indices=tris,
                                                vertex_colors=rgb.reshape(-1, 3)))

    # -- set-up
    def _open(self) -> None:
        import rerun as rr

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=None, send_properties=True)
        sinks = [rr.FileSink(str(self.path))]
        if self.spawn:
            try:
                self.rec.spawn(connect=False, hide_welcome_screen=True)
                sinks.append(rr.GrpcSink())
            except Exception as e:  # no viewer binary or no display: keep the file
                warn(f"could not spawn a Rerun viewer ({str(e).splitlines()[0] if str(e) else type(e).__name__});"
                     f" recording to {self.path} only")
        if self.connect:
            sinks.append(rr.GrpcSink(self.connect))
        self.rec.set_sinks(*sinks)
        self.rec.send_recording_name(f"{self.cfg.regime} → {self.path.parent.name or self.path.parent}")

    def on_start(self, state: TrainState) -> None:
        import rerun as rr

        self._open()
        rec = self.rec
        lines = [f"# {self.cfg.regime}", "", f"signature {self.cfg.field.sig}, box [{self.lo}, {self.hi}]^{self.n}",
                 "", "| key | value |", "|---|---|"]
        lines += [f"| `{k}` | `{v}` |" for k, v in describe(self.cfg)]
        rec.log("config", rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN), static=True)
        for h in state.history:  # a resumed run: its earlier epochs from the checkpoint
            self._log_scalars(h["epoch"], h)
        if state.history:
            self._send_blueprint()
        self._log_paths()
        self._log_scene()
        self._log_field(state, state.epoch)

    # -- per epoch
    def on_epoch(self, state: TrainState, metrics: dict) -> None:
        self._log_scalars(state.epoch, metrics)
        if not self._blueprint_sent and (state.epoch % self.cfg.train.eval_every == 0
                                         or state.epoch == self.cfg.train.epochs):
            self._send_blueprint()
        if state.epoch % self.every == 0 or state.epoch == self.cfg.train.epochs:
            self._log_field(state, state.epoch)

    def on_end(self, state: TrainState) -> None:
        if self.rec is None:
            return
        if self._last_view != state.epoch:
            self._log_field(state, state.epoch)
        if not self._blueprint_sent:
            self._send_blueprint()
        try:  # a live viewer that went away must not hold up the end of training
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
        except RuntimeError as e:  # what rerun raises when the flush times out
            warn(f"Rerun stream not fully flushed ({str(e).splitlines()[0] if str(e) else type(e).__name__});"
                 f" {self.path} is complete")
        self.rec.disconnect()  # closes the file and writes its footer
        self.rec = None

    # -- pieces
    def _log_scalars(self, epoch: int, metrics: dict) -> None:
        import rerun as rr

        self.rec.set_time("epoch", sequence=int(epoch))
        self._seen.update(k for k, v in metrics.items() if k not in NOT_PLOTTED and isinstance(v, (int, float)))
        for k, v in _finite_numbers(metrics).items():
            if k not in self._keys:
                self._keys.add(k)
                style = (rr.SeriesPoints(names=LABELS.get(k, k), marker_sizes=3.0) if k in AS_POINTS
                         else rr.SeriesLines(names=LABELS.get(k, k), widths=1.5))
                self.rec.log(_entity(k), style, static=True)
            self.rec.log(_entity(k), rr.Scalars(v))

    def _fmap(self, state: TrainState):
        """The scene's feature map at the current weights: the evaluation's of this epoch where it made one
        (``TrainState.fmap``, the same encoding), else encoded here."""
        if state.fmap is not None and state.fmap[0] == state.epoch:
            return state.fmap[1]
        field = state.field
        scene = self.task.scene() if self.task is not None else None
        dev = next(field.parameters()).device
        return field.encode(None if scene is None else scene.to(dev))

    @torch.no_grad()
    def _log_field(self, state: TrainState, epoch: int) -> None:
        field = state.field
        was_training = field.training
        field.eval()
        try:
            fmap = self._fmap(state)
            self.rec.set_time("epoch", sequence=int(epoch))
            self.log_field(field, fmap)
            self._last_view = epoch
        finally:
            field.train(was_training)

    def _log_paths(self) -> None:
        if self.task is None or self.sample_paths < 1:
            return
        gen = torch.Generator().manual_seed(int(self.cfg.train.seed) * 31 + 5)
        pos, neg = self.task.batch(gen)[:2]  # a (pos, neg, grid) batch: its paths
        pos, neg = pos[: self.sample_paths].double().cpu().numpy(), neg[: self.sample_paths].double().cpu().numpy()
        colors = [POS_COLOR] * len(pos) + [NEG_COLOR] * len(neg)
        labels = ["positive"] * len(pos) + ["negative"] * len(neg)
        self.log_paths(list(pos) + list(neg), colors, labels)

    def _log_scene(self) -> None:
        import rerun as rr

        scene = self.task.scene() if self.task is not None else None
        if scene is None or scene.dim() != 3:  # (C, N0, N1): a 2-axis grid
            return
        img = scene[0].double().cpu().numpy().T[::-1]  # rows: axis 1 descending; columns: axis 0
        self.rec.log("field/scene", rr.Tensor(np.ascontiguousarray(img), dim_names=("row", "column")), static=True)

    def _send_blueprint(self) -> None:
        import rerun.blueprint as rrb

        grouped = set()
        series = []
        for title, keys in METRIC_GROUPS:
            present = [k for k in keys if k in self._seen]
            grouped.update(keys)
            if present:
                series.append(rrb.TimeSeriesView(name=title, origin="/metrics",
                                                 contents=[f"+ /{_entity(k)}" for k in present]))
        rest = sorted(self._seen - grouped)
        if rest:
            series.append(rrb.TimeSeriesView(name="other metrics", origin="/metrics",
                                             contents=[f"+ /{_entity(k)}" for k in rest]))
        tabs = [*self.extra_tabs(), self.paths_view(),
                rrb.TextDocumentView(name="configuration", origin="/config")]
        views = [*self.field_views(), rrb.Tabs(*tabs)]
        half = (len(series) + 1) // 2
        columns = [rrb.Vertical(*part) for part in (series[:half], series[half:]) if part]
        columns.append(rrb.Vertical(*views))
        blueprint = rrb.Blueprint(rrb.Horizontal(*columns, column_shares=[1] * (len(columns) - 1) + [1.4]),
                                  collapse_panels=False)
        self.rec.send_blueprint(blueprint)
        self._blueprint_sent = True


def recorder_options(options: dict) -> dict | None:
    """The recorder keyword arguments of a run's options, or None when options['rerun'] is False."""
    if options.get("rerun", True) is False:
        return None
    return dict(task=options.get("task"), spawn=bool(options.get("rerun_spawn")), connect=options.get("rerun_connect"),
                every=options.get("rerun_every"))
