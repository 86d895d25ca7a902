"""Conv4d (3D convolutions combined along the fourth axis) against brute-force 4D correlation.

Definition under test (stride 1, zero padding k//2, odd k):
    y[b, o, i] = bias_o + Σ_c Σ_{j ∈ [0,k)^4} W[o, c, j] · x[b, c, i + j − k//2]   (x = 0 outside).
References:
  * ``unfold_reference``: the same sum as one einsum over the k⁴ patches of the zero-padded
    input (torch.Tensor.unfold on each axis), differentiable, float64;
  * ``scipy.ndimage.correlate`` (mode='constant', cval=0; odd kernels are centred), summed over
    input channels — an implementation that shares nothing with ours;
  * for the input gradient, scipy.ndimage.convolve of the output cotangent with each kernel
    (the adjoint of a zero-padded correlation is the zero-padded convolution).
Tolerances: float64 1e-12 (sums of O(100) unit-size products), float32 1e-5.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
import torch.nn as nn
from scipy import ndimage

from lorentz.field.encoders import Conv4d, GridCNN, conv_nd

torch.set_num_threads(1)

TOL64 = 1e-12
TOL32 = 1e-5

# (in_channels, out_channels, kernel, grid shape): cubic and non-cubic grids, an axis shorter
# than the kernel, kernels 1, 3 and 5
CASES = [
    (1, 1, 3, (4, 4, 4, 4)),
    (2, 3, 3, (5, 3, 4, 6)),
    (3, 2, 1, (3, 4, 2, 3)),
    (2, 2, 5, (6, 5, 4, 3)),
    (1, 2, 5, (2, 6, 3, 5)),
    (2, 1, 3, (1, 3, 3, 2)),
]


def unfold_reference(x: torch.Tensor, W: torch.Tensor, b: torch.Tensor | None) -> torch.Tensor:
    """x: (B, C, N0..N3), W: (O, C, k, k, k, k) → (B, O, N0..N3) by an einsum over patches."""
    k = W.shape[-1]
    p = k // 2
    xp = torch.nn.functional.pad(x, (p,) * 8)
    patches = xp.unfold(2, k, 1).unfold(3, k, 1).unfold(4, k, 1).unfold(5, k, 1)  # (B,C,N0..N3,k,k,k,k)
    y = torch.einsum("bcijklpqrs,ocpqrs->boijkl", patches, W)
    if b is not None:
        y = y + b.view(1, -1, 1, 1, 1, 1)
    return y


def scipy_reference(x: np.ndarray, W: np.ndarray, b: np.ndarray | None) -> np.ndarray:
    B, C = x.shape[:2]
    O = W.shape[0]
    y = np.zeros((B, O) + x.shape[2:])
    for bi in range(B):
        for o in range(O):
            for c in range(C):
                y[bi, o] += ndimage.correlate(x[bi, c], W[o, c], mode="constant", cval=0.0)
            if b is not None:
                y[bi, o] += b[o]
    return y


def make(cin, cout, k, shape, seed, dtype=torch.float64, bias=True, batch=2):
    torch.manual_seed(seed)
    conv = Conv4d(cin, cout, k, bias=bias).to(dtype)
    with torch.no_grad():  # unit-size weights so that errors are not hidden by small ones
        conv.weight.normal_()
        if conv.bias is not None:
            conv.bias.normal_()
    x = torch.randn(batch, cin, *shape, dtype=dtype)
    return conv, x


@pytest.mark.parametrize("cin,cout,k,shape", CASES)
def test_forward_matches_scipy_correlate(cin, cout, k, shape):
    conv, x = make(cin, cout, k, shape, seed=k + 10 * cin + 100 * cout)
    with torch.no_grad():
        y = conv(x)
    assert y.shape == (x.shape[0], cout, *shape)
    ref = scipy_reference(x.numpy(), conv.weight.detach().numpy(), conv.bias.detach().numpy())
    np.testing.assert_allclose(y.numpy(), ref, rtol=0, atol=TOL64)


@pytest.mark.parametrize("cin,cout,k,shape", CASES)
def test_forward_matches_unfold_reference_without_bias(cin, cout, k, shape):
    conv, x = make(cin, cout, k, shape, seed=7 + k, bias=False)
    assert conv.bias is None
    with torch.no_grad():
        torch.testing.assert_close(conv(x), unfold_reference(x, conv.weight, None), rtol=0, atol=TOL64)


@pytest.mark.parametrize("cin,cout,k,shape", CASES)
def test_gradients_match_unfold_reference(cin, cout, k, shape):
    conv, x = make(cin, cout, k, shape, seed=3 * k + cin)
    x.requires_grad_(True)
    cot = torch.randn(x.shape[0], cout, *shape, dtype=torch.float64)
    ours = torch.autograd.grad((conv(x) * cot).sum(), (x, conv.weight, conv.bias))
    ref = torch.autograd.grad((unfold_reference(x, conv.weight, conv.bias) * cot).sum(), (x, conv.weight, conv.bias))
    for a, r in zip(ours, ref):
        torch.testing.assert_close(a, r, rtol=0, atol=TOL64)
    # bias gradient in closed form: Σ over batch and grid of the cotangent
    torch.testing.assert_close(ours[2], cot.sum(dim=(0, 2, 3, 4, 5)), rtol=0, atol=TOL64)


@pytest.mark.parametrize("cin,cout,k,shape", CASES[:4])
def test_input_gradient_is_scipy_convolution_of_cotangent(cin, cout, k, shape):
    conv, x = make(cin, cout, k, shape, seed=11 + k)
    x.requires_grad_(True)
    cot = torch.randn(x.shape[0], cout, *shape, dtype=torch.float64)
    (gx,) = torch.autograd.grad((conv(x) * cot).sum(), (x,))
    W, g = conv.weight.detach().numpy(), cot.numpy()
    expect = np.zeros(x.shape)
    for bi in range(x.shape[0]):
        for c in range(cin):
            for o in range(cout):
                expect[bi, c] += ndimage.convolve(g[bi, o], W[o, c], mode="constant", cval=0.0)
    np.testing.assert_allclose(gx.numpy(), expect, rtol=0, atol=TOL64)


def test_gradcheck():
    """torch.autograd.gradcheck of the input, weight and bias gradients (float64)."""
    torch.manual_seed(0)
    conv = Conv4d(2, 2, 3).double()
    x = torch.randn(1, 2, 3, 2, 3, 2, dtype=torch.float64, requires_grad=True)

    def f(inp, w, b):
        return torch.func.functional_call(conv, {"weight": w, "bias": b}, (inp,))

    assert torch.autograd.gradcheck(f, (x, conv.weight.detach().clone().requires_grad_(True),
                                        conv.bias.detach().clone().requires_grad_(True)))


def test_float32_matches_float64_reference():
    conv, x = make(3, 4, 3, (5, 4, 6, 3), seed=42, dtype=torch.float32)
    with torch.no_grad():
        y = conv(x)
    assert y.dtype == torch.float32
    ref = unfold_reference(x.double(), conv.weight.double(), conv.bias.double())
    torch.testing.assert_close(y.double(), ref, rtol=0, atol=TOL32 * 10)  # sums of 324 products ~ 1e-6·√324


def test_central_tap_only_is_a_3d_convolution_per_slice():
    """With W[:, :, j0, …] = 0 except j0 = k//2 the fourth axis is not mixed: each slice is
    nn.Conv3d with that kernel."""
    conv, x = make(2, 3, 3, (4, 5, 4, 3), seed=5)
    with torch.no_grad():
        keep = conv.weight[:, :, 1].clone()
        conv.weight.zero_()
        conv.weight[:, :, 1] = keep
        c3 = nn.Conv3d(2, 3, 3, padding=1).double()
        c3.weight.copy_(keep)
        c3.bias.copy_(conv.bias)
        y = conv(x)
        for i in range(x.shape[2]):
            torch.testing.assert_close(y[:, :, i], c3(x[:, :, i]), rtol=0, atol=TOL64)


def test_even_kernel_is_refused_and_grid_cnn_uses_conv4d():
    with pytest.raises(ValueError, match="odd"):
        Conv4d(1, 1, 4)
    assert isinstance(conv_nd(4, 2, 3), Conv4d)
    cnn = GridCNN(4, 2, 5, 3, layers=2).double()
    grid = torch.randn(2, 4, 3, 3, 5, dtype=torch.float64)
    out = cnn(grid)
    assert out.shape == (3, 4, 3, 3, 5)
    c1, act, c2 = cnn.net
    ref = unfold_reference(act(unfold_reference(grid[None], c1.weight, c1.bias)), c2.weight, c2.bias)[0]
    torch.testing.assert_close(out, ref, rtol=0, atol=TOL64)
