"""The files of a finished zero-shot suite (2D or 6D): tables, scenes, the rows, a Markdown
summary and the HTML page.  The suite runner (``robotics.common.suites``) computes the result;
this module, its caller's side, writes it (``write_suite_files``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterable

from lorentz.train.files import write_json, write_text_atomic

from robotics.common.suite_html import write_suite_page
from robotics.common.suite_tables import markdown_table, table_lines


def write_suite_files(out: Path, result: dict, stats: Iterable[Any], title: str, command: str) -> None:
    """A finished suite's outputs in ``out``: table.txt, table.md, scenes/<level>_<index>.json
    (any case can be replayed with plan2d / plan6d --scene), suite.json (every row), suite.md
    and report.html (``suite_html.write_suite_page``; figures already written into ``out``)."""
    stats = list(stats)
    agg, paper = result["table"], result.get("paper")
    write_text_atomic(out / "table.txt", "\n".join(table_lines(agg, stats, paper)) + "\n")
    md = markdown_table(agg, stats, paper)
    write_text_atomic(out / "table.md", md + "\n")
    scenes = out / "scenes"
    scenes.mkdir(exist_ok=True)
    for r in result["rows"]:
        write_text_atomic(scenes / f"{r['level']}_{r['index']}.json", json.dumps(r["scene"], indent=1) + "\n")
    write_json(out / "suite.json", result)
    figs = "\n".join(f"![{f}]({f})" for f in result["figures"])
    secs = "\n".join(f"- {k}: {v:.1f} s" for k, v in result["seconds"].items())
    write_text_atomic(out / "suite.md", f"# {title}\n\ncheckpoint `{result['checkpoint']}` (epoch {result['epoch']}), "
                                        f"training scene {result['train_scene']}, suite seed "
                                        f"{result['options']['seed']}\n\n{md}\n\n{secs}\n\n{figs}\n\n"
                                        f"```\n{command}\n```\n")
    write_suite_page(out / "report.html", result, stats, title, out, command)
