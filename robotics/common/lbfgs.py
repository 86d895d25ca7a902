"""L-BFGS on a batch of independent problems at once: B objectives f_b(x_b), x_b ∈ R^D, each with its
own curvature memory and its own step length, whose values and gradients come from one call.

Why not ``torch.optim.LBFGS`` on Σ_b f_b: one line search and one memory for the whole sum mix the
problems' scales (on the 6D planner's four refinement starts, 3% dearer paths after the same
iterations), and one problem after the other calls the objective B times as often, where each call on a
small batch costs mostly fixed overhead (the 6D metric field: 12.7 ms for 128 points with gradient,
22.7 ms for 512).  scipy's L-BFGS-B solves one problem per call.

Per problem (Nocedal & Wright, Algorithm 7.4/7.5): the direction d = −H g from the two-loop recursion
over the last ``history`` pairs (s, y) with sᵀy > 0 (H₀ = (sᵀy / yᵀy)·I from the newest pair; on the
first iteration d = −g·min(1, 1/‖g‖₁), as torch's LBFGS scales its first step), then a backtracking
line search for the Armijo condition f(x + t d) ≤ f(x) + c₁ t gᵀd from t = 1, each new t the minimiser
of the quadratic through f(x), gᵀd and f(x + t d), kept in [0.1 t, 0.5 t].  Every trial point of every
problem still searching is evaluated in one call.  A problem stops when its value changes by less than
``tol`` or its gradient's largest entry is below ``tol``, or when its line search fails (``max_trials``).

A preconditioner ``h0`` (g ↦ M⁻¹ g, (B, D) → (B, D), linear, symmetric positive definite per row) replaces
the identity in H₀: the first direction is d = −M⁻¹ g with t = 1 (M should then be the Hessian's scale,
so that the first step is a Newton step of the model M), later ones H₀ = γ M⁻¹ with γ = sᵀy / yᵀM⁻¹y
from each row's newest kept pair (Nocedal & Wright §7.2 with M = I)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

# objective(x: (b, D), rows: (b,) long, which problems these are) → (f: (b,), g: (b, D))
Objective = Callable[[torch.Tensor, torch.Tensor], tuple[torch.Tensor, torch.Tensor]]
Preconditioner = Callable[[torch.Tensor], torch.Tensor]  # g: (B, D) ↦ M⁻¹ g: (B, D)


@dataclass
class BatchedResult:
    x: torch.Tensor  # (B, D) the last accepted points
    f: torch.Tensor  # (B,) their values
    evaluations: int  # calls of the objective
    iterations: torch.Tensor  # (B,) accepted steps per problem


def batched_lbfgs(objective: Objective, x0: torch.Tensor, iterations: int = 10, history: int = 20,
                  tol: float = 1e-12, c1: float = 1e-4, max_trials: int = 10,
                  h0: Preconditioner | None = None) -> BatchedResult:
    """Minimise B independent objectives from x0: (B, D) with at most ``iterations`` steps each (module
    doc).  ``objective`` is called with the rows still being searched only; ``h0`` (optional) is applied
    to all B rows at once."""
    if x0.ndim != 2:
        raise ValueError(f"x0 must be (problems, dimension), got shape {tuple(x0.shape)}")
    if iterations < 1 or history < 1 or max_trials < 1:
        raise ValueError("iterations, history and max_trials must be >= 1")
    B = x0.shape[0]
    every = torch.arange(B)
    x = x0.detach().clone()
    f, g = objective(x, every)
    calls = 1
    S: list[torch.Tensor] = []  # (B, D) each; a problem's unused slots hold zeros (ρ = 0 skips them)
    Y: list[torch.Tensor] = []
    R: list[torch.Tensor] = []  # (B,) ρ = 1/sᵀy, 0 where the pair was rejected
    Q: list[torch.Tensor] = []  # (B,) yᵀ M⁻¹ y of each pair (yᵀy without h0)
    steps = torch.zeros(B, dtype=torch.long)
    active = g.abs().amax(-1) > tol
    for it in range(iterations):
        if not bool(active.any()):
            break
        d = _direction(g, S, Y, R, Q, h0)
        gtd = (g * d).sum(-1)
        uphill = gtd >= 0  # a stale memory: fall back to steepest descent
        d[uphill] = -g[uphill]
        gtd[uphill] = -(g[uphill] ** 2).sum(-1)
        t = torch.ones(B, dtype=x.dtype)
        if not S and h0 is None:
            t = torch.clamp(1.0 / g.abs().sum(-1).clamp_min(1e-300), max=1.0)
        searching = active.clone()
        x_new, f_new, g_new = x.clone(), f.clone(), g.clone()
        accepted = torch.zeros(B, dtype=torch.bool)
        for _ in range(max_trials):
            rows = every[searching]
            if len(rows) == 0:
                break
            xt = x[rows] + t[rows, None] * d[rows]
            ft, gt = objective(xt, rows)
            calls += 1
            ok = torch.isfinite(ft) & (ft <= f[rows] + c1 * t[rows] * gtd[rows])
            good = rows[ok]
            x_new[good], f_new[good], g_new[good] = xt[ok], ft[ok], gt[ok]
            accepted[good] = True
            searching[good] = False
            bad = rows[~ok]
            if len(bad):  # the minimiser of the quadratic through f(x), gᵀd, f(x + t d), kept in [0.1 t, 0.5 t]
                tb, fb = t[bad], ft[~ok]
                curv = 2 * (fb - f[bad] - gtd[bad] * tb)
                tq = torch.where(torch.isfinite(fb) & (curv > 0), -gtd[bad] * tb ** 2 / curv.clamp_min(1e-300), 0.5 * tb)
                t[bad] = torch.minimum(torch.maximum(tq, 0.1 * tb), 0.5 * tb)
        s, y = x_new - x, g_new - g
        sy = (s * y).sum(-1)
        keep = accepted & (sy > 1e-10)
        S.append(torch.where(keep[:, None], s, 0.0))
        Y.append(torch.where(keep[:, None], y, 0.0))
        R.append(torch.where(keep, 1.0 / sy.where(keep, torch.ones_like(sy)), 0.0))
        Q.append(((Y[-1] * (Y[-1] if h0 is None else h0(Y[-1]))).sum(-1)))
        if len(S) > history:
            S.pop(0), Y.pop(0), R.pop(0), Q.pop(0)
        change = (f - f_new).abs()
        x, f, g = x_new, f_new, g_new
        steps += accepted.long()
        active = active & accepted & (change > tol) & (g.abs().amax(-1) > tol)
    return BatchedResult(x, f, calls, steps)


def _direction(g: torch.Tensor, S: list, Y: list, R: list, Q: list, h0: Preconditioner | None) -> torch.Tensor:
    """d = −H g, H the L-BFGS inverse Hessian of each row's own pairs (two-loop recursion), H₀ = γ·M⁻¹
    (M = I without ``h0``; γ = 1 with h0 and no kept pair yet)."""
    q = g.clone()
    alphas = []
    for s, y, rho in zip(reversed(S), reversed(Y), reversed(R)):
        a = rho * (s * q).sum(-1)
        q -= a[:, None] * y
        alphas.append(a)
    gamma = torch.ones(g.shape[0], dtype=g.dtype)
    done = torch.zeros(g.shape[0], dtype=torch.bool)
    for rho, yy in zip(reversed(R), reversed(Q)):  # H₀ from each row's newest kept pair
        use = (rho > 0) & ~done
        gamma = torch.where(use, (1.0 / rho.where(use, torch.ones_like(rho))) / yy.clamp_min(1e-300), gamma)
        done |= use
    r = gamma[:, None] * (q if h0 is None else h0(q))
    for (s, y, rho), a in zip(zip(S, Y, R), reversed(alphas)):
        b = rho * (y * r).sum(-1)
        r += (a - b)[:, None] * s
    return -r
