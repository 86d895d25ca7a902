"""DIR/report.html of a sweep: one standalone page made from the results.jsonl lines.

Per cell (grid point): for every numeric metric the mean over its seeds with a 95% bootstrap
interval (``bootstrap_interval``: seeded percentile bootstrap of the mean), the verdict counts
("3 of 5 time_dependent"), and the paper's values where the cell is one of its tables' rows
(``lorentz.spacetime.paper.paper_row``, found from the configuration's clamp).  Plots (matplotlib
``Figure``s, embedded as PNG): separation against each swept key (seeds as points, mean with its
interval), G_tt(r) per seed (the validator's profile, median over time), and the verdict map over the
grid (the last key across, the others down).  Timings are not shown: the page is the same for an
interrupted and an uninterrupted sweep.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import numpy as np

from lorentz.viz.figures import log_scale
from lorentz.viz.html import E, img, write_page

LEVEL = 0.95
BOOTSTRAP = 4000
MAIN = ("separation", "loss")  # training metrics of the main table; the evaluation's metrics follow
MAX_PANELS = 24


def bootstrap_interval(values, level: float = LEVEL, n_boot: int = BOOTSTRAP, seed: int = 0) -> tuple[float, float] | None:
    """The ``level`` percentile-bootstrap interval of the mean of ``values`` (finite ones; a sequence of
    numbers): ``n_boot`` resamples with replacement drawn by ``numpy.random.default_rng(seed)``, the
    (1 − level)/2 and (1 + level)/2 quantiles of their means.  None for fewer than two values."""
    x = np.asarray([v for v in values if v is not None], dtype=np.float64)
    x = x[np.isfinite(x)]
    if len(x) < 2:
        return None
    idx = np.random.default_rng(seed).integers(0, len(x), size=(n_boot, len(x)))
    lo, hi = np.quantile(x[idx].mean(axis=1), [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


def _num(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def cells(lines: list[dict]) -> list[dict]:
    """The lines grouped by grid point, in the lines' order: [{point, lines, done (lines with status
    done), stats {metric: {n, mean, interval, values}}, verdicts {key: Counter}}]; metrics are the
    training summary's and the evaluation's ``metrics``, verdicts the evaluation's ``verdicts``."""
    groups: dict[str, dict] = {}
    for line in lines:
        key = repr(sorted(line["point"].items()))
        groups.setdefault(key, {"point": line["point"], "lines": []})["lines"].append(line)
    out = []
    for g in groups.values():
        done = [ln for ln in g["lines"] if ln["status"] == "done"]
        values: dict[str, list] = {}
        verdicts: dict[str, Counter] = {}
        for ln in done:
            ev = ln.get("evaluation") or {}
            for k, v in list((ln.get("metrics") or {}).items()) + list((ev.get("metrics") or {}).items()):
                if _num(v) is not None:
                    values.setdefault(k, []).append(_num(v))
            for k, v in (ev.get("verdicts") or {}).items():
                verdicts.setdefault(k, Counter())[str(v).lower() if isinstance(v, bool) else str(v)] += 1
        stats = {k: {"n": len(v), "mean": float(np.mean(v)), "interval": bootstrap_interval(v), "values": v}
                 for k, v in values.items()}
        out.append({**g, "done": done, "stats": stats, "verdicts": verdicts})
    return out


def _fmt(v: float | None) -> str:
    return "—" if v is None else f"{v:.4g}"


def _stat_text(s: dict | None) -> str:
    if s is None:
        return "—"
    iv = s["interval"]
    return _fmt(s["mean"]) + (f" [{_fmt(iv[0])}, {_fmt(iv[1])}]" if iv else "") + f" (n={s['n']})"


def verdict_text(counter: Counter, n: int) -> str:
    """``"3 of 5 time_dependent, 2 of 5 g_tt_flip"``, the most frequent first."""
    return ", ".join(f"{k} of {n} {label}" for label, k in counter.most_common())


def _paper(cell: dict) -> str:
    from lorentz.spacetime.paper import TABLES, paper_row

    line = cell["lines"][0]
    clamp = ((line.get("config") or {}).get("field") or {}).get("clamp")
    if not isinstance(clamp, dict):
        return ""
    name, values = paper_row(line["regime"], clamp)
    if values is None:
        return ""
    columns = next(t.columns for t in TABLES if t.name == name)
    return f"Table {name}: " + ", ".join(f"{c} {'—' if v is None else v}" for c, v in zip(columns, values))


def _label(point: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in point.items()) or "(no grid)"


def _tables(cs: list[dict]) -> list[str]:
    every = sorted({k for c in cs for k in c["stats"]})
    evaluated = sorted({k for c in cs for k in c["stats"] if "." in k})
    main = [k for k in MAIN if k in every] + evaluated
    keys = list(cs[0]["point"]) if cs else []
    vkeys = sorted({k for c in cs for k in c["verdicts"]})
    head = "".join(f"<th>{E(k)}</th>" for k in keys) + "<th>seeds done</th>" + "".join(
        f"<th>{E(m)}: mean [95% CI]</th>" for m in main) + "".join(f"<th>{E(v)}</th>" for v in vkeys) + "<th>paper</th>"
    rows = []
    for c in cs:
        cols = "".join(f"<td>{E(str(c['point'][k]))}</td>" for k in keys)
        cols += f"<td class=num>{len(c['done'])} of {len(c['lines'])}</td>"
        cols += "".join(f"<td class=num>{E(_stat_text(c['stats'].get(m)))}</td>" for m in main)
        cols += "".join(f"<td>{E(verdict_text(c['verdicts'].get(v, Counter()), len(c['done'])))}</td>" for v in vkeys)
        rows.append(f"<tr>{cols}<td class=note>{E(_paper(c))}</td></tr>")
    parts = ["<h2>Cells</h2>", f"<table><tr>{head}</tr>{''.join(rows)}</table>"]
    long = "".join(f"<tr><td>{E(_label(c['point']))}</td><td>{E(m)}</td><td class=num>{E(_stat_text(c['stats'].get(m)))}</td>"
                   f"<td class=num>{E(', '.join(_fmt(v) for v in c['stats'][m]['values']))}</td></tr>"
                   for c in cs for m in every if m in c["stats"])
    parts += ["<details><summary>every metric of every cell</summary><table><tr><th>cell</th><th>metric</th>"
              f"<th>mean [95% CI]</th><th>per seed</th></tr>{long}</table></details>"]
    return parts


def _separation_figures(cs: list[dict], keys: list[str]) -> list[str]:
    from matplotlib.figure import Figure

    parts = []
    for key in keys:
        fig = Figure(figsize=(6.4, 3.6))
        ax = fig.add_subplot()
        others = [k for k in keys if k != key]
        series: dict[str, list] = {}
        for c in cs:
            series.setdefault(", ".join(f"{k}={c['point'][k]}" for k in others), []).append(c)
        xs_all = [c["point"][key] for c in cs]
        numeric = all(_num(x) is not None for x in xs_all)
        order = list(dict.fromkeys(map(str, xs_all)))
        for i, (name, group) in enumerate(series.items()):
            xs, mean, lo, hi = [], [], [], []
            for c in group:
                s = c["stats"].get("separation")
                if s is None:
                    continue
                x = float(c["point"][key]) if numeric else order.index(str(c["point"][key]))
                jitter = (np.arange(len(s["values"])) - (len(s["values"]) - 1) / 2) * (0.004 if numeric else 0.04)
                ax.scatter(x + jitter * (abs(x) if numeric and x else 1), s["values"], s=10, alpha=0.5, color=f"C{i % 10}")
                iv = s["interval"] or (s["mean"], s["mean"])
                xs.append(x), mean.append(s["mean"]), lo.append(s["mean"] - iv[0]), hi.append(iv[1] - s["mean"])
            if xs:
                ax.errorbar(xs, mean, yerr=[lo, hi], marker="o", capsize=3, color=f"C{i % 10}", label=name or None)
        if not numeric:
            ax.set_xticks(range(len(order)), order)
        vals = [v for c in cs for v in c["stats"].get("separation", {}).get("values", [])]
        if vals and min(vals) > 0 and max(vals) / min(vals) > 10:
            log_scale(ax, "log")
        ax.set_xlabel(key), ax.set_ylabel("separation (held-out)")
        if len(series) > 1:
            ax.legend(fontsize=7)
        parts.append(img(fig, f"separation against {key}"))
    return parts


def _profile_figure(cs: list[dict]) -> list[str]:
    from matplotlib.figure import Figure

    have = [c for c in cs if any(((ln.get("evaluation") or {}).get("validator") or {}).get("profile") for ln in c["done"])]
    if not have:
        return []
    have = have[:MAX_PANELS]
    ncol = min(4, len(have))
    nrow = math.ceil(len(have) / ncol)
    fig = Figure(figsize=(3.2 * ncol, 2.5 * nrow))
    for i, c in enumerate(have):
        ax = fig.add_subplot(nrow, ncol, i + 1)
        for ln in c["done"]:
            prof = ((ln.get("evaluation") or {}).get("validator") or {}).get("profile") or {}
            r = np.asarray(prof.get("r") or [], dtype=float)
            g = np.asarray([np.nan if v is None else v for v in prof.get("g_tt_over_time") or []], dtype=float)
            if len(r) and len(r) == len(g):
                ax.plot(r, g, lw=1, label=f"seed {ln['seed']}")
        ax.axhline(0, color="k", lw=0.5)
        log_scale(ax, "symlog", linthresh=0.1)
        ax.set_title(_label(c["point"]), fontsize=8)
        ax.tick_params(labelsize=7)
        if i == 0:
            ax.legend(fontsize=6)
    fig.supxlabel("r"), fig.supylabel("G_tt (median over time)")
    return [img(fig, "G_tt(r) per seed")]


def _map_figure(cs: list[dict], keys: list[str]) -> list[str]:
    from matplotlib.figure import Figure

    if not cs:
        return []
    across = keys[-1] if keys else None
    cols = list(dict.fromkeys(str(c["point"][across]) for c in cs)) if across else [""]
    rows = list(dict.fromkeys(", ".join(f"{k}={c['point'][k]}" for k in keys[:-1]) for c in cs))
    with_verdicts = any(c["verdicts"].get("verdict") for c in cs)
    metric = None if with_verdicts else next((m for m in ["suite.pass_rate", "separation"] if any(m in c["stats"] for c in cs)), None)
    labels = sorted({v for c in cs for v in c["verdicts"].get("verdict", {})})
    grid = np.full((len(rows), len(cols)), np.nan)
    fig = Figure(figsize=(1.6 + 1.5 * len(cols), 0.9 + 0.55 * len(rows)))
    ax = fig.add_subplot()
    for c in cs:
        i = rows.index(", ".join(f"{k}={c['point'][k]}" for k in keys[:-1]))
        j = cols.index(str(c["point"][across])) if across else 0
        n = len(c["done"])
        if with_verdicts and c["verdicts"].get("verdict"):
            top, k = c["verdicts"]["verdict"].most_common(1)[0]
            grid[i, j] = labels.index(top)
            genuine = c["verdicts"].get("genuine_horizon", Counter()).get("true", 0)
            text = f"{k}/{n} {top}\ngenuine {genuine}/{n}"
        elif metric and metric in c["stats"]:
            grid[i, j] = c["stats"][metric]["mean"]
            text = f"{metric}\n{_fmt(c['stats'][metric]['mean'])} (n={n})"
        else:
            text = f"n={n}"
        ax.text(j, i, text, ha="center", va="center", fontsize=7)
    cmap = "tab20" if with_verdicts else "viridis"
    ax.imshow(grid, cmap=cmap, vmin=0 if with_verdicts else None, vmax=19 if with_verdicts else None, aspect="auto",
              alpha=0.45)
    ax.set_xticks(range(len(cols)), [f"{across}={c}" for c in cols] if across else cols, fontsize=7)
    ax.set_yticks(range(len(rows)), rows, fontsize=7)
    title = "most frequent verdict per cell" if with_verdicts else (f"mean {metric}" if metric else "")
    ax.set_title(title, fontsize=9)
    return [img(fig, "verdict map")]


def write_report(path: str | Path, sweep: dict, lines: list[dict]) -> Path:
    """Write the sweep's page to ``path`` from its definition (sweep.json's dict) and its results.jsonl
    lines; returns the path."""
    cs = cells(lines)
    keys = list(sweep.get("grid") or {})
    done = sum(ln["status"] == "done" for ln in lines)
    failed = [ln for ln in lines if ln["status"] == "failed"]
    grid = "; ".join(k + " ∈ {" + ", ".join(map(str, v)) + "}" for k, v in (sweep.get("grid") or {}).items())
    named = f" (named grid {sweep['name']})" if sweep.get("name") else ""
    fixed = ", ".join(list(sweep.get("fixed", [])) + list(sweep.get("sets", []))) or "nothing else"
    head = (f"<h1>Sweep of {E(sweep['regime'])}</h1><p>{E(grid or 'no grid')} × seeds "
            f"{E(', '.join(map(str, sweep.get('seeds', []))))}{E(named)}; fixed: {E(fixed)}; "
            f"{done} of {len(lines)} tasks done, {len(failed)} failed.</p>"
            f"<p class=note>Intervals: {int(LEVEL * 100)}% percentile bootstrap of the mean over seeds "
            f"({BOOTSTRAP} resamples, seed 0); none for fewer than two seeds.</p>")
    parts = [head] + _tables(cs)
    if failed:
        parts += ["<h2>Failed tasks</h2><ul>" + "".join(f"<li><code>{E(ln['tag'])}</code>: {E(str(ln['error']))}</li>"
                                                      for ln in failed) + "</ul>"]
    if any("separation" in c["stats"] for c in cs) and keys:
        parts += ["<h2>Separation against each swept key</h2>"] + _separation_figures(cs, keys)
    prof = _profile_figure(cs)
    if prof:
        parts += ["<h2>G_tt(r) per seed</h2><p class=note>The validator's radial profile about the grid origin, "
                  "median over its time slices; symmetric-log axis.</p>"] + prof
    parts += ["<h2>Verdict map</h2>"] + _map_figure(cs, keys)
    return write_page(path, f"sweep {sweep['regime']}", parts, footer="lorentz sweep: results.jsonl holds every value shown")
