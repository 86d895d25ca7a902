"""Cheap per-epoch probes of a Lorentzian field for the training log (not the validator:
``analysis`` decides what emerged).

On the t = 0 slice, G_tt is sampled on rays: radii r_j ∈ [0, 0.95] × fixed unit directions
of the spatial sphere; the profile is the median over directions.
"""

from __future__ import annotations

import math

import torch

from lorentz.field.metric_field import MetricField


def sphere_directions(dim: int, count: int, seed: int = 0) -> torch.Tensor:
    """count unit vectors of R^dim: (count, dim); evenly spaced on the circle for dim = 2."""
    if dim == 1:
        return torch.tensor([[1.0], [-1.0]], dtype=torch.float64)
    if dim == 2:
        a = torch.arange(count, dtype=torch.float64) * (2 * math.pi / count)
        return torch.stack([torch.cos(a), torch.sin(a)], -1)
    g = torch.Generator().manual_seed(seed)
    v = torch.randn(count, dim, generator=g, dtype=torch.float64)
    return v / v.norm(dim=-1, keepdim=True)


def first_crossing(r: torch.Tensor, f: torch.Tensor) -> float | None:
    """Outermost r where f changes sign, by linear interpolation, or None."""
    s = torch.sign(f)
    idx = torch.nonzero(s[1:] * s[:-1] < 0).flatten()
    if len(idx) == 0:
        return None
    i = int(idx[-1])
    return float(r[i] - f[i] * (r[i + 1] - r[i]) / (f[i + 1] - f[i]))


def ray_points(n: int, t: float = 0.0, radii: int = 48, directions: int = 16,
               r_max: float = 0.95) -> tuple[torch.Tensor, torch.Tensor]:
    """The probe's rays on the slice x⁰ = t: r (radii,) = linspace(0, r_max) and the points
    x (radii, directions', n) float64 at r × the unit directions of the spatial sphere."""
    r = torch.linspace(0.0, r_max, radii, dtype=torch.float64)
    dirs = sphere_directions(n - 1, directions)
    x = torch.zeros(radii, len(dirs), n, dtype=torch.float64)
    x[..., 0] = t
    x[..., 1:] = r.view(-1, 1, 1) * dirs.unsqueeze(0)
    return r, x


@torch.no_grad()
def radial_profile(field: MetricField, fmap: torch.Tensor, t: float = 0.0, radii: int = 48,
                   directions: int = 16, r_max: float = 0.95) -> tuple[torch.Tensor, torch.Tensor]:
    """G_tt(r) on the slice x⁰ = t: r (radii,) and the median over directions (radii,), float64 on
    the CPU; the rays of ``lorentzian_probe``."""
    r, x = ray_points(field.cfg.n, t, radii, directions, r_max)
    return r, field.evaluate(x.to(fmap.device), fmap).G[..., 0, 0].median(dim=1).values.cpu()


@torch.no_grad()
def lorentzian_probe(field: MetricField, fmap: torch.Tensor, t: float = 0.0, radii: int = 48,
                     directions: int = 16, r_far: float = 0.9) -> dict[str, float]:
    r, x = ray_points(field.cfg.n, t, radii, directions)
    smp = field.evaluate(x.to(fmap.device), fmap)
    gtt = smp.G[..., 0, 0].median(dim=1).values.cpu()
    saturated = (smp.mu.abs().amax(-1) >= 0.99 * smp.L).double().mean()
    far = gtt[r >= r_far - 1e-9].median()
    out = {"g_tt_center": float(gtt[0]), "g_tt_far": float(far), "clamp_saturation": float(saturated),
           "sign_changes": float(int(((torch.sign(gtt[1:]) * torch.sign(gtt[:-1])) < 0).sum()))}
    h = first_crossing(r, gtt)
    out["horizon_r"] = float("nan") if h is None else h
    return out
