"""Parameter scans of the paper's tables on local worker processes.

* ``decay`` (Table 2, btz3d): w ∈ {0.08, 0.04, 0.02, 0.01} × r_tr ∈ {0.35, 0.20, 0.10}.
* ``lc`` (Table 3, schwarzschild4d): L_c ∈ {3, 4, 5, 6, 7, 8}.

Each (point, seed) trains in its own process (one torch thread) into OUT/<tag>/ckpt.pt and
is skipped when that checkpoint is already complete, so an interrupted scan resumes.  After
training, each checkpoint is judged by the validator (``python -m analysis.horizon --json``,
run as a separate program) when it is installed; the table sets our numbers beside the
paper's.
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import os
import subprocess
import sys
from dataclasses import dataclass
from importlib.util import find_spec
from pathlib import Path

from tqdm import tqdm

from lorentz.spacetime.paper import PAPER_DECAY, PAPER_LC
from lorentz.train.files import write_json


@dataclass(frozen=True)
class Job:
    regime: str
    tag: str
    sets: tuple[str, ...]
    paper: tuple


def decay_jobs(seeds: list[int]) -> list[Job]:
    return [Job("btz3d", f"w{w}_rtr{r}_s{s}", (f"w={w}", f"r_tr={r}", f"seed={s}"), PAPER_DECAY[(w, r)])
            for (w, r) in PAPER_DECAY for s in seeds]


def lc_jobs(seeds: list[int]) -> list[Job]:
    return [Job("schwarzschild4d", f"Lc{lc}_s{s}", (f"L_c={lc}", f"seed={s}"), PAPER_LC[lc])
            for lc in PAPER_LC for s in seeds]


def _work(args) -> tuple[str, dict]:
    job, out, extra = args
    import torch

    torch.set_num_threads(1)
    from lorentz.train.checkpoint import read_checkpoint
    from lorentz.cli import run_training

    ckpt = Path(out) / job.tag / "ckpt.pt"
    if ckpt.exists():
        data = read_checkpoint(ckpt)
        if data.get("complete"):
            return job.tag, data["history"][-1]
    state, _ = run_training(job.regime, ckpt.parent, list(job.sets) + list(extra), resume=ckpt.exists(), quiet=True,
                            options={"rerun": False, "report": False})
    return job.tag, state.history[-1]


def validate(ckpt: Path) -> dict | None:
    """Verdict of the validator, run as its own program; None when it is not installed."""
    if find_spec("analysis") is None or find_spec("analysis.horizon") is None:
        return None
    res = subprocess.run([sys.executable, "-m", "analysis.horizon", str(ckpt), "--json", "-"],
                         capture_output=True, text=True)
    if res.returncode not in (0, 1):
        return {"verdict": "error: " + (res.stderr.strip().splitlines() or ["?"])[-1]}
    try:
        return json.loads(res.stdout)
    except json.JSONDecodeError:
        return {"verdict": "error: unreadable validator output"}


def _num(v, fmt="{:.4g}") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return fmt.format(v)


def run_scan(kind: str, out: str | os.PathLike, seeds: list[int], workers: int, extra: list[str]) -> list[dict]:
    jobs = decay_jobs(seeds) if kind == "decay" else lc_jobs(seeds)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = mp.get_context("spawn")
    results: dict[str, dict] = {}
    with ctx.Pool(max(1, workers)) as pool:
        it = pool.imap_unordered(_work, [(j, str(out), tuple(extra)) for j in jobs])
        for tag, last in tqdm(it, total=len(jobs), desc=f"scan {kind}"):
            results[tag] = last
    rows = []
    for j in tqdm(jobs, desc="validate"):
        last = results[j.tag]
        v = validate(out / j.tag / "ckpt.pt")
        rows.append({"tag": j.tag, "sets": list(j.sets), "paper": list(j.paper), "final": last, "validator": v})
    write_json(out / "scan.json", {"kind": kind, "rows": rows})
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
