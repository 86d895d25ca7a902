"""The spacetime regimes' parts of the paper's reproduction (``Regime.paper``): Table 2 (btz3d, the decay
scan, default and static) and Table 3 (schwarzschild4d, the L_c scan, and its static row at L_c = 8).

Seeds: the headline cell, the paper's optimum (3D: w = 0.01, r_tr = 0.35, the btz3d defaults; 4D:
L_c = 8), gets every seed of ``--seeds``, the other cells the first three.  Every cell is judged by the
validator (``lorentz.spacetime.evaluate``: ``python -m analysis.horizon --json``, its defaults).

``spacetime_table(cells)`` makes the page's table (``lorentz.train.reproduction``'s format): per cell,
the verdict counts ("3 of 5 time_dependent; 0 genuine, 2 black_hole_horizon"), the first slice's
verdict, G_tt at the centre (over time and on the first slice, t = −1), the separation on fresh paths
and with the field frozen at t = 0, the outermost horizon, the training's held-out separation, each
over the finished seeds, and the paper's values of that cell (``lorentz.spacetime.paper``).
"""

from __future__ import annotations

from collections import Counter

from lorentz.spacetime.paper import TABLES, paper_row
from lorentz.train.reproduction import PaperPart, PaperSweep

STATIC = "frozen_axes=0"
TABLE = "lorentz.spacetime.reproduction:spacetime_table"
DECAY_HEADLINE = {"w": 0.01, "r_tr": 0.35}
LC_HEADLINE = {"L_c": 8.0}

BTZ3D_PAPER = PaperPart(
    "3d", 3, "Table 2: the 3D decay scan (btz3d), default and static fields",
    (PaperSweep("btz3d_decay", "btz3d", ("decay",), label="default", full=(DECAY_HEADLINE,)),
     PaperSweep("btz3d_decay_static", "btz3d", ("decay",), (STATIC,), label="static", full=(DECAY_HEADLINE,))),
    TABLE, note="Headline cell w = 0.01, r_tr = 0.35 (the paper's optimum): every seed; the others: three.")

SCH4D_PAPER = PaperPart(
    "4d", 4, "Table 3: the 4D L_c scan (schwarzschild4d) and its static row",
    (PaperSweep("sch4d_lc", "schwarzschild4d", ("lc",), label="default", full=(LC_HEADLINE,)),
     PaperSweep("sch4d_static", "schwarzschild4d", ("lc",), (STATIC,), label="static", only=(LC_HEADLINE,))),
    TABLE, note="Headline cell L_c = 8: every seed (default and static); the other L_c: three seeds.")

COLUMNS = ("verdicts", "first slice (t = −1)", "G_tt(0)", "G_tt(0) at t = −1", "sep fresh", "sep frozen (t = 0)",
           "outer horizon r", "sep (training, held-out)")


def _number(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _values(lines: list[dict], get) -> dict:
    """{"values": [get(line) for each line where it is a number]}."""
    out = []
    for ln in lines:
        try:
            v = _number(get(ln))
        except (KeyError, IndexError, TypeError, AttributeError):
            v = None
        if v is not None:
            out.append(v)
    return {"values": out}


def _evaluation(line: dict) -> dict:
    return line.get("evaluation") or {}


def _first_slice(line: dict) -> dict:
    slices = (_evaluation(line).get("validator") or {}).get("per_slice") or [{}]
    return slices[0] or {}


def _truth(v) -> bool:
    return v is True or str(v).lower() == "true"


def _outer_horizon(line: dict) -> float | None:
    """The outermost counted horizon's radius, from the validator's JSON (its ``horizons``, every
    counted horizon's median radius; None where it counts none)."""
    radii = [r for r in ((_evaluation(line).get("validator") or {}).get("horizons") or []) if _number(r) is not None]
    return max(radii) if radii else None


def _verdicts(lines: list[dict]) -> dict:
    """The verdict counts of a cell's finished seeds, with the genuine and black-hole-horizon counts."""
    verdicts = Counter(str(_evaluation(ln).get("verdicts", {}).get("verdict", "none")) for ln in lines)
    flags = {"genuine": sum(_truth(_evaluation(ln).get("verdicts", {}).get("genuine_horizon")) for ln in lines),
             "black_hole_horizon": sum(_truth(_evaluation(ln).get("verdicts", {}).get("black_hole_horizon"))
                                       for ln in lines)}
    return {"counts": dict(verdicts.most_common()), "n": len(lines), "flags": flags}


def _paper_cells(regime: str, config: dict) -> tuple[str | None, list]:
    """(table name, one entry per paper column) for a cell's configuration."""
    clamp = ((config or {}).get("field") or {}).get("clamp")
    name, row = paper_row(regime, clamp) if isinstance(clamp, dict) else (None, None)
    if row is None:
        return None, []
    cells = []
    for v in row:
        if isinstance(v, bool):
            cells.append({"text": "yes" if v else "no"})
        elif v is None:
            cells.append({"text": "none"})
        else:
            cells.append({"value": float(v)})
    return name, cells


def _point_text(point: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in point.items())


def spacetime_table(cells: list[dict]) -> list[dict]:
    """The part's one table: a row per cell (default rows, then static), columns ``COLUMNS`` and the
    paper's values of that cell (its one run; the paper has no static runs)."""
    rows, paper_columns = [], ()
    order = {"default": 0, "static": 1}
    for cell in sorted(cells, key=lambda c: order.get(c["label"], 2)):
        lines = cell["lines"]
        ev = lambda key: (lambda ln: _evaluation(ln).get("metrics", {}).get(key))  # noqa: E731
        entries = [_verdicts(lines) if lines else None,
                   {"counts": dict(Counter(str(_first_slice(ln).get("verdict")) for ln in lines).most_common()),
                    "n": len(lines)} if lines else None,
                   _values(lines, ev("validator.g_tt_center")),
                   _values(lines, lambda ln: _first_slice(ln).get("g_tt_center")),
                   _values(lines, ev("validator.sep_fresh")),
                   _values(lines, ev("validator.sep_frozen")),
                   _values(lines, _outer_horizon),
                   _values(lines, lambda ln: (ln.get("metrics") or {}).get("separation"))]
        name, paper = _paper_cells(cell["regime"], cell["config"])
        if name is not None:
            paper_columns = next(t.columns for t in TABLES if t.name == name)
        rows.append({"label": f"{_point_text(cell['point'])} ({cell['label']})", "kind": "measured",
                     "done": len(lines), "planned": len(cell["planned"]), "cells": entries, "paper": paper})
    width = len(paper_columns)
    for row in rows:
        paper = row.pop("paper")
        row["cells"] += paper + [None] * (width - len(paper))
    return [{"title": "", "columns": list(COLUMNS) + [f"paper: {c}" for c in paper_columns], "rows": rows,
             "note": "G_tt(0): the validator's G_tt at the centre (median over its time slices) and on the first "
                     "slice; separations: mean outgoing / mean ingoing cost on 256 fresh paths, under the field and "
                     "under the field frozen at t = 0. The paper's columns are its one run of the cell, beside both "
                     "our default and static rows.",
             "plot": {"column": "sep fresh", "log": True}}]
