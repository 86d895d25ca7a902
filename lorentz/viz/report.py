"""The run report: a finished training run writes ``DIR/report.html`` (a regime's ``report``).

The report is made by ``python -m analysis.report DIR --out DIR/report.html`` in its own
process: ``lorentz`` never imports ``analysis`` (imports run analysis → lorentz only), and a
failing report never takes the finished checkpoint with it.  Off with options['report'] False
(``--no-report``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from importlib.util import find_spec
from pathlib import Path

from lorentz.train.warn import warn


def report_command(out_dir: Path) -> list[str]:
    """The report of a finished run, without the validator (``--no-analyse``): the main job runs
    ``analysis.horizon`` next, and the report should not run it twice."""
    return [sys.executable, "-m", "analysis.report", str(out_dir), "--out", str(Path(out_dir) / "report.html"),
            "--no-analyse"]


def write_report(out_dir: Path, ckpt: Path, options: dict) -> Path | None:
    """DIR/report.html, or None (switched off, analysis not installed,
    or the report failed: then a ``LorentzWarning``, one line on the command line)."""
    if options.get("report", True) is False:
        return None
    if find_spec("analysis") is None or find_spec("analysis.report") is None:
        warn("analysis.report is not installed; no report.html written")
        return None
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    res = subprocess.run(report_command(out_dir), capture_output=True, text=True, env=env)
    target = Path(out_dir) / "report.html"
    if res.returncode != 0 or not target.exists():
        last = (res.stderr.strip().splitlines() or [f"exit status {res.returncode}"])[-1]
        warn(f"report failed ({last}); the checkpoint {ckpt} is complete")
        return None
    return target
