"""A regime is a plug-in: data that names everything it adds to the one training loop.

A package adds a regime with one entry point in its ``pyproject.toml``::

    [project.entry-points."lorentz.regimes"]
    planar2d = "robotics.planar2d.regime:PLANAR2D"

so a checkpoint of any installed regime loads without importing its package first, and a new
regime is one folder and one entry-point line.  ``register_regime`` adds one at run time (a test,
a notebook).  The hooks that draw or write files (recorders, the report) are named as
``"module:attribute"`` strings and imported only when a run uses them: the engine imports no
regime and no drawing, and ``--help`` loads neither.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Callable

GROUP = "lorentz.regimes"


def load_object(ref: str) -> Any:
    """The object a ``"package.module:attribute"`` reference names."""
    module, _, attr = ref.partition(":")
    if not module or not attr:
        raise ValueError(f"{ref!r} is not of the form 'module:attribute'")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


@dataclass(frozen=True)
class Regime:
    """One regime.

    name: the regime's name, as in checkpoints and on the command line.
    config_cls / default: its typed run configuration (a frozen dataclass) and the paper's values.
    make_task(cfg) → Task: batches of positive and negative paths, the scene, held-out evaluation.
    make_field(cfg) → MetricField.
    program: the command that trains it (``python -m <program> train <name>``).
    recorders: ``"module:factory"``; factory(out_dir, cfg, options) → Observer | None (Rerun).
    report: ``"module:function"``; function(out_dir, ckpt, options) → Path | None, after training.
    scene_option: ``"module:function"`` translating ``--scene VALUE`` into the config's ``scene``.
    run_sets: ``--set`` values that depend on the run directory, formatted with ``out``
    (e.g. ``"paths.pool_dir={out}/pools"``).
    commands: ``"module:function"``; function(subparsers, host) adds the regime's own subcommands
    (plan, suite, reproduce) to its program's command line; host gives the program's ``train`` and
    ``print_run``."""

    name: str
    config_cls: type
    default: Callable[[], Any]
    make_task: Callable[[Any], Any]
    make_field: Callable[[Any], Any]
    summary: str = ""
    program: str = "lorentz"
    recorders: tuple[str, ...] = ()
    report: str | None = None
    scene_option: str | None = None
    run_sets: tuple[str, ...] = ()
    commands: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.name or not self.name.isidentifier():
            raise ValueError(f"a regime name must be an identifier, got {self.name!r}")
        for ref in self.recorders + self.commands + tuple(r for r in (self.report, self.scene_option) if r):
            if ":" not in ref:
                raise ValueError(f"regime {self.name}: {ref!r} is not of the form 'module:attribute'")


_REGISTERED: dict[str, Regime] = {}
_LOADED: dict[str, Regime] = {}


def register_regime(regime: Regime) -> None:
    """Add a regime for this process (entry points are the way for an installed package)."""
    _REGISTERED[regime.name] = regime


def _entry_points() -> dict:
    return {ep.name: ep for ep in entry_points(group=GROUP)}


def regime_names() -> list[str]:
    """Every regime known here: the installed entry points and the registered ones."""
    return sorted(set(_entry_points()) | set(_REGISTERED))


def get_regime(name: str) -> Regime:
    """The regime called ``name`` (its entry point is loaded on first use)."""
    if name in _REGISTERED:
        return _REGISTERED[name]
    if name in _LOADED:
        return _LOADED[name]
    ep = _entry_points().get(name)
    if ep is None:
        raise KeyError(f"unknown regime {name!r}; known: {', '.join(regime_names())}")
    regime = ep.load()
    if not isinstance(regime, Regime) or regime.name != name:
        raise KeyError(f"entry point {name} = {ep.value} is not the Regime {name!r}")
    _LOADED[name] = regime
    return regime
