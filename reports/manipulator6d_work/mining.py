"""The planner's failures as negatives (``paths.mine_every``) against the paper row, seed by seed, on
the same pools and the 91 suite queries: the suite's figures, the queries that changed, and the
training (steps, mining rounds, mined paths) from each checkpoint's history.

    python reports/manipulator6d_work/mining.py runs/m6d_work/arm:runs/m6d_work/mine_s0 \
        runs/m6d_work/arm_s1:runs/m6d_work/mine_s1 … > mining_tables.md

Each argument is BASE_RUN:MINING_RUN (run directories with ckpt.pt, config.json and suite/suite.json).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import torch

FIGURES = (("pass (%)", "Pass rate (%)", 1), ("initial path pass (%)", "Initial path pass (%)", 1),
           ("median separation (×)", "Median sep (×)", 2), ("strong separation (%)", "Strong sep (≥2×, %)", 1),
           ("time per query (ms, median)", "Learned: total ms (median, encoding apart)", 0),
           ("refinement (ms, median)", "Learned: refine ms (median)", 0),
           ("length / RRTConnect (median)", "Learned / RRTConnect length (median)", 3))


def suite(run: Path) -> dict:
    return json.loads((run / "suite" / "suite.json").read_text())


def training(run: Path) -> dict:
    """Seconds of steps and of mining, rounds, mined paths kept, failure rates and the last held-out
    separation, from the checkpoint's history (whole run, across a resume)."""
    data = torch.load(run / "ckpt.pt", map_location="cpu", weights_only=True)
    h = data["history"]
    rounds = [e for e in h if "mine_fail_rate" in e]
    sep = [e["separation"] for e in h if "separation" in e]
    return {"epochs": data["epoch"], "step_s": sum(e["step_seconds"] for e in h),
            "mine_s": sum(e["mine_seconds"] for e in rounds), "rounds": len(rounds),
            "kept": len(data["task"]["mined"]) if "task" in data else 0,
            "fail": [e["mine_fail_rate"] for e in rounds], "separation": sep[-1] if sep else float("nan"),
            "loss": h[-1]["loss"]}


def main(pairs: list[str]) -> None:
    for pair in pairs:
        base, mine = (Path(p) for p in pair.split(":"))
        sb, sm = suite(base), suite(mine)
        seed = json.loads((mine / "config.json").read_text())["train"]["seed"]
        cfg = {"mine_every": 0, "mine_queries": 32, "mine_share": 0.25, "mine_refine": True,
               **json.loads((mine / "config.json").read_text())["paths"]}
        print(f"### Seed {seed}: `{base}` (paper row) against `{mine}` (mine_every={cfg['mine_every']}, "
              f"mine_queries={cfg['mine_queries']}, mine_share={cfg['mine_share']}, "
              f"mine_refine={cfg['mine_refine']})\n")
        print("| figure | paper row | mining |")
        print("|---|---:|---:|")
        for label, key, nd in FIGURES:
            print(f"| {label} | {sb['table']['All'][key]:.{nd}f} | {sm['table']['All'][key]:.{nd}f} |")
        tb, tm = training(base), training(mine)
        print(f"| training: steps (s) | {tb['step_s']:.0f} | {tm['step_s']:.0f} |")
        print(f"| training: mining (s) | – | {tm['mine_s']:.0f} ({tm['rounds']} rounds) |")
        print(f"| final loss / held-out separation (×) | {tb['loss']:.3f} / {tb['separation']:.2f} | "
              f"{tm['loss']:.3f} / {tm['separation']:.2f} |")
        key = lambda r: (tuple(r["start"]), tuple(r["goal"]))  # noqa: E731
        pb = {key(r): r["pass"] for r in sb["rows"]}
        pm = {key(r): r["pass"] for r in sm["rows"]}
        common = pb.keys() & pm.keys()
        won = sum(pm[k] and not pb[k] for k in common)
        lost = sum(pb[k] and not pm[k] for k in common)
        fail = tm["fail"] or [float("nan")]
        print(f"\nSame {len(common)} queries: {won} pass only with mining, {lost} only without. Mined paths kept "
              f"at the end: {tm['kept']}; share of the training-scene queries whose plan collided, by round: first "
              f"{fail[0]:.2f}, mean of the last five {sum(fail[-5:]) / len(fail[-5:]):.2f}.\n")


if __name__ == "__main__":
    main(sys.argv[1:])
