"""One self-contained HTML page of a zero-shot suite (2D or 6D): the Table 1 layout beside the
paper's numbers, the figure strip (or its panels) embedded as base64 PNG ``data:`` URLs (the page opens
offline, without its directory), the failing cases, the timings, the options and the command.
Every string that comes from a result goes through ``html.escape``."""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path
from typing import Iterable

from robotics.common.suites import Stat, table_rows

E = html.escape

CSS = ("body{font-family:system-ui,sans-serif;margin:0;color:#1b1f24;background:#f6f7f9}"
       "main{max-width:1180px;margin:0 auto;padding:18px 26px 40px;background:#fff}"
       "table{border-collapse:collapse;font-size:.88em;margin:.5em 0}"
       "td,th{border:1px solid #d0d7de;padding:3px 8px}td.num{text-align:right;font-variant-numeric:tabular-nums}"
       "tr.paper td{color:#57606a;font-style:italic}th{background:#f0f3f6}"
       "img{max-width:100%;height:auto;display:block;margin:.4em 0}"
       "pre{background:#f0f3f6;padding:8px;overflow-x:auto;font-size:.82em}")


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "<tr>" + "".join(f"<th>{E(h)}</th>" for h in header) + "</tr>"
    body = []
    for r in rows:
        cls = ' class="paper"' if r[0].startswith("  paper:") else ""
        body.append(f"<tr{cls}><td>{E(r[0].strip())}</td>" + "".join(f'<td class="num">{E(c)}</td>' for c in r[1:])
                    + "</tr>")
    return "<table>" + head + "".join(body) + "</table>"


def _figure(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img src="data:image/png;base64,{data}" alt="{E(path.name)}">'


def _case(r: dict) -> str:
    return f"{r['level']}#{r['index']} (seed {r['seed']})"


def suite_html(result: dict, stats: Iterable[Stat], title: str, directory: Path, command: str) -> str:
    """The page of ``result`` (suite.json's dict); figures are read from ``directory``."""
    agg = result["table"]
    # a statistic no row carries (a result written before it existed) is left out, not shown as dashes
    stats = [st for st in stats if any(math.isfinite(agg[c].get(st.label, math.nan)) for c in agg)]
    header, rows = table_rows(agg, stats, result.get("paper"))
    body = [f"<h1>{E(title)}</h1>",
            f"<p>checkpoint <code>{E(str(result['checkpoint']))}</code>, epoch {int(result['epoch'])}, training scene "
            f"{E(str(result.get('train_scene')))}, suite seed {E(str(result['options'].get('seed')))}</p>",
            "<h2>Table 1</h2>", _table(header, rows),
            '<p>Rows in italics are the paper\'s. "Pass" is judged afterwards by the dense collision check; '
            "the planner never sees collision information.</p>"]
    figures = [directory / f for f in result.get("figures", []) if (directory / f).is_file()]
    strips = [f for f in figures if "_" not in f.stem]  # fig3.png holds the panels fig3_[a-d].png
    figures = strips or figures
    if figures:
        body.append("<h2>Figures</h2>" + "".join(_figure(f) for f in figures))
    failing = [_case(r) for r in result["rows"] if not r["pass"]]
    body.append(f"<h2>Failing cases ({len(failing)} of {len(result['rows'])})</h2>"
                + ("<p>" + E(", ".join(failing)) + "</p>" if failing else "<p>none</p>")
                + "<p>Each case's scene is in <code>scenes/&lt;level&gt;_&lt;index&gt;.json</code>, its row "
                  "(start, goal, costs, times) in <code>suite.json</code>.</p>")
    secs = ", ".join(f"{k} {v:.1f} s" for k, v in result.get("seconds", {}).items())
    body.append(f"<h2>Time</h2><p>{E(secs)}</p>")
    body.append("<h2>Reproduce</h2><pre>" + E(command) + "</pre>")
    body.append("<h2>Options</h2><pre>" + E(json.dumps(result["options"], indent=1, default=str)) + "</pre>")
    return (f"<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{E(title)}</title>"
            f"<style>{CSS}</style></head><body><main>" + "\n".join(body) + "</main></body></html>\n")
