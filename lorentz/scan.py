"""The paper's scans as named grids of the sweep (``lorentz.sweep``), on local worker processes.

* ``decay`` (Table 2, btz3d): w ∈ {0.08, 0.04, 0.02, 0.01} × r_tr ∈ {0.35, 0.20, 0.10}.
* ``lc`` (Table 3, schwarzschild4d): L_c ∈ {3, 4, 5, 6, 7, 8}.

Each (point, seed) is a sweep task: it trains in its own worker process (one torch thread) into
OUT/<tag>/ckpt.pt, resuming a half-trained checkpoint, is judged by the validator
(``python -m analysis.horizon --json``, run as a separate program, when it is installed) and writes
OUT/<tag>/result.json; a task with a result is skipped, so an interrupted scan resumes.  Besides the
sweep's OUT/results.jsonl and OUT/report.html, OUT/scan.json keeps the rows of the table, which sets
our numbers beside the paper's.
"""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from lorentz.spacetime.paper import paper_row
from lorentz.sweep.engine import run_sweep
from lorentz.sweep.grid import build_sweep
from lorentz.train.files import write_json

REGIMES = {"decay": "btz3d", "lc": "schwarzschild4d"}


@dataclass(frozen=True)
class Job:
    regime: str
    tag: str
    sets: tuple[str, ...]
    paper: tuple


def _jobs(kind: str, seeds: list[int]) -> list[Job]:
    sweep, tasks, configs = build_sweep(REGIMES[kind], [kind], tuple(seeds))
    return [Job(sweep.regime, t.tag, tuple(f"{k}={v}" for k, v in t.point) + (f"seed={t.seed}",),
                tuple(paper_row(sweep.regime, asdict(c.field.clamp))[1] or ())) for t, c in zip(tasks, configs)]


def decay_jobs(seeds: list[int]) -> list[Job]:
    """The tasks of Table 2 (the named grid ``decay``), point by point, seeds innermost."""
    return _jobs("decay", seeds)


def lc_jobs(seeds: list[int]) -> list[Job]:
    """The tasks of Table 3 (the named grid ``lc``), point by point, seeds innermost."""
    return _jobs("lc", seeds)


def _num(v, fmt="{:.4g}") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return fmt.format(v)


def run_scan(kind: str, out: str | os.PathLike, seeds: list[int], workers: int, extra: list) -> list[dict]:
    """Run the scan's jobs (``decay_jobs`` / ``lc_jobs``) as a sweep on ``workers`` local processes,
    with ``extra`` assignments (--config entries, --set texts) on every job; write OUT/scan.json and
    return its rows {tag, sets, paper, final (the training summary), validator}."""
    jobs = decay_jobs(seeds) if kind == "decay" else lc_jobs(seeds)
    sweep, tasks, configs = build_sweep(REGIMES[kind], [kind], tuple(seeds), list(extra), None, out)
    wanted = {j.tag for j in jobs}
    chosen = [(t, c) for t, c in zip(tasks, configs) if t.tag in wanted]
    res = run_sweep(sweep, [t for t, _ in chosen], [c for _, c in chosen], out, "local", workers)
    lines = {ln["tag"]: ln for ln in res["lines"]}
    rows = []
    for j in jobs:
        ln = lines[j.tag]
        if ln["status"] != "done":
            raise ValueError(f"scan {kind}: {j.tag} did not finish ({ln['error']}); run the scan again to resume it")
        rows.append({"tag": j.tag, "sets": list(j.sets), "paper": list(j.paper), "final": ln["metrics"],
                     "validator": (ln["evaluation"] or {}).get("validator")})
    write_json(Path(out) / "scan.json", {"kind": kind, "rows": rows})
    return rows


def table_lines(kind: str, rows: list[dict]) -> list[str]:
    lines = []
    if kind == "decay":
        lines.append(f"{'w':>5} {'r_tr':>5} {'seed':>4} | {'paper G_tt(0)':>13} {'sep':>5} {'r_h':>6} {'BH':>3} | "
                     f"{'ours G_tt(0)':>12} {'sep':>7} {'r_h':>6} {'verdict':>12} {'genuine':>7}")
    else:
        lines.append(f"{'L_c':>4} {'seed':>4} | {'paper G_tt(0)':>13} {'r_h':>6} {'sep':>5} | "
                     f"{'ours G_tt(0)':>12} {'r_h':>6} {'sep':>7} {'verdict':>12} {'genuine':>7}")
    for row in rows:
        p, f, v = row["paper"], row["final"], row["validator"] or {}
        kv = dict(s.split("=", 1) for s in row["sets"])
        g0 = v.get("g_tt_center", f.get("g_tt_center"))
        hs = v.get("horizons")
        rh = hs[-1] if hs else (None if v else f.get("horizon_r"))
        verdict = v.get("verdict", "(probe)")
        genuine = {True: "yes", False: "no"}.get(v.get("genuine_horizon"), "—")
        if kind == "decay":
            lines.append(f"{kv['w']:>5} {kv['r_tr']:>5} {kv['seed']:>4} | {_num(p[0]):>13} {p[1]:>4}× "
                         f"{_num(p[2]):>6} {'✓' if p[3] else '':>3} | {_num(g0):>12} {_num(f.get('separation'), '{:.3g}×'):>7} "
                         f"{_num(rh, '{:.3f}'):>6} {verdict:>12} {genuine:>7}")
        else:
            lines.append(f"{kv['L_c']:>4} {kv['seed']:>4} | {_num(p[0]):>13} {_num(p[1]):>6} {p[2]:>4}× | "
                         f"{_num(g0):>12} {_num(rh, '{:.3f}'):>6} {_num(f.get('separation'), '{:.3g}×'):>7} "
                         f"{verdict:>12} {genuine:>7}")
    return lines
