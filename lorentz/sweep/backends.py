"""Where a sweep's tasks run.  A backend runs ``lorentz.sweep.task.run_task`` on task dicts:

  slots                how many tasks it runs at once
  submit(spec)         start one task (the driver never submits more than ``slots`` at a time)
  wait() -> [(spec, outcome)]   block until at least one started task ends; outcome is run_task's
                       {tag, status, error, skipped}, or a failed one when the worker itself died
  close()              stop the workers

``LocalBackend``: N worker processes on this machine (spawned, one torch thread each), each fed one
task at a time through its own pipe, so the driver knows exactly which tasks run, and a worker that
dies (killed, out of memory) fails only its own task and is replaced.  On Linux every worker is
killed with the driver (``PR_SET_PDEATHSIG``), so a killed sweep leaves no task running behind it.
``make_backend("ray", …)`` loads ``lorentz.sweep.ray_backend`` (Ray is imported there only).
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from multiprocessing.connection import wait as wait_ready

from lorentz.train.workers import die_with_parent


def _worker(conn) -> None:
    """A local worker: one torch thread; run each task dict that arrives, send back its outcome."""
    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's to handle
    import torch

    torch.set_num_threads(1)
    from lorentz.sweep.task import run_task

    while True:
        try:
            spec = conn.recv()
        except (EOFError, OSError):
            return
        conn.send(run_task(spec))


class LocalBackend:
    """``workers`` spawned processes, started as they are needed and replaced when one dies."""

    def __init__(self, workers: int):
        self.slots = max(1, int(workers))
        self.ctx = mp.get_context("spawn")
        self.idle: list[tuple] = []  # (process, connection)
        self.busy: dict = {}  # connection -> (process, spec)

    def _start(self) -> tuple:
        here, there = self.ctx.Pipe(duplex=True)
        # not daemonic: a task may start processes of its own (the 6D regime makes its path pools in a pool)
        p = self.ctx.Process(target=_worker, args=(there,), daemon=False)
        p.start()
        there.close()
        return p, here

    def submit(self, spec: dict) -> None:
        p, conn = self.idle.pop() if self.idle else self._start()
        conn.send(spec)
        self.busy[conn] = (p, spec)

    def wait(self) -> list[tuple[dict, dict]]:
        sentinels = {p.sentinel: conn for conn, (p, _) in self.busy.items()}
        ready = wait_ready(list(self.busy) + list(sentinels))
        conns = {c for c in ready if c in self.busy} | {sentinels[s] for s in ready if s in sentinels}
        out = []
        for conn in conns:
            p, spec = self.busy.pop(conn)
            try:
                outcome = conn.recv() if conn.poll() else None
            except (EOFError, OSError):
                outcome = None
            if outcome is None:  # the worker died with its task
                p.join(timeout=5)
                conn.close()
                out.append((spec, {"tag": spec["tag"], "status": "failed", "skipped": False,
                                   "error": f"the worker process died (exit code {p.exitcode}) before the task "
                                            "ended; run the sweep again to resume it"}))
            else:
                self.idle.append((p, conn))
                out.append((spec, outcome))
        return out

    def close(self) -> None:
        for p, conn in self.idle + [(p, c) for c, (p, _) in self.busy.items()]:
            conn.close()
        for p, _ in self.idle:
            p.join(timeout=5)
        for p, _ in self.idle + list(self.busy.values()):
            if p.is_alive():
                p.kill()
                p.join()
        self.idle, self.busy = [], {}


def make_backend(kind: str, workers: int | None, address: str | None = None):
    """The backend called ``kind`` ("local" or "ray"); ValueError (one line) for a bad request."""
    if kind == "local":
        if address is not None:
            raise ValueError("--address is for --backend ray")
        return LocalBackend(workers or 2)
    if kind == "ray":
        from lorentz.sweep.ray_backend import RayBackend

        return RayBackend(workers, address)
    raise ValueError(f"unknown backend {kind!r}; known: local, ray")
