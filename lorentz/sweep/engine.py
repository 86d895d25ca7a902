"""The sweep driver: check what is on disk, run the tasks that are not done on a backend, then
rebuild DIR/results.jsonl and DIR/report.html from the task directories.

The driver writes DIR/sweep.json (the sweep's definition), DIR/results.jsonl and DIR/report.html; every
task writes its own DIR/<tag>/ (``lorentz.sweep.task``).  results.jsonl has one line per (point,
seed) in the sweep's fixed order (``Sweep.tasks``), each line the task's result.json with the keys in
``LINE_KEYS`` order; its ``timings`` are the only values that differ between an interrupted and
rerun sweep and an uninterrupted one (``comparable`` drops them).
"""

from __future__ import annotations

import sys
from collections import deque
from pathlib import Path
from typing import Any

from lorentz.sweep.grid import Sweep, Task, config_difference, config_json
from lorentz.train.regime import get_regime
from lorentz.sweep.task import RESULT, is_done, read_result
from lorentz.train.files import read_json, strict_json, write_json, write_text_atomic

LINE_KEYS = ("tag", "regime", "point", "seed", "status", "error", "metrics", "evaluation", "config", "sets", "timings")
RESULTS = "results.jsonl"


def task_specs(sweep: Sweep, tasks: list[Task], configs: list[Any], out: Path) -> list[dict]:
    """The task dicts ``run_task`` takes, one per task (same order)."""
    defaults = config_json(get_regime(sweep.regime).default())
    return [{"regime": sweep.regime, "dir": str(out / t.tag), "tag": t.tag, "sets": list(t.sets),
             "config": config_json(c), "defaults": defaults, "point": {k: v for k, v in t.point}, "seed": t.seed,
             "eval_options": dict(sweep.eval_options or {})} for t, c in zip(tasks, configs)]


def check_existing(specs: list[dict]) -> None:
    """Refuse (ValueError, one line) a sweep directory whose task directories hold another
    configuration than this sweep's for the same tag (a changed --set or --config)."""
    for spec in specs:
        d = Path(spec["dir"])
        for name in ("config.json", RESULT):
            path = d / name
            if not path.is_file():
                continue
            data = read_json(path, "task file")
            old = data.get("config") if name == RESULT else data
            diff = config_difference(old, spec["config"], spec["defaults"]) if isinstance(old, dict) else None
            if diff:
                raise ValueError(f"{path} was made with another configuration ({diff}); "
                                 "use another --out, or the same --set / --config as before")


def result_line(spec: dict, driver_errors: dict[str, str]) -> dict:
    """The results.jsonl line of one task: its result.json, or, where it has none, status "failed"
    (the driver saw its worker die) or "pending" (never run to the end)."""
    result = read_result(spec["dir"])
    if result is None or config_difference(result.get("config"), spec["config"], spec["defaults"]) is not None:
        error = driver_errors.get(spec["tag"])
        result = {"tag": spec["tag"], "regime": spec["regime"], "point": spec["point"], "seed": spec["seed"],
                  "status": "failed" if error else "pending", "error": error, "metrics": {}, "evaluation": None,
                  "config": spec["config"], "sets": spec["sets"], "timings": {}}
    return {k: result.get(k) for k in LINE_KEYS}


def comparable(lines: list[dict]) -> list[dict]:
    """results.jsonl lines without their timings: what an interrupted and an uninterrupted sweep share."""
    return [{k: v for k, v in line.items() if k != "timings"} for line in lines]


def read_results(out: str | Path) -> list[dict]:
    """The lines of OUT/results.jsonl."""
    import json

    return [json.loads(line) for line in (Path(out) / RESULTS).read_text(encoding="utf-8").splitlines() if line]


def write_results(out: Path, specs: list[dict], driver_errors: dict[str, str]) -> list[dict]:
    """Rebuild OUT/results.jsonl from the task directories (atomically); returns its lines."""
    lines = [result_line(s, driver_errors) for s in specs]
    write_text_atomic(out / RESULTS, "".join(strict_json(line, indent=None) + "\n" for line in lines))
    return lines


def _schedule(backend, todo: list[dict], bar, counts: dict, driver_errors: dict) -> None:
    """Run ``todo`` on ``backend``, never more than ``backend.slots`` at once; the bar's postfix says
    done / running / failed."""
    queue, running = deque(todo), 0

    def show():
        bar.set_postfix_str(f"done {counts['done']} / running {running} / failed {counts['failed']}")

    show()
    while queue or running:
        while queue and running < backend.slots:
            backend.submit(queue.popleft())
            running += 1
        show()
        for spec, outcome in backend.wait():
            running -= 1
            counts["failed" if outcome["status"] == "failed" else "done"] += 1
            if outcome["status"] == "failed":
                driver_errors[spec["tag"]] = outcome.get("error") or "failed"
                bar.write(f"{spec['tag']}: failed: {outcome.get('error')}", file=sys.stderr)
            bar.update(1)
        show()


def run_sweep(sweep: Sweep, tasks: list[Task], configs: list[Any], out: str | Path, backend: str = "local",
              workers: int | None = None, address: str | None = None, quiet: bool = False,
              report: bool = True) -> dict:
    """Run a checked sweep (``grid.build_sweep``) into ``out``: tasks already done are skipped, the rest
    run on the backend; then results.jsonl and (``report``) report.html are rebuilt.  Returns {lines,
    ran, skipped, failed, seconds}."""
    import time

    from tqdm import tqdm

    from lorentz.sweep.backends import make_backend

    t0 = time.perf_counter()
    out = Path(out)
    specs = task_specs(sweep, tasks, configs, out)
    check_existing(specs)
    todo = [s for s in specs if not is_done(read_result(s["dir"]), s["config"], s["defaults"])]
    runner = make_backend(backend, workers, address) if todo else None
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "sweep.json", sweep.describe())
    counts = {"done": len(specs) - len(todo), "failed": 0}
    driver_errors: dict[str, str] = {}
    bar = tqdm(total=len(specs), initial=counts["done"], desc=f"sweep {sweep.regime}", unit="task", file=sys.stderr,
               disable=quiet, dynamic_ncols=True)
    try:
        if runner is not None:
            _schedule(runner, todo, bar, counts, driver_errors)
    finally:
        if runner is not None:
            runner.close()
        bar.close()
        lines = write_results(out, specs, driver_errors)
    if report:
        from lorentz.sweep.report import write_report

        write_report(out / "report.html", sweep.describe(), lines)
    return {"lines": lines, "ran": len(todo), "skipped": len(specs) - len(todo),
            "failed": sum(line["status"] != "done" for line in lines), "seconds": time.perf_counter() - t0}
