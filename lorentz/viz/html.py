"""The one HTML page writer of the project: one stylesheet, one PNG embedder, one atomic write.

  page(title, body_parts, footer=None) -> str    a self-contained page (UTF-8, viewport, the CSS)
  write_page(path, title, body_parts, …) -> Path  the same, written atomically
  png_base64(fig) / png_data_uri(fig)             a matplotlib ``Figure`` as PNG text / data: URL
  img(fig, alt) / img_file(path, alt)             an <img> with the PNG embedded (the page opens offline)
  fmt(v) / table(rows, header) / Link(href, text)  values as report text, an escaped <table>, a linked cell
  software_versions() / generated_note(by)        the versions a report was made with, its time stamp

Bodies are lists of HTML fragments; every string that comes from data must go through
``E`` (``html.escape``) before it is put into one.  Figures are ``matplotlib.figure.Figure``
objects (no pyplot, no backend switch): saving one needs no global state.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import io
import json
import math
import os
import platform
from importlib import metadata
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from lorentz.train.files import write_text_atomic

E = html.escape
DPI = 110

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:0;color:#1b1f24;background:#f6f7f9}
main{max-width:1180px;margin:0 auto;padding:18px 26px 40px;background:#fff}
h1{font-size:1.5em;margin:.2em 0}h2{font-size:1.15em;border-bottom:1px solid #d0d7de;padding-bottom:4px;margin-top:1.6em}
table{border-collapse:collapse;font-size:.88em;margin:.5em 0}td,th{border:1px solid #d0d7de;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f3f6}td.num{text-align:right;font-variant-numeric:tabular-nums}tr.paper td{color:#57606a;font-style:italic}
.verdict{display:inline-block;padding:4px 12px;border-radius:14px;font-weight:600;margin-right:8px}
.good{background:#d9f2df;color:#1a5e2a}.bad{background:#fde2e1;color:#8a1c17}.neutral{background:#e8ecf0;color:#333}
img{max-width:100%;height:auto;display:block;margin:.4em 0}pre{background:#f0f3f6;padding:8px;overflow-x:auto;font-size:.82em}
.note{color:#57606a;font-size:.9em}code{background:#f0f3f6;padding:0 3px}
.findings li{background:#fff4d6;border-left:4px solid #d4a017;margin:3px 0;padding:3px 8px;list-style:none}
"""


def png_base64(fig, dpi: int = DPI) -> str:
    """A ``matplotlib.figure.Figure`` as base64 PNG text (tight bounding box, white background)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", facecolor="white")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def png_data_uri(fig, dpi: int = DPI) -> str:
    return "data:image/png;base64," + png_base64(fig, dpi)


def img(fig, alt: str, dpi: int = DPI) -> str:
    """<img> of a Figure, embedded as a data: URL."""
    return f'<img alt="{E(alt)}" src="{png_data_uri(fig, dpi)}">'


def img_file(path: str | os.PathLike, alt: str | None = None) -> str:
    """<img> of a PNG file, embedded as a data: URL (the page does not need the file)."""
    p = Path(path)
    data = base64.b64encode(p.read_bytes()).decode("ascii")
    return f'<img alt="{E(alt if alt is not None else p.name)}" src="data:image/png;base64,{data}">'


def page(title: str, body_parts: Iterable[str], footer: str | None = None) -> str:
    """A whole page: <title> and the stylesheet; the body parts inside <main>, joined by newlines;
    ``footer`` (plain text, escaped here) as a last note."""
    end = f'\n<p class="note">{E(footer)}</p>' if footer else ""
    return ("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{E(title)}</title>"
            f"<style>{CSS}</style></head><body><main>\n" + "\n".join(body_parts) + end +
            "\n</main></body></html>\n")


def write_page(path: str | os.PathLike, title: str, body_parts: Iterable[str], footer: str | None = None) -> Path:
    """``page(...)`` written atomically to ``path`` (a reader never sees half a page)."""
    return write_text_atomic(path, page(title, body_parts, footer))


# ---------------------------------------------------------------- report text

SOFTWARE = ("lorentz", "torch", "numpy", "scipy", "sympy", "matplotlib", "rerun-sdk")


def generated_note(by: str) -> str:
    stamp = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    return f"Generated {stamp} by {by}."


# ---------------------------------------------------------------- formatting

def fmt(v: Any) -> str:
    """A value as report text (not yet escaped)."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "—" if not math.isfinite(float(v)) else f"{float(v):.6g}"
    if isinstance(v, (list, tuple)):
        return "—" if len(v) == 0 else ", ".join(fmt(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v, default=str)
    return str(v)


class Link:
    """A table cell that links to a relative path (both escaped)."""

    def __init__(self, href: str, text: str):
        self.href, self.text = href, text


def table(rows: list[tuple], header: tuple | None = None) -> str:
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{E(str(h))}</th>" for h in header) + "</tr>")
    for row in rows:
        cells = []
        for c in row:
            if isinstance(c, Link):
                cells.append(f'<td><a href="{E(c.href)}">{E(c.text)}</a></td>')
                continue
            raw = c if isinstance(c, str) else fmt(c)
            cls = ' class="num"' if isinstance(c, (int, float, np.number)) and not isinstance(c, bool) else ""
            cells.append(f"<td{cls}>{E(raw)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def software_versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in SOFTWARE:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def flatten(d: Any, prefix: str = "") -> list[tuple[str, Any]]:
    if isinstance(d, dict):
        out = []
        for k, v in d.items():
            out += flatten(v, f"{prefix}.{k}" if prefix else str(k))
        return out
    return [(prefix, d)]
