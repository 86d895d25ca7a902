"""How a sweep judges a trained spacetime run: the validator, run as its own program.

``validate(ckpt)`` runs ``python -m analysis.horizon CKPT --json -`` in a separate process, so the
engine imports nothing of ``analysis`` (not even lazily); it is what the scans have always done.
``evaluate(out_dir, ckpt, options)`` is the regime's ``evaluate`` plug-in (``Regime.evaluate``):
the validator's JSON, with the numbers and verdicts a sweep sums up per cell picked out of it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from importlib.util import find_spec
from pathlib import Path

# sweep --eval key=value → the validator's option (each an int, except t: comma-separated times)
OPTIONS = {"resolution": ("--resolution", int, 5), "slices": ("--slices", int, 1), "seed": ("--seed", int, 0),
           "paths": ("--paths", int, 1), "t": ("--t", str, None)}


def _validator_path() -> str | None:
    """The directory that holds the ``analysis`` package when it has the validator, else None.
    Found from the package's location alone: ``find_spec`` of the top-level name imports nothing."""
    spec = find_spec("analysis")
    for loc in (spec.submodule_search_locations or []) if spec is not None else []:
        if (Path(loc) / "horizon.py").is_file() or (Path(loc) / "horizon" / "__init__.py").is_file():
            return str(Path(loc).parent)
    return None


def validate(ckpt: str | os.PathLike, args: tuple[str, ...] = (), cwd: str | os.PathLike | None = None) -> dict | None:
    """The validator's JSON verdict on checkpoint ``ckpt`` (``python -m analysis.horizon CKPT --json -
    ARGS``, run as its own program, in ``cwd`` when given, so a relative ``ckpt`` keeps the JSON free of
    the run's absolute place); None when the validator is not installed; ``{"verdict": "error: …"}``
    when it refuses the checkpoint or prints something unreadable; RuntimeError when a signal stopped it
    (so a sweep task fails, and runs again, instead of keeping a verdict that was never made)."""
    where = _validator_path()
    if where is None:
        return None
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    env["PYTHONPATH"] = os.pathsep.join([where] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    res = subprocess.run([sys.executable, "-m", "analysis.horizon", str(ckpt), "--json", "-", *args],
                         capture_output=True, text=True, cwd=cwd, env=env)
    if res.returncode < 0:  # killed (Ctrl-C in the terminal, SIGKILL): no verdict, and not a refusal either
        raise RuntimeError(f"the validator was stopped by signal {-res.returncode}")
    if res.returncode not in (0, 1):
        return {"verdict": "error: " + (res.stderr.strip().splitlines() or ["?"])[-1]}
    try:
        return json.loads(res.stdout)
    except json.JSONDecodeError:
        return {"verdict": "error: unreadable validator output"}


def evaluation_options(options: dict[str, str]) -> dict:
    """``sweep --eval`` options for the validator, checked: {resolution, slices, seed, paths: int; t: text}
    → the same keys with typed values; ValueError (one line) for an unknown key or a bad value."""
    out = {}
    for key, text in options.items():
        if key not in OPTIONS:
            raise ValueError(f"--eval {key}: the validator takes {', '.join(OPTIONS)}")
        _, kind, low = OPTIONS[key]
        try:
            value = kind(text)
        except ValueError:
            raise ValueError(f"--eval {key}={text}: not an integer") from None
        if low is not None and value < low:
            raise ValueError(f"--eval {key}={text}: must be at least {low}")
        if kind is str:
            try:
                [float(x) for x in value.split(",") if x.strip()]
            except ValueError:
                raise ValueError(f"--eval t={text}: comma-separated times, e.g. -0.5,0,0.5") from None
        out[key] = value
    return out


def _number(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def evaluate(out_dir: str | os.PathLike, ckpt: str | os.PathLike, options: dict) -> dict:
    """The validator on ``ckpt`` (run in ``out_dir`` with the checkpoint's relative name) with the
    options of ``evaluation_options``.  Returns {"validator": its JSON or None, "metrics": {validator.X:
    number} (G_tt at the centre and far, the outermost horizon radius, the fresh / frozen separations,
    the clamp's saturated share), "verdicts": {verdict, genuine_horizon, black_hole_horizon,
    early_slice (the first slice's verdict)}}."""
    args: list[str] = []
    for key, value in options.items():
        args += [OPTIONS[key][0], str(value)]
    out_dir, ckpt = Path(out_dir), Path(ckpt)
    rel = ckpt.relative_to(out_dir) if ckpt.is_relative_to(out_dir) else ckpt
    v = validate(rel, tuple(args), cwd=out_dir)
    if v is None:
        return {"validator": None, "metrics": {}, "verdicts": {}}
    sep = (v.get("static") or {}).get("separation") or {}
    horizons = v.get("horizons") or []
    metrics = {"validator.g_tt_center": _number(v.get("g_tt_center")), "validator.g_tt_far": _number(v.get("g_tt_far")),
               "validator.horizon_r": _number(max(horizons)) if horizons else None,
               "validator.sep_fresh": _number(sep.get("fresh")), "validator.sep_frozen": _number(sep.get("frozen_t0")),
               "validator.clamp_saturated": _number((v.get("clamp") or {}).get("saturated_share"))}
    slices = v.get("per_slice") or []
    verdicts = {"verdict": v.get("verdict"), "genuine_horizon": v.get("genuine_horizon"),
                "black_hole_horizon": v.get("black_hole_horizon"),
                "early_slice": slices[0].get("verdict") if slices else None}
    return {"validator": v, "metrics": {k: x for k, x in metrics.items() if x is not None},
            "verdicts": {k: x for k, x in verdicts.items() if x is not None}}
