"""benchmarks/bench_floor.py counts FLOPs by closed forms: conv 2·C_in·C_out·k^d·voxels forward
(twice that backward, grad input + grad weight), Linear 2·in·out·batch, eigh 9k³ per matrix,
one flop per element for everything else; its dispatch-mode count agrees with FlopCounterMode."""

import importlib.util
import sys
from pathlib import Path

import torch

from lorentz.field.encoders import Conv4d

_SPEC = importlib.util.spec_from_file_location("bench_floor", Path(__file__).parents[1] / "benchmarks" / "bench_floor.py")
bench_floor = importlib.util.module_from_spec(_SPEC)
sys.modules.setdefault("bench_floor", bench_floor)
_SPEC.loader.exec_module(bench_floor)


def _count(fn_fwd, out_grad=True):
    c = bench_floor.Counting()
    with c.counter:
        with c.probe("layer", "fwd"):
            y = fn_fwd()
        if out_grad:
            with c.probe("layer", "bwd"):
                y.backward(torch.ones_like(y))
    by = {}
    for ev in c.counter.events:
        key = (ev.region[1], ev.kind)
        by[key] = by.get(key, 0.0) + ev.flops
    return by, c


def _check_flopcounter_agrees(by, c):
    for d in ("fwd", "bwd"):
        ours = by.get((d, "mm"), 0.0) + by.get((d, "conv"), 0.0)
        assert ours == c.flopcounter_totals.get(("layer", d), 0)


def test_conv3d_flops_closed_form():
    cin, cout, k, shape = 2, 3, 3, (4, 5, 6)
    conv = torch.nn.Conv3d(cin, cout, k, padding=1).double()
    x = torch.randn(1, cin, *shape, dtype=torch.float64, requires_grad=True)
    by, c = _count(lambda: conv(x))
    fwd = 2 * cin * cout * k**3 * (4 * 5 * 6)
    assert by[("fwd", "conv")] == fwd
    assert by[("bwd", "conv")] == 2 * fwd  # grad input + grad weight
    _check_flopcounter_agrees(by, c)


def test_conv4d_flops_closed_form():
    cin, cout, k, N = 2, 3, 3, (3, 4, 5, 6)
    conv = Conv4d(cin, cout, k).double()
    x = torch.randn(1, cin, *N, dtype=torch.float64)
    by, c = _count(lambda: conv(x))
    assert by[("fwd", "conv")] == 2 * cin * cout * k**4 * (3 * 4 * 5 * 6)
    assert by[("bwd", "conv")] == 2 * cin * cout * k**4 * (3 * 4 * 5 * 6)  # grad weight only: x needs none
    _check_flopcounter_agrees(by, c)


def test_linear_flops_closed_form():
    lin = torch.nn.Linear(5, 7)
    x = torch.randn(11, 5, requires_grad=True)
    by, c = _count(lambda: lin(x))
    assert by[("fwd", "mm")] == 2 * 5 * 7 * 11
    assert by[("bwd", "mm")] == 2 * (2 * 5 * 7 * 11)
    _check_flopcounter_agrees(by, c)


def test_eigh_and_elementwise_counts():
    A = torch.randn(10, 4, 4, dtype=torch.float64)
    A = A + A.mT
    v = torch.randn(100, dtype=torch.float64)
    c = bench_floor.Counting()
    with c.counter:
        with c.probe("x", "fwd"):
            torch.linalg.eigh(A)
            torch.exp(v)
            v.sum()
            v.view(10, 10).t()  # views: nothing
    evs = c.counter.events
    eigh = [e for e in evs if e.kind == "eigh"]
    assert len(eigh) == 1 and eigh[0].flops == 10 * 9 * 4**3 and eigh[0].units == 10
    ew = [e for e in evs if e.kind == "elementwise"]
    assert [(e.op, e.flops) for e in ew] == [("aten.exp", 100.0), ("aten.sum", 100.0)]


def test_round_summary_is_median_and_range():
    rounds = [{"ratio": r} for r in (2.9, 2.4, 2.7, 3.5, 2.5)]
    s = bench_floor.round_summary(rounds)
    assert (s["ratio_rounds_median"], s["ratio_rounds_min"], s["ratio_rounds_max"]) == (2.7, 2.4, 3.5)
    assert bench_floor.round_summary([])["ratio_rounds_median"] is None
