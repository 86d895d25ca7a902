"""lorentz.train.adam.Adam is torch.optim.Adam(fused=True): the same parameters bit for bit, the same
state_dict layout both ways, and no import of torch._dynamo."""

import subprocess
import sys

import pytest
import torch

from lorentz.train.adam import Adam


def _net(seed: int) -> torch.nn.Module:
    torch.manual_seed(seed)
    return torch.nn.Sequential(torch.nn.Linear(3, 8), torch.nn.SiLU(), torch.nn.Linear(8, 2))


def _steps(net, opt, count: int, seed: int) -> None:
    g = torch.Generator().manual_seed(seed)
    for _ in range(count):
        x = torch.randn(16, 3, generator=g)
        loss = net(x).square().mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()


def _same(a, b) -> bool:
    return all(torch.equal(p, q) for p, q in zip(a.parameters(), b.parameters()))


def test_steps_equal_torch_fused_adam_bit_for_bit():
    ours, theirs = _net(0), _net(0)
    a, b = Adam(ours.parameters(), 1e-2), torch.optim.Adam(theirs.parameters(), lr=1e-2, fused=True)
    _steps(ours, a, 25, 1)
    _steps(theirs, b, 25, 1)
    assert _same(ours, theirs)
    sa, sb = a.state_dict(), b.state_dict()
    assert sa["param_groups"] == sb["param_groups"]
    assert sa["state"].keys() == sb["state"].keys()
    for i in sa["state"]:
        for k in ("step", "exp_avg", "exp_avg_sq"):
            t, u = sa["state"][i][k], sb["state"][i][k]
            assert t.dtype == u.dtype and torch.equal(t, u)


@pytest.mark.parametrize("writer", ["ours", "torch"])
def test_state_dicts_resume_across_the_two(writer):
    """A run written by either optimizer continues in the other exactly as it would have in itself."""
    ref, net = _net(0), _net(0)
    make = {"ours": lambda m: Adam(m.parameters(), 1e-2),
            "torch": lambda m: torch.optim.Adam(m.parameters(), lr=1e-2, fused=True)}
    other = "torch" if writer == "ours" else "ours"
    ref_opt = make[writer](ref)
    _steps(ref, ref_opt, 10, 1)
    first = make[writer](net)
    _steps(net, first, 10, 1)  # the same ten steps
    resumed = make[other](net)
    resumed.load_state_dict(first.state_dict())
    _steps(ref, ref_opt, 10, 2)
    _steps(net, resumed, 10, 2)
    assert _same(ref, net)


def test_refuses_a_state_that_does_not_fit():
    a = Adam(_net(0).parameters(), 1e-2)
    small = torch.nn.Linear(3, 2)
    other = torch.optim.Adam(small.parameters(), lr=1e-2)
    small(torch.ones(1, 3)).sum().backward()
    other.step()
    with pytest.raises(ValueError, match="parameters"):
        a.load_state_dict(other.state_dict())
    net = _net(0)
    b = Adam(net.parameters(), 1e-2)
    _steps(net, b, 1, 0)
    sd = b.state_dict()
    sd["state"][0] = {**sd["state"][0], "exp_avg": torch.zeros(2, 2)}
    with pytest.raises(ValueError, match="shape"):
        Adam(_net(0).parameters(), 1e-2).load_state_dict(sd)
    with pytest.raises(ValueError, match="one parameter group"):
        Adam(_net(0).parameters(), 1e-2).load_state_dict("not a state")
    partial = b.state_dict()
    partial["state"][1] = {"step": partial["state"][1]["step"]}
    with pytest.raises(ValueError, match="lacks"):
        Adam(_net(0).parameters(), 1e-2).load_state_dict(partial)
    with pytest.raises(ValueError, match="learning rate"):
        Adam(_net(0).parameters(), 0.0)


def test_training_does_not_import_dynamo():
    """The reason for the class (module doc): a step, a state_dict and its load without torch._dynamo."""
    code = ("import sys, torch; from lorentz.train.adam import Adam; m = torch.nn.Linear(2, 1); "
            "o = Adam(m.parameters(), 1e-3); m(torch.ones(1, 2)).sum().backward(); "
            "torch.nn.utils.clip_grad_norm_(m.parameters(), 1.0); o.step(); o.zero_grad(); "
            "o.load_state_dict(o.state_dict()); print('torch._dynamo' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
