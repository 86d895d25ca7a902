"""Every speed target of issue 14, measured in one sitting, printed and written to reports/benchmarks.md.

    python benchmarks/run_all.py [--out reports/benchmarks.md] [--ckpt2d CKPT] [--skip NAME,…]
    python benchmarks/run_all.py --render reports/benchmarks.json     (the report again from a run's saved figures)

Runs, each as its own process on one torch thread (7–12 minutes on the project's 2-core machine):
  cli        benchmarks/bench_cli.py                 every --help ≤ 0.5 s
  main       benchmarks/bench_main_job.py            train btz3d 400 epochs + validator ≤ 40 s, ≤ 1.5× pure steps
  4d         benchmarks/bench_main_job.py --regime schwarzschild4d --train-only      400 epochs ≤ 90 s
  floor      benchmarks/bench_floor.py               each training step within 2× of its FLOP floor
  planar2d   benchmarks/bench_planar2d.py [CKPT]     query ≤ 100 ms median, 90-scene suite ≤ 30 s
Each figure sits beside the baseline it was measured against in the same run (the pure training
steps, the bare interpreter, the oracle planner, the FLOP floor at this machine's measured rates).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def run(name: str, args: list[str], tmp: Path) -> tuple[dict | None, str, float]:
    """(its JSON, its printed output, seconds) of one benchmark script."""
    out = tmp / f"{name}.json"
    cmd = [sys.executable, str(HERE / args[0]), *args[1:], "--json", str(out)]
    print(f"== {name}: {' '.join(['python', 'benchmarks/' + args[0], *args[1:]])}", flush=True)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env={**os.environ, "OMP_NUM_THREADS": "1"})
    dt = time.perf_counter() - t0
    print(res.stdout, end="", flush=True)
    if res.returncode != 0:
        print(f"   failed: {(res.stderr.strip().splitlines() or ['?'])[-1]}", flush=True)
        return None, res.stdout, dt
    return json.loads(out.read_text()), res.stdout, dt


def status(ok: bool | str | None) -> str:
    """met / **not met** for a target, a remark as it is, — for a breakdown row."""
    if isinstance(ok, str):
        return ok
    return "—" if ok is None else ("met" if ok else "**not met**")


def rows_for(name: str, r: dict) -> list[tuple[str, str, str, str, bool | str | None]]:
    """(figure, measured, baseline in the same run, target, met) rows of one benchmark's JSON."""
    if name == "cli":
        worst = max(r["seconds"], key=r["seconds"].get)
        return [(f"`{k}`", f"{v:.2f} s", f"{v / r['interpreter']:.1f}× `python -c pass` ({r['interpreter']:.2f} s)",
                 "≤ 0.5 s", v <= 0.5) for k, v in r["seconds"].items()] + [
            ("slowest --help", f"{r['seconds'][worst]:.2f} s (`{worst}`)", "", "≤ 0.5 s", r["met"])]
    if name == "main":
        s = r["seconds"]
        return [("main job: train btz3d (recording, report) + validator", f"{r['job']:.1f} s",
                 f"{r['ratio']:.2f}× its pure steps ({s['pure steps']:.1f} s)", "≤ 40 s and ≤ 1.5×", main_status(r)),
                ("  train", f"{s['train']:.1f} s", f"{s['train'] / s['pure steps']:.2f}×", "", None),
                ("  of which evaluation, checkpoints, start-up",
                 f"{r['breakdown']['evaluation, checkpoints, start-up']:.1f} s", "", "", None),
                ("  of which recording + report.html", f"{r['breakdown']['recording + report.html']:.1f} s", "", "", None),
                ("  validator (--html)", f"{s['validator']:.1f} s", f"{s['validator'] / s['pure steps']:.2f}×", "", None)] + (
                [("  floor: the pure steps + `import torch` in each of the two processes",
                  f"{s['pure steps'] + 2 * s['import torch (one process)']:.1f} s",
                  f"{(s['pure steps'] + 2 * s['import torch (one process)']) / s['pure steps']:.2f}× "
                  f"(`import torch` {s['import torch (one process)']:.2f} s)", "", None)]
                if "import torch (one process)" in s else [])
    if name == "4d":
        s = r["seconds"]
        return [("schwarzschild4d, 400 epochs (recording, report)", f"{s['train']:.1f} s",
                 f"{s['train'] / s['pure steps']:.2f}× its pure steps ({s['pure steps']:.1f} s)", "≤ 90 s",
                 s["train"] <= 90.0)]
    if name == "floor":
        out = []
        for v in r.get("regimes", []):
            st = v["step"]
            meas, floor = 1e3 * st["measured_real_s"], 1e3 * st["floor_s"]
            if st.get("rounds"):  # the verdict from the interleaved rounds (rates and step in the same minute)
                med = st["ratio_rounds_median"]
                out.append((f"{v['regime']}: one training step", f"{meas:.1f} ms",
                            f"{med:.2f}× its floor, median of {len(st['rounds'])} interleaved rounds "
                            f"[{st['ratio_rounds_min']:.2f}, {st['ratio_rounds_max']:.2f}] (FLOPs at this machine's "
                            f"rates re-measured each round; {meas / floor:.1f}× the rates measured once, {floor:.1f} ms)",
                            "≤ 2× floor", med <= 2.0 or kernel_bound(v)))
                bound = None if med <= 2.0 else torch_kernel_bound(v)  # where it is not met: how far torch's kernels go
                if bound is not None:
                    out.append((f"  {v['regime']}: with every piece but the CNN and MLP head at its floor",
                                f"{1e3 * bound[0]:.1f} ms", f"{bound[2]:.2f}× its floor as the rounds read it "
                                f"({bound[0] / st['floor_s']:.2f}× in the single measurement, where the whole step is "
                                f"{meas / floor:.2f}×; the CNN and head as measured, torch's convolution and matmul "
                                f"kernels: {1e3 * bound[1]:.1f} ms)", "", None))
            else:
                out.append((f"{v['regime']}: one training step", f"{meas:.1f} ms",
                            f"{meas / floor:.1f}× its floor {floor:.1f} ms (FLOPs at this machine's measured rates)",
                            "≤ 2× floor", meas <= 2 * floor))
        return out
    if name == "planar2d":
        q, s = r["query_ms"], r["suite"]
        rows = [("2D query (raster, encoder, edge costs, search), median", f"{q['learned']:.1f} ms",
                 f"{q['learned'] / q['oracle']:.2f}× the oracle planner ({q['oracle']:.1f} ms)", "≤ 100 ms",
                 q["learned"] <= 100.0)]
        if s:
            w = r.get("suite_workers") or s
            rows.append(("2D suite, 90 scenes (refinement on), --workers 2", f"{w['suite_seconds']:.1f} s",
                         f"pass {w['pass_rate']:.0f}%, after refinement {w['pass_refined']:.0f}%; the same rows as "
                         f"one process", "≤ 30 s", w["suite_seconds"] <= 30.0))
            rows.append(("  in one process", f"{s['suite_seconds']:.1f} s",
                         f"{s['suite_seconds'] / w['suite_seconds']:.2f}× the two workers'", "≤ 30 s",
                         s["suite_seconds"] <= 30.0))
        return rows
    return []


def main_status(r: dict) -> bool | str:
    """The main job's verdict; where the ratio cannot be met, why: its bound (the pure steps, an ``import torch`` in
    each of the job's two processes, and the validator's own work: its wall time less its ``import torch``)."""
    s = r["seconds"]
    if r["met"] or "import torch (one process)" not in s:
        return r["met"]
    base = s["pure steps"]
    bound = (base + s["import torch (one process)"] + s["validator"]) / base
    seconds = "met" if r["job"] <= 40.0 else "**not met**"
    if bound <= 1.5:
        return f"≤ 40 s {seconds}; ≤ 1.5× **not met**"
    return (f"≤ 40 s {seconds}; ≤ 1.5× cannot be met with this validator: the pure steps, two `import torch` and the "
            f"validator's own work alone are {bound:.2f}×")


def torch_kernel_bound(v: dict) -> tuple[float, float, float] | None:
    """(seconds, of which the CNN and head as measured, its ratio to the floor) of a step whose every other component
    ran at its floor.  The ratio is scaled as the verdict is read: by the interleaved rounds' median over the ratio
    of the single measurement the components come from."""
    rows, st = v.get("rows") or [], v["step"]
    if not rows:
        return None
    kept = sum(r["measured_s"] for r in rows if r["component"] in ("encoder", "head"))
    rest = sum(r["floor_s"] for r in rows if r["component"] not in ("encoder", "head"))
    ratio = (kept + rest) / st["floor_s"]
    if st.get("ratio_rounds_median"):
        ratio *= st["ratio_rounds_median"] / (st["measured_real_s"] / st["floor_s"])
    return kept + rest, kept, ratio


def kernel_bound(v: dict) -> bool | str:
    """A remark where the step cannot come within 2× of its floor while torch's own kernels run the CNN and head."""
    bound = torch_kernel_bound(v)
    if bound is None or bound[2] <= 2.0:
        return False
    return (f"cannot be met with torch's convolution and matmul kernels at these shapes: the CNN and head as measured "
            f"and everything else at its floor make {bound[2]:.2f}× (**not met**)")


def floor_rows(results: dict) -> list[tuple[str, str, str, str, bool | str | None]]:
    """Whether the 4D target is reachable here at all: 400 × the 4D step's FLOP floor (from the
    floor benchmark of the same sitting) against the ≤ 90 s target."""
    floor, d4 = results.get("floor"), results.get("4d")
    v = next((v for v in (floor or {}).get("regimes", []) if v["regime"] == "schwarzschild4d"), None)
    if v is None or not d4:
        return []
    epochs = int(d4.get("epochs", 400))
    need = epochs * v["step"]["floor_s"]
    return [(f"  schwarzschild4d: {epochs} × its step's FLOP floor", f"{need:.1f} s",
             "the steps alone at this machine's measured conv/matmul rates (floor benchmark)", "≤ 90 s",
             "reachable" if need <= 90.0 else "below the floor here: the target cannot be met on this machine")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "reports" / "benchmarks.md"), help="the markdown report to write")
    ap.add_argument("--ckpt2d", default=None, help="a planar2d checkpoint for the 2D figures (default: train one)")
    ap.add_argument("--skip", default="", help="comma-separated benchmarks to leave out (cli, main, 4d, floor, planar2d)")
    ap.add_argument("--render", default=None, metavar="JSON", help="run nothing: rewrite --out from the JSON a run "
                    "saved beside its report (reports/benchmarks.json)")
    args = ap.parse_args()
    plan = {"cli": ["bench_cli.py"], "main": ["bench_main_job.py"],
            "4d": ["bench_main_job.py", "--regime", "schwarzschild4d", "--train-only"],
            "floor": ["bench_floor.py"],
            "planar2d": ["bench_planar2d.py", *([args.ckpt2d] if args.ckpt2d else [])]}
    skip = {s for s in args.skip.split(",") if s}
    unknown = skip - set(plan)
    if unknown:
        raise SystemExit(f"error: unknown benchmark(s) {', '.join(sorted(unknown))}; known: {', '.join(plan)}")
    if args.render:
        saved = json.loads(Path(args.render).read_text())
        write_report(args.out, saved["results"], saved["outputs"], saved["seconds"], saved["when"], saved["failed"])
        return
    results, outputs, seconds = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, cmd in plan.items():
            if name in skip:
                continue
            results[name], outputs[name], seconds[name] = run(name, cmd, Path(tmp))
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    failed = [n for n in plan if n not in skip and results.get(n) is None]
    raw = Path(args.out).with_suffix(".json")
    raw.parent.mkdir(parents=True, exist_ok=True)
    raw.write_text(json.dumps({"when": when, "results": results, "outputs": outputs, "seconds": seconds,
                               "failed": failed}, indent=1, allow_nan=False) + "\n")
    write_report(args.out, results, outputs, seconds, when, failed)
    print(f"wrote {args.out} (and every benchmark's JSON: {raw})")


def write_report(out: str, results: dict, outputs: dict, seconds: dict, when: str, failed: list[str]) -> None:
    """The markdown report from the benchmarks' JSON and printed outputs."""
    table = [row for name, r in results.items() if r for row in rows_for(name, r)]
    at = next((i + 1 for i, row in enumerate(table) if row[0].startswith("schwarzschild4d, ")), len(table))
    table[at:at] = floor_rows(results)
    lines = ["# Benchmarks", "",
             f"Written by `python benchmarks/run_all.py` on {when}: {platform.machine()}, {os.cpu_count()} CPU cores "
             "(shared), one torch thread per process. Every ratio is against a baseline measured in the same run.", "",
             "| figure | measured | against (same run) | target | status |", "|---|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} | {status(e)} |" for a, b, c, d, e in table]
    if failed:
        lines += ["", "Failed to run: " + ", ".join(failed) + "."]
    lines += ["", "## Output of each benchmark", ""]
    for name, text in outputs.items():
        lines += [f"### {name} ({seconds[name]:.0f} s)", "", "```", text.rstrip(), "```", ""]
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text("\n".join(lines) + "\n")

if __name__ == "__main__":
    main()
