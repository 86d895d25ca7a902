"""The per-level table of a zero-shot suite (the paper's Table 1 layout) as text rows, plain
text lines and Markdown: formatting only, no suite logic (``robotics.common.suites`` computes the
aggregate ``agg`` {column: {statistic label: value}} and the ``Stat``s)."""

from __future__ import annotations

import math
from typing import Any, Iterable


def _fmt(v: Any, digits: int) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}f}"


def table_rows(agg: dict[str, dict[str, float]], stats: Iterable[Any],
               paper: dict[str, dict[str, float]] | None = None) -> tuple[list[str], list[list[str]]]:
    """(header, rows) with each paper row right below the matching measured row."""
    cols = list(agg)
    header = [""] + cols
    out = [["Scenes"] + [str(int(agg[c]["scenes"])) for c in cols]]
    for s in stats:
        out.append([s.label] + [_fmt(agg[c].get(s.label), s.digits) for c in cols])
        if paper and s.label in paper:
            out.append([f"  paper: {s.label}"] + [_fmt(paper[s.label].get(c), s.digits) for c in cols])
    return header, out


def table_lines(agg, stats, paper=None) -> list[str]:
    header, rows = table_rows(agg, stats, paper)
    widths = [max(len(r[i]) for r in [header] + rows) for i in range(len(header))]
    line = lambda r: "  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i]) for i, c in enumerate(r))
    return [line(header)] + [line(r) for r in rows]


def markdown_table(agg, stats, paper=None) -> str:
    header, rows = table_rows(agg, stats, paper)
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)
