"""Rerun recording of a training run: ``DIR/train.rrd``, optionally streamed live.

One ``rr.RecordingStream`` per run (application id ``lorentz``).  Everything is logged on
the sequence timeline ``epoch`` (epochs completed; 0 is the field before training):

  metrics/<key>         ``Scalars``: every finite number of the epoch's metrics dict (loss,
                        mean positive/negative path cost, separation, G_tt centre/far,
                        horizon radius when one exists, clamp saturation, and whatever a
                        regime adds), styled once with static ``SeriesLines`` (``SeriesPoints``
                        for the horizon radius, which exists only at some epochs)
  field/profile         ``BarChart`` of G_tt(r) on the t = 0 slice, median over directions,
                        with ``abscissa`` r (Lorentzian fields)
  field/plane/value     ``Image`` of a scalar of G over a coordinate plane: G_tt over (x¹, x²)
                        at t = 0 (Lorentzian; SymLog colours, red > 0 > blue) or ½·log det G over
                        (x⁰, x¹) (Riemannian; viridis); rows run from the top of the box down
  field/plane/values    ``Tensor``: the same scalar in float64, shape (rows, columns)
  field/plane/horizon   circle r = r_h when the profile crosses zero (cleared otherwise)
  field/plane/ellipses  Riemannian: unit-cost ellipses {δ : δᵀ G_ab δ = s²} of the plane block
  field/plane/paths     Riemannian: a few positive (green) and negative (red) paths, in pixels
  field/scene           the task's scene grid (e.g. an obstacle density), when it has 2 axes
  field/surface         ``Mesh3D`` rubber sheet: height and colour from the plane scalar
  paths                 Lorentzian: a few ingoing (blue) and outgoing (red) worldlines drawn
                        at (x¹, x², t) (n ≥ 3) or (x, t) (n = 2); other fields: first 3 axes
  config                ``TextDocument``: the run configuration

The field views are refreshed every ``every`` epochs (default: at most about 40 times per
run, always at the first and last epoch).  A blueprint lays the views out.

Rerun's usage analytics run only inside the Rerun *viewer*, never in this SDK writer; they
are off when the environment variable ``CI`` is set or after ``rerun analytics disable``.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import torch

from lorentz.train.config import describe
from lorentz.spacetime.probes import sphere_directions
from lorentz.train.loop import Observer, TrainState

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
POS_COLOR, NEG_COLOR, HORIZON_COLOR = (40, 110, 230), (220, 50, 40), (250, 250, 250)


# ---------------------------------------------------------------- field samples (float64)

@torch.no_grad()
def radial_profile(field, fmap: torch.Tensor, t: float = 0.0, radii: int = 48, directions: int = 16,
                   r_max: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """G_tt(r) on the slice x⁰ = t: r: (radii,) = linspace(0, r_max), g: (radii,) the median over
    ``directions`` unit vectors of the spatial sphere.  Same rays as ``probes.lorentzian_probe``."""
    n = field.cfg.n
    r = torch.linspace(0.0, r_max, radii, dtype=torch.float64)
    dirs = sphere_directions(n - 1, directions)
    x = torch.zeros(radii, len(dirs), n, dtype=torch.float64, device=fmap.device)
    x[..., 0] = t
    x[..., 1:] = (r.view(-1, 1, 1) * dirs.unsqueeze(0)).to(fmap.device)
    g = field.evaluate(x, fmap).G[..., 0, 0].median(dim=1).values
    return r.numpy(), g.cpu().numpy()


def plane_points(n: int, axes: tuple[int, int], lo: float, hi: float, res: int,
                 base: torch.Tensor | None = None) -> torch.Tensor:
    """Pixel centres of a res × res image of the plane spanned by ``axes``: (res, res, n) float64.
    Column j holds x^{axes[0]} = lo + (j + ½)h, row i holds x^{axes[1]} = hi − (i + ½)h (up is up);
    the other coordinates are taken from ``base`` (default 0)."""
    h = (hi - lo) / res
    c = lo + (torch.arange(res, dtype=torch.float64) + 0.5) * h
    x = torch.zeros(res, res, n, dtype=torch.float64) if base is None else base.to(torch.float64).expand(res, res, n).clone()
    x[..., axes[0]] = c.view(1, -1)
    x[..., axes[1]] = c.flip(0).view(-1, 1)
    return x


def to_pixels(xy: np.ndarray, lo: float, hi: float, res: int) -> np.ndarray:
    """World (x, y): (..., 2) → image pixel coordinates (u, v): (..., 2) of ``plane_points``."""
    h = (hi - lo) / res
    return np.stack([(xy[..., 0] - lo) / h, (hi - xy[..., 1]) / h], axis=-1)


def symlog_rgb(values: np.ndarray, linthresh: float = 0.05, cmap: str = "RdBu_r") -> np.ndarray:
    """Colours (..., 3) uint8 of ``values`` under a symmetric-log norm centred on 0 (matplotlib's
    SymLogNorm, vmax = max |value|): red positive, blue negative, white at 0."""
    from matplotlib import colormaps
    from matplotlib.colors import SymLogNorm

    vmax = float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else 1.0
    vmax = max(vmax, 2 * linthresh)
    norm = SymLogNorm(linthresh=linthresh, vmin=-vmax, vmax=vmax, base=10)
    rgba = colormaps[cmap](norm(np.nan_to_num(values)))
    return (rgba[..., :3] * 255).round().astype(np.uint8)


def sequential_rgb(values: np.ndarray, cmap: str = "viridis") -> np.ndarray:
    """Colours (..., 3) uint8 of ``values`` over [min, max] (matplotlib's Normalize)."""
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    rgba = colormaps[cmap](Normalize(float(np.nanmin(values)), float(np.nanmax(values)))(values))
    return (rgba[..., :3] * 255).round().astype(np.uint8)


def symlog(values: np.ndarray, linthresh: float = 0.05) -> np.ndarray:
    """sign(v)·log10(1 + |v|/linthresh), the height of the rubber sheet."""
    return np.sign(values) * np.log10(1.0 + np.abs(values) / linthresh)


def sheet_mesh(values: np.ndarray, lo: float, hi: float, height: float = 0.6):
    """Rubber sheet of a (res, res) plane image: vertices (res², 3) at the pixel centres with
    z = height·symlog(v)/max|symlog(v)|, triangles (2(res−1)², 3) uint32."""
    res = values.shape[0]
    h = (hi - lo) / res
    c = lo + (np.arange(res) + 0.5) * h
    X, Y = np.meshgrid(c, c[::-1])
    s = symlog(values)
    scale = float(np.max(np.abs(s))) or 1.0
    verts = np.stack([X, Y, height * s / scale], -1).reshape(-1, 3)
    idx = np.arange(res * res).reshape(res, res)
    a, b, c2, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    tris = np.concatenate([np.stack([a, c2, b], -1).reshape(-1, 3), np.stack([b, c2, d], -1).reshape(-1, 3)])
    return verts, tris.astype(np.uint32)


def ellipse_strips(G: np.ndarray, centres: np.ndarray, size: float, segments: int = 32) -> np.ndarray:
    """Outlines of {c + δ : δᵀ G δ = s²} for G: (k, 2, 2) SPD and centres (k, 2): (k, segments+1, 2).
    One s for all, chosen so the largest semi-axis, 1/√λ_min, is ``size``."""
    lam, V = np.linalg.eigh(G)
    semi = 1.0 / np.sqrt(np.clip(lam, 1e-300, None))  # (k, 2)
    s = size / float(semi.max())
    a = np.linspace(0.0, 2 * np.pi, segments + 1)
    u = np.stack([np.cos(a), np.sin(a)], -1)  # (segments+1, 2)
    return centres[:, None, :] + s * np.einsum("kij,kj,pj->kpi", V, semi, u)


def circle(r: float, segments: int = 96) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi, segments + 1)
    return r * np.stack([np.cos(a), np.sin(a)], -1)


def crossing_radius(r: np.ndarray, g: np.ndarray) -> float | None:
    """Outermost sign change of g(r) by linear interpolation, or None (as the training probe)."""
    s = np.sign(g)
    idx = np.nonzero(s[1:] * s[:-1] < 0)[0]
    if len(idx) == 0:
        return None
    i = int(idx[-1])
    return float(r[i] - g[i] * (r[i + 1] - r[i]) / (g[i + 1] - g[i]))


# ---------------------------------------------------------------- the observer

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


class TrainingRecorder(Observer):
    """Writes ``path`` (an .rrd file) and optionally streams to a viewer (``spawn`` a new one, or
    ``connect`` to the gRPC URL of a running one, e.g. rerun+http://127.0.0.1:9876/proxy)."""

    def __init__(self, path: str | Path, cfg: Any, task: Any = None, spawn: bool = False,
                 connect: str | None = None, every: int | None = None, resolution: int = 48,
                 sample_paths: int = 6, ellipses: int = 12):
        self.path, self.cfg, self.task = Path(path), cfg, task
        self.spawn, self.connect = spawn, connect
        epochs = cfg.train.epochs
        self.every = max(1, int(every) if every else math.ceil(epochs / 40))
        self.resolution, self.sample_paths, self.ellipses = resolution, sample_paths, ellipses
        self.sig = cfg.field.sig
        self.lo, self.hi = (float(b) for b in cfg.field.box)
        self.rec = None
        self._blueprint_sent = False
        self._keys: set[str] = set()  # logged (finite at least once)
        self._seen: set[str] = set()  # numeric metrics, NaN included (e.g. horizon_r before a horizon)
        self._last_view = None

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
                print(f"warning: could not spawn a Rerun viewer ({str(e).splitlines()[0] if str(e) else type(e).__name__});"
                      f" recording to {self.path} only", file=sys.stderr)
        if self.connect:
            sinks.append(rr.GrpcSink(self.connect))
        self.rec.set_sinks(*sinks)
        self.rec.send_recording_name(f"{self.cfg.regime} → {self.path.parent.name or self.path.parent}")

    def on_start(self, state: TrainState) -> None:
        import rerun as rr

        self._open()
        rec = self.rec
        lines = [f"# {self.cfg.regime}", "", f"signature {self.sig}, box [{self.lo}, {self.hi}]^{self.cfg.field.n}", "",
                 "| key | value |", "|---|---|"]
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
            print(f"warning: Rerun stream not fully flushed ({str(e).splitlines()[0] if str(e) else type(e).__name__});"
                  f" {self.path} is complete", file=sys.stderr)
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

    def _fmap(self, field):
        scene = self.task.scene() if self.task is not None else None
        dev = next(field.parameters()).device
        return field.encode(None if scene is None else scene.to(dev))

    @torch.no_grad()
    def _log_field(self, state: TrainState, epoch: int) -> None:
        import rerun as rr

        field = state.field
        was_training = field.training
        field.eval()
        try:
            fmap = self._fmap(field)
            self.rec.set_time("epoch", sequence=int(epoch))
            n, res = field.cfg.n, self.resolution
            if self.sig.is_lorentzian:
                r, g = radial_profile(field, fmap)
                dr = float(r[1] - r[0])
                self.rec.log("field/profile", rr.BarChart(g, abscissa=r, widths=np.full_like(r, 0.9 * dr)))
                rh = crossing_radius(r, g)
                if n >= 3:
                    x = plane_points(n, (1, 2), self.lo, self.hi, res)
                    values = field.evaluate(x.to(fmap.device), fmap).G[..., 0, 0].cpu().numpy()
                    self._log_plane(values)
                    if rh is not None:
                        ring = to_pixels(circle(rh), self.lo, self.hi, res)
                        self.rec.log("field/plane/horizon", rr.LineStrips2D([ring], colors=[HORIZON_COLOR],
                                                                             radii=0.3, labels=[f"r_h = {rh:.3f}"]))
                    else:
                        self.rec.log("field/plane/horizon", rr.Clear(recursive=False))
            elif n >= 2:
                x = plane_points(n, (0, 1), self.lo, self.hi, res)
                G = field.evaluate(x.to(fmap.device), fmap).G.cpu().numpy()
                values = 0.5 * np.linalg.slogdet(G)[1]
                self._log_plane(values)
                k = self.ellipses
                xe = plane_points(n, (0, 1), self.lo, self.hi, k)
                Ge = field.evaluate(xe.to(fmap.device), fmap).G[..., :2, :2].cpu().numpy().reshape(-1, 2, 2)
                cell = (self.hi - self.lo) / k
                strips = ellipse_strips(Ge, xe[..., :2].reshape(-1, 2).numpy(), 0.45 * cell)
                self.rec.log("field/plane/ellipses", rr.LineStrips2D(to_pixels(strips, self.lo, self.hi, res),
                                                                     colors=[(20, 20, 20)], radii=0.15))
            self._last_view = epoch
        finally:
            field.train(was_training)

    def _log_plane(self, values: np.ndarray) -> None:
        """G_tt (Lorentzian): diverging SymLog colours around 0; ½ log det G (Riemannian): viridis."""
        import rerun as rr

        rgb = symlog_rgb(values) if self.sig.is_lorentzian else sequential_rgb(values)
        self.rec.log("field/plane/value", rr.Image(rgb, draw_order=0.0))
        self.rec.log("field/plane/values", rr.Tensor(values, dim_names=("row", "column")))
        verts, tris = sheet_mesh(values, self.lo, self.hi)
        self.rec.log("field/surface", rr.Mesh3D(vertex_positions=verts, triangle_indices=tris,
                                                vertex_colors=rgb.reshape(-1, 3)))

    def _log_paths(self) -> None:
        import rerun as rr

        if self.task is None or self.sample_paths < 1:
            return
        gen = torch.Generator().manual_seed(int(self.cfg.train.seed) * 31 + 5)
        pos, neg = self.task.batch(gen)
        pos, neg = pos[: self.sample_paths].double().cpu().numpy(), neg[: self.sample_paths].double().cpu().numpy()
        n = pos.shape[-1]
        colors = [POS_COLOR] * len(pos) + [NEG_COLOR] * len(neg)
        labels = ["positive"] * len(pos) + ["negative"] * len(neg)
        strips = list(pos) + list(neg)
        if self.sig.is_lorentzian:
            if n >= 3:  # (x¹, x², t): time drawn upwards
                pts = [s[:, [1, 2, 0]] for s in strips]
                self.rec.log("paths", rr.LineStrips3D(pts, colors=colors, radii=0.006, labels=labels,
                                                         show_labels=False), static=True)
            else:
                pts = [s[:, [1, 0]] * np.array([1.0, -1.0]) for s in strips]  # (x, t) with t up
                self.rec.log("paths", rr.LineStrips2D(pts, colors=colors, radii=0.006, labels=labels,
                                                         show_labels=False), static=True)
        else:
            if n >= 2:
                pix = [to_pixels(s[:, :2], self.lo, self.hi, self.resolution) for s in strips]
                self.rec.log("field/plane/paths", rr.LineStrips2D(pix, colors=colors, radii=0.25, labels=labels,
                                                                  show_labels=False, draw_order=10.0), static=True)
            pts = [s[:, :3] if n >= 3 else np.concatenate([s, np.zeros((len(s), 3 - n))], -1) for s in strips]
            self.rec.log("paths", rr.LineStrips3D(pts, colors=colors, radii=0.006, labels=labels,
                                                         show_labels=False), static=True)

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
        views = []
        if self.sig.is_lorentzian:
            views.append(rrb.BarChartView(name="G_tt(r), t = 0 (median over directions)", origin="/field/profile"))
            if self.cfg.field.n >= 3:
                views.append(rrb.Spatial2DView(name="G_tt over (x¹, x²), t = 0", origin="/field/plane"))
        elif self.cfg.field.n >= 2:
            views.append(rrb.Spatial2DView(name="½ log det G and unit-cost ellipses", origin="/field/plane"))
        tabs = []
        if self.cfg.field.n >= 2 and not (self.sig.is_lorentzian and self.cfg.field.n < 3):
            tabs.append(rrb.Spatial3DView(name="rubber sheet", origin="/field/surface"))
        tabs.append(rrb.Spatial3DView(name="sampled paths (x¹, x², t)" if self.sig.is_lorentzian else "sampled paths",
                                      origin="/paths") if not (self.sig.is_lorentzian and self.cfg.field.n < 3)
                    else rrb.Spatial2DView(name="sampled paths (x, t)", origin="/paths"))
        tabs.append(rrb.TextDocumentView(name="configuration", origin="/config"))
        views.append(rrb.Tabs(*tabs))
        half = (len(series) + 1) // 2
        columns = [rrb.Vertical(*part) for part in (series[:half], series[half:]) if part]
        columns.append(rrb.Vertical(*views))
        blueprint = rrb.Blueprint(rrb.Horizontal(*columns, column_shares=[1] * (len(columns) - 1) + [1.4]),
                                  collapse_panels=False)
        self.rec.send_blueprint(blueprint)
        self._blueprint_sent = True


# ---------------------------------------------------------------- command-line wiring

def recorder_factory(out_dir: Path, cfg: Any, options: dict) -> TrainingRecorder | None:
    """A regime's recorder: DIR/train.rrd unless options['rerun'] is False."""
    if options.get("rerun", True) is False:
        return None
    return TrainingRecorder(Path(out_dir) / "train.rrd", cfg, task=options.get("task"),
                            spawn=bool(options.get("rerun_spawn")), connect=options.get("rerun_connect"),
                            every=options.get("rerun_every"))
