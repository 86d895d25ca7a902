"""The Lorentzian spacetime regimes of the paper (3D BTZ-like, 4D Schwarzschild-like): one run
configuration, one task (ingoing worldlines positive, outgoing negative), two defaults.  The
``Regime`` objects that name them are in ``lorentz.spacetime.plugin``.

Signature (−, +, +, …), time first, coordinates in [−1, 1]^n.
"""

from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import torch

from lorentz.geometry.clamp import ClampConfig
from lorentz.field.metric_field import FieldConfig, MetricField
from lorentz.spacetime.paths import PathConfig, ingoing_paths, outgoing_paths
from lorentz.spacetime.probes import lorentzian_probe
from lorentz.train.loop import TrainConfig, draw_from_pools, held_out_separation


@dataclass(frozen=True)
class SpacetimeRun:
    """A Lorentzian spacetime run: ingoing paths are positive, outgoing negative."""

    regime: str = "btz3d"
    field: FieldConfig = dc_field(default_factory=FieldConfig)
    paths: PathConfig = dc_field(default_factory=PathConfig)
    train: TrainConfig = dc_field(default_factory=TrainConfig)

    def __post_init__(self) -> None:
        if self.field.signature != "lorentzian":
            raise ValueError("a spacetime run needs a Lorentzian signature")
        if 0 < self.paths.pool < max(self.paths.n_pos, self.paths.n_neg):
            raise ValueError("paths.pool must be 0 (fresh paths) or at least max(n_pos, n_neg)")


class SpacetimeTask:
    """Fresh (or pooled) ingoing/outgoing worldlines and a fixed held-out evaluation set."""

    def __init__(self, cfg: SpacetimeRun):
        self.cfg = cfg
        self.n = cfg.field.n
        pc = cfg.paths
        g = torch.Generator().manual_seed(cfg.train.seed * 7919 + 17)
        self.eval_pos = ingoing_paths(pc.eval_paths, self.n, pc, g)
        self.eval_neg = outgoing_paths(pc.eval_paths, self.n, pc, g)
        self.pool_pos = self.pool_neg = None
        if pc.pool > 0:
            gp = torch.Generator().manual_seed(cfg.train.seed * 104729 + 3)
            self.pool_pos = ingoing_paths(pc.pool, self.n, pc, gp)
            self.pool_neg = outgoing_paths(pc.pool, self.n, pc, gp)

    def scene(self):
        return None  # the field's own fixed latent grid

    def batch(self, gen: torch.Generator):
        pc = self.cfg.paths
        if self.pool_pos is None:
            return ingoing_paths(pc.n_pos, self.n, pc, gen), outgoing_paths(pc.n_neg, self.n, pc, gen)
        return draw_from_pools(self.pool_pos, self.pool_neg, pc.n_pos, pc.n_neg, gen)

    def evaluate(self, field: MetricField, fmap: torch.Tensor) -> dict[str, float]:
        out = held_out_separation(field, fmap, self.eval_pos, self.eval_neg)
        out.update(lorentzian_probe(field, fmap))
        return out


def btz3d() -> SpacetimeRun:
    """Section 3D of the paper: (t, x, y) ∈ [−1, 1]³, latent grid 12³, radial clamp
    L_c = 6, L_f = 0.5, r_tr = 0.35, w = 0.01."""
    return SpacetimeRun(
        regime="btz3d",
        field=FieldConfig(n=3, signature="lorentzian", grid_shape=(12, 12, 12),
                          clamp=ClampConfig(kind="radial", L_c=6.0, L_f=0.5, r_tr=0.35, w=0.01)),
    )


def schwarzschild4d() -> SpacetimeRun:
    """Section 4D of the paper: (t, x, y, z) ∈ [−1, 1]⁴, latent grid 12⁴, radial clamp
    L_c = 8, L_f = 0.5, r_tr = 0.20, w = 0.01."""
    return SpacetimeRun(
        regime="schwarzschild4d",
        field=FieldConfig(n=4, signature="lorentzian", grid_shape=(12, 12, 12, 12),
                          clamp=ClampConfig(kind="radial", L_c=8.0, L_f=0.5, r_tr=0.20, w=0.01)),
    )


def spacetime_field(cfg: SpacetimeRun) -> MetricField:
    return MetricField(cfg.field)
