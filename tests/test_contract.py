"""Sums over a short last axis as products with ones (lorentz.geometry.contract): the same values and
gradients as ``sum`` (float64, exact up to the summation order: 1e-15 relative), over one or two axes."""

import pytest
import torch

from lorentz.geometry.contract import dot, last_sum


def test_last_sum_and_dot_are_sums():
    g = torch.Generator().manual_seed(0)
    x = torch.randn(7, 5, 3, 3, dtype=torch.float64, generator=g, requires_grad=True)
    torch.testing.assert_close(last_sum(x), x.sum(-1), rtol=1e-15, atol=1e-15)
    torch.testing.assert_close(last_sum(x, 2), x.sum((-1, -2)), rtol=1e-15, atol=1e-14)
    a, b = x[..., 0], x[..., 1]
    torch.testing.assert_close(dot(a, b), (a * b).sum(-1), rtol=1e-15, atol=1e-15)
    (g1,) = torch.autograd.grad((last_sum(x, 2) * torch.arange(5.0, dtype=torch.float64)).sum(), x)
    torch.testing.assert_close(g1, torch.arange(5.0, dtype=torch.float64)[None, :, None, None].expand_as(x))
    with pytest.raises(ValueError, match="axes"):
        last_sum(x, 3)
