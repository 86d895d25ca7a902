"""Checkpoints: atomic save, safe load, rebuild, resume.

Format (a dict, loadable with ``torch.load(weights_only=True)``):
  format   "lorentz-checkpoint"
  version  2 (1 still reads)
  regime   regime name, e.g. "btz3d"
  config   the run configuration as a plain dict (``config.to_dict``)
  model    the MetricField state_dict (weights and the scene/latent grid)
  optimizer  Adam state_dict
  epoch    epochs completed
  history  list of per-epoch metric dicts
  complete True once epoch == config.train.epochs
  software {"lorentz": …, "torch": …}
  task     only when the task keeps a state (``TrainState.task_state``, ``lorentz.train.loop``): a
           dict of tensors and plain values, restored on resume
  digest   SHA-256 of the model and optimizer tensors (dtype, shape and bytes, in key order), and of
           the task state when there is one: loading recomputes it, so a damaged weight is refused
           (version 1 files have none)
The file is written to a temporary name beside the target and renamed into place, so a
killed run never leaves a half-written checkpoint.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import warnings
from pathlib import Path
from typing import Any

import torch

from lorentz import __version__
from lorentz.train.budget import field_bytes, require
from lorentz.train.config import ConfigError, from_dict, to_dict
from lorentz.field.metric_field import MetricField
from lorentz.train.files import CheckpointError, atomic_write, require_file
from lorentz.train.regime import get_regime
from lorentz.train.loop import TrainState, new_state

FORMAT = "lorentz-checkpoint"
VERSION = 2
READABLE = (1, 2)  # version 1: no digest


def tensor_digest(obj: Any) -> str:
    """SHA-256 over every tensor in a nested dict/list (key order, dtype, shape, bytes) and its
    other leaves (their repr)."""
    h = hashlib.sha256()

    def walk(o, key: str) -> None:
        if isinstance(o, dict):
            for k in sorted(o, key=str):
                walk(o[k], f"{key}/{k}")
        elif isinstance(o, (list, tuple)):
            for i, v in enumerate(o):
                walk(v, f"{key}/{i}")
        elif isinstance(o, torch.Tensor):
            t = o.detach().cpu().contiguous()
            h.update(f"{key}:{t.dtype}:{tuple(t.shape)}".encode())
            h.update(t.reshape(-1).view(torch.uint8).numpy().tobytes() if t.numel() else b"")
        else:
            h.update(f"{key}={o!r}".encode())

    walk(obj, "")
    return h.hexdigest()


def _digested(data: dict) -> dict:
    """The parts of a checkpoint dict its digest covers: model, optimizer and (when present) task."""
    out = {"model": data["model"], "optimizer": data.get("optimizer")}
    if "task" in data:  # files without a task state keep the digest they always had
        out["task"] = data["task"]
    return out


def save_checkpoint(state: TrainState, path: str | os.PathLike) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "version": VERSION,
        "regime": state.cfg.regime,
        "config": to_dict(state.cfg),
        "model": {k: v.detach().cpu() for k, v in state.field.state_dict().items()},
        "optimizer": state.optimizer.state_dict(),
        "epoch": state.epoch,
        "history": state.history,
        "complete": state.epoch >= state.cfg.train.epochs,
        "software": {"lorentz": __version__, "torch": str(torch.__version__)},
    }
    if state.task_state is not None:
        payload["task"] = state.task_state
    payload["digest"] = tensor_digest(_digested(payload))
    return atomic_write(path, lambda fh: torch.save(payload, fh))


def read_checkpoint(path: str | os.PathLike) -> dict:
    """The raw checkpoint dict, validated; CheckpointError for anything unusable."""
    path = require_file(path, "checkpoint", CheckpointError)
    try:
        with warnings.catch_warnings():  # one line for the user, not torch's warning first
            warnings.simplefilter("ignore")
            data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # torch.load on a foreign or damaged file can raise almost anything (KeyError, …)
        kind = "unsafe or foreign objects" if isinstance(e, pickle.UnpicklingError) else "not a torch file, or damaged"
        raise CheckpointError(f"{path} is not a readable lorentz checkpoint ({kind})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a lorentz checkpoint (no '{FORMAT}' header)")
    if data.get("version") not in READABLE:
        raise CheckpointError(f"{path} has checkpoint version {data.get('version')!r}, this lorentz reads "
                              f"{', '.join(map(str, READABLE))}")
    for key in ("regime", "config", "model", "epoch", "history") + (("digest",) if data["version"] >= 2 else ()):
        if key not in data:
            raise CheckpointError(f"{path} is damaged: missing '{key}'")
    kinds = {"regime": str, "config": dict, "model": dict, "history": list}
    wrong = [k for k, t in kinds.items() if not isinstance(data[k], t)]
    if wrong or not isinstance(data["epoch"], int) or isinstance(data["epoch"], bool) or data["epoch"] < 0:
        raise CheckpointError(f"{path} is damaged: {', '.join(wrong) or 'epoch'} has the wrong type")
    if data["version"] >= 2:
        got = tensor_digest(_digested(data))
        if got != data["digest"]:
            raise CheckpointError(f"{path} is damaged: its tensors do not match the digest written with them")
    return data


def config_of(data: dict) -> Any:
    try:
        regime = get_regime(data["regime"])
    except KeyError as e:
        raise CheckpointError(f"checkpoint regime {data['regime']!r} is not available here ({e.args[0]})") from None
    try:
        return from_dict(regime.config_cls, data["config"])
    except ConfigError as e:
        raise CheckpointError(f"checkpoint configuration is invalid: {e}") from None


def build_field(cfg: Any) -> MetricField:
    """A freshly initialised field for cfg (weights seeded by cfg.train.seed); refused first when
    its grid and activations would exceed the memory budget (``lorentz.train.budget``)."""
    require(field_bytes(cfg.field), f"a {cfg.regime} field with grid {tuple(cfg.field.grid_shape)}")
    torch.manual_seed(cfg.train.seed)
    return get_regime(cfg.regime).make_field(cfg)


def load_field(path: str | os.PathLike, device: str | torch.device = "cpu",
               data: dict | None = None) -> tuple[MetricField, Any, dict]:
    """(field in eval mode, run config, raw checkpoint dict); ``data``: the dict ``read_checkpoint``
    already returned for ``path`` (not read and verified twice)."""
    data = read_checkpoint(path) if data is None else data
    cfg = config_of(data)
    field = build_field(cfg)
    try:
        field.load_state_dict(data["model"])
    except (RuntimeError, KeyError) as e:
        raise CheckpointError(f"{path}: weights do not match the configuration ({str(e).splitlines()[0][:160]})") from None
    bad = [k for k, v in data["model"].items() if isinstance(v, torch.Tensor) and v.is_floating_point()
           and not bool(torch.isfinite(v).all())]
    if bad:
        raise CheckpointError(f"{path}: the weights hold NaN or inf ({', '.join(bad[:3])}{', …' if len(bad) > 3 else ''})")
    field.to(device).eval()
    return field, cfg, data


def resume_state(path: str | os.PathLike, device: torch.device, cfg: Any | None = None,
                 data: dict | None = None) -> TrainState:
    """TrainState to continue from a checkpoint (optionally with a longer epoch count); ``data`` as
    for ``load_field``."""
    field, ckpt_cfg, data = load_field(path, device, data)
    cfg = ckpt_cfg if cfg is None else cfg
    state = new_state(cfg, field, device)
    if "optimizer" in data:
        try:
            state.optimizer.load_state_dict(data["optimizer"])
        except (ValueError, KeyError, IndexError) as e:
            raise CheckpointError(f"{path}: its optimizer state does not fit the field ({e})") from None
    state.epoch = int(data["epoch"])
    state.history = list(data["history"])
    if data.get("task") is not None:
        if not isinstance(data["task"], dict):
            raise CheckpointError(f"{path} is damaged: its task state is not a dict")
        state.task_state = data["task"]
    return state


class CheckpointWriter:
    """Observer: writes the checkpoint every ``every`` epochs and at the end."""

    def __init__(self, path: str | os.PathLike, every: int):
        self.path, self.every = Path(path), every

    def on_start(self, state):
        pass

    def on_epoch(self, state, metrics):
        if state.epoch % self.every == 0:
            save_checkpoint(state, self.path)

    def on_end(self, state):
        save_checkpoint(state, self.path)
