"""The robot suites' table of the paper's reproduction (``lorentz.train.reproduction``'s format): one
column per level and All; per statistic of the suite's table (``robotics.common.suites``), a row of
the learned planner's value over the finished training seeds, the paper's row below it where the
paper has one, then the suite's baseline rows (RRTConnect, the straight line; in 2D Euclidean and
oracle A*), also over the seeds (the baselines' queries are the same for every seed; their values
vary only where a baseline is randomised or timed).

Data in, data out: the cells are the sweep's (one per grid point; the reproduction runs one, the
paper's settings), their lines the results.jsonl lines of the finished tasks, whose evaluation holds
the suite's per-level table (``robotics.common.suite_report.sweep_evaluate``).
"""

from __future__ import annotations


def _level_values(lines: list[dict], level: str, label: str) -> dict:
    """{"values": [the suite table's ``label`` at ``level`` for every line that has a number]}."""
    out = []
    for ln in lines:
        table = (((ln.get("evaluation") or {}).get("suite") or {}).get("table") or {})
        v = (table.get(level) or {}).get(label)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out.append(float(v))
    return {"values": out}


def suite_table(cells: list[dict], levels: tuple[str, ...], paper: dict, measured: tuple[str, ...],
                baselines: tuple[str, ...], title: str = "") -> list[dict]:
    """One table per cell: columns ``levels`` + All; rows ``measured`` (each followed by the paper's
    row from ``paper`` {label: {level: value}} when it has one), then ``baselines``."""
    columns = list(levels) + ["All"]
    tables = []
    for cell in cells:
        lines, planned = cell["lines"], len(cell["planned"])
        rows = [{"label": "Scenes", "kind": "measured", "done": len(lines), "planned": planned,
                 "cells": [_level_values(lines, c, "scenes") for c in columns]}]
        for label in measured:
            rows.append({"label": label, "kind": "measured", "done": len(lines), "planned": planned,
                         "cells": [_level_values(lines, c, label) for c in columns]})
            if label in paper:
                rows.append({"label": f"paper: {label}", "kind": "paper",
                             "cells": [None if paper[label].get(c) is None else {"value": float(paper[label][c])}
                                       for c in columns]})
        for label in baselines:
            rows.append({"label": label, "kind": "baseline", "done": len(lines), "planned": planned,
                         "cells": [_level_values(lines, c, label) for c in columns]})
        point = ", ".join(f"{k} = {v}" for k, v in cell["point"].items())
        tables.append({"title": title + (f" ({point})" if point else ""), "columns": columns, "rows": rows,
                       "note": "Each value: the mean over the finished training seeds of that seed's suite "
                               "statistic, with its 95% bootstrap interval; the scenes and queries are the same "
                               "for every seed (suite seed 0).",
                       "plot": {"row": measured[0], "log": False}})
    return tables
