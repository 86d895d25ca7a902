"""Standalone HTML reports of training runs and sampled fields.

    python -m analysis.report SOURCE --out report.html [--resolution N --slices K]
    python -m analysis.report RUN --csv history.csv|-     (the metrics history, one row per epoch)

SOURCE is a checkpoint (``ckpt.pt``), a run directory holding one, a directory of runs or a
scan (``OUT/scan.json`` and/or ``OUT/*/ckpt.pt``: one table like the paper's Tables 2 and 3,
the paper's values side by side), a sampled field (``.npz``) or an analytic reference
(e.g. ``btz:M=0.2``).  A report is one HTML file that opens offline: figures are PNGs
embedded as base64 ``data:`` URLs, there is no script, and every string that comes from a
configuration or a file goes through ``html.escape``.

A Lorentzian source shows the validator's verdict and numbers (``analysis.horizon``), G_tt(r)
per time slice with the reference fits, the rubber sheet of G_tt over a spatial slice, the
signature and cross-term maps; a training run adds its curves, its configuration, the
software versions and the command that reproduces it.  A Riemannian run (e.g. robotics)
shows ½·log det G over the plane with unit-cost ellipses of G⁻¹ instead.  With ``--no-analyse``
(what training writes as ``DIR/report.html``) a run report skips the validator and shows the
training probe's G_tt(r) per time slice; ``analysis.horizon`` gives the verdict.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from lorentz.train.files import write_text_atomic
from lorentz.viz.html import page
from lorentz.viz.report import riemannian_sections, run_header, run_page, training_sections

from analysis.field_page import (E, Link, field_report, field_sections, flatten, fmt, generated_note,  # noqa: F401
                                 json_section, software_versions, table, verdict_section)

# ---------------------------------------------------------------- analysis adapter

def analyse_source(source: str, resolution: int | None = None, slices: int | None = None):
    """(result dict of ``analysis.horizon.analyse``, the SampledField it analysed)."""
    from analysis import horizon

    opts = {k: v for k, v in (("resolution", resolution), ("slices", slices)) if v is not None}
    return horizon.analyse_field(source, **opts)


# ---------------------------------------------------------------- single reports

def run_report(ckpt: Path, resolution: int | None = None, slices: int | None = None, analyse: bool = True) -> str:
    """A run's page: with ``analyse`` and a Lorentzian field, the validator's verdict and sections
    in place of the training probe; otherwise the page training writes (``lorentz.viz.report``)."""
    from lorentz.spacetime.report import probe_sections
    from lorentz.train.checkpoint import load_field

    loaded = field, cfg, data = load_field(ckpt)
    if not field.sig.is_lorentzian:
        return run_page(ckpt, riemannian_sections, by="analysis.report", loaded=loaded)
    if not analyse:
        return run_page(ckpt, lambda f, c, p: probe_sections(f, c, p, slices or 5), by="analysis.report", loaded=loaded)
    title, body = run_header(ckpt, field, cfg, data)
    result, sf = analyse_source(str(ckpt), resolution, slices)
    body += verdict_section(result) + field_sections(result, sf)
    body.append(json_section(result))
    body += training_sections(data, ckpt.parent)
    return page(title, body, footer=generated_note("analysis.report"))


# ---------------------------------------------------------------- several runs

def discover_runs(directory: Path) -> list[Path]:
    return sorted(p for p in directory.glob("*/ckpt.pt") if p.is_file())


def run_row(ckpt: Path, validator: dict | None) -> dict:
    from lorentz.train.checkpoint import read_checkpoint

    data = read_checkpoint(ckpt)
    last = next((h for h in reversed(data["history"]) if "separation" in h), data["history"][-1] if data["history"] else {})
    clamp = data["config"].get("field", {}).get("clamp", {})
    return {"tag": ckpt.parent.name, "regime": data["regime"], "epoch": data["epoch"],
            "epochs": data["config"].get("train", {}).get("epochs"), "seed": data["config"].get("train", {}).get("seed"),
            "clamp": clamp, "final": last, "validator": validator,
            "report": (ckpt.parent / "report.html").exists()}


def paper_row(row: dict):
    from lorentz.spacetime.paper import paper_row as lookup

    return lookup(row["regime"], row["clamp"])


def _ours(row: dict) -> tuple:
    v, f = row["validator"] or {}, row["final"]
    g0 = v.get("g_tt_center", f.get("g_tt_center"))
    hs = v.get("horizons")
    rh = (hs[-1] if hs else None) if v else (f.get("horizon_r") if f.get("horizon_r") == f.get("horizon_r") else None)
    sep = f.get("separation")
    return g0, sep, rh, v.get("verdict", "(training probe)"), v.get("genuine_horizon")


def multi_report(directory: Path, analyse: bool = True, resolution: int | None = None,
                 slices: int | None = None) -> str:
    scan_path = directory / "scan.json"
    validators: dict[str, dict | None] = {}
    kind = None
    if scan_path.exists():
        try:
            scan = json.loads(scan_path.read_text())
            kind = scan.get("kind")
            validators = {r["tag"]: r.get("validator") for r in scan.get("rows", [])}
        except (json.JSONDecodeError, AttributeError, KeyError, TypeError):
            raise ValueError(f"{scan_path} is not a readable scan.json") from None
    ckpts = discover_runs(directory)
    if not ckpts:
        raise ValueError(f"{directory} holds no runs (no */ckpt.pt)")
    rows = []
    for ck in ckpts:
        v = validators.get(ck.parent.name)
        if v is None and analyse:
            try:
                v = analyse_source(str(ck), resolution, slices)[0]
            except ValueError as e:  # a Riemannian run, or a damaged checkpoint: say so in its row
                v = {"verdict": f"not analysed: {str(e).splitlines()[0]}"}
        rows.append(run_row(ck, v))
    title = f"runs in {directory.name or directory}" + (f" — {kind} scan" if kind else "")
    body = [f"<h1>{E(title)}</h1>", f"<p class=\"note\">{len(rows)} runs under {E(str(directory))}</p>"]
    decay = [r for r in rows if paper_row(r)[0] == "decay"]
    lc = [r for r in rows if paper_row(r)[0] == "lc"]
    other = [r for r in rows if paper_row(r)[0] is None]
    link = lambda r: Link(f"{r['tag']}/report.html", "report") if r["report"] else "—"  # noqa: E731
    if decay:
        body.append("<h2>Decay scan (paper Table 2: btz3d, L_c = 6, L_f = 0.5)</h2>")
        trs = []
        for r in sorted(decay, key=lambda r: (-r["clamp"]["w"], -r["clamp"]["r_tr"], r["seed"] or 0)):
            p = paper_row(r)[1] or (None,) * 4
            g0, sep, rh, verdict, gen = _ours(r)
            trs.append((r["clamp"]["w"], r["clamp"]["r_tr"], r["seed"], p[0], p[1], p[2], "✓" if p[3] else "",
                        g0, sep, rh, verdict, gen, f"{r['epoch']}/{r['epochs']}", link(r)))
        body.append(table(trs, ("w", "r_tr", "seed", "paper G_tt(0)", "paper sep", "paper r_h", "paper BH",
                                "G_tt(0)", "sep (fresh)", "r_h", "verdict", "genuine", "epochs", "report")))
    if lc:
        body.append("<h2>L_c scan (paper Table 3: schwarzschild4d, r_tr = 0.20, w = 0.01)</h2>")
        trs = []
        for r in sorted(lc, key=lambda r: (r["clamp"]["L_c"], r["seed"] or 0)):
            p = paper_row(r)[1] or (None,) * 3
            g0, sep, rh, verdict, gen = _ours(r)
            trs.append((r["clamp"]["L_c"], r["seed"], p[0], p[1], p[2], g0, rh, sep, verdict, gen,
                        f"{r['epoch']}/{r['epochs']}", link(r)))
        body.append(table(trs, ("L_c", "seed", "paper G_tt(0)", "paper r_h", "paper sep", "G_tt(0)", "r_h",
                                "sep (fresh)", "verdict", "genuine", "epochs", "report")))
    if other:
        body.append("<h2>Other runs</h2>")
        trs = []
        for r in other:
            g0, sep, rh, verdict, gen = _ours(r)
            trs.append((r["tag"], r["regime"], f"{r['epoch']}/{r['epochs']}", r["final"].get("loss"), sep, g0, rh,
                        verdict, link(r)))
        body.append(table(trs, ("run", "regime", "epochs", "loss", "sep", "G_tt(0)", "r_h", "verdict", "report")))
    body.append("<p class=\"note\">Our G_tt(0), r_h and verdict come from the validator (analysis.horizon) when it "
                "ran, otherwise from the training probe; separation is mean outgoing / ingoing cost on fresh paths "
                "at the last epoch. The paper's values are from its Tables 2 and 3.</p>")
    body.append("<h2>Software</h2>" + table(list(software_versions().items()), ("package", "version")))
    body.append("<h2>Reproduce</h2><pre>" + E(f"python -m analysis.report {directory} --out report.html") + "</pre>")
    return page(title, body, footer=generated_note("analysis.report"))


# ---------------------------------------------------------------- the metrics history as CSV

def history_table(history: list[dict]) -> tuple[list[str], list[list[str]]]:
    """(columns, rows) of a run's metrics history: one row per epoch, the union of the keys as
    columns (``epoch`` first, then in order of first appearance); an empty cell where an epoch
    has no value (e.g. between evaluations) or a non-finite one."""
    import math

    columns = list(dict.fromkeys(["epoch"] + [k for h in history for k in h]))
    if not history:
        columns = []

    def cell(v) -> str:
        if v is None:
            return ""
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, np.integer)):
            return str(int(v))
        if isinstance(v, (float, np.floating)):
            return repr(float(v)) if math.isfinite(v) else ""
        return str(v)

    return columns, [[cell(h.get(c)) for c in columns] for h in history]


def history_csv(source: str) -> str:
    """The metrics history of the run at ``source`` (a checkpoint or a run directory) as CSV text."""
    import csv
    import io

    from lorentz.train.checkpoint import read_checkpoint

    p = Path(source)
    ckpt = p / "ckpt.pt" if p.is_dir() else p
    if p.is_dir() and not ckpt.is_file():
        raise ValueError(f"--csv takes one run (a checkpoint or a run directory); {p} holds no ckpt.pt")
    if ckpt.suffix == ".npz" or (not ckpt.exists() and ":" in source):
        raise ValueError(f"--csv takes one run (a checkpoint or a run directory), not {source}")
    columns, rows = history_table(read_checkpoint(ckpt).get("history") or [])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows(rows)
    return buf.getvalue()


# ---------------------------------------------------------------- command line

def write_html(text: str, out: Path) -> Path:
    return write_text_atomic(out, text)


def build(source: str, resolution: int | None = None, slices: int | None = None, analyse: bool = True) -> str:
    p = Path(source)
    if p.is_dir():
        if (p / "ckpt.pt").is_file():
            return run_report(p / "ckpt.pt", resolution, slices, analyse)
        return multi_report(p, analyse, resolution, slices)
    if p.suffix == ".pt" or (p.exists() and p.suffix != ".npz"):
        return run_report(p, resolution, slices, analyse)
    result, sf = analyse_source(source, resolution, slices)
    return field_report(source, result, sf, command=f"python -m analysis.report {source} --out report.html")


def build_parser() -> argparse.ArgumentParser:
    from lorentz.cli import Parser

    p = Parser(prog="python -m analysis.report", description=__doc__.split("\n\n")[0], version=True)
    p.add_argument("source", help="ckpt.pt, a run directory, a directory of runs / a scan, a .npz field or a reference")
    p.add_argument("--out", default=None, help="the HTML file to write")
    p.add_argument("--csv", default=None, metavar="OUT.csv|-", help="write the run's metrics history as CSV (one row "
                   "per epoch, a column per metric, empty where missing); - for standard output")
    p.add_argument("--resolution", type=int, default=None, help="grid nodes per spatial axis for the analysis")
    p.add_argument("--slices", type=int, default=None, help="time slices for the analysis")
    p.add_argument("--no-analyse", action="store_true", help="no validator run: a run report shows the training probe's "
                   "G_tt(r) instead of the verdict, a multi-run report uses scan.json / the probes")
    p.add_argument("--max-memory", default=None, metavar="SIZE", help="refuse a request estimated above SIZE "
                   "(e.g. 8G; default half the available memory)")
    return p


def main(argv=None) -> int:
    from lorentz.cli import guarded

    @guarded
    def run(argv=None) -> int:
        import sys

        args = build_parser().parse_args(argv)
        if args.out is None and args.csv is None:
            raise ValueError("give --out OUT.html, --csv OUT.csv (or -), or both")
        if args.max_memory is not None:
            from lorentz.train.budget import set_budget

            set_budget(args.max_memory)
        if args.csv is not None:
            from lorentz.train.files import require_writable

            text = history_csv(args.source)  # a source that is not a run is refused before anything is written
            if args.csv != "-":
                require_writable(args.csv, "--csv")
        if args.out is not None:
            out = write_html(build(args.source, args.resolution, args.slices, not args.no_analyse), Path(args.out))
            print(f"report {out}", file=sys.stderr if args.csv == "-" else sys.stdout)
        if args.csv == "-":
            sys.stdout.write(text)
        elif args.csv is not None:
            print(f"csv    {write_text_atomic(Path(args.csv), text)}")
        return 0

    return run(argv)


if __name__ == "__main__":
    raise SystemExit(main())
