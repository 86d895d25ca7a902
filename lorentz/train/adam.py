"""The training optimizer: torch's Adam arithmetic without ``torch.optim.Optimizer``.

Each step is ``torch.optim.adam.adam``, the function ``torch.optim.Adam.step`` calls, with torch's
fused kernel where the parameters' device has one (CPU and CUDA since torch 2.4: one kernel over
every tensor; the step alone took 0.17–0.26 against 0.68–0.97 ms for btz3d's 56,090 weights on one
core, three interleaved runs of 200 steps), so the parameters follow ``torch.optim.Adam(fused=True)``
bit for bit (``tests/test_adam.py``).  Why not that class itself: its ``__init__``, ``zero_grad``,
``state_dict`` and ``load_state_dict`` are wrapped in ``torch._disable_dynamo``, which imports
``torch._dynamo`` on the first call — 1.3–1.8 s of every training start on this machine, more than
evaluation and checkpoints of a 400-epoch btz3d run together (``benchmarks/bench_main_job.py``).

``state_dict()`` is ``torch.optim.Adam``'s format (``state``: parameter index → step, exp_avg,
exp_avg_sq; ``param_groups``: one group with its hyper-parameters and indices), so a checkpoint
written with either resumes with the other.
"""

from __future__ import annotations

from typing import Any

import torch
from torch.optim.adam import adam as adam_step

try:  # the devices with a fused Adam kernel, as torch.optim.Adam decides it
    from torch.utils._foreach_utils import _get_fused_kernels_supported_devices
except ImportError:  # pragma: no cover - older torch
    def _get_fused_kernels_supported_devices() -> list[str]:
        return ["cpu", "cuda"]

BETAS = (0.9, 0.999)
EPS = 1e-8


class Adam:
    """Adam (β = (0.9, 0.999), ε = 1e-8, no weight decay) over ``params`` at learning rate ``lr``."""

    def __init__(self, params, lr: float):
        self.params = list(params)
        if not self.params:
            raise ValueError("the optimizer got no parameters")
        if not lr > 0:
            raise ValueError(f"the learning rate must be > 0, not {lr}")
        supported = _get_fused_kernels_supported_devices()
        self.fused = all(p.device.type in supported and p.dtype.is_floating_point for p in self.params)
        self.group = {"lr": float(lr), "betas": BETAS, "eps": EPS, "weight_decay": 0, "amsgrad": False,
                      "maximize": False, "foreach": None, "capturable": False, "differentiable": False,
                      "fused": True if self.fused else None, "decoupled_weight_decay": False}
        self.state: dict[int, dict[str, torch.Tensor]] = {}

    def zero_grad(self, set_to_none: bool = True) -> None:
        for p in self.params:
            if set_to_none:
                p.grad = None
            elif p.grad is not None:
                p.grad.zero_()

    def _step_count(self, value, p: torch.Tensor) -> torch.Tensor:
        """A parameter's step count as torch.optim.Adam keeps it: float32 on the parameter's device
        with the fused kernel, the default dtype on the CPU otherwise."""
        dtype = torch.float32 if self.fused else torch.get_default_dtype()
        return torch.as_tensor(value, dtype=dtype).to(p.device if self.fused else "cpu").clone()

    def _state(self, i: int, p: torch.Tensor) -> dict[str, torch.Tensor]:
        if i not in self.state:  # as torch.optim.Adam creates it at a parameter's first step
            self.state[i] = {"step": self._step_count(0.0, p),
                             "exp_avg": torch.zeros_like(p, memory_format=torch.preserve_format),
                             "exp_avg_sq": torch.zeros_like(p, memory_format=torch.preserve_format)}
        return self.state[i]

    @torch.no_grad()
    def step(self) -> None:
        live = [(i, p) for i, p in enumerate(self.params) if p.grad is not None]
        if not live:
            return
        states = [self._state(i, p) for i, p in live]
        g = self.group
        adam_step([p for _, p in live], [p.grad for _, p in live], [s["exp_avg"] for s in states],
                  [s["exp_avg_sq"] for s in states], [], [s["step"] for s in states],
                  foreach=False, capturable=False, differentiable=False, fused=self.fused or None,
                  grad_scale=None, found_inf=None, has_complex=any(torch.is_complex(p) for _, p in live),
                  amsgrad=False, beta1=g["betas"][0], beta2=g["betas"][1], lr=g["lr"], weight_decay=0.0,
                  eps=g["eps"], maximize=False, decoupled_weight_decay=False)

    def state_dict(self) -> dict[str, Any]:
        """``torch.optim.Adam.state_dict()``'s layout (module doc)."""
        return {"state": {i: dict(s) for i, s in sorted(self.state.items())},
                "param_groups": [{**self.group, "params": list(range(len(self.params)))}]}

    def load_state_dict(self, sd: dict[str, Any]) -> None:
        """Moments and steps from a ``state_dict`` of this class or of ``torch.optim.Adam``; the saved
        learning rate replaces the current one, as torch's does.  ValueError where it does not fit."""
        groups = sd.get("param_groups") if isinstance(sd, dict) else None
        if not isinstance(groups, list) or len(groups) != 1 or not isinstance(groups[0], dict):
            raise ValueError("the optimizer state must hold one parameter group")
        idx = list(groups[0].get("params", []))
        if idx != list(range(len(self.params))):
            raise ValueError(f"the optimizer state is for {len(idx)} parameters, the field has {len(self.params)}")
        if groups[0].get("amsgrad") or groups[0].get("weight_decay") or groups[0].get("maximize"):
            raise ValueError("the optimizer state uses Adam options this trainer does not (amsgrad, "
                             "weight decay or maximize)")
        state = {}
        for i, s in sd.get("state", {}).items():
            if not (isinstance(s, dict) and "step" in s and isinstance(s.get("exp_avg"), torch.Tensor)
                    and isinstance(s.get("exp_avg_sq"), torch.Tensor)):
                raise ValueError(f"the optimizer state of parameter {i} lacks step, exp_avg or exp_avg_sq")
            p = self.params[int(i)]
            if tuple(s["exp_avg"].shape) != tuple(p.shape) or tuple(s["exp_avg_sq"].shape) != tuple(p.shape):
                raise ValueError(f"the optimizer state of parameter {i} has shape {tuple(s['exp_avg'].shape)}, "
                                 f"the parameter {tuple(p.shape)}")
            state[int(i)] = {"step": self._step_count(s["step"], p),
                             "exp_avg": s["exp_avg"].to(device=p.device, dtype=p.dtype).clone(),
                             "exp_avg_sq": s["exp_avg_sq"].to(device=p.device, dtype=p.dtype).clone()}
        self.state = state
        self.group = {**self.group, "lr": float(groups[0]["lr"]), "betas": tuple(groups[0].get("betas", BETAS)),
                      "eps": float(groups[0].get("eps", EPS))}
