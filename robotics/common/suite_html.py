"""One self-contained HTML page of a zero-shot suite (2D or 6D): the Table 1 layout beside the
paper's numbers, the figure strip (or its panels) embedded as base64 PNG ``data:`` URLs (the page opens
offline, without its directory), the failing cases, the timings, the options and the command.
Every string that comes from a result goes through ``html.escape``."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Iterable

from lorentz.viz.html import E, img_file, page, write_page

from robotics.common.suite_tables import table_rows


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "<tr>" + "".join(f"<th>{E(h)}</th>" for h in header) + "</tr>"
    body = []
    for r in rows:
        cls = ' class="paper"' if r[0].startswith("  paper:") else ""
        body.append(f"<tr{cls}><td>{E(r[0].strip())}</td>" + "".join(f'<td class="num">{E(c)}</td>' for c in r[1:])
                    + "</tr>")
    return "<table>" + head + "".join(body) + "</table>"


def _case(r: dict) -> str:
    return f"{r['level']}#{r['index']} (seed {r['seed']})"


def suite_body(result: dict, stats: Iterable[Any], title: str, directory: Path, command: str) -> list[str]:
    """The body parts of the page of ``result`` (suite.json's dict); figures are read from ``directory``."""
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
        body.append("<h2>Figures</h2>" + "".join(img_file(f) for f in figures))
    failing = [_case(r) for r in result["rows"] if not r["pass"]]
    body.append(f"<h2>Failing cases ({len(failing)} of {len(result['rows'])})</h2>"
                + ("<p>" + E(", ".join(failing)) + "</p>" if failing else "<p>none</p>")
                + "<p>Each case's scene is in <code>scenes/&lt;level&gt;_&lt;index&gt;.json</code>, its row "
                  "(start, goal, costs, times) in <code>suite.json</code>.</p>")
    secs = ", ".join(f"{k} {v:.1f} s" for k, v in result.get("seconds", {}).items())
    body.append(f"<h2>Time</h2><p>{E(secs)}</p>")
    body.append("<h2>Reproduce</h2><pre>" + E(command) + "</pre>")
    body.append("<h2>Options</h2><pre>" + E(json.dumps(result["options"], indent=1, default=str)) + "</pre>")
    return body


def suite_html(result: dict, stats: Iterable[Any], title: str, directory: Path, command: str) -> str:
    """The page of ``result`` as text."""
    return page(title, suite_body(result, stats, title, directory, command))


def write_suite_page(path: str | os.PathLike, result: dict, stats: Iterable[Any], title: str, directory: Path,
                     command: str) -> Path:
    """The page of ``result`` written atomically to ``path``."""
    return write_page(path, title, suite_body(result, stats, title, directory, command))
