"""A suite's cases in worker processes (``suite --workers N``).

N spawned processes, each with the parent's torch thread count, its own copy of the field (loaded
from the checkpoint) and its own evaluator (``SuiteSpec.evaluator``).  Cases go out one at a time;
each comes back as its row (``robotics.common.suites.suite_row``, timed inside the worker) and the
plans the figures draw from it, and the rows are put back in level and index order.  A case is
seeded by the suite seed, its level and its index alone, so the rows are those of one process
(``tests/test_robotics_planar.py``) except for their timings.  The workers ignore Ctrl-C (the
parent stops them) and die with the parent (Linux).
"""

from __future__ import annotations

import signal
from typing import Any, Callable

_EVALUATOR: Any = None  # this worker's evaluator


def _start(evaluator: Callable, ckpt: str, opts, threads: int) -> None:
    global _EVALUATOR
    from lorentz.train.workers import die_with_parent

    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import torch

    torch.set_num_threads(threads)
    from lorentz.train.checkpoint import load_field

    field, cfg, _ = load_field(ckpt)  # the parent has read it and checked its regime
    _EVALUATOR = evaluator(field, cfg, opts)


def _case(level, index: int) -> tuple[dict, dict | None]:
    from robotics.common.suites import suite_row

    row = suite_row(level, index, _EVALUATOR.case, _EVALUATOR)
    return row, _EVALUATOR.plans.pop((level.name, index), None)


def evaluate_in_workers(evaluator: Callable, ckpt, opts, levels: list, workers: int,
                        progress: Callable[[int, int, dict], None] | None = None) -> tuple[list[dict], dict]:
    """(rows in level and index order, {(level, index): plans}) of every case of ``levels``, in
    ``workers`` processes; a worker's error is raised here, a worker that dies is a RuntimeError."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    import torch

    tasks = [(lv, i) for lv in levels for i in range(lv.count)]
    rows: list[dict | None] = [None] * len(tasks)
    plans: dict = {}
    if not tasks:
        return [], plans
    pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=mp.get_context("spawn"),
                               initializer=_start,
                               initargs=(evaluator, str(ckpt), opts, torch.get_num_threads()))
    try:
        pending = {pool.submit(_case, lv, i): k for k, (lv, i) in enumerate(tasks)}
        for done, fut in enumerate(as_completed(pending), 1):
            row, plan = fut.result()
            rows[pending[fut]] = row
            if plan is not None:
                plans[(row["level"], row["index"])] = plan
            if progress is not None:
                progress(done, len(tasks), row)
    except BrokenProcessPool:
        raise RuntimeError("a suite worker process died (killed, or out of memory); run the suite again, "
                           "with fewer --workers") from None
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return rows, plans  # type: ignore[return-value]
