"""Terminal observers: a tqdm progress bar with the headline metrics."""

from __future__ import annotations

import math
import sys

from tqdm import tqdm

from lorentz.train.loop import Observer, TrainState


def _fmt(v: float) -> str:
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return f"{v:.3g}"


class ProgressBar(Observer):
    KEYS = ("loss", "separation", "g_tt_center", "horizon_r")

    def __init__(self, desc: str = "train", file=None, disable: bool = False):
        self.desc, self.file, self.disable = desc, file or sys.stderr, disable
        self.bar = None
        self.shown: dict[str, str] = {}  # the last value of each key: held-out metrics come every eval_every epochs

    def on_start(self, state: TrainState) -> None:
        self.bar = tqdm(total=state.cfg.train.epochs, initial=state.epoch, desc=self.desc, file=self.file,
                        disable=self.disable, dynamic_ncols=True, leave=True)

    def on_epoch(self, state: TrainState, metrics: dict) -> None:
        self.bar.update(1)
        self.shown.update({k: _fmt(metrics[k]) for k in self.KEYS if k in metrics})
        self.bar.set_postfix(self.shown, refresh=False)

    def on_end(self, state: TrainState) -> None:
        self.bar.close()
