"""What a reproduction runs: the parts the regimes declare (``Regime.paper``), chosen with ``--parts``,
and for each of their sweeps the tasks of the plan (``lorentz.train.reproduction.planned_seeds``).

A sweep of a part is a sweep of the engine (``lorentz.sweep.grid.build_sweep``) over every seed, of
which the plan keeps, per point, the seeds it gets; the tags are the sweep's own (``w0.01_rtr0.35_s3``),
so a plain ``python -m lorentz sweep`` into the same directory with the same settings reuses them.  The
kept tasks run seed-major (every cell's first seed, then every cell's second …), so a reproduction
stopped early has the most cells with a result.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lorentz.train.files import read_json
from lorentz.train.regime import get_regime, load_object, regime_names
from lorentz.train.reproduction import PaperPart, PaperSweep, planned_seeds

STATE = "reproduce.json"
FORMAT = "lorentz-reproduce"


def read_state(out: str | Path) -> dict | None:
    """OUT/reproduce.json, or None when there is none."""
    path = Path(out) / STATE
    if not path.is_file():
        return None
    data = read_json(path, "reproduction state")
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path} is not a reproduction's state ({FORMAT})")
    return data


def paper_parts() -> dict[str, PaperPart]:
    """{key: PaperPart} of every installed regime that declares one, in the parts' order."""
    parts: dict[str, PaperPart] = {}
    for name in regime_names():
        ref = get_regime(name).paper
        if not ref:
            continue
        part = load_object(ref)
        if not isinstance(part, PaperPart):
            raise ValueError(f"regime {name}: paper {ref!r} is not a PaperPart")
        if part.key in parts:
            raise ValueError(f"two regimes declare the paper part {part.key!r}")
        parts[part.key] = part
    return dict(sorted(parts.items(), key=lambda kv: (kv[1].order, kv[0])))


def choose_parts(text: str | None, known: dict[str, PaperPart]) -> list[PaperPart]:
    """The parts named by ``--parts`` (comma-separated keys, each once; None: every part, in order);
    ValueError (one line) for an unknown or repeated one."""
    if text is None:
        return list(known.values())
    keys = [k.strip() for k in text.split(",") if k.strip()]
    unknown = [k for k in keys if k not in known]
    if unknown or not keys:
        what = f"unknown part {unknown[0]!r}" if unknown else "no part given"
        raise ValueError(f"--parts: {what}; known: {', '.join(known)}")
    if len(set(keys)) != len(keys):
        raise ValueError(f"--parts names a part twice: {text!r}")
    return [known[k] for k in keys]


def sweep_dir(out: str | Path, sweep: PaperSweep) -> Path:
    """The sweep's directory: OUT/<name>, absolute (its path enters configurations through ``{dir}``)."""
    return Path(out).resolve() / sweep.name


def sweep_sets(sweep: PaperSweep, directory: Path) -> list[str]:
    """The sweep's ``--set`` items with ``{dir}`` replaced by its directory."""
    return [s.replace("{dir}", str(directory)) for s in sweep.sets]


def planned_tasks(sweep: PaperSweep, out: str | Path, seeds: tuple[int, ...]) -> tuple[Any, list, list]:
    """(the engine's Sweep, the plan's tasks, their configurations) of ``sweep`` under ``out``: every
    value checked (``build_sweep``: one line of error for a bad one), the tasks of each point cut to its
    planned seeds, seed-major."""
    from lorentz.sweep.command import eval_options
    from lorentz.sweep.grid import build_sweep

    directory = sweep_dir(out, sweep)
    engine_sweep, tasks, configs = build_sweep(sweep.regime, list(sweep.grid), tuple(seeds),
                                               sweep_sets(sweep, directory), eval_options(list(sweep.eval)),
                                               directory)
    kept = [(t, c) for t, c in zip(tasks, configs) if t.seed in planned_seeds(sweep, dict(t.point), seeds)]
    if not kept:
        raise ValueError(f"paper sweep {sweep.name}: the plan keeps no task (check its 'only' points)")
    order = {s: i for i, s in enumerate(seeds)}
    kept.sort(key=lambda tc: order[tc[0].seed])  # stable: the grid's order within a seed
    return engine_sweep, [t for t, _ in kept], [c for _, c in kept]


def plan_json(parts: list[PaperPart], seeds: tuple[int, ...]) -> dict:
    """The plan as DIR/reproduce.json keeps it."""
    return {"seeds": list(seeds), "parts": [p.to_json() for p in parts]}


def plan_from_json(data: dict) -> tuple[list[PaperPart], tuple[int, ...]]:
    """(parts, seeds) of a plan ``plan_json`` wrote."""
    return [PaperPart.from_json(p) for p in data["parts"]], tuple(int(s) for s in data["seeds"])
