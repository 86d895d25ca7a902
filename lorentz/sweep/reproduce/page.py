"""DIR/index.html and DIR/paper.json of a reproduction, made from its task directories.

The plan comes from DIR/reproduce.json; each sweep's lines are rebuilt from its task directories
(``lorentz.sweep.engine.result_line``: a task without a finished result of this configuration is
"pending"), so the page can be written while the reproduction runs.  Each part's table function
(``PaperPart.table``) turns the cells' finished lines into tables of per-seed values; here every
``{"values": […]}`` entry gets its mean and its 95% bootstrap interval
(``lorentz.sweep.report.bootstrap_interval``, the sweep report's), and a row with fewer finished
seeds than planned says so ("2 of 5 seeds done").  Wall times: per sweep the sum of its tasks'
seconds, its longest task, and its own wall time summed over the sittings (reproduce.json), with the
split across a Ray cluster (the tasks are independent: their measured seconds scheduled longest first
onto the least-loaded CPU).
"""

from __future__ import annotations

import heapq
import math
import shutil
from datetime import datetime, timezone
from pathlib import Path

from lorentz.sweep.report import BOOTSTRAP, LEVEL, bootstrap_interval
from lorentz.viz.figures import log_scale
from lorentz.viz.html import E, img, write_page
from lorentz.train.files import strict_json, write_text_atomic
from lorentz.train.regime import load_object
from lorentz.train.reproduction import PaperPart

PAPER_FORMAT = "lorentz-paper"
CLUSTER_CPUS = (2, 8, 32)


def fmt(v: float | None) -> str:
    """A number with four significant digits ("—" for None)."""
    return "—" if v is None else f"{v:.4g}"


def collect(part: PaperPart, out: Path, seeds: tuple[int, ...], runs: dict) -> tuple[list[dict], list[dict]]:
    """(cells, sweeps) of ``part``: its cells in the format of ``lorentz.train.reproduction`` and per sweep
    its counts and timings (tasks, done, failed, pending, task seconds, longest task, wall seconds over
    the sittings, sittings)."""
    from lorentz.sweep.engine import result_line, task_specs
    from lorentz.sweep.reproduce.plan import planned_tasks, sweep_dir

    cells, sweeps = [], []
    for sw in part.sweeps:
        engine_sweep, tasks, configs = planned_tasks(sw, out, seeds)
        lines = [result_line(s, {}) for s in task_specs(engine_sweep, tasks, configs, sweep_dir(out, sw))]
        groups: dict[str, dict] = {}
        for ln in lines:
            cell = groups.setdefault(repr(sorted(ln["point"].items())), {
                "sweep": sw.name, "label": sw.label, "regime": sw.regime, "point": ln["point"], "config": ln["config"],
                "planned": [], "lines": []})
            cell["planned"].append(ln["seed"])
            if ln["status"] == "done":
                cell["lines"].append(ln)
        cells += list(groups.values())
        seconds = [float((ln.get("timings") or {}).get("task_seconds") or 0.0) for ln in lines if ln["status"] == "done"]
        sittings = runs.get(sw.name, [])
        sweeps.append({"name": sw.name, "regime": sw.regime, "label": sw.label, "tasks": len(lines),
                       "done": sum(ln["status"] == "done" for ln in lines),
                       "failed": sum(ln["status"] == "failed" for ln in lines),
                       "pending": sum(ln["status"] == "pending" for ln in lines),
                       "task_seconds": sum(seconds), "longest_task_seconds": max(seconds, default=None),
                       "task_durations": seconds,
                       "wall_seconds": sum(float(r.get("seconds") or 0.0) for r in sittings), "sittings": len(sittings),
                       "untimed_sittings": sum(r.get("seconds") is None for r in sittings)})
    return cells, sweeps


def summarise(entry: dict | None) -> dict | None:
    """An entry with its statistics: a ``values`` entry gains n, mean and interval (None below two values)."""
    if entry is None or "values" not in entry:
        return entry
    values = [float(v) for v in entry["values"] if v is not None and math.isfinite(float(v))]
    mean = sum(values) / len(values) if values else None
    return {**entry, "values": values, "n": len(values), "mean": mean, "interval": bootstrap_interval(values)}


def entry_text(entry: dict | None) -> str:
    """How an entry reads on the page."""
    if entry is None:
        return "—"
    if "values" in entry:
        if not entry["n"]:
            return "—"
        iv = entry["interval"]
        return fmt(entry["mean"]) + (f" [{fmt(iv[0])}, {fmt(iv[1])}]" if iv else f" ({entry['n']} seed)")
    if "counts" in entry:
        n = entry["n"]
        text = ", ".join(f"{k} of {n} {label}" for label, k in entry["counts"].items())
        flags = entry.get("flags") or {}
        return text + ("; " + ", ".join(f"{k} {label}" for label, k in flags.items()) if flags else "")
    if "value" in entry:
        return fmt(entry["value"])
    return str(entry.get("text", "—"))


def seeds_text(row: dict) -> str:
    """"5 of 5", or "2 of 5 seeds done" when a row has fewer finished seeds than planned."""
    if "planned" not in row:
        return ""
    done, planned = row.get("done", 0), row["planned"]
    return f"{done} of {planned}" if done >= planned else f"{done} of {planned} seeds done"


def table_html(table: dict) -> str:
    """One table: the rows' label, seeds and entries; the paper's rows in italics."""
    head = "<tr><th></th><th>seeds</th>" + "".join(f"<th>{E(c)}</th>" for c in table["columns"]) + "</tr>"
    rows = []
    for row in table["rows"]:
        cls = ' class="paper"' if row.get("kind") == "paper" else ""
        seeds = seeds_text(row)
        mark = "<b>" + E(seeds) + "</b>" if seeds.endswith("done") else E(seeds)
        cells = "".join(f"<td class=num>{E(entry_text(e))}</td>" for e in row["cells"])
        rows.append(f"<tr{cls}><td>{E(row['label'])}</td><td class=num>{mark}</td>{cells}</tr>")
    title = f"<h3>{E(table['title'])}</h3>" if table.get("title") else ""
    note = f"<p class=note>{E(table['note'])}</p>" if table.get("note") else ""
    return f"{title}<table>{head}{''.join(rows)}</table>{note}"


def table_figure(table: dict) -> str:
    """The table's plot (``plot``: one row across the columns, or one column down the rows): the mean with
    its interval, every seed as a point, the paper's values where the table has them."""
    spec = table.get("plot")
    if not spec:
        return ""
    from matplotlib.figure import Figure

    if "row" in spec:
        row = next((r for r in table["rows"] if r["label"] == spec["row"]), None)
        paper = next((r for r in table["rows"] if r["label"] == f"paper: {spec['row']}"), None)
        labels, entries = table["columns"], row["cells"] if row else []
        papers = paper["cells"] if paper else []
        name = spec["row"]
    else:
        col = table["columns"].index(spec["column"]) if spec["column"] in table["columns"] else None
        pcol = next((i for i, c in enumerate(table["columns"]) if c.startswith("paper:") and "sep" in c), None)
        rows = [r for r in table["rows"] if r.get("kind") != "paper"]
        labels = [r["label"] for r in rows]
        entries = [r["cells"][col] for r in rows] if col is not None else []
        papers = [r["cells"][pcol] for r in rows] if pcol is not None else []
        name = spec["column"]
    if not any(e and e.get("n") for e in entries):
        return ""
    fig = Figure(figsize=(max(5.0, 0.42 * len(labels) + 2), 3.4))
    ax = fig.add_subplot()
    for i, e in enumerate(entries):
        if not e or not e.get("n"):
            continue
        ax.scatter([i] * e["n"], e["values"], s=10, alpha=0.5, color="C0")
        lo, hi = e["interval"] or (e["mean"], e["mean"])
        ax.errorbar([i], [e["mean"]], yerr=[[e["mean"] - lo], [hi - e["mean"]]], marker="o", capsize=3, color="C0")
    px = [(i, p["value"]) for i, p in enumerate(papers) if p and "value" in p]
    if px:
        ax.scatter(*zip(*px), marker="x", color="C3", label="paper", zorder=3)
        ax.legend(fontsize=7)
    if spec.get("log"):
        log_scale(ax, "log")
    ax.set_xticks(range(len(labels)), labels, rotation=60 if len(labels) > 8 else 0, ha="right" if len(labels) > 8
                  else "center", fontsize=7)
    ax.set_ylabel(name)
    return img(fig, f"{name}: mean over seeds with its interval")


def _duration(seconds: float | None) -> str:
    if seconds is None:
        return "—"
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min" if seconds < 7200 else f"{seconds / 3600:.2f} h"


def cluster_estimate(sweeps: list[dict], cpus: int) -> float | None:
    """Wall seconds of ``sweeps`` on a Ray cluster of ``cpus`` CPUs, one task per CPU: the measured task
    seconds (a planned task not yet done counts as its sweep's mean) scheduled longest first onto the
    least-loaded CPU (LPT, within 4/3 of the best schedule); None before any task has finished.  Tasks
    are taken as independent: a 6D sweep's pools, built by whichever task comes first, are in its
    longest task."""
    durations = []
    for s in sweeps:
        measured = [float(x) for x in s.get("task_durations") or []]
        if measured:
            durations += measured + [sum(measured) / len(measured)] * max(0, s["tasks"] - len(measured))
    if not durations:
        return None
    loads = [0.0] * cpus
    for d in sorted(durations, reverse=True):
        heapq.heapreplace(loads, loads[0] + d)
    return max(loads)


TIMING_COLUMNS = ("part", "sweep", "tasks done / planned", "sum of task seconds", "longest task",
                  "sweep wall time (sittings)") + tuple(f"Ray, {c} CPUs" for c in CLUSTER_CPUS)


def timing_rows(parts: list[dict]) -> list[list[str]]:
    """One row of ``TIMING_COLUMNS`` per sweep and one per part ("all").  A sitting killed outright has no
    wall time: its sweep's wall time reads "≥ …" and counts it as "1 untimed"."""
    rows = []
    for p in parts:
        for s in p["sweeps"] + [None]:
            group = p["sweeps"] if s is None else [s]
            wall = _duration(sum(x["wall_seconds"] for x in group))
            untimed = sum(x.get("untimed_sittings", 0) for x in group)
            sittings = f"{sum(x['sittings'] for x in group)}" + (f", {untimed} untimed" if untimed else "")
            rows.append([p["key"], "all" if s is None else s["name"],
                         f"{sum(x['done'] for x in group)} / {sum(x['tasks'] for x in group)}",
                         _duration(sum(x["task_seconds"] for x in group)),
                         _duration(max((x["longest_task_seconds"] or 0 for x in group), default=0) or None),
                         ("≥ " if untimed else "") + f"{wall} ({sittings})"]
                        + [_duration(cluster_estimate(group, c)) for c in CLUSTER_CPUS])
    return rows


def timings_note(parts: list[dict]) -> str:
    """What the wall-time table's columns mean, and the whole reproduction's Ray split."""
    every = [s for p in parts for s in p["sweeps"]]
    line = ", ".join(f"{c} CPUs ≈ {_duration(cluster_estimate(every, c))}" for c in CLUSTER_CPUS)
    return ("Sum of task seconds: each task's own time (training and evaluation). Sweep wall time: the driver's, "
            "summed over the sittings of a resumed run. The tasks are independent, so on a Ray cluster (--backend ray "
            "--address …) the Ray columns schedule the measured task seconds longest first onto the least-loaded CPU "
            f"(a sweep alone, then its part); the whole reproduction as one pool of tasks: {line}.")


def timings_html(parts: list[dict]) -> str:
    """The wall-time table of every sweep and part, and the Ray split."""
    head = "<tr>" + "".join(f"<th>{E(c)}</th>" for c in TIMING_COLUMNS) + "</tr>"
    rows = "".join("<tr>" + "".join(f"<td{' class=num' if i > 1 else ''}>{E(v)}</td>" for i, v in enumerate(r))
                   + "</tr>" for r in timing_rows(parts))
    return f"<h2>Wall time</h2><table>{head}{rows}</table><p class=note>{E(timings_note(parts))}</p>"


def _md_row(cells: list[str]) -> str:
    return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"


def summary_markdown(paper: dict) -> str:
    """summary.md: the page's tables and wall times as Markdown, for the README and for diffs."""
    done = sum(s["done"] for p in paper["parts"] for s in p["sweeps"])
    tasks = sum(s["tasks"] for p in paper["parts"] for s in p["sweeps"])
    lines = ["# The paper, reproduced over seeds", "",
             f"Written by `python -m lorentz reproduce` ({paper['written']}): seeds "
             f"{', '.join(map(str, paper['seeds']))}; {done} of {tasks} tasks done. Each value is the mean over the "
             f"finished training seeds with its {int(LEVEL * 100)}% percentile bootstrap interval of the mean "
             f"([low, high]; {BOOTSTRAP} resamples); rows starting \"paper:\" are the paper's.", ""]
    for p in paper["parts"]:
        lines += [f"## {p['title']}", ""] + ([p["note"], ""] if p.get("note") else [])
        for t in p["tables"]:
            lines += [f"### {t['title']}", ""] if t.get("title") else []
            lines += [_md_row(["", "seeds", *t["columns"]]), _md_row(["---"] * (len(t["columns"]) + 2))]
            lines += [_md_row([r["label"], seeds_text(r), *(entry_text(e) for e in r["cells"])]) for r in t["rows"]]
            lines += ["", t["note"], ""] if t.get("note") else [""]
    lines += ["## Wall time", "", _md_row(list(TIMING_COLUMNS)), _md_row(["---"] * len(TIMING_COLUMNS))]
    lines += [_md_row(r) for r in timing_rows(paper["parts"])] + ["", timings_note(paper["parts"]), ""]
    return "\n".join(lines)


def build_paper(out: Path, parts: list[PaperPart], seeds: tuple[int, ...], runs: dict) -> dict:
    """paper.json's dict: per part its sweeps (counts, timings) and its tables with the statistics."""
    result = []
    for part in parts:
        cells, sweeps = collect(part, out, seeds, runs)
        tables = load_object(part.table)(cells)
        for t in tables:
            t["rows"] = [{**r, "cells": [summarise(e) for e in r["cells"]]} for r in t["rows"]]
        result.append({"key": part.key, "title": part.title, "note": part.note, "sweeps": sweeps, "tables": tables})
    return {"format": PAPER_FORMAT, "version": 1, "seeds": list(seeds),
            "written": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "bootstrap": {"level": LEVEL, "resamples": BOOTSTRAP, "seed": 0, "of": "the mean over seeds"},
            "parts": result}


def page_parts(paper: dict) -> list[str]:
    """The page's body: a header, each part's tables and plots, the wall times."""
    done = sum(s["done"] for p in paper["parts"] for s in p["sweeps"])
    tasks = sum(s["tasks"] for p in paper["parts"] for s in p["sweeps"])
    body = [f"<h1>The paper, reproduced over seeds</h1><p>Seeds {E(', '.join(map(str, paper['seeds'])))}; "
            f"{done} of {tasks} tasks done (written {E(paper['written'])}).</p><p class=note>Each value is the mean over "
            f"the finished training seeds with its {int(LEVEL * 100)}% percentile bootstrap interval of the mean "
            f"([low, high]; {BOOTSTRAP} resamples, seed 0; none for one seed). Rows in italics are the paper's. "
            "A row with fewer finished seeds than planned says so in bold.</p>"]
    for p in paper["parts"]:
        body.append(f"<h2>{E(p['title'])} <span class=note>(part {E(p['key'])})</span></h2>")
        if p.get("note"):
            body.append(f"<p class=note>{E(p['note'])}</p>")
        for t in p["tables"]:
            body += [table_html(t), table_figure(t)]
    body.append(timings_html(paper["parts"]))
    return body


def write_paper(out: str | Path, publish: str | Path | None = None) -> dict:
    """Write OUT/index.html, OUT/paper.json and OUT/summary.md from the plan in OUT/reproduce.json and the task
    directories; with ``publish``, copy the three there.  Returns {html, json,
    published, paper}."""
    from lorentz.sweep.reproduce.plan import STATE, plan_from_json, read_state

    out = Path(out)
    state = read_state(out)
    if state is None:
        raise FileNotFoundError(f"{out / STATE} not found: no reproduction was started in {out}")
    parts, seeds = plan_from_json(state)
    paper = build_paper(out, parts, seeds, state.get("runs") or {})
    html = write_page(out / "index.html", "lorentz: the paper over seeds", page_parts(paper),
                      footer="python -m lorentz reproduce: paper.json holds every value shown")
    write_text_atomic(out / "paper.json", strict_json(paper) + "\n")
    write_text_atomic(out / "summary.md", summary_markdown(paper))
    done = {"html": html, "json": out / "paper.json", "published": None, "paper": paper}
    if publish is not None:
        to = Path(publish)
        to.mkdir(parents=True, exist_ok=True)
        for name in ("index.html", "paper.json", "summary.md"):
            shutil.copyfile(out / name, to / name)
        done["published"] = to
    return done
