"""The Ray backend of a sweep: each task is one ``ray.remote(num_cpus=1)`` call of
``lorentz.sweep.task.run_task`` (the function the local backend runs), on this machine or a cluster.

Ray is imported here only (the optional extra ``pip install 'lorentz[cluster]'``), so the command's
``--help`` does not load it.  Without ``--address`` a local Ray is started with ``num_cpus=--workers``
and stopped at the end; with ``--address auto`` or ``ray://HOST:10001`` the sweep joins that cluster.
The tasks write their own directories: on a cluster, the sweep directory must be on a filesystem that
every node mounts at the same path, and lorentz (with the validator, for the spacetime regimes) must
be installed on every node.  A task whose worker dies is retried by Ray (``max_retries``) and resumes
from its checkpoint.
"""

from __future__ import annotations

MISSING = "the ray backend needs `pip install 'lorentz[cluster]'`"
RETRIES = 2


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
        self.started = not ray.is_initialized()
        if self.started:
            options = dict(include_dashboard=False, logging_level=logging.ERROR, log_to_driver=False,
                           configure_logging=True)
            if address is None:
                ray.init(num_cpus=workers or 2, **options)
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
