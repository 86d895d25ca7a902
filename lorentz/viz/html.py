"""The one HTML page writer of the project: one stylesheet, one PNG embedder, one atomic write.

  page(title, body_parts, footer=None) -> str    a self-contained page (UTF-8, viewport, the CSS)
  write_page(path, title, body_parts, …) -> Path  the same, written atomically
  png_base64(fig) / png_data_uri(fig)             a matplotlib ``Figure`` as PNG text / data: URL
  img(fig, alt) / img_file(path, alt)             an <img> with the PNG embedded (the page opens offline)

Bodies are lists of HTML fragments; every string that comes from data must go through
``E`` (``html.escape``) before it is put into one.  Figures are ``matplotlib.figure.Figure``
objects (no pyplot, no backend switch): saving one needs no global state.
"""

from __future__ import annotations

import base64
import html
import io
import os
from pathlib import Path
from typing import Iterable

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
