"""The one training loop, for every regime.

A regime supplies a typed run configuration (``cfg.field``, ``cfg.train`` and its own task
options) and a ``Task`` that draws positive and negative paths and measures held-out
metrics.  The loop: encode the scene, evaluate G at the midpoints of all positive and
negative paths in one batch, path costs, causal contrastive loss, Adam step (optional
gradient clipping).  After every epoch the metrics go to the observers (progress bar,
Rerun, checkpoint writer, …), which the command line attaches.

Determinism: the weights are initialised from ``train.seed`` and epoch e draws its batch
from a generator seeded by (seed, e), so a resumed run continues exactly as an
uninterrupted one would (on CPU).

Tasks that change while training.  A task may define ``on_epoch(epoch, field)``: the loop calls
it after every epoch's step (and evaluation), with the field in eval mode and no gradient, and
merges the dict of numbers it returns (or nothing, for None) into that epoch's metrics.  Such a
task keeps what it changed in ``state_dict()`` (a dict of tensors and plain values, or None for
nothing to keep), which the loop puts in ``TrainState.task_state`` after every epoch, so the
checkpoint carries it; ``train`` hands a restored ``task_state`` back to ``load_state_dict``
before the first epoch, so a resumed run continues as the uninterrupted one.  The engine knows
nothing of what the task keeps.
"""

from __future__ import annotations

import math

import time
from dataclasses import dataclass, field as dc_field
from typing import Any, Protocol

import torch

from lorentz.field.metric_field import MetricField
from lorentz.train.adam import Adam
from lorentz.train.config import setting
from lorentz.train.loss import LOSSES
from lorentz.geometry.cost import midpoints_and_steps, path_costs, segment_costs, separation


MAX_EPOCHS = 10_000_000


@dataclass(frozen=True)
class TrainConfig:
    epochs: int = setting(400, "training epochs (one batch of positives and negatives each); --resume may raise it")
    lr: float = setting(3e-3, "Adam learning rate, in (0, 1]")
    grad_clip: float = setting(0.0, "clip the gradient norm to this value; 0: no clipping")
    seed: int = setting(0, "seeds the network weights and every epoch's batch")
    checkpoint_every: int = setting(25, "write OUT/ckpt.pt every this many epochs (and at the end)")
    eval_every: int = setting(10, "held-out evaluation and probes every this many epochs (and at the last)")
    device: str = setting("auto", "auto (CUDA when present), cpu, cuda or cuda:K; --device sets it too")
    loss: str = setting("ratio", "the contrastive loss on path costs: the paper's ratio, its log, or a pairwise hinge "
                        "(lorentz.train.loss)", tuple(LOSSES))

    def __post_init__(self) -> None:
        if not 1 <= self.epochs <= MAX_EPOCHS:
            raise ValueError(f"epochs must be in [1, {MAX_EPOCHS}]")
        if not 0 < self.lr <= 1:
            raise ValueError("lr must be in (0, 1]")
        if not (math.isfinite(self.grad_clip) and self.grad_clip >= 0):
            raise ValueError("grad_clip must be a finite number >= 0 (0: off)")
        if self.seed < 0:
            raise ValueError("seed must be >= 0")
        if self.checkpoint_every < 1 or self.eval_every < 1:
            raise ValueError("checkpoint_every and eval_every must be >= 1")
        if self.loss not in LOSSES:
            raise ValueError(f"loss must be one of {sorted(LOSSES)}, got {self.loss!r}")
        if self.device not in ("auto", "cpu", "cuda") and not self.device.startswith("cuda:"):
            raise ValueError("device must be auto, cpu or cuda[:k]")


def resolve_device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise ValueError("--device cuda was asked for but no CUDA device is available")
    return torch.device(name)


class Task(Protocol):
    """Where the paths come from.  Paths are (P, K+1, n) float64 tensors.  Optional, for tasks
    that change while training (module docstring): ``on_epoch(epoch, field) -> dict | None``,
    ``state_dict() -> dict | None`` and ``load_state_dict(dict)``."""

    def batch(self, gen: torch.Generator) -> tuple[torch.Tensor, ...]: ...
    # (pos, neg), or (pos, neg, grid): a task over several scenes names the scene grid of its batch,
    # which the step encodes instead of ``scene()`` (evaluation keeps ``scene()``)

    def evaluate(self, field: MetricField, fmap: torch.Tensor) -> dict[str, float]: ...

    def scene(self) -> torch.Tensor | None: ...


def draw_from_pools(pool_pos: torch.Tensor, pool_neg: torch.Tensor, n_pos: int, n_neg: int,
                    gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """A batch of n_pos positive and n_neg negative paths drawn without replacement from fixed
    pools (P, K+1, n) and (Q, K'+1, n): the paper's random subset per epoch."""
    if n_pos > len(pool_pos) or n_neg > len(pool_neg):
        raise ValueError(f"batch ({n_pos}, {n_neg}) is larger than the pools ({len(pool_pos)}, {len(pool_neg)})")
    ip = torch.randperm(len(pool_pos), generator=gen)[:n_pos]
    ineg = torch.randperm(len(pool_neg), generator=gen)[:n_neg]
    return pool_pos[ip], pool_neg[ineg]


def held_out_separation(field: MetricField, fmap: torch.Tensor, pos: torch.Tensor, neg: torch.Tensor) -> dict[str, float]:
    """Mean costs of held-out positive and negative paths and their ratio (``separation``)."""
    dev = fmap.device
    cp = path_costs(lambda x: field(x, fmap), pos.to(dev))
    cn = path_costs(lambda x: field(x, fmap), neg.to(dev))
    return {"eval_pos_cost": float(cp.mean()), "eval_neg_cost": float(cn.mean()),
            "separation": separation(cp, cn)}


class PooledTask:
    """A task over fixed path pools and a scene grid: the robotics regimes.  A subclass sets
    ``pool_pos``, ``pool_neg`` (training pools), ``eval_pos``, ``eval_neg`` (held-out paths),
    ``grid`` (the scene, or None for the field's own) and ``batch_sizes`` (n_pos, n_neg)."""

    pool_pos: torch.Tensor
    pool_neg: torch.Tensor
    eval_pos: torch.Tensor
    eval_neg: torch.Tensor
    grid: torch.Tensor | None = None
    batch_sizes: tuple[int, int]

    def scene(self) -> torch.Tensor | None:
        return self.grid

    def batch(self, gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        return draw_from_pools(self.pool_pos, self.pool_neg, *self.batch_sizes, gen)

    def evaluate(self, field: MetricField, fmap: torch.Tensor) -> dict[str, float]:
        return held_out_separation(field, fmap, self.eval_pos, self.eval_neg)


def epoch_generator(seed: int, epoch: int) -> torch.Generator:
    return torch.Generator().manual_seed(int(seed) * 1_000_003 + int(epoch))


def batch_costs(field: MetricField, fmap: torch.Tensor, pos: torch.Tensor, neg: torch.Tensor):
    """Costs of pos (P, K+1, n) and neg (Q, K'+1, n) paths from one field evaluation."""
    mp, sp = midpoints_and_steps(pos)
    mn, sn = midpoints_and_steps(neg)
    if mp.shape[1] == mn.shape[1]:
        G = field(torch.cat([mp, mn]), fmap)
        c = segment_costs(G, torch.cat([sp, sn])).sum(-1)
        return c[: len(pos)], c[len(pos):]
    return (segment_costs(field(mp, fmap), sp).sum(-1), segment_costs(field(mn, fmap), sn).sum(-1))


@dataclass
class TrainState:
    cfg: Any
    field: MetricField
    optimizer: Adam
    epoch: int = 0  # epochs completed
    history: list[dict] = dc_field(default_factory=list)
    device: torch.device = torch.device("cpu")
    task_state: dict | None = None  # the task's ``state_dict()`` after the last epoch (None: it keeps nothing)
    # (epoch, the scene's feature map without gradient after that epoch's step) where the evaluation encoded it,
    # for observers that draw the field at the same epoch (``recording``): one CNN pass instead of two
    fmap: tuple[int, torch.Tensor] | None = None


class Observer:
    """Receives training events; every method is optional."""

    def on_start(self, state: TrainState) -> None: ...

    def on_epoch(self, state: TrainState, metrics: dict[str, float]) -> None: ...

    def on_end(self, state: TrainState) -> None: ...


def adam(params, lr: float) -> Adam:
    """The training optimizer: Adam with torch's fused kernel where the device has one
    (``lorentz.train.adam``: torch.optim.Adam's arithmetic and state layout, without its import of
    torch._dynamo)."""
    return Adam(params, lr)


def new_state(cfg: Any, field: MetricField, device: torch.device) -> TrainState:
    field.to(device)
    opt = adam(field.parameters(), cfg.train.lr)
    return TrainState(cfg=cfg, field=field, optimizer=opt, device=device)


def train(state: TrainState, task: Task, observers: list[Observer] = ()) -> TrainState:
    """Run epochs state.epoch+1 … cfg.train.epochs, in place."""
    tc = state.cfg.train
    field, opt = state.field, state.optimizer
    scene = task.scene()
    if scene is not None:
        scene = scene.to(state.device)
    if state.task_state is not None:  # a resumed run: the task continues from what it kept
        if not hasattr(task, "load_state_dict"):
            raise ValueError("the checkpoint holds a task state but this task cannot load one")
        task.load_state_dict(state.task_state)
    on_epoch = getattr(task, "on_epoch", None)
    for ob in observers:
        ob.on_start(state)
    while state.epoch < tc.epochs:
        epoch = state.epoch + 1
        t_start = time.perf_counter()
        field.train()
        drawn = task.batch(epoch_generator(tc.seed, epoch))
        pos, neg = drawn[0].to(state.device), drawn[1].to(state.device)
        fmap = field.encode(scene if len(drawn) < 3 else drawn[2].to(state.device))
        cp, cn = batch_costs(field, fmap, pos, neg)
        loss = LOSSES[tc.loss](cp, cn)
        if not torch.isfinite(loss):
            raise FloatingPointError(f"loss is not finite at epoch {epoch}")
        opt.zero_grad(set_to_none=True)
        loss.backward()
        grad_norm = torch.nn.utils.clip_grad_norm_(field.parameters(), tc.grad_clip if tc.grad_clip > 0 else float("inf"))
        opt.step()
        metrics = {
            "epoch": epoch,
            "loss": float(loss.detach()),
            "pos_cost": float(cp.detach().mean()),
            "neg_cost": float(cn.detach().mean()),
            "train_separation": separation(cp.detach(), cn.detach()),
            "grad_norm": float(grad_norm),
        }
        metrics["step_seconds"] = time.perf_counter() - t_start
        if epoch % tc.eval_every == 0 or epoch == tc.epochs:
            field.eval()
            with torch.no_grad():
                state.fmap = (epoch, field.encode(scene))
                metrics.update(task.evaluate(field, state.fmap[1]))
        if on_epoch is not None:
            field.eval()
            with torch.no_grad():
                metrics.update(on_epoch(epoch, field) or {})
        if hasattr(task, "state_dict"):
            state.task_state = task.state_dict()
        state.epoch = epoch
        state.history.append(metrics)
        for ob in observers:
            ob.on_epoch(state, metrics)
    for ob in observers:
        ob.on_end(state)
    return state
