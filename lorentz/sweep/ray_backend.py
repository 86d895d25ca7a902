"""The Ray backend of a sweep: each task is one ``ray.remote(num_cpus=1)`` call of
``lorentz.sweep.task.run_task`` (the function the local backend runs), on this machine or a cluster.

Ray is imported here only (the optional extra ``pip install 'lorentz[cluster]'``), so the command's
``--help`` does not load it.  Without ``--address`` a local Ray is started with ``num_cpus=--workers``
and stopped at the end; with ``--address auto`` or ``ray://HOST:10001`` the sweep joins that cluster.
The tasks write their own directories: on a cluster, the sweep directory must be on a filesystem that
every node mounts at the same path, and lorentz (with the validator, for the spacetime regimes) must
be installed on every node.  A task whose worker dies is retried by Ray (``max_retries``) and resumes
from its checkpoint.  A local Ray outlives a driver killed with SIGKILL in part (its agents stay), so a
watchdog process (``WATCHDOG``) kills the processes the local Ray started when the driver goes.
"""

from __future__ import annotations

import os
import subprocess
import sys

MISSING = "the ray backend needs `pip install 'lorentz[cluster]'`"
RETRIES = 2

# reads "pid starttime" lines, then waits for its standard input to close (the driver ended, or died):
# then SIGKILLs every listed process that is still the same one (same start time in /proc/PID/stat)
WATCHDOG = """
import os, signal, sys
def start(pid):
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[19]
    except OSError:
        return None
known = []
for line in sys.stdin:
    if not line.strip():
        break
    known.append(line.split())
sys.stdin.read()
for pid, when in known:
    if start(pid) == when:
        try:
            os.kill(int(pid), signal.SIGKILL)
        except OSError:
            pass
"""


def _descendants(root: int) -> list[tuple[int, str]]:
    """(pid, start time) of every process below ``root``, read from /proc (empty where there is none)."""
    parent, started = {}, {}
    for entry in os.listdir("/proc") if os.path.isdir("/proc") else []:
        if entry.isdigit():
            try:
                fields = open(f"/proc/{entry}/stat").read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parent[int(entry)], started[int(entry)] = int(fields[1]), fields[19]
    out, frontier = [], [root]
    while frontier:
        here = frontier.pop()
        kids = [p for p, pp in parent.items() if pp == here]
        out += [(k, started[k]) for k in kids]
        frontier += kids
    return out


def watch_local_ray() -> subprocess.Popen | None:
    """Start the watchdog over the processes this driver has started so far (the local Ray's), or None
    where /proc is missing.  Closing its standard input (``close``, or the driver's death) sets it off."""
    procs = _descendants(os.getpid())
    if not procs:
        return None
    dog = subprocess.Popen([sys.executable, "-c", WATCHDOG], stdin=subprocess.PIPE, text=True, start_new_session=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    dog.stdin.write("".join(f"{pid} {when}\n" for pid, when in procs) + "\n")
    dog.stdin.flush()
    return dog


class RayBackend:
    """Tasks as Ray remote calls; ``slots``: --workers, or the cluster's CPUs when joining one."""

    def __init__(self, workers: int | None, address: str | None):
        try:
            import ray
        except ImportError:
            raise ValueError(MISSING) from None
        import logging

        from lorentz.sweep.task import run_task

        self.ray = ray
        self.watchdog = None
        self.started = not ray.is_initialized()
        if self.started:
            options = dict(include_dashboard=False, logging_level=logging.ERROR, log_to_driver=False,
                           configure_logging=True)
            if address is None:
                ray.init(num_cpus=workers or 2, **options)
                self.watchdog = watch_local_ray()
            else:
                try:
                    ray.init(address=address, **options)
                except (ConnectionError, RuntimeError, ValueError) as e:
                    raise ValueError(f"--address {address}: cannot join the Ray cluster "
                                     f"({str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__})") from None
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.slots = max(1, workers or cpus)
        self.remote = ray.remote(num_cpus=1, max_retries=RETRIES)(run_task)
        self.running: dict = {}  # ObjectRef -> spec

    def submit(self, spec: dict) -> None:
        self.running[self.remote.remote(spec)] = spec

    def wait(self) -> list[tuple[dict, dict]]:
        ready, _ = self.ray.wait(list(self.running), num_returns=1)
        out = []
        for ref in ready:
            spec = self.running.pop(ref)
            try:
                outcome = self.ray.get(ref)
            except Exception as e:  # a worker that died RETRIES + 1 times, or Ray itself
                text = str(e).strip().splitlines()
                outcome = {"tag": spec["tag"], "status": "failed", "skipped": False,
                           "error": f"ray: {type(e).__name__}: {text[0] if text else ''}; run the sweep again to resume it"}
            out.append((spec, outcome))
        return out

    def close(self) -> None:
        for ref in list(self.running):
            self.ray.cancel(ref, force=True)
        self.running = {}
        if self.started:
            self.ray.shutdown()
        if self.watchdog is not None:  # whatever of the local Ray is left goes now
            self.watchdog.stdin.close()
            self.watchdog.wait()
            self.watchdog = None
