"""What a sweep runs: a grid of configuration keys × seeds, checked before anything starts.

``--grid key=v1,v2,…`` is one axis (values split on ``;`` when the text holds one, so a tuple key
sweeps as ``grid_shape=6,6,6;8,8,8``, and ``()`` is the empty tuple); ``--grid NAME`` is a named grid, one of the paper's scan
tables (``lorentz.spacetime.paper.TABLES``: ``decay``, ``lc``), with its fixed clamp values.  The
cartesian product of the axes, in the order given, times the seeds, is the list of tasks; each
task's tag (its directory's name) is ``<key><value>_…_s<seed>``, e.g. ``w0.08_rtr0.35_s0``.

Every key and value goes through the configuration machinery (``lorentz.train.config``) on the
regime's defaults, and every task's whole configuration is built once here, so a bad key, value or
combination is one line of error before any worker starts.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lorentz.cli import prepare_config, run_sets
from lorentz.train.config import ConfigError, apply_overrides, leaf_value, resolve_key, to_dict
from lorentz.train.files import to_jsonable
from lorentz.train.regime import get_regime, load_object

SEED_KEY = "train.seed"
MAX_TASKS = 100_000


@dataclass(frozen=True)
class Axis:
    """One swept key: as written (``key``), its dotted path, its values (typed, in order), the texts
    that set them (``--set`` syntax) and the prefix of the tags (``short``)."""

    key: str
    path: str
    values: tuple
    texts: tuple[str, ...]
    short: str


@dataclass(frozen=True)
class Task:
    """One (point, seed): its tag, the point as ((key, value), …), the seed, and every assignment
    applied on the regime's defaults, in order (the regime's run-directory sets, the named grid's
    fixed values, --config / --set, the point, the seed)."""

    tag: str
    point: tuple[tuple[str, Any], ...]
    seed: int
    sets: tuple


@dataclass(frozen=True)
class Sweep:
    """A checked sweep: regime, axes, seeds, the user's assignments (--config entries as (key, value,
    file) tuples, then --set texts), the named grids' fixed assignments, the evaluation's options
    (checked by the regime's ``evaluate_options``) and the named grid's name, if any."""

    regime: str
    axes: tuple[Axis, ...]
    seeds: tuple[int, ...]
    sets: tuple = ()
    fixed: tuple[str, ...] = ()
    eval_options: dict | None = None
    name: str | None = None

    def tasks(self, out: str | Path) -> list[Task]:
        """Every (point, seed), points in the cartesian order of the axes (the first slowest), seeds
        innermost; ``out`` is the sweep directory (a regime's run sets name the task's directory)."""
        tasks = []
        for combo in itertools.product(*[range(len(a.values)) for a in self.axes]):
            point = tuple((a.key, a.values[i]) for a, i in zip(self.axes, combo))
            texts = [f"{a.path}={a.texts[i]}" for a, i in zip(self.axes, combo)]
            stem = "_".join(f"{a.short}{_tag_text(a.values[i])}" for a, i in zip(self.axes, combo))
            for s in self.seeds:
                tag = f"{stem}_s{s}" if stem else f"s{s}"
                own = run_sets(self.regime, Path(out) / tag)
                tasks.append(Task(tag, point, s, tuple(own) + self.fixed + tuple(self.sets) + tuple(texts)
                                  + (f"{SEED_KEY}={s}",)))
        return tasks

    def describe(self) -> dict:
        """The sweep as JSON (DIR/sweep.json)."""
        return to_jsonable({"regime": self.regime, "name": self.name, "seeds": list(self.seeds),
                            "grid": {a.key: list(a.values) for a in self.axes}, "fixed": list(self.fixed),
                            "sets": [s if isinstance(s, str) else f"{s[0]}={s[1]}" for s in self.sets],
                            "eval": self.eval_options or {}})


def parse_seeds(text: str) -> tuple[int, ...]:
    """``0-4`` (a range, both ends included), ``0,2,5``, or both (``0-2,7``) → the seeds in order,
    each once; ValueError naming --seeds for anything else."""
    seeds: list[int] = []
    bad = ValueError(f"--seeds takes integers >= 0 as a range or a list, e.g. 0-4 or 0,2,5; got {text!r}")
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", part) or re.fullmatch(r"(\d+)", part)
        if not m:
            raise bad
        lo, hi = int(m.group(1)), int(m.group(m.lastindex))
        if hi < lo or hi - lo >= MAX_TASKS:
            raise bad
        seeds += [s for s in range(lo, hi + 1) if s not in seeds]
    if not seeds:
        raise bad
    return tuple(seeds)


def _text(value: Any) -> str:
    """A typed value as --set text."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return ",".join(map(_text, value)) if value else "()"
    return "none" if value is None else str(value)


def _tag_text(value: Any) -> str:
    """A typed value as it appears in a tag: tuples joined by x, anything but [A-Za-z0-9.+-] as -."""
    text = ("x".join(map(_text, value)) or "none") if isinstance(value, tuple) else _text(value)
    return re.sub(r"[^A-Za-z0-9.+-]", "-", text)


def parse_axis(cfg: Any, spec: str) -> Axis:
    """One ``--grid key=v1,v2,…`` on the default configuration ``cfg``: each value parsed and checked
    by the key's declared type and choices (ConfigError, one line, for a bad key or value)."""
    key, sep, rest = spec.partition("=")
    key = key.strip()
    if not sep or not key or not rest.strip():
        raise ConfigError(f"--grid takes key=v1,v2,… or a named grid ({', '.join(named_grids())}), got {spec!r}")
    path = resolve_key(cfg, key)
    if path == SEED_KEY:
        raise ConfigError("--grid: the seed is swept by --seeds")
    parts = [p.strip() for p in rest.split(";" if ";" in rest else ",")]
    if any(not p for p in parts):
        raise ConfigError(f"--grid {key}: an empty value in {rest!r}")
    values = tuple(leaf_value(apply_overrides(cfg, [f"{path}={p}"]), path) for p in parts)
    if len(set(map(repr, values))) != len(values):
        raise ConfigError(f"--grid {key}: a value is given twice in {rest!r}")
    return Axis(key, path, values, tuple(_text(v) for v in values), re.sub(r"[^A-Za-z0-9]", "", key.split(".")[-1]))


def named_grids() -> dict:
    """{name: the paper's table (``PaperTable``)} for the named grids."""
    from lorentz.spacetime.paper import TABLES

    return {t.name: t for t in TABLES}


def named_axes(cfg: Any, regime: str, name: str) -> tuple[list[Axis], tuple[str, ...]]:
    """The axes and fixed assignments of named grid ``name`` (a paper table) for ``regime``."""
    grids = named_grids()
    if name not in grids:
        raise ConfigError(f"--grid {name}: not key=v1,v2,… and not a named grid ({', '.join(grids)})")
    table = grids[name]
    if table.regime != regime:
        raise ConfigError(f"--grid {name} is a grid of {table.regime}, not {regime}")
    axes = [parse_axis(cfg, f"{k}={';'.join(map(_text, table.values(k)))}") for k in table.keys]
    return axes, tuple(f"{k}={_text(v)}" for k, v in table.fixed.items())


def build_sweep(regime: str, grid: list[str], seeds: tuple[int, ...], sets: list = (),
                eval_options: dict[str, str] | None = None, out: str | Path = ".") -> tuple[Sweep, list[Task], list[Any]]:
    """The checked sweep, its tasks and each task's resolved configuration (same order).  Refused
    with one line (ConfigError / ValueError): an unknown regime, key or named grid, a bad value, a key
    swept twice or both swept and --set, the seed in --grid or --set, a combination the configuration
    refuses, an evaluation option the regime's ``evaluate_options`` refuses."""
    reg = get_regime(regime)
    cfg = reg.default()
    axes: list[Axis] = []
    fixed: tuple[str, ...] = ()
    name = None
    for spec in grid:
        if "=" in spec:
            axes.append(parse_axis(cfg, spec))
        else:
            more, fix = named_axes(cfg, regime, spec.strip())
            axes += more
            fixed += fix
            name = spec.strip() if name is None else f"{name}+{spec.strip()}"
    paths = [a.path for a in axes]
    twice = sorted({p for p in paths if paths.count(p) > 1})
    if twice:
        raise ConfigError(f"--grid sweeps {', '.join(twice)} twice")
    shorts = [a.short for a in axes]
    if len(set(shorts)) != len(shorts):
        raise ConfigError(f"--grid keys {', '.join(a.key for a in axes)} would give the same tags; name them apart")
    user = list(sets)
    for item in user:
        key = item[0] if isinstance(item, tuple) else item.partition("=")[0].strip()
        path = resolve_key(cfg, key)
        if path == SEED_KEY:
            raise ConfigError("--set: the seed is swept by --seeds")
        if path in paths:
            raise ConfigError(f"{key} is swept by --grid; do not --set it too")
    options = {}
    if eval_options:
        if reg.evaluate_options is None:
            raise ValueError(f"--eval: regime {regime} takes no evaluation options")
        options = load_object(reg.evaluate_options)(dict(eval_options))
    sweep = Sweep(regime, tuple(axes), tuple(seeds), tuple(user), fixed, options, name)
    tasks = sweep.tasks(out)
    if len(tasks) > MAX_TASKS:
        raise ValueError(f"the sweep has {len(tasks)} tasks, more than {MAX_TASKS}")
    configs = [prepare_config(regime, list(t.sets), None) for t in tasks]
    return sweep, tasks, configs


def config_json(cfg: Any) -> dict:
    """A resolved configuration as plain JSON (what DIR/<tag>/config.json holds, read back)."""
    return to_jsonable(to_dict(cfg))


def config_difference(old: Any, new: Any, defaults: Any, prefix: str = "") -> str | None:
    """The first key where a stored configuration ``old`` and this sweep's ``new`` differ, as
    "key: old → new", or None when they are the same run.  A key that only ``new`` has was added to the
    code after ``old`` was written; it is the same run when the new value is the key's default
    (``defaults``: the regime's default configuration as JSON), which keeps the behaviour of before."""
    if isinstance(old, dict) and isinstance(new, dict):
        defaults = defaults if isinstance(defaults, dict) else {}
        for k in new:
            if k not in old:
                if new[k] != defaults.get(k):
                    return f"{prefix}{k}: (absent) → {new[k]!r}"
                continue
            diff = config_difference(old[k], new[k], defaults.get(k), f"{prefix}{k}.")
            if diff:
                return diff
        for k in old:
            if k not in new:
                return f"{prefix}{k}: {old[k]!r} → (absent)"
        return None
    return None if old == new else f"{prefix.rstrip('.')}: {old!r} → {new!r}"
