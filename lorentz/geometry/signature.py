"""The metric signature η as a value.

Convention (the only place it is written down): coordinates are ordered time first,
x = (t, x¹, …, x^{n−1}), and a Lorentzian signature is (−, +, +, …).  A Riemannian
signature is (+, +, …, +).  Nothing else in the package branches on "Riemannian versus
Lorentzian" by code path; it reads ``Signature.is_riemannian`` where the paper's
equations differ (the minimum-eigenvalue shift applies to η = I only).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class Signature:
    """Diagonal entries of η, each +1 or −1, time first."""

    diagonal: tuple[int, ...]

    def __post_init__(self) -> None:
        if len(self.diagonal) < 1:
            raise ValueError("a signature needs at least one entry")
        if any(s not in (-1, 1) for s in self.diagonal):
            raise ValueError(f"signature entries must be ±1, got {self.diagonal}")
        object.__setattr__(self, "diagonal", tuple(int(s) for s in self.diagonal))

    @property
    def n(self) -> int:
        return len(self.diagonal)

    @property
    def negatives(self) -> int:
        return sum(1 for s in self.diagonal if s < 0)

    @property
    def positives(self) -> int:
        return self.n - self.negatives

    @property
    def is_riemannian(self) -> bool:
        return self.negatives == 0

    @property
    def is_lorentzian(self) -> bool:
        return self.negatives == 1 and self.diagonal[0] == -1

    def eta(self, dtype: torch.dtype = torch.float64, device=None) -> torch.Tensor:
        """η: (n, n) diagonal matrix."""
        return torch.diag(torch.tensor(self.diagonal, dtype=dtype, device=device))

    def __str__(self) -> str:
        return "(" + ",".join("+" if s > 0 else "-" for s in self.diagonal) + ")"


def riemannian(n: int) -> Signature:
    """η = I_n."""
    return Signature((1,) * n)


def lorentzian(n: int) -> Signature:
    """η = diag(−1, +1, …, +1), time first."""
    if n < 2:
        raise ValueError("a Lorentzian signature needs n >= 2")
    return Signature((-1,) + (1,) * (n - 1))


def from_name(name: str, n: int) -> Signature:
    """'riemannian' or 'lorentzian' → Signature of dimension n."""
    if name == "riemannian":
        return riemannian(n)
    if name == "lorentzian":
        return lorentzian(n)
    raise ValueError(f"unknown signature {name!r}: expected 'riemannian' or 'lorentzian'")
