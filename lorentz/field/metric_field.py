"""MetricField: scene grid → CNN features → features(x) ⊕ PE(x) → MLP → t_k(x) → H(x)
→ Cartan clamp → E = exp(H̃) → G(x) = E η E.

Shapes: points x: (..., n); G: (..., n, n).  The CNN and MLP run in ``network_dtype``
(float32 by default); from the coefficients on (H, eigendecomposition, clamp, exponential,
G) everything is float64.  A field is rebuilt from its ``FieldConfig`` alone plus weights.
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field as dc_field
from typing import Callable, NamedTuple

import torch
import torch.nn as nn

from lorentz.geometry.basis import assemble, positive_trace, sym_dim
from lorentz.geometry.clamp import ClampConfig
from lorentz.field.encoders import FourierEncoding, GridCNN, mlp, multilinear_interpolate
from lorentz.geometry.metric import clamped_metric
from lorentz.geometry.signature import Signature, from_name
from lorentz.geometry.symmetry import SYMMETRIES, radial_direction, radial_point, spherical_part

DTYPES = {"float32": torch.float32, "float64": torch.float64}


def _key(default=None, help: str = "", choices=None, factory=None):
    """A FieldConfig field with its meaning and choices (``lorentz.train.config`` reads them)."""
    meta = {"help": help, **({"choices": choices} if choices is not None else {})}
    if factory is not None:
        return dc_field(default_factory=factory, metadata=meta)
    return dc_field(default=default, metadata=meta)


@dataclass(frozen=True)
class FieldConfig:
    n: int = _key(3, "dimension of the manifold: coordinates x⁰ … x^{n−1}, time first when Lorentzian")
    signature: str = _key("lorentzian", "η: (−, +, …, +) or (+, …, +)", ("lorentzian", "riemannian"))
    grid_shape: tuple[int, ...] = _key((12, 12, 12), "nodes per axis of the grid the CNN reads (latent or scene)")
    grid_channels: int = _key(4, "channels of that grid (a scene's density: 1)")
    box: tuple[float, float] = _key((-1.0, 1.0), "(lo, hi): the coordinate range of every axis")
    feature_dim: int = _key(20, "CNN output channels, interpolated at a point as its features")
    cnn_hidden: int = _key(32, "hidden channels of the CNN")
    cnn_layers: int = _key(3, "same-padded convolutions of the CNN, each followed by SiLU")
    pe_frequencies: int = _key(4, "positional encoding [x, sin 2^k πx, cos 2^k πx] for k below this")
    mlp_hidden: int = _key(64, "hidden width of the MLP from features ⊕ encoding to H's n(n+1)/2 coefficients")
    mlp_layers: int = _key(3, "linear layers of that MLP")
    frozen_axes: tuple[int, ...] = _key((), "coordinates the field ignores (0: independent of t, a static field)")
    symmetry: str = _key("none", "none, or spherical about the spatial origin by construction: coefficients read on "
                         "the ray (t, r, 0, …), H of the form α e_t e_tᵀ + c(e_t x̂ᵀ + x̂ e_tᵀ) + a x̂x̂ᵀ + b(I − x̂x̂ᵀ)",
                         SYMMETRIES)
    readout: str = _key("grid", "how a point reads the grid (a regime may register its own)",
                        lambda: tuple(sorted(READOUTS)))
    network_dtype: str = _key("float32", "dtype of the CNN and MLP; assembly of G is always float64",
                              lambda: tuple(DTYPES))
    latent_seed: int = _key(0, "seed of the fixed random latent grid")
    clamp: ClampConfig = _key(help="the Cartan clamp of H's eigenvalues", factory=ClampConfig)

    def __post_init__(self) -> None:
        from_name(self.signature, self.n)  # validates
        if self.network_dtype not in DTYPES:
            raise ValueError(f"network_dtype must be one of {sorted(DTYPES)}")
        if any(not 0 <= a < self.n for a in self.frozen_axes):
            raise ValueError(f"frozen_axes {self.frozen_axes} out of range for n={self.n}")
        if self.symmetry not in SYMMETRIES:
            raise ValueError(f"symmetry must be one of {SYMMETRIES}, got {self.symmetry!r}")
        if self.symmetry == "spherical" and (sum(1 for s in from_name(self.signature, self.n).diagonal if s < 0) > 1
                                             or self.n < 2):
            raise ValueError("spherical symmetry needs n >= 2 and at most one time axis")
        if self.readout not in READOUTS:
            raise ValueError(f"unknown readout {self.readout!r}; known: {sorted(READOUTS)}")
        if any(s < 2 for s in self.grid_shape):
            raise ValueError("every grid axis needs at least 2 nodes")
        sizes = {"feature_dim": self.feature_dim, "cnn_hidden": self.cnn_hidden, "cnn_layers": self.cnn_layers,
                 "mlp_hidden": self.mlp_hidden, "mlp_layers": self.mlp_layers, "grid_channels": self.grid_channels}
        small = [k for k, v in sizes.items() if v < 1]
        if small:
            raise ValueError(f"{', '.join(small)} must be >= 1")
        if self.pe_frequencies < 0:
            raise ValueError("pe_frequencies must be >= 0")
        if not all(math.isfinite(b) for b in self.box):
            raise ValueError("box must be finite")
        if not self.box[0] < self.box[1]:
            raise ValueError("box must be (lo, hi) with lo < hi")

    @property
    def sig(self) -> Signature:
        return from_name(self.signature, self.n)

    @property
    def m(self) -> int:
        return sym_dim(self.n)


class GridReadout(nn.Module):
    """features(x) = interp(fmap, x with frozen axes set to 0) ⊕ PE(same x).
    Needs the grid to have n axes."""

    def __init__(self, cfg: FieldConfig):
        super().__init__()
        if len(cfg.grid_shape) != cfg.n:
            raise ValueError(f"grid readout needs an {cfg.n}-axis grid, got {cfg.grid_shape}")
        self.lo, self.hi = cfg.box
        mask = torch.ones(cfg.n)
        mask[list(cfg.frozen_axes)] = 0.0
        self.register_buffer("mask", mask, persistent=False)
        self.pe = FourierEncoding(cfg.n, cfg.pe_frequencies)
        self.out_dim = cfg.feature_dim + self.pe.out_dim

    def forward(self, fmap: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        xq = (x * self.mask.to(x.dtype)).to(fmap.dtype)
        return torch.cat([multilinear_interpolate(fmap, xq, self.lo, self.hi), self.pe(xq)], dim=-1)


READOUTS: dict[str, Callable[[FieldConfig], nn.Module]] = {"grid": GridReadout}


def register_readout(name: str, factory: Callable[[FieldConfig], nn.Module]) -> None:
    """Let a regime outside the core (e.g. robotics) bring its own readout."""
    READOUTS[name] = factory


class MetricSample(NamedTuple):
    G: torch.Tensor  # (..., n, n) float64
    H: torch.Tensor  # (..., n, n) float64, before the clamp
    mu: torch.Tensor  # (..., n) eigenvalues of H̃, ascending
    L: torch.Tensor  # (...) clamp scale at x
    norm_H: torch.Tensor  # (...) spectral norm of H


class MetricField(nn.Module):
    def __init__(self, cfg: FieldConfig, scene: torch.Tensor | None = None):
        super().__init__()
        self.cfg = cfg
        self.sig = cfg.sig
        ndt = DTYPES[cfg.network_dtype]
        self.encoder = GridCNN(len(cfg.grid_shape), cfg.grid_channels, cfg.cnn_hidden, cfg.feature_dim,
                               cfg.cnn_layers).to(ndt)
        self.readout = READOUTS[cfg.readout](cfg).to(ndt)
        self.head = mlp(self.readout.out_dim, cfg.mlp_hidden, cfg.m, cfg.mlp_layers).to(ndt)
        if scene is None:
            g = torch.Generator().manual_seed(cfg.latent_seed)
            scene = torch.randn(cfg.grid_channels, *cfg.grid_shape, generator=g)
        self.register_buffer("scene", scene.to(ndt))
        self.time_axes = [i for i, s in enumerate(self.sig.diagonal) if s < 0]
        self.spatial_axes = [i for i in range(cfg.n) if i not in self.time_axes]

    @property
    def network_dtype(self) -> torch.dtype:
        return DTYPES[self.cfg.network_dtype]

    def encode(self, scene: torch.Tensor | None = None) -> torch.Tensor:
        """Feature map (feature_dim, N_0, …) of a scene (default: the field's own)."""
        s = self.scene if scene is None else scene.to(self.network_dtype)
        return self.encoder(s)

    def spatial_radius(self, x: torch.Tensor) -> torch.Tensor:
        """r: (...) Euclidean norm of the spatial coordinates of x: (..., n)."""
        return x[..., self.spatial_axes].norm(dim=-1)

    def coefficients(self, x: torch.Tensor, fmap: torch.Tensor | None = None) -> torch.Tensor:
        """t: (..., m) float64 with t_0 > 0."""
        if fmap is None:
            fmap = self.encode()
        raw = self.head(self.readout(fmap, x))
        return positive_trace(raw.to(torch.float64))

    def evaluate(self, x: torch.Tensor, fmap: torch.Tensor | None = None) -> MetricSample:
        if x.shape[-1] != self.cfg.n:
            raise ValueError(f"points must have {self.cfg.n} coordinates, got shape {tuple(x.shape)}")
        x = x.to(torch.float64)
        if self.cfg.symmetry == "spherical":  # lorentz.geometry.symmetry: H from the ray, turned to x̂
            H_ray = assemble(self.coefficients(radial_point(x, self.spatial_axes), fmap), self.cfg.n)
            H = spherical_part(H_ray, radial_direction(x, self.spatial_axes)[1], self.time_axes, self.spatial_axes)
        else:
            H = assemble(self.coefficients(x, fmap), self.cfg.n)
        L = self.cfg.clamp.scale(self.spatial_radius(x))
        G, mu, s = clamped_metric(H, L, self.sig)
        return MetricSample(G, H, mu, L, s)

    def forward(self, x: torch.Tensor, fmap: torch.Tensor | None = None) -> torch.Tensor:
        """G(x): (..., n, n) float64."""
        return self.evaluate(x, fmap).G
