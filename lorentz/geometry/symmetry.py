"""Spherical symmetry of a metric field about the spatial origin, imposed by construction.

A field is spherically symmetric about the origin when G(t, Rx) = R̂ G(t, x) R̂ᵀ for every rotation R
of the spatial axes (R̂ = R on the spatial axes, 1 on the time axis).  With time axis t (at most one)
and the radial direction x̂ = x_s/|x_s| of the spatial part x_s, every such symmetric matrix is

    H = α e_t e_tᵀ + c (e_t x̂ᵀ + x̂ e_tᵀ) + a x̂x̂ᵀ + b (I_s − x̂x̂ᵀ),

with α, c, a, b functions of (t, r).  The field reads its coefficients on the ray x' = (t, r e₁)
(``radial_point``), assembles H' there, and keeps of it the part of this form
(``spherical_part``: α = H'_tt, c = H'_t1, a = H'_11, b the mean of the other spatial diagonal
entries, so that tr H = tr H'), turned to the direction x̂.  The algebra of such matrices is closed
under products, so exp(H̃) and G = exp(H̃)ᵀ η exp(H̃) keep the form (η is diagonal, −1 on e_t): G_ti
is radial, G_ti = B x̂_i, and a static spherical field is the (A, B, C) form of
``analysis.references`` with an angular factor D: ds² = A dt² + 2B dt dr + C dr² + D r² dΩ².  At
r = 0, where x̂ is undefined, x̂ = e₁ (the first spatial axis).

Shapes: points x: (..., n); H: (..., n, n).  Conventions: the time axis is the negative entry of
the signature (none for a Riemannian field); spatial axes are the others, in order.
"""

from __future__ import annotations

import torch

SYMMETRIES = ("none", "spherical")


def radial_direction(x: torch.Tensor, spatial_axes: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
    """(r: (...), x̂: (..., S)) of the spatial part of x: (..., n); x̂ = e₁ where r = 0."""
    xs = x[..., spatial_axes]
    r = xs.norm(dim=-1)
    e1 = torch.zeros_like(xs)
    e1[..., 0] = 1.0
    xhat = torch.where((r > 0)[..., None], xs / r.clamp_min(torch.finfo(x.dtype).tiny)[..., None], e1)
    return r, xhat


def radial_point(x: torch.Tensor, spatial_axes: list[int]) -> torch.Tensor:
    """x' = x with its spatial part replaced by (r, 0, …, 0): (..., n)."""
    r, _ = radial_direction(x, spatial_axes)
    out = x.clone()
    out[..., spatial_axes] = 0.0
    out[..., spatial_axes[0]] = r
    return out


def spherical_part(H: torch.Tensor, xhat: torch.Tensor, time_axes: list[int], spatial_axes: list[int]) -> torch.Tensor:
    """The spherically symmetric part of H: (..., n, n) read in the frame (e_t, e₁, …), turned to x̂: (..., S).

    Returns α e_t e_tᵀ + c (e_t x̂ᵀ + x̂ e_tᵀ) + a x̂x̂ᵀ + b (I_s − x̂x̂ᵀ) (see the module docstring);
    its trace equals tr H."""
    if len(time_axes) > 1:
        raise ValueError("spherical symmetry needs at most one time axis")
    S = len(spatial_axes)
    s0 = spatial_axes[0]
    a = H[..., s0, s0]
    rest = spatial_axes[1:]
    b = torch.stack([H[..., i, i] for i in rest], -1).mean(-1) if rest else torch.zeros_like(a)
    out = torch.zeros_like(H)
    nn_ = xhat[..., :, None] * xhat[..., None, :]
    eye = torch.eye(S, dtype=H.dtype, device=H.device)
    block = a[..., None, None] * nn_ + b[..., None, None] * (eye - nn_)
    idx = torch.tensor(spatial_axes, device=H.device)
    out[..., idx[:, None], idx[None, :]] = block
    if time_axes:
        t = time_axes[0]
        c = H[..., t, s0]
        out[..., t, t] = H[..., t, t]
        out[..., t, idx] = c[..., None] * xhat
        out[..., idx, t] = c[..., None] * xhat
    return out
