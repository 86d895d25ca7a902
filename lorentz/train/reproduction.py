"""What a regime contributes to the paper's reproduction (``python -m lorentz reproduce``), as data.

A regime's plug-in names a ``PaperPart`` (``Regime.paper``, ``"module:attribute"``): the part's name on
the command line (``--parts 2d,6d,3d,4d``), its place on the page, its sweeps (``PaperSweep``: a sweep
directory, its grid, its ``--set`` and ``--eval`` values, which cells get every seed) and the
``"module:function"`` that turns the results of its sweeps into the page's tables.

The table function is data-in, data-out, so a regime needs nothing of the command that runs it::

    table(cells: list[dict]) -> list[dict]

Each cell is {"sweep": the PaperSweep's name, "label": its label, "regime", "point": {key: value},
"config": the cell's resolved configuration (JSON), "planned": [seeds], "lines": [the results.jsonl
lines of its finished tasks]}.  Each table it returns is {"title", "note" (optional), "columns":
[header, …], "rows": [{"label", "kind": "measured" | "baseline" | "paper", "done" and "planned"
(optional: seeds finished and planned for the row), "cells": [entry per column]}], "plot"
(optional: {"row": label} or {"column": header}, and "log": bool)}.  An entry is None ("—"),
{"values": [one number per finished seed]} (the page adds the mean and its 95% bootstrap interval),
{"counts": {label: k}, "n": n, "flags": {label: k}} ("3 of 5 time_dependent; 0 genuine"),
{"value": number} (one number, e.g. the paper's) or {"text": str}.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class PaperSweep:
    """One sweep of a reproduction.

    name: its directory under the reproduction's DIR (e.g. ``btz3d_decay``); regime: what it trains.
    grid: ``--grid`` items (``key=v1,v2`` or a named grid); sets: ``--set`` items, where ``{dir}``
    stands for the sweep's directory (e.g. one pool cache for every seed); eval: ``--eval`` items.
    label: the row's label on the page ("default", "static"); only: the points run (each a dict of
    some grid keys; None: every point); full: the points that get every seed (None: every point);
    the others get the first ``rest_seeds`` seeds."""

    name: str
    regime: str
    grid: tuple[str, ...] = ()
    sets: tuple[str, ...] = ()
    eval: tuple[str, ...] = ()
    label: str = ""
    only: tuple[dict, ...] | None = None
    full: tuple[dict, ...] | None = None
    rest_seeds: int = 3

    def __post_init__(self) -> None:
        if not self.name or "/" in self.name or self.name.startswith("."):
            raise ValueError(f"a paper sweep needs a plain directory name, got {self.name!r}")
        if self.rest_seeds < 1:
            raise ValueError(f"paper sweep {self.name}: rest_seeds must be at least 1")


@dataclass(frozen=True)
class PaperPart:
    """One part of the paper: key (``--parts`` name, e.g. "3d"), order (its place on the page and in
    the run), title, its sweeps, and table (``"module:function"``, see the module's docstring)."""

    key: str
    order: int
    title: str
    sweeps: tuple[PaperSweep, ...]
    table: str
    note: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        module, _, attr = self.table.partition(":")
        if not self.key or not module or not attr:
            raise ValueError(f"paper part {self.key!r}: a key and a 'module:function' table are needed")
        names = [s.name for s in self.sweeps]
        if not names or len(set(names)) != len(names):
            raise ValueError(f"paper part {self.key}: its sweeps need distinct names, got {names}")

    def to_json(self) -> dict:
        """The part as plain JSON (what DIR/reproduce.json keeps)."""
        return asdict(self)

    @staticmethod
    def from_json(data: dict) -> "PaperPart":
        """The part ``to_json`` wrote."""
        sweeps = []
        for s in data["sweeps"]:
            s = dict(s)
            for key in ("grid", "sets", "eval"):
                s[key] = tuple(s.get(key) or ())
            for key in ("only", "full"):
                s[key] = None if s.get(key) is None else tuple(s[key])
            sweeps.append(PaperSweep(**s))
        return PaperPart(**{**data, "sweeps": tuple(sweeps)})


def matches(point: dict[str, Any], wanted: dict[str, Any]) -> bool:
    """Whether grid point ``point`` has every value of ``wanted`` (numbers compared to 1e-9)."""
    for key, value in wanted.items():
        have = point.get(key)
        if isinstance(value, (int, float)) and isinstance(have, (int, float)) and not isinstance(have, bool):
            if abs(float(have) - float(value)) > 1e-9 * max(1.0, abs(float(value))):
                return False
        elif have != value:
            return False
    return True


def planned_seeds(sweep: PaperSweep, point: dict[str, Any], seeds: tuple[int, ...]) -> tuple[int, ...]:
    """The seeds the reproduction runs for ``point`` of ``sweep``: every seed for a full point, the
    first ``rest_seeds`` otherwise; () for a point the sweep does not run (``only``)."""
    if sweep.only is not None and not any(matches(point, w) for w in sweep.only):
        return ()
    if sweep.full is None or any(matches(point, w) for w in sweep.full):
        return tuple(seeds)
    return tuple(seeds[:sweep.rest_seeds])
