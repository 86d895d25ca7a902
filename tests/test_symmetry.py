"""Spherical symmetry by construction (``field.symmetry=spherical``, lorentz.geometry.symmetry).

Facts: G(t, Rx) = R̂ G(t, x) R̂ᵀ for random spatial rotations (to float64 rounding); the time row is
radial, G_ti = B x̂_i; the trace of H is that of the ray's H (so |det G| = exp(2 tr H̃) still holds);
the same field without the option is not symmetric (the test can fail); and a static spherical
field has no twist and no anisotropy in the validator's checks.
"""

import numpy as np
import pytest
import torch

from lorentz.field.metric_field import FieldConfig, MetricField
from lorentz.geometry.symmetry import radial_direction, spherical_part

TOL = 1e-12  # float64 assembly: rounding of an eigendecomposition and exponential of 3×3 / 4×4 matrices


def field(n: int, symmetry: str, frozen=()) -> MetricField:
    torch.manual_seed(0)
    return MetricField(FieldConfig(n=n, grid_shape=(6,) * n, symmetry=symmetry, network_dtype="float64",
                                   frozen_axes=frozen))


def rotations(n: int, count: int, seed: int = 1) -> list[torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    out = []
    for _ in range(count):
        Q, _ = torch.linalg.qr(torch.randn(n - 1, n - 1, generator=g, dtype=torch.float64))
        R = torch.eye(n, dtype=torch.float64)
        R[1:, 1:] = Q
        out.append(R)
    return out


def points(n: int, count: int = 64, seed: int = 2) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.rand(count, n, generator=g, dtype=torch.float64) * 1.8 - 0.9


@pytest.mark.parametrize("n", [3, 4])
def test_a_spherical_field_commutes_with_spatial_rotations(n):
    f, x = field(n, "spherical"), points(n)
    with torch.no_grad():
        G = f(x)
        for R in rotations(n, 4):
            np.testing.assert_allclose(f(x @ R.T), R @ G @ R.T, atol=TOL * G.abs().max().item(), rtol=0)
    plain = field(n, "none")
    with torch.no_grad():
        R = rotations(n, 1)[0]
        assert (plain(x @ R.T) - R @ plain(x) @ R.T).abs().max() > 1e-3  # the option is what makes it symmetric


@pytest.mark.parametrize("n", [3, 4])
def test_the_time_row_is_radial_and_the_determinant_identity_holds(n):
    f, x = field(n, "spherical"), points(n)
    with torch.no_grad():
        s = f.evaluate(x)
    xh = x[:, 1:] / x[:, 1:].norm(dim=-1, keepdim=True)
    b = s.G[:, 0, 1:]
    tangential = b - (b * xh).sum(-1, keepdim=True) * xh
    assert tangential.abs().max() <= TOL * b.abs().max()
    np.testing.assert_allclose(torch.linalg.det(s.G).abs().log(), 2 * s.mu.sum(-1), atol=TOL * n, rtol=0)


def test_the_spherical_part_keeps_the_trace_and_is_idempotent():
    g = torch.Generator().manual_seed(3)
    A = torch.randn(10, 4, 4, generator=g, dtype=torch.float64)
    H = A + A.transpose(-1, -2)
    e1 = torch.zeros(10, 3, dtype=torch.float64)
    e1[:, 0] = 1.0
    P = spherical_part(H, e1, [0], [1, 2, 3])
    np.testing.assert_allclose(P.diagonal(dim1=-2, dim2=-1).sum(-1), H.diagonal(dim1=-2, dim2=-1).sum(-1), atol=1e-14)
    np.testing.assert_allclose(spherical_part(P, e1, [0], [1, 2, 3]), P, atol=1e-15)
    assert P[:, 0, 2:].abs().max() == 0 and P[:, 2, 3].abs().max() == 0  # no tangential or shear part
    r, xh = radial_direction(torch.zeros(2, 4, dtype=torch.float64), [1, 2, 3])
    assert r.tolist() == [0.0, 0.0] and xh[:, 0].tolist() == [1.0, 1.0]  # x̂ = e₁ at the centre


def test_bad_symmetry_values_are_refused():
    with pytest.raises(ValueError, match="symmetry must be one of"):
        FieldConfig(symmetry="axial")


def test_a_static_spherical_field_has_no_twist_and_no_anisotropy():
    """The validator's own checks on the sampled field: ξ = G_tμ is hypersurface-orthogonal (twist ≈ 0)
    and G is symmetric about the centre (anisotropy ≈ 0), where the plain field has both."""
    from analysis.checks import symmetry_check
    from analysis.sampled import SampledField, grid_axes, grid_points
    from analysis.stationarity import twist
    from analysis.validate import SPHERICAL_TOL, TWIST_TOL

    out = {}
    axes = grid_axes(4, resolution=33, slices=1)
    x = torch.as_tensor(grid_points(axes))
    for sym in ("spherical", "none"):
        f = field(4, sym, frozen=(0,))
        with torch.no_grad():
            sf = SampledField(f(x).numpy(), axes, (-1, 1, 1, 1))
        dG = np.zeros_like(sf.G[0])  # static: ∂_t G = 0
        out[sym] = (twist(sf.G[0], dG, sf.axes[1:], np.zeros(3))["twist"],
                    symmetry_check(sf, None, 200, 0, centre=np.zeros(3))["anisotropy"])
    # zero in exact arithmetic; on the grid the finite differences (twist) and the interpolation
    # (anisotropy) leave O(h²): below a tenth of the validator's tolerances, where the plain field is above them
    assert out["spherical"][0] < 0.1 * TWIST_TOL and out["spherical"][1] < 0.1 * SPHERICAL_TOL, out
    assert out["none"][0] > TWIST_TOL and out["none"][1] > SPHERICAL_TOL, out
