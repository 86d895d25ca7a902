#!/usr/bin/env python3
"""The README's five-seed tables, compact, from reports/paper/paper.json.

    python reports/paper/readme_tables.py > /tmp/paper_tables.md

Standalone (standard library only).  Every number is read from paper.json, which
``python -m lorentz reproduce`` writes; summary.md beside it has the full tables.  A value is the
mean over seeds with its 95% bootstrap interval of the mean, [low, high].
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHORT = {"time_dependent": "time-dep.", "rotating_black_hole": "rotating BH", "charged_black_hole": "charged BH",
         "distorted_black_hole": "distorted BH", "no_horizon": "none", "g_tt_flip": "g_tt_flip",
         "unresolved_horizon": "unresolved", "multiple_crossings": "multiple", "ergoregion": "ergoregion"}


def num(v: float | None) -> str:
    if v is None:
        return "—"
    a = abs(v)
    return f"{v:.3g}" if 1e-3 <= a < 1e4 or v == 0 else f"{v:.2g}"


def mean_iv(e: dict | None, unit: str = "") -> str:
    if not e or not e.get("n"):
        return "—"
    iv = e.get("interval")
    return f"{num(e['mean'])}{unit}" + (f" [{num(iv[0])}, {num(iv[1])}]" if iv else "")


def paper_value(e: dict | None) -> str:
    if not e:
        return "—"
    return num(e["value"]) if "value" in e else str(e.get("text", "—"))


def counts(e: dict | None) -> str:
    if not e or not e.get("n"):
        return "—"
    return ", ".join(f"{k} {SHORT.get(v, v)}" for v, k in e["counts"].items()) + f" (of {e['n']})"


def row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def robot_table(part: dict, keys: tuple[str, ...]) -> list[str]:
    t = part["tables"][0]
    rows = {r["label"]: r for r in t["rows"]}
    out = [row(["", *t["columns"]]), row(["---"] * (len(t["columns"]) + 1))]
    for k in keys:
        if k in rows:
            out.append(row([k, *(mean_iv(e) if "values" in (e or {}) else paper_value(e) for e in rows[k]["cells"])]))
    return out


def spacetime_table(part: dict, paper_cols: tuple[str, ...]) -> list[str]:
    t = part["tables"][0]
    col = {c: i for i, c in enumerate(t["columns"])}
    by = {}
    for r in t["rows"]:
        label, kind = r["label"].rsplit(" (", 1)
        by.setdefault(label, {})[kind.rstrip(")")] = r
    out = [row(["cell", "seeds (default / static)", "default: verdicts", "default: sep fresh", "default: sep frozen",
                "static: verdicts", "static: outer horizon r", "static: sep", *(f"paper: {c}" for c in paper_cols)]),
           row(["---"] * (8 + len(paper_cols)))]
    for label, kinds in by.items():
        d, s = kinds.get("default"), kinds.get("static")
        ref = d or s
        seeds = " / ".join(str(x["done"]) if x else "—" for x in (d, s))
        out.append(row([label, seeds, counts(d["cells"][col["verdicts"]]) if d else "—",
                        mean_iv(d["cells"][col["sep fresh"]], "×") if d else "—",
                        mean_iv(d["cells"][col["sep frozen (t = 0)"]], "×") if d else "—",
                        counts(s["cells"][col["verdicts"]]) if s else "not run",
                        mean_iv(s["cells"][col["outer horizon r"]]) if s else "—",
                        mean_iv(s["cells"][col["sep fresh"]], "×") if s else "—",
                        *(paper_value(ref["cells"][col[f"paper: {c}"]]) for c in paper_cols)]))
    return out


def main(path: Path = HERE / "paper.json") -> None:
    paper = json.loads(path.read_text())
    parts = {p["key"]: p for p in paper["parts"]}
    robot = ("Pass rate (%)", "paper: Pass rate (%)", "Median sep (×)", "paper: Median sep (×)",
             "Strong sep (≥2×, %)", "paper: Strong sep (≥2×, %)")
    blocks = [("Table 1, planar 2D", robot_table(parts["2d"], robot)),
              ("6D manipulator", robot_table(parts["6d"], robot + ("Learned / RRTConnect length (median)",
                                                                   "RRTConnect success (%)"))),
              ("Table 2, 3D decay scan", spacetime_table(parts["3d"], ("G_tt(0)", "separation", "r_h", "black hole"))),
              ("Table 3, 4D L_c scan", spacetime_table(parts["4d"], ("G_tt(0)", "r_h", "separation")))]
    for title, lines in blocks:
        print(f"**{title}**\n")
        print("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "paper.json")
