"""Training outputs of the 6D regime: a Rerun recording and an HTML report.

``ArmRecorder`` (an Observer) writes DIR/arm.rrd, beside the field recorder's DIR/train.rrd
(``robotics.common.recorder``):
  metrics/<key>         Scalars of every finite metric, on the ``epoch`` timeline
  world/spheres         the training scene's spheres (Points3D with radii), static
  world/positive/i      the arm (LineStrips3D through the frame origins) at 8 configurations
  world/negative/i      along a few positive (green) and negative (red) training paths, static
``write_report`` makes DIR/report.html: configuration, pool sizes and generation times, the
loss and separation curves, and the arm along two training paths (figures embedded).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any


from lorentz.train.config import describe
from lorentz.train.loop import Observer
from lorentz.viz.html import E, img, write_page

from robotics.common.planning import resample_polyline
from robotics.manipulator6d.kinematics import PAPER_ARM


class ArmRecorder(Observer):
    def __init__(self, path: Path, cfg: Any, task: Any, sample_paths: int = 3):
        import rerun as rr

        self.rr, self.path, self.cfg, self.task = rr, Path(path), cfg, task
        self.sample_paths = sample_paths
        self.rec = rr.RecordingStream("lorentz-manipulator6d")
        self.rec.save(str(self.path))

    def on_start(self, state) -> None:
        rr, rec = self.rr, self.rec
        sc = self.task.scene_obj
        if len(sc.spheres):
            rec.log("world/spheres", rr.Points3D(sc.centers, radii=sc.radii, colors=[200, 60, 60]), static=True)
        for name, paths, color in (("positive", self.task.pool_pos, [40, 170, 60]),
                                   ("negative", self.task.pool_neg, [210, 50, 50])):
            for i in range(min(self.sample_paths, len(paths))):
                poses = PAPER_ARM.origins(resample_polyline(paths[i], 8)).numpy()
                rec.log(f"world/{name}/{i}", rr.LineStrips3D(list(poses), colors=color), static=True)
        rec.log("config", rr.TextDocument("\n".join(f"{k} = {v}" for k, v in describe(self.cfg))), static=True)

    def on_epoch(self, state, metrics: dict) -> None:
        self.rec.set_time("epoch", sequence=int(state.epoch))
        for k, v in metrics.items():
            if isinstance(v, (int, float)) and math.isfinite(v) and k != "epoch":
                self.rec.log(f"metrics/{k}", self.rr.Scalars(float(v)))

    def on_end(self, state) -> None:
        self.rec.flush()


def recorder_factory(out_dir: Path, cfg: Any, options: dict):
    """The arm's recorder (DIR/arm.rrd, beside the field's train.rrd), unless options['rerun'] is False."""
    if options.get("rerun", True) is False:
        return None
    try:
        import rerun  # noqa: F401
    except ImportError:
        return None
    return ArmRecorder(Path(out_dir) / "arm.rrd", cfg, options.get("task"))


def write_report(out_dir: Path, ckpt: Path, options: dict) -> Path | None:
    """The manipulator6d run report: DIR/report.html."""
    if options.get("report", True) is False:
        return None
    from lorentz.train.checkpoint import config_of, read_checkpoint

    data = read_checkpoint(ckpt)
    from matplotlib.figure import Figure

    from robotics.manipulator6d.figures import draw_panel
    from robotics.manipulator6d.regime import run_scene

    cfg = config_of(data)
    hist = data["history"]
    ep = [h["epoch"] for h in hist]
    fig = Figure(figsize=(10, 3.4))
    axs = fig.subplots(1, 2)
    axs[0].plot(ep, [h["loss"] for h in hist])
    axs[0].set_title("causal contrastive loss")
    axs[1].plot(ep, [h["train_separation"] for h in hist], label="batch")
    ev = [(h["epoch"], h["separation"]) for h in hist if "separation" in h]
    if ev:
        axs[1].plot(*zip(*ev), label="held-out")
    axs[1].set_title("separation (neg / pos cost)")
    axs[1].legend()
    for a in axs:
        a.set_xlabel("epoch")
    fig.tight_layout()
    curves = img(fig, "loss and separation over epochs", dpi=90)
    task = options.get("task")
    if task is None and cfg.paths.pool_dir and Path(cfg.paths.pool_dir).exists():
        from robotics.manipulator6d.regime import Manipulator6DTask

        task = Manipulator6DTask(cfg)  # the pools are cached there: a fast load
    panels = ""
    if task is not None:
        fig = Figure(figsize=(9, 4.4))
        for k, (paths, name) in enumerate(((task.pool_pos, "positive (RRTConnect)"),
                                           (task.pool_neg, "negative (straight, collides)"))):
            ax = fig.add_subplot(1, 2, k + 1, projection="3d")
            draw_panel(ax, run_scene(cfg), paths[0].numpy(), f"training {name}")
        fig.tight_layout()
        panels = img(fig, "the arm along a positive and a negative training path", dpi=90)
    info = ""
    if task is not None:
        info = "<ul>" + "".join(f"<li>{E(k)}: {E(str(v))}</li>"
                                for k, v in {**getattr(task, "pool_info", {})}.items()) + "</ul>"
    last = hist[-1]
    rows = "".join(f"<tr><td>{E(k)}</td><td>{E(str(v))}</td></tr>" for k, v in describe(cfg))
    body = ["<h1>manipulator6d training run</h1>",
            f"<p>checkpoint {E(str(ckpt))}, epoch {data['epoch']}, final loss {last['loss']:.4g}, "
            f"held-out separation {last.get('separation', float('nan')):.4g}</p>",
            f"<h2>Pools</h2>{info}", f"<h2>Curves</h2>{curves}", f"<h2>Training paths</h2>{panels}",
            f"<h2>Configuration</h2><table>{rows}</table>"]
    return write_page(Path(out_dir) / "report.html", "manipulator6d", body)
