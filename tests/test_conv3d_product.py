"""The small-grid Conv3d (one matrix product over the shifted copies of the padded grid) against
torch's conv3d, which shares no code with it: outputs and all three gradients (input, weight,
bias), kernels 1, 3 and 5, cubic and non-cubic grids, an axis shorter than the kernel, and the
fall-back to conv3d for batches and large grids.  Tolerances: float64 1e-12 (sums of O(10³)
unit-size products), float32 2e-5; torch.autograd.gradcheck in float64 at its defaults.
"""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F

import lorentz.field.encoders as encoders
from lorentz.field.encoders import Conv3d, GridCNN, _Im2colConv

torch.set_num_threads(1)

TOL64 = 1e-12
TOL32 = 2e-5
CASES = [(1, 1, 3, (4, 4, 4)), (4, 32, 3, (12, 12, 12)), (3, 2, 1, (3, 4, 2)), (2, 3, 5, (6, 5, 4)),
         (2, 2, 3, (1, 3, 2))]


@pytest.mark.parametrize("cin,cout,k,shape", CASES)
@pytest.mark.parametrize("dtype,tol", [(torch.float64, TOL64), (torch.float32, TOL32)])
def test_the_product_is_conv3d_with_its_gradients(cin, cout, k, shape, dtype, tol):
    g = torch.Generator().manual_seed(cin * 100 + k)
    x = torch.randn(cin, *shape, generator=g, dtype=dtype, requires_grad=True)
    w = torch.randn(cout, cin, k, k, k, generator=g, dtype=dtype, requires_grad=True)
    b = torch.randn(cout, generator=g, dtype=dtype, requires_grad=True)
    cot = torch.randn(cout, *shape, generator=g, dtype=dtype)
    ours = _Im2colConv.apply(x, w, b)
    ref = F.conv3d(x[None], w, b, padding=k // 2)[0]
    scale = ref.abs().max().item()
    assert ours.shape == ref.shape and (ours - ref).abs().max().item() <= tol * scale
    g_ours = torch.autograd.grad((ours * cot).sum(), (x, w, b))
    g_ref = torch.autograd.grad((ref * cot).sum(), (x, w, b))
    for a, r in zip(g_ours, g_ref):
        assert (a - r).abs().max().item() <= tol * r.abs().max().item()


def test_gradcheck_float64():
    g = torch.Generator().manual_seed(0)
    args = (torch.randn(2, 3, 4, 2, generator=g, dtype=torch.float64, requires_grad=True),
            torch.randn(3, 2, 3, 3, 3, generator=g, dtype=torch.float64, requires_grad=True),
            torch.randn(3, generator=g, dtype=torch.float64, requires_grad=True))
    assert torch.autograd.gradcheck(_Im2colConv.apply, args)


def test_the_module_keeps_nn_conv3d_state_and_falls_back(monkeypatch):
    conv = Conv3d(2, 3, 3, padding=1).double()
    plain = torch.nn.Conv3d(2, 3, 3, padding=1).double()
    plain.load_state_dict(conv.state_dict())  # same keys and shapes: checkpoints load either way
    assert isinstance(conv, torch.nn.Conv3d) and set(conv.state_dict()) == {"weight", "bias"}
    calls = []
    real = _Im2colConv.apply
    monkeypatch.setattr(_Im2colConv, "apply", lambda *a: calls.append(1) or real(*a))
    one, batch = torch.randn(1, 2, 5, 5, 5, dtype=torch.float64), torch.randn(2, 2, 5, 5, 5, dtype=torch.float64)
    assert torch.allclose(conv(one), plain(one), atol=TOL64, rtol=0) and calls == [1]
    assert torch.allclose(conv(batch), plain(batch), atol=TOL64, rtol=0) and calls == [1]  # a batch: conv3d
    monkeypatch.setattr(encoders, "IM2COL_MAX_NODES", 5**3 - 1)
    assert torch.allclose(conv(one), plain(one), atol=TOL64, rtol=0) and calls == [1]  # too large: conv3d


def test_a_3d_cnn_uses_it():
    cnn = GridCNN(3, 4, 8, 5)
    assert all(type(m) is Conv3d for m in cnn.net if isinstance(m, torch.nn.Conv3d))
