import math

import pytest
import torch

from lorentz.geometry.clamp import ClampConfig, cartan_factor, cartan_factor_derivatives


def test_radial_profile_limits():
    c = ClampConfig(kind="radial", L_c=6.0, L_f=0.5, r_tr=0.35, w=0.01)
    r = torch.tensor([0.0, 0.35, 0.9], dtype=torch.float64)
    L = c.scale(r)
    assert math.isclose(float(L[0]), 0.5 + 5.5 / (1 + math.exp(-35.0)), rel_tol=1e-14)
    assert math.isclose(float(L[1]), (6.0 + 0.5) / 2, rel_tol=1e-14)  # σ(0) = 1/2
    assert math.isclose(float(L[2]), 0.5, rel_tol=1e-15, abs_tol=1e-20)
    assert math.isclose(c.center_scale(), float(L[0]))


def test_uniform_profile():
    c = ClampConfig(kind="uniform", L=12.0)
    assert torch.equal(c.scale(torch.rand(5, dtype=torch.float64)), torch.full((5,), 12.0, dtype=torch.float64))


def test_cartan_factor_small_and_large_norm():
    s = torch.tensor([1e-3, 1.0, 1e3], dtype=torch.float64)
    c = cartan_factor(s, 2.0)
    assert math.isclose(float(c[0]), 1.0, rel_tol=1e-6)  # c → 1 for ε ≪ ‖H‖ ≪ L (tanh u/u = 1 − u²/3)
    assert math.isclose(float(c[2] * s[2]), 2.0, rel_tol=1e-12)  # c‖H‖ → L for ‖H‖ ≫ L
    assert (c > 0).all() and (c * s < 2.0 + 1e-12).all()


def test_cartan_factor_derivatives_by_finite_differences():
    s = torch.tensor([0.3, 2.0, 7.0], dtype=torch.float64)
    L = torch.tensor([1.0, 1.5, 4.0], dtype=torch.float64)
    ds, dL = cartan_factor_derivatives(s, L)
    h = 1e-6
    fd_s = (cartan_factor(s + h, L) - cartan_factor(s - h, L)) / (2 * h)
    fd_L = (cartan_factor(s, L + h) - cartan_factor(s, L - h)) / (2 * h)
    assert torch.allclose(ds, fd_s, rtol=1e-7)
    assert torch.allclose(dL, fd_L, rtol=1e-7)


@pytest.mark.parametrize("kw", [dict(kind="bogus"), dict(kind="radial", w=0.0), dict(kind="uniform", L=-1.0)])
def test_bad_clamp_config(kw):
    with pytest.raises(ValueError):
        ClampConfig(**kw)
