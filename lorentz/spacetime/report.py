"""The spacetime regimes' run report (their plug-in's ``report``): ``lorentz.viz.report``'s page
with the training probe's G_tt(r) per time slice as its field section."""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np

from lorentz.viz.figures import profiles_figure
from lorentz.viz.html import E, img
from lorentz.viz.report import write_report as write_run_report


def probe_sections(field, cfg, ckpt: Path, slices: int = 5) -> list[str]:
    """The training probe's G_tt(r) (median over directions about the origin) on ``slices`` time
    slices, without the validator: what a run report shows before ``analysis.horizon`` has read it."""
    import torch

    from lorentz.spacetime.probes import radial_profile

    lo, hi = (float(b) for b in field.cfg.box)
    times = np.linspace(lo, hi, slices)
    with torch.no_grad():
        fmap = field.encode()
        rows = [radial_profile(field, fmap, float(t)) for t in times]
    r = rows[0][0].numpy()
    g = np.stack([p.numpy() for _, p in rows])
    fig = profiles_figure(r, g, times, np.median(g, axis=0), [], title="G_tt(r) about the origin, per time slice")
    command = shlex.join(["python", "-m", "analysis.horizon", str(ckpt), "--html", str(ckpt.parent / "analysis.html")])
    return ["<h2>G_tt(r), the training probe</h2>",
            "<p class=\"note\">The median over directions of G_tt on rays from the origin, as the training log "
            "measures it. It is not a verdict: a sign change of G_tt is a static limit, not a horizon. The validator "
            f"decides what emerged (horizons as null and trapped surfaces, stationarity, symmetry): <code>{E(command)}</code>"
            "</p>", img(fig, "G_tt(r) per time slice")]


def write_report(out_dir: Path, ckpt: Path, options: dict) -> Path | None:
    """DIR/report.html of a spacetime run (see ``lorentz.viz.report.write_report``)."""
    return write_run_report(out_dir, ckpt, options, probe_sections)
