"""One sweep task, the same function on every backend: train (or resume), evaluate, write its result.

A task is a plain dict (it crosses process and machine boundaries): regime, dir (the task's own
directory), tag, sets (every assignment on the regime's defaults), config (the resolved
configuration as JSON, to check what is on disk against), point, seed, eval_options.
``run_task`` writes only inside ``dir``:

  dir/ckpt.pt, dir/config.json   the training run (``lorentz.cli.run_training``), checkpointed
                                 every ``checkpoint_every`` epochs, written atomically
  dir/result.json                the task's result, written atomically last (``RESULT_FORMAT``)
  dir/.task.lock                 held while the task runs (one runner per task)

A task whose result.json is done is not run again.  A killed task (SIGKILL included) leaves its last
checkpoint, from which the next run resumes: the loop draws epoch e's batch from (seed, e) and the
checkpoint holds the weights, the optimizer state and the history, so a resumed run is exact (on CPU;
``tests/test_train.py`` checks the weights and losses bit for bit, ``tests/test_sweep.py`` the results
of a killed and rerun sweep).
"""

from __future__ import annotations

import os
import socket
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from lorentz.train.files import read_json, to_jsonable, write_json
from lorentz.train.regime import get_regime, load_object

RESULT = "result.json"
RESULT_FORMAT = "lorentz-sweep-task"
TRAIN_OPTIONS = {"rerun": False, "report": False}
DROP = ("step_seconds",)  # history keys that are timings, not results


@contextmanager
def task_lock(directory: Path):
    """Hold an exclusive advisory lock on DIRECTORY/.task.lock (waiting for another runner of the same
    task, e.g. a worker left over from a killed driver, to finish); the kernel drops it on any exit."""
    import fcntl

    directory.mkdir(parents=True, exist_ok=True)
    fd = os.open(directory / ".task.lock", os.O_RDWR | os.O_CREAT, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def read_result(directory: str | os.PathLike) -> dict | None:
    """DIRECTORY/result.json, or None when there is none (or it is not a sweep task's result)."""
    path = Path(directory) / RESULT
    if not path.is_file():
        return None
    try:
        data = read_json(path, "sweep result")
    except ValueError:
        return None
    return data if isinstance(data, dict) and data.get("format") == RESULT_FORMAT else None


def is_done(result: dict | None, config: dict, defaults: dict | None = None) -> bool:
    """Whether ``result`` is a finished task of this configuration (``grid.config_difference``: keys
    added to the code since, at their defaults, are the same run)."""
    from lorentz.sweep.grid import config_difference

    return (result is not None and result.get("status") == "done"
            and config_difference(result.get("config"), config, defaults) is None)


def history_summary(history: list[dict]) -> dict:
    """The final training history summed up: the last evaluated epoch's metrics (separation, held-out
    costs, probes …; its timings left out), plus ``epochs`` and the first and last epochs' losses."""
    if not history:
        return {}
    evaluated = next((h for h in reversed(history) if "separation" in h), history[-1])
    out = {k: v for k, v in evaluated.items() if k not in DROP}
    out.update(epochs=len(history), first_loss=history[0].get("loss"), final_loss=history[-1].get("loss"))
    return to_jsonable(out)


def one_line(e: BaseException) -> str:
    """An exception as one line: the commands' user-error text, else ``Type: first line``."""
    from lorentz.cli import USER_ERRORS, user_error_text

    if isinstance(e, USER_ERRORS):
        return user_error_text(e)
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0]}" if text else type(e).__name__


def _train(spec: dict, directory: Path) -> tuple[list[dict], Path, float]:
    """Train the task (resume from a checkpoint of this configuration; nothing when it is complete);
    returns (history, checkpoint, this sitting's wall seconds)."""
    from lorentz.cli import run_training
    from lorentz.sweep.grid import config_json
    from lorentz.train.checkpoint import config_of, read_checkpoint

    ckpt = directory / "ckpt.pt"
    t0 = time.perf_counter()
    if ckpt.exists():
        data = read_checkpoint(ckpt)
        if config_json(config_of(data)) != spec["config"]:
            raise ValueError(f"{ckpt} holds a run of another configuration; use another --out")
        if data.get("complete"):
            return list(data["history"]), ckpt, 0.0
    state, ckpt = run_training(spec["regime"], directory, list(spec["sets"]), resume=ckpt.exists(), quiet=True,
                               options=dict(TRAIN_OPTIONS))
    return list(state.history), ckpt, time.perf_counter() - t0


def run_task(spec: dict) -> dict:
    """Run one task (see the module's docstring) with one torch thread; returns {tag, status, error,
    skipped}: status "done" or "failed" (the one-line error is in the result too)."""
    import torch

    torch.set_num_threads(1)
    directory = Path(spec["dir"])
    with task_lock(directory):
        if is_done(read_result(directory), spec["config"], spec.get("defaults")):
            return {"tag": spec["tag"], "status": "done", "error": None, "skipped": True}
        t0 = time.perf_counter()
        result: dict[str, Any] = {"format": RESULT_FORMAT, "version": 1, "tag": spec["tag"], "regime": spec["regime"],
                                  "point": dict(spec["point"]), "seed": spec["seed"], "status": "done", "error": None,
                                  "config": spec["config"], "sets": [s if isinstance(s, str) else list(s)
                                                                     for s in spec["sets"]],
                                  "metrics": {}, "evaluation": None}
        timings: dict[str, Any] = {"host": socket.gethostname(), "pid": os.getpid()}
        try:
            history, ckpt, wall = _train(spec, directory)
            timings.update(train_wall_seconds=wall, train_step_seconds=sum(h.get("step_seconds", 0.0) for h in history))
            result["metrics"] = history_summary(history)
            plugin = get_regime(spec["regime"]).evaluate
            if plugin is not None:
                t1 = time.perf_counter()
                evaluation = dict(load_object(plugin)(directory, ckpt, dict(spec.get("eval_options") or {})))
                timings["evaluate_seconds"] = time.perf_counter() - t1
                if "seconds" in evaluation:
                    timings["evaluation"] = evaluation.pop("seconds")
                result["evaluation"] = to_jsonable(evaluation)
        except Exception as e:  # the task fails alone, with one line; the sweep goes on
            result.update(status="failed", error=one_line(e))
        timings["task_seconds"] = time.perf_counter() - t0
        result["timings"] = timings
        write_json(directory / RESULT, result)
    return {"tag": spec["tag"], "status": result["status"], "error": result["error"], "skipped": False}
