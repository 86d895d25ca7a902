"""A regime is a plug-in: data that names everything it adds to the one training loop.

A package adds a regime with one entry point in its ``pyproject.toml``::

    [project.entry-points."lorentz.regimes"]
    planar2d = "robotics.planar2d.plugin:PLANAR2D"

so a checkpoint of any installed regime loads without importing its package first, and a new
regime is one folder and one entry-point line.  ``register_regime`` adds one at run time (a test,
a notebook).  The module an entry point names only builds the ``Regime``: everything it holds
can be a ``"module:attribute"`` string, imported on first use (the configuration class, the
defaults, the task and field factories on first access; the recorders and the report when a run
uses them; a command's arguments when that command is the one chosen).  So the engine imports no
regime and no drawing, and ``--help`` loads neither, nor torch.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Callable

GROUP = "lorentz.regimes"


def _is_ref(ref: Any) -> bool:
    module, _, attr = ref.partition(":") if isinstance(ref, str) else ("", "", "")
    return bool(module) and bool(attr)


def load_object(ref: str) -> Any:
    """The object a ``"package.module:attribute"`` reference names."""
    module, _, attr = ref.partition(":")
    if not _is_ref(ref):
        raise ValueError(f"{ref!r} is not of the form 'module:attribute'")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


@dataclass(frozen=True)
class Command:
    """A subcommand a regime adds to its program's command line.

    name / help: the subcommand and its one-line help, as ``PROGRAM --help`` lists it (known
    without importing anything); add: ``"module:function"``, function(parser, host) adds the
    command's arguments to its own subparser and sets its ``run``; host gives the program's
    ``train``, ``print_run`` and ``add_train_arguments``.  Imported only when the command is the
    one chosen (or a caller builds every command's parser)."""

    name: str
    help: str
    add: str

    def __post_init__(self) -> None:
        if not self.name or not self.help.strip():
            raise ValueError(f"a command needs a name and a help line, got {self.name!r}, {self.help!r}")
        if not _is_ref(self.add):
            raise ValueError(f"command {self.name}: {self.add!r} is not of the form 'module:attribute'")


# given as "module:attribute", these are imported on first access (and kept)
LAZY_FIELDS = ("config_cls", "default", "make_task", "make_field")


@dataclass(frozen=True)
class Regime:
    """One regime.

    name: the regime's name, as in checkpoints and on the command line.
    config_cls / default: its typed run configuration (a frozen dataclass) and the paper's values.
    make_task(cfg) → Task: batches of positive and negative paths, the scene, held-out evaluation.
    make_field(cfg) → MetricField.
    (Each of these four is the object or its ``"module:attribute"`` name, imported on first access:
    ``regime.config_cls`` is the class either way.)
    program: the command that trains it (``python -m <program> train <name>``).
    recorders: ``"module:factory"``; factory(out_dir, cfg, options) → Observer | None (Rerun).
    report: ``"module:function"``; function(out_dir, ckpt, options) → Path | None, after training.
    evaluate: ``"module:function"``; function(out_dir, ckpt, options) → dict, the JSON-able judgement of
    a trained run that a sweep records (``lorentz.sweep``): the validator for the spacetime regimes,
    the zero-shot suite for the robot ones.  Keys the sweep reads: ``metrics`` {name: number} (summed
    up per cell with an interval), ``verdicts`` {name: str | bool} (counted per cell), ``seconds``
    {name: float} (timings, kept apart from the results); anything else is kept as it is.
    evaluate_options: ``"module:function"``; function({key: text}) → dict, the evaluation's options
    (``sweep --eval key=value``) checked and normalised before any task starts (ValueError, one line,
    for a bad one); the result is what ``evaluate`` gets as ``options``.
    scene_option: ``"module:function"`` translating ``--scene VALUE`` into the config's ``scene``.
    run_sets: ``--set`` values that depend on the run directory, formatted with ``out``
    (e.g. ``"paths.pool_dir={out}/pools"``).
    commands: the regime's own subcommands (plan, suite, reproduce) on its program's command line,
    each a ``Command`` (name, help, the function that adds its arguments).
    paper: ``"module:attribute"`` naming the regime's ``lorentz.train.reproduction.PaperPart``: its
    sweeps in ``python -m lorentz reproduce`` and the function that makes its tables of the paper."""

    name: str
    config_cls: type | str
    default: Callable[[], Any] | str
    make_task: Callable[[Any], Any] | str
    make_field: Callable[[Any], Any] | str
    summary: str = ""
    program: str = "lorentz"
    recorders: tuple[str, ...] = ()
    report: str | None = None
    evaluate: str | None = None
    evaluate_options: str | None = None
    scene_option: str | None = None
    run_sets: tuple[str, ...] = ()
    commands: tuple[Command, ...] = ()
    paper: str | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.name.isidentifier():
            raise ValueError(f"a regime name must be an identifier, got {self.name!r}")
        for ref in self.recorders + tuple(r for r in (self.report, self.evaluate, self.evaluate_options,
                                                        self.scene_option, self.paper) if r):
            if not _is_ref(ref):
                raise ValueError(f"regime {self.name}: {ref!r} is not of the form 'module:attribute'")
        for key in LAZY_FIELDS:
            value = object.__getattribute__(self, key)
            if isinstance(value, str) and not _is_ref(value):
                raise ValueError(f"regime {self.name}: {key} {value!r} is not of the form 'module:attribute'")
            if not isinstance(value, str) and not callable(value):
                raise ValueError(f"regime {self.name}: {key} must be callable or a 'module:attribute' name")
        if not all(isinstance(c, Command) for c in self.commands):
            raise ValueError(f"regime {self.name}: commands must be Command(name, help, 'module:function')")
        names = [c.name for c in self.commands]
        if len(set(names)) != len(names):
            raise ValueError(f"regime {self.name}: a command is declared twice in {names}")
        object.__setattr__(self, "_resolved", {})

    def __getattribute__(self, key: str) -> Any:
        value = object.__getattribute__(self, key)
        if key in LAZY_FIELDS and isinstance(value, str):  # a name: the object it names, imported once
            resolved = object.__getattribute__(self, "_resolved")
            if key not in resolved:
                resolved[key] = load_object(value)
            return resolved[key]
        return value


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
