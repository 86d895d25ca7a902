"""Run a reproduction: every sweep of every chosen part, in order, each resumable (the engine skips
finished tasks and resumes half-trained ones), with a line when a part and a sweep start and end, the
sweeps' own progress bars between, and the page rewritten after every sweep.

DIR/reproduce.json (``plan.STATE``) keeps the plan (parts and seeds, what ``--page-only`` reads) and, per
sweep, one record per sitting: when it started, its wall seconds, tasks run / skipped / failed, the
backend and workers, and whether it ended or was interrupted (a sitting killed outright keeps
``seconds: null``), so the page can sum a sweep's wall time
over the sittings of a reproduction that spans sessions.
"""

from __future__ import annotations

import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from lorentz.sweep.reproduce.plan import FORMAT, STATE, plan_json, planned_tasks, read_state, sweep_dir
from lorentz.train.files import write_json
from lorentz.train.reproduction import PaperPart

def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _say(text: str) -> None:
    print(text, flush=True)


def prepare(parts: list[PaperPart], out: str | Path, seeds: tuple[int, ...]) -> list[tuple]:
    """[(part, [(paper sweep, engine sweep, tasks, configs), …]), …], every sweep checked before anything
    runs (a bad key or value in any of them is one line of error)."""
    return [(part, [(sw, *planned_tasks(sw, out, seeds)) for sw in part.sweeps]) for part in parts]


def run_reproduction(parts: list[PaperPart], out: str | Path, seeds: tuple[int, ...], backend: str = "local",
                     workers: int | None = None, address: str | None = None, quiet: bool = False,
                     publish: str | Path | None = None) -> dict:
    """Run the parts' sweeps into OUT/<sweep>/ (``lorentz.sweep.engine.run_sweep``), then write
    OUT/index.html and OUT/paper.json (and copy them to ``publish`` when given).  Returns {ran, skipped,
    failed, seconds, page}: tasks run, already done and not done over every sweep."""
    from lorentz.sweep.engine import run_sweep
    from lorentz.sweep.reproduce.page import write_paper

    t_all = time.perf_counter()
    out = Path(out)
    prepared = prepare(parts, out, seeds)
    out.mkdir(parents=True, exist_ok=True)
    state = read_state(out) or {"format": FORMAT, "version": 1, "runs": {}}
    state.update(plan_json(parts, seeds))
    write_json(out / STATE, state)
    totals = {"ran": 0, "skipped": 0, "failed": 0}
    for part, sweeps in prepared:
        n = sum(len(tasks) for _, _, tasks, _ in sweeps)
        _say(f"part {part.key} started: {part.title}; {len(sweeps)} sweep(s), {n} tasks, seeds "
             f"{','.join(map(str, seeds))}")
        t_part, part_failed = time.perf_counter(), 0
        for sw, engine_sweep, tasks, configs in sweeps:
            _say(f"  sweep {sw.name} started: {len(tasks)} tasks ({sw.regime}{', ' + sw.label if sw.label else ''})")
            # recorded before the sweep runs, so a sitting killed without ``finally`` (SIGKILL, a session's
            # end) still shows, as interrupted with no wall time
            record = {"started": _now(), "backend": backend, "workers": workers, "status": "interrupted",
                      "seconds": None}
            state.setdefault("runs", {}).setdefault(sw.name, []).append(record)
            write_json(out / STATE, state)
            t0 = time.perf_counter()
            try:
                res = run_sweep(engine_sweep, tasks, configs, sweep_dir(out, sw), backend=backend, workers=workers,
                                address=address, quiet=quiet, report=True)
                record.update(status="ended", ran=res["ran"], skipped=res["skipped"], failed=res["failed"])
            finally:
                record["seconds"] = time.perf_counter() - t0
                write_json(out / STATE, state)
            for k in totals:
                totals[k] += res[k]
            part_failed += res["failed"]
            _say(f"  sweep {sw.name} ended: {res['ran']} run, {res['skipped']} already done, {res['failed']} not done; "
                 f"{record['seconds']:.0f} s")
            write_paper(out)
        _say(f"part {part.key} ended: {n - part_failed} of {n} tasks done; {time.perf_counter() - t_part:.0f} s")
    page = write_paper(out, publish)
    _say(f"page       {page['html']}" + (f" (and {page['published']})" if page.get("published") else ""))
    if totals["failed"]:
        print(f"{totals['failed']} task(s) not done: run the same command again to retry them", file=sys.stderr)
    return {**totals, "seconds": time.perf_counter() - t_all, "page": page}
