"""Memory budgets: a request is refused before it allocates what the machine does not have.

The budget is ``BUDGET_FRACTION`` of the memory available when the command starts (Linux
``MemAvailable``; the physical memory elsewhere), or what ``--max-memory`` / ``LORENTZ_MAX_MEMORY``
says (e.g. ``4G``, ``512M``, or bytes).  Commands estimate the bytes a request needs from its
declared shapes (grid sizes, path counts, array headers) and call ``require`` before allocating.
"""

from __future__ import annotations

import math
import os
import re
from typing import Any

BUDGET_FRACTION = 0.5
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}
_override: int | None = None


class MemoryBudgetError(ValueError):
    """A request larger than the memory budget; the message is one line with the estimate."""


def parse_size(text: str) -> int:
    """Bytes from '4G', '512M', '1.5G', '100000'."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([KMGT]?)i?B?\s*", str(text), flags=re.I)
    if not m:
        raise ValueError(f"a memory size is a number with an optional K/M/G/T suffix, got {text!r}")
    value = float(m.group(1)) * _UNITS[m.group(2).upper()]
    if not math.isfinite(value) or value < 1:
        raise ValueError(f"a memory size must be positive, got {text!r}")
    return int(value)


def available_memory() -> int:
    """Bytes available to a new allocation now (MemAvailable), else physical memory."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def set_budget(size: str | int | None) -> None:
    """Set the budget of this process (None: back to the default)."""
    global _override
    _override = None if size is None else (size if isinstance(size, int) else parse_size(size))


def budget() -> tuple[int, str]:
    """(bytes, how it was set)."""
    if _override is not None:
        return _override, "--max-memory"  # also set_budget() from a program
    env = os.environ.get("LORENTZ_MAX_MEMORY")
    if env:
        return parse_size(env), "LORENTZ_MAX_MEMORY"
    return int(BUDGET_FRACTION * available_memory()), f"{BUDGET_FRACTION:.0%} of the available memory"


def human(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024:
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.3g} EiB"


def require(needed: float, what: str) -> None:
    """Refuse (MemoryBudgetError) a request estimated at ``needed`` bytes above the budget."""
    limit, how = budget()
    if not needed <= limit:
        change = "" if how == "--max-memory" else "; --max-memory changes it"
        raise MemoryBudgetError(f"{what} needs about {human(needed)}, over the memory budget of {human(limit)} "
                                f"({how}{change})")


def field_bytes(f: Any) -> float:
    """A field's grid and its encoder's activations (float32, kept for backward) from a FieldConfig."""
    width = max(f.grid_channels, f.cnn_hidden, f.feature_dim)
    return math.prod(f.grid_shape) * width * 4.0 * (3 * f.cnn_layers + 2)


def training_bytes(cfg: Any) -> float:
    """An estimate of the largest arrays of a training run (beside the interpreter and torch, about
    0.4 GB), from its configuration: the scene or latent grid and the encoder's activations (with
    gradients), the path pools, and one batch's metric evaluation along its paths (G, H and the
    symmetric exponential at every midpoint).

    Reads the config's own leaves: field.{n, grid_shape, grid_channels, cnn_hidden, feature_dim,
    cnn_layers} and, where present, path counts (n_pos, n_neg, eval_pos, eval_neg, eval_paths,
    batch_pos, batch_neg) and lengths (segments → K+1 points, points)."""
    from lorentz.train.config import describe

    leaves = {k.rsplit(".", 1)[-1]: v for k, v in describe(cfg)}
    f = cfg.field
    field = field_bytes(f)
    points = leaves.get("points") or (leaves["segments"] + 1 if "segments" in leaves else 2)
    counts = sum(leaves.get(k, 0) for k in ("n_pos", "n_neg", "eval_pos", "eval_neg")) + 2 * leaves.get("eval_paths", 0)
    pools = counts * points * f.n * 8.0
    batch = (leaves.get("batch_pos", leaves.get("n_pos", 0)) + leaves.get("batch_neg", leaves.get("n_neg", 0)))
    batch = max(batch, 2 * leaves.get("eval_paths", 0))
    metric = batch * points * (f.n * f.n * 8.0 * 24 + (f.mlp_hidden + f.feature_dim) * 4.0 * 2 * f.mlp_layers)
    return field + pools + metric


def grid_bytes(shape: tuple[int, ...], d: int) -> float:
    """The validator's peak on a sampled grid of ``shape`` (time first) of d × d metrics: G, its
    derivatives and the splines of one slice, about six copies of G (measured: 5 × 64³ in 4D,
    168 MB of G, 600 MB above the interpreter)."""
    return 6.0 * math.prod(shape) * d * d * 8.0
