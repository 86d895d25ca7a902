"""Zero-shot suites, in any configuration space: levels of seeded cases, one result row per
case, and the per-level table of the paper's Table 1 layout.

A suite is a list of ``Level``s; a regime supplies ``make_case(level, index, seed)`` and
``evaluate(case) -> row``.  A row is a flat JSON-serialisable dict with at least
``level``, ``pass`` (bool) and ``separation`` (mean cost of penetrating paths over mean cost
of collision-free paths on that case's own test paths).  ``aggregate`` reduces rows per
level and over all rows with the statistics below; ``table_lines`` / ``markdown_table``
print them beside the paper's numbers.

Statistics (``Stat.how``):
  percent   100 · mean of a boolean key
  median    median of a numeric key (non-finite values dropped)
  share>=X  100 · fraction of rows whose key is ≥ X
  sum       sum of a numeric key
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable

import numpy as np


MAX_CASES = 10_000  # scenes per level: each is planned and certified, about a second or more apiece


@dataclass(frozen=True)
class Level:
    name: str  # "L1"
    title: str  # "start/goal"
    count: int


@dataclass(frozen=True)
class Stat:
    label: str
    key: str
    how: str  # percent | median | share>=X | sum
    digits: int = 1


TABLE1 = (Stat("Pass rate (%)", "pass", "percent", 0),
          Stat("Median sep (×)", "separation", "median", 2),
          Stat("Strong sep (≥2×, %)", "separation", "share>=2", 0))


def reduce(rows: list[dict], stat: Stat) -> float:
    vals = [r[stat.key] for r in rows if stat.key in r and r[stat.key] is not None]
    if not vals:
        return float("nan")
    if stat.how == "percent":
        return 100.0 * float(np.mean([bool(v) for v in vals]))
    num = np.asarray([float(v) for v in vals])
    if stat.how == "median":
        fin = num[np.isfinite(num)]
        return float(np.median(fin)) if len(fin) else float("nan")
    if stat.how == "sum":
        return float(num.sum())
    if stat.how.startswith("share>="):
        thr = float(stat.how.split(">=", 1)[1])
        return 100.0 * float(np.mean(num >= thr))
    raise ValueError(f"unknown statistic {stat.how!r}")


def aggregate(rows: list[dict], levels: Iterable[Level], stats: Iterable[Stat] = TABLE1) -> dict[str, dict[str, float]]:
    """{column ("L1" … , "All"): {stat label: value, "scenes": count}}."""
    stats = list(stats)
    cols: dict[str, dict[str, float]] = {}
    for lv in levels:
        sub = [r for r in rows if r["level"] == lv.name]
        cols[lv.name] = {"scenes": len(sub), **{s.label: reduce(sub, s) for s in stats}}
    cols["All"] = {"scenes": len(rows), **{s.label: reduce(rows, s) for s in stats}}
    return cols


def suite_row(level: Level, index: int, make_case: Callable[[Level, int], Any],
              evaluate: Callable[[Any], dict]) -> dict:
    """The row of one case: level, index, the evaluation's keys, and case_seconds (drawing and
    evaluating it)."""
    t0 = time.perf_counter()
    case = make_case(level, index)
    row = {"level": level.name, "index": index, **evaluate(case)}
    row["case_seconds"] = time.perf_counter() - t0
    return row


def run_suite(levels: Iterable[Level], make_case: Callable[[Level, int], Any], evaluate: Callable[[Any], dict],
              progress: Callable[[int, int, dict], None] | None = None) -> list[dict]:
    """Evaluate every case of every level, in order (``suite_row`` each)."""
    levels = list(levels)
    total = sum(lv.count for lv in levels)
    rows: list[dict] = []
    for lv in levels:
        for i in range(lv.count):
            rows.append(suite_row(lv, i, make_case, evaluate))
            if progress is not None:
                progress(len(rows), total, rows[-1])
    return rows


def select_levels(known: Iterable[Level], names: Iterable[str], counts: Iterable[int]) -> list[Level]:
    """The levels named, in order, each with its own scene count (ValueError for a bad request)."""
    by_name = {lv.name: lv for lv in known}
    names, counts = list(names), list(counts)
    if len(counts) != len(names):
        raise ValueError("give one count per level")
    out = []
    for name, c in zip(names, counts):
        if name not in by_name:
            raise ValueError(f"unknown level {name!r}; known: {', '.join(by_name)}")
        if not 0 <= c <= MAX_CASES:
            raise ValueError(f"scene counts must be in [0, {MAX_CASES}] per level, got {c}")
        out.append(Level(name, by_name[name].title, c))
    return out


def level_seed(base: int, level_index: int, case_index: int) -> int:
    """The seed of one case: independent streams per (suite seed, level, case)."""
    return int(np.random.SeedSequence([base, level_index, case_index]).generate_state(1)[0])


def query_key(row: dict) -> tuple:
    """What makes two suite rows the same query: level, index, start, goal."""
    return row["level"], row["index"], tuple(row["start"]), tuple(row["goal"])


def compare_results(results: dict[str, dict]) -> tuple[int, list[dict]]:
    """Suite results (suite.json dicts) side by side: (number of queries common to all, one
    summary per result: queries, passes, pass rate, and pass rate on the common queries).
    Queries are certified by RRTConnect within a wall-clock budget, so a loaded machine can
    accept a different query for a case; comparisons of variants are fair on the common ones."""
    if not results:
        raise ValueError("give at least one suite result")
    common = set.intersection(*[{query_key(r) for r in res["rows"]} for res in results.values()])
    out = []
    for name, res in results.items():
        rows = res["rows"]
        on = [r for r in rows if query_key(r) in common]
        sep = [r["separation"] for r in rows if math.isfinite(r.get("separation", math.nan))]
        out.append({"name": name, "queries": len(rows), "pass": sum(bool(r["pass"]) for r in rows),
                    "pass_pct": 100.0 * float(np.mean([bool(r["pass"]) for r in rows])) if rows else math.nan,
                    "common_pass": sum(bool(r["pass"]) for r in on),
                    "common_pct": 100.0 * float(np.mean([bool(r["pass"]) for r in on])) if on else math.nan,
                    "median_sep": float(np.median(sep)) if sep else math.nan})
    return len(common), out
