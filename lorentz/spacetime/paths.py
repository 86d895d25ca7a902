"""Ingoing and outgoing worldlines for the spacetime regimes.

Coordinates are (t, x¹, …, x^{d}) in [−1, 1]^{d+1}, time first.  An *ingoing* path starts
at radius r > r_outer and ends at r < r_inner (r_outer = r_max/2, r_inner = r_max/4 with
r_max = 1 the radius of the grid); an *outgoing* path does the reverse.  The paper leaves
four things open; each is an option here:

* ``radius``: 'spatial' (r of the spatial coordinates, the default) or 'spacetime' (r of
  all coordinates).  With 'spacetime' the two path sets are mirror images of each other
  (reverse an ingoing path and you have an outgoing one) so their expected costs are equal
  for *any* field: the loss cannot separate them.
* ``time``: how t advances along a path.  'rising' (default): t goes from t_start to
  t_start + duration on every path, ingoing and outgoing alike (an arrow of time);
  'constant': δt = 0, purely spatial paths at a random time (G_tt never enters the cost);
  'random': t_end − t_start uniform in [−duration, duration] (no arrow).
* ``shape``: 'straight' worldlines (default) or 'bent' (a spatial sine bump of relative
  amplitude ``bend`` perpendicular to the chord, zero at both ends).
* ``pool``: 0 draws fresh paths every epoch (default); N > 0 draws N of each kind once and
  samples batches from that fixed pool.

Paths are (P, K+1, n) float64 with K = ``segments``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from lorentz.geometry.cost import straight_paths
from lorentz.train.config import setting


@dataclass(frozen=True)
class PathConfig:
    n_pos: int = setting(200, "ingoing (positive) worldlines per batch")
    n_neg: int = setting(400, "outgoing (negative) worldlines per batch")
    segments: int = setting(16, "K, the segments per path (K + 1 points)")
    r_outer: float = setting(0.5, "the far end of a path lies at spatial radius r > r_outer")
    r_inner: float = setting(0.25, "the near end of a path lies at spatial radius r < r_inner (0 < r_inner < r_outer < 1)")
    radius: str = setting("spatial", "r is the norm of the spatial coordinates (spatial) or of all of them, t included "
                          "(spacetime)", ("spatial", "spacetime"))
    time: str = setting("rising", "how t runs along a path: rises by duration, stays constant, or moves by a random ±δt",
                        ("rising", "constant", "random"))
    duration: float = setting(1.0, "how far t advances along a path, in (0, 2]")
    shape: str = setting("straight", "straight worldlines, or bent by a spatial sine bump of relative amplitude bend",
                         ("straight", "bent"))
    bend: float = setting(0.2, "amplitude of the bump of bent paths, relative to the chord length")
    pool: int = setting(0, "0: fresh paths every epoch; N > 0: a fixed pool of N per kind drawn once")
    eval_paths: int = setting(256, "held-out fresh paths per kind (another seed) for the separation metric")

    def __post_init__(self) -> None:
        if self.radius not in ("spatial", "spacetime"):
            raise ValueError("radius must be 'spatial' or 'spacetime'")
        if self.time not in ("rising", "constant", "random"):
            raise ValueError("time must be 'rising', 'constant' or 'random'")
        if self.shape not in ("straight", "bent"):
            raise ValueError("shape must be 'straight' or 'bent'")
        if not 0 < self.r_inner < self.r_outer < 1:
            raise ValueError("need 0 < r_inner < r_outer < 1")
        if not 0 < self.duration <= 2:
            raise ValueError("duration must lie in (0, 2]")
        if self.segments < 1 or self.n_pos < 1 or self.n_neg < 1 or self.eval_paths < 1:
            raise ValueError("segments, n_pos, n_neg and eval_paths must be positive")
        if self.pool < 0:
            raise ValueError("pool must be >= 0")


def _uniform(shape, lo, hi, gen) -> torch.Tensor:
    return lo + (hi - lo) * torch.rand(*shape, generator=gen, dtype=torch.float64)


def _points_outside(count: int, dim: int, radius: float, gen) -> torch.Tensor:
    """Uniform points of [−1, 1]^dim with Euclidean norm > radius."""
    out = []
    while sum(len(o) for o in out) < count:
        p = _uniform((2 * count + 8, dim), -1.0, 1.0, gen)
        out.append(p[p.norm(dim=-1) > radius])
    return torch.cat(out)[:count]


def _points_inside(count: int, dim: int, radius: float, gen) -> torch.Tensor:
    """Uniform points of the ball of the given radius."""
    out = []
    while sum(len(o) for o in out) < count:
        p = _uniform((2 * count + 8, dim), -radius, radius, gen)
        out.append(p[p.norm(dim=-1) < radius])
    return torch.cat(out)[:count]


def _bend(paths: torch.Tensor, amplitude: float, first_spatial: int, gen) -> torch.Tensor:
    """Add a sine bump perpendicular (in space) to each chord."""
    P, K1, n = paths.shape
    chord = paths[:, -1, first_spatial:] - paths[:, 0, first_spatial:]
    rnd = torch.randn(P, n - first_spatial, generator=gen, dtype=torch.float64)
    unit = chord / chord.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    perp = rnd - (rnd * unit).sum(-1, keepdim=True) * unit
    perp = perp / perp.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    s = torch.linspace(0.0, 1.0, K1, dtype=torch.float64)
    bump = torch.sin(math.pi * s).view(1, -1, 1) * (amplitude * chord.norm(dim=-1)).view(-1, 1, 1)
    out = paths.clone()
    out[:, :, first_spatial:] += bump * perp.unsqueeze(1)
    return out.clamp(-1.0, 1.0)


def _times(count: int, cfg: PathConfig, gen) -> tuple[torch.Tensor, torch.Tensor]:
    if cfg.time == "rising":
        t0 = _uniform((count,), -1.0, 1.0 - cfg.duration, gen)
        return t0, t0 + cfg.duration
    if cfg.time == "constant":
        t0 = _uniform((count,), -1.0, 1.0, gen)
        return t0, t0
    dt = _uniform((count,), -cfg.duration, cfg.duration, gen)
    lo = torch.clamp(-1.0 - torch.minimum(dt, torch.zeros_like(dt)), max=1.0)
    hi = torch.clamp(1.0 - torch.maximum(dt, torch.zeros_like(dt)), min=-1.0)
    t0 = lo + (hi - lo) * torch.rand(count, generator=gen, dtype=torch.float64)
    return t0, t0 + dt


def worldlines(count: int, n: int, cfg: PathConfig, ingoing: bool, gen: torch.Generator) -> torch.Tensor:
    """``count`` ingoing (or outgoing) paths in n-dimensional spacetime: (count, K+1, n)."""
    if cfg.radius == "spacetime":
        far = _points_outside(count, n, cfg.r_outer, gen)
        near = _points_inside(count, n, cfg.r_inner, gen)
    else:
        t_a, t_b = _times(count, cfg, gen)
        far = torch.cat([t_a.unsqueeze(-1), _points_outside(count, n - 1, cfg.r_outer, gen)], -1)
        near = torch.cat([t_b.unsqueeze(-1), _points_inside(count, n - 1, cfg.r_inner, gen)], -1)
        if not ingoing:  # outgoing: start near the centre at t_a, end far at t_b
            far, near = far.clone(), near.clone()
            far[:, 0], near[:, 0] = t_b, t_a
    start, end = (far, near) if ingoing else (near, far)
    paths = straight_paths(start.to(torch.float64), end, cfg.segments + 1)
    if cfg.shape == "bent":
        paths = _bend(paths, cfg.bend, 0 if cfg.radius == "spacetime" else 1, gen)
    return paths


def ingoing_paths(count: int, n: int, cfg: PathConfig, gen: torch.Generator) -> torch.Tensor:
    return worldlines(count, n, cfg, True, gen)


def outgoing_paths(count: int, n: int, cfg: PathConfig, gen: torch.Generator) -> torch.Tensor:
    return worldlines(count, n, cfg, False, gen)
