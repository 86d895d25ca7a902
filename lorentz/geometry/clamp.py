"""The Cartan spectral clamp, Eq. (cartan), and the clamp scale L(x).

    H̃ = c·H,   c = tanh(‖H‖/L) / (‖H‖/L + ε),   ε = 1e-12,

with ‖H‖ the spectral norm (largest |eigenvalue|) of the symmetric H.  Since
tanh(u) ≤ u, the spectral radius of H̃ is tanh(‖H‖/L)·L/(1 + ε/u) < L.

The scale L is uniform or the radial profile of Eq. (L_radial),

    L(r) = L_f + (L_c − L_f)·σ((r_tr − r)/w),

where r is the Euclidean radius of the spatial coordinates (time excluded: for a
Lorentzian field coordinate 0 is time).
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field

import torch

EPS = 1e-12


def cartan_factor(s: torch.Tensor, L: torch.Tensor | float, eps: float = EPS) -> torch.Tensor:
    """c(s) = tanh(s/L)/(s/L + ε) for spectral norms s: (...) → (...)."""
    u = s / L
    return torch.tanh(u) / (u + eps)


def cartan_factor_derivatives(s: torch.Tensor, L: torch.Tensor, eps: float = EPS):
    """(∂c/∂s, ∂c/∂L) at s, L: (...)."""
    u = s / L
    th = torch.tanh(u)
    sech2 = 1.0 - th * th
    dc_du = (sech2 * (u + eps) - th) / (u + eps) ** 2
    return dc_du / L, -dc_du * s / (L * L)


CLAMP_KINDS = ("uniform", "radial")
MAX_BOUND = 50.0  # exp(2·50) ≈ 3e43: G stays far inside float64 and the validator's range


@dataclass(frozen=True)
class ClampConfig:
    """kind='uniform' uses L; kind='radial' uses L_c, L_f, r_tr, w."""

    kind: str = field(default="radial", metadata={"help": "uniform: one bound L; radial: L(r) = L_f + (L_c − L_f)·σ((r_tr − r)/w)",
                                                  "choices": CLAMP_KINDS})
    L: float = field(default=12.0, metadata={"help": "the uniform clamp's bound on H's eigenvalues"})
    L_c: float = field(default=6.0, metadata={"help": "radial clamp: the bound at the core (r → 0); L_c >= L_f"})
    L_f: float = field(default=0.5, metadata={"help": "radial clamp: the bound far out (r → ∞)"})
    r_tr: float = field(default=0.35, metadata={"help": "radial clamp: the transition radius between the two bounds"})
    w: float = field(default=0.01, metadata={"help": "radial clamp: the width of the transition"})

    def __post_init__(self) -> None:
        if self.kind not in CLAMP_KINDS:
            raise ValueError(f"clamp kind must be 'uniform' or 'radial', got {self.kind!r}")
        if not all(math.isfinite(v) for v in (self.L, self.L_c, self.L_f, self.r_tr, self.w)):
            raise ValueError("clamp values (L, L_c, L_f, r_tr, w) must be finite")
        if max(self.L, self.L_c, self.L_f) > MAX_BOUND:
            raise ValueError(f"clamp bounds L, L_c, L_f are at most {MAX_BOUND:g} (G's eigenvalues reach exp(±2L))")
        if self.kind == "uniform" and not self.L > 0:
            raise ValueError("uniform clamp needs L > 0")
        if self.kind == "radial":
            if not (self.L_c > 0 and self.L_f > 0):
                raise ValueError("radial clamp needs L_c > 0 and L_f > 0")
            if self.L_c < self.L_f:
                raise ValueError(f"radial clamp needs L_c >= L_f (the core bound is the larger), got L_c={self.L_c} < L_f={self.L_f}")
            if not self.w > 0:
                raise ValueError("radial clamp needs w > 0")
            if not self.r_tr > 0:
                raise ValueError("radial clamp needs a transition radius r_tr > 0")

    def center_scale(self) -> float:
        """L(0)."""
        return float(self.scale(torch.zeros((), dtype=torch.float64)))

    def scale(self, r: torch.Tensor) -> torch.Tensor:
        """L at spatial radius r: (...) → (...), in r's dtype."""
        if self.kind == "uniform":
            return torch.full_like(r, self.L)
        return self.L_f + (self.L_c - self.L_f) * torch.sigmoid((self.r_tr - r) / self.w)
