"""The run report: a finished training run writes ``DIR/report.html`` (a regime's ``report``).

The page is made in the training process, from the checkpoint on disk: a header; the section the
regime gives about its field, ``field_sections(field, cfg, ckpt) -> [html]`` (Riemannian fields:
½ log det G over a plane with unit-cost ellipses, ``riemannian_sections``; the spacetime regimes:
the training probe's G_tt(r), ``lorentz.spacetime.report``); the training curves; the
configuration; the software versions; the commands that reproduce the run and its report.  No
validator runs: ``analysis.horizon`` gives the verdict, and ``python -m analysis.report DIR``
rebuilds the page with it.  A failing report is a ``LorentzWarning`` (one line on the command
line) and never takes the finished checkpoint with it.  Off with options['report'] False
(``--no-report``).

It used to be ``python -m analysis.report DIR --no-analyse`` in a second interpreter, which
imported torch and matplotlib again: 3.9 s for the btz3d report, against 2.0 s here (issue 14).
"""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Callable

import numpy as np

from lorentz.train.files import write_text_atomic
from lorentz.train.warn import warn
from lorentz.viz.figures import history_figure, plane_figure
from lorentz.viz.html import E, flatten, fmt, generated_note, img, page, software_versions, table

FieldSections = Callable[..., list[str]]  # (field, cfg, ckpt) -> HTML fragments


def config_overrides(regime: str, config: dict) -> list[str]:
    """key=value for every configuration leaf that differs from the regime's default."""
    from lorentz.train.config import to_dict
    from lorentz.train.regime import get_regime

    try:
        default = dict(flatten(to_dict(get_regime(regime).default())))
    except KeyError:
        default = {}
    sets = []
    for k, v in flatten(config):
        if k == "regime" or default.get(k, object()) == v or (isinstance(v, list) and default.get(k) == tuple(v)):
            continue
        sets.append(f"{k}={','.join(map(str, v)) if isinstance(v, (list, tuple)) else v}")
    return sets


def reproduce_command(regime: str, config: dict, run_dir: Path) -> str:
    from lorentz.train.regime import get_regime

    try:
        prog = get_regime(regime).program
    except KeyError:
        prog = "lorentz"
    parts = ["python", "-m", prog, "train", regime, "--out", str(run_dir)]
    for s in config_overrides(regime, config):
        parts += ["--set", s]
    return shlex.join(parts)


def riemannian_sections(field, cfg, ckpt: Path | None = None) -> list[str]:
    """½ log det G over the (x⁰, x¹) plane of the box with unit-cost ellipses (other axes at 0)."""
    import torch

    from lorentz.viz.plot_geometry import ellipse_strips

    lo, hi = (float(b) for b in cfg.field.box)
    n = cfg.field.n
    res, k = 96, 14
    c = np.linspace(lo, hi, res)
    X = np.zeros((res, res, n))
    X[..., 0], X[..., 1] = np.meshgrid(c, c, indexing="ij")
    ce = lo + (np.arange(k) + 0.5) * (hi - lo) / k
    Xe = np.zeros((k, k, n))
    Xe[..., 0], Xe[..., 1] = np.meshgrid(ce, ce, indexing="ij")
    with torch.no_grad():
        fmap = field.encode()
        G = field(torch.from_numpy(X), fmap).numpy()
        Ge = field(torch.from_numpy(Xe.reshape(-1, n)), fmap).numpy()[:, :2, :2]
    half = 0.5 * np.linalg.slogdet(G)[1]
    ell = ellipse_strips(Ge, Xe[..., :2].reshape(-1, 2), 0.45 * (hi - lo) / k)
    scene = field.scene[0].double().cpu().numpy() if field.scene.dim() == 3 else None
    fig = plane_figure(c, c, half, ell, scene, "½ log det G and unit-cost ellipses {δ: δᵀGδ = s²}")
    return ["<h2>The learned metric over the plane</h2>",
            "<p class=\"note\">Colour: ½ log det G (the log of the area element); black: unit-cost ellipses of the "
            "plane block of G (axes ∝ 1/√λ, so small ellipses mark expensive regions); white: the scene's half-density "
            "contour when the field carries a 2-axis scene.</p>", img(fig, "learned metric over the plane")]


def training_sections(data: dict, run_dir: Path) -> list[str]:
    from lorentz.train.checkpoint import config_of
    from lorentz.train.config import describe

    out = []
    history = data.get("history") or []
    fig = history_figure(history)
    out.append("<h2>Training</h2>")
    if fig is not None:
        out.append(img(fig, "training curves"))
    if history:
        last = history[-1]
        out.append(table([(k, v) for k, v in last.items() if isinstance(v, (int, float))], ("final metric", "value")))
    cfg = config_of(data)
    out.append("<h2>Configuration</h2>")
    out.append(table([(k, fmt(v)) for k, v in describe(cfg)], ("key", "value")))
    soft = software_versions()
    trained = data.get("software") or {}
    names = list(dict.fromkeys(list(soft) + list(trained)))
    out.append("<h2>Software</h2>")
    out.append(table([(k, soft.get(k, "—"), trained.get(k, "—")) for k in names], ("package", "this report", "training")))
    out.append("<h2>Reproduce</h2>")
    out.append("<pre>" + E(reproduce_command(data["regime"], data["config"], run_dir)) + "\n" +
               E(shlex.join(["python", "-m", "analysis.report", str(run_dir), "--out", str(run_dir / "report.html")])) +
               "</pre>")
    return out


def run_header(ckpt: Path, field, cfg, data: dict) -> tuple[str, list[str]]:
    """(title, [h1, note]) of a run's page."""
    run_dir = Path(ckpt).parent
    title = f"{data['regime']} — {run_dir.name or run_dir}"
    return title, [f"<h1>{E(title)}</h1>",
                   f"<p class=\"note\">checkpoint {E(str(ckpt))}, epoch {E(fmt(data.get('epoch')))} of "
                   f"{E(fmt(cfg.train.epochs))}, signature {E(str(field.sig))}</p>"]


def run_page(ckpt: Path, field_sections: FieldSections = riemannian_sections, by: str = "lorentz.viz.report",
             loaded: tuple | None = None) -> str:
    """The report page of the run whose checkpoint is ``ckpt``, without the validator;
    ``loaded``: its ``load_field(ckpt)`` when the caller has it already."""
    from lorentz.train.checkpoint import load_field

    ckpt = Path(ckpt)
    field, cfg, data = loaded if loaded is not None else load_field(ckpt)
    title, body = run_header(ckpt, field, cfg, data)
    body += field_sections(field, cfg, ckpt) + training_sections(data, ckpt.parent)
    return page(title, body, footer=generated_note(by))


def write_report(out_dir: Path, ckpt: Path, options: dict,
                 field_sections: FieldSections = riemannian_sections) -> Path | None:
    """DIR/report.html, or None (switched off, or the report failed: then a ``LorentzWarning``)."""
    if options.get("report", True) is False:
        return None
    target = Path(out_dir) / "report.html"
    try:
        write_text_atomic(target, run_page(Path(ckpt), field_sections))
    except Exception as e:  # a view of the run: whatever breaks it, the checkpoint stands
        last = (str(e).strip().splitlines() or [type(e).__name__])[-1]
        warn(f"report failed ({type(e).__name__}: {last}); the checkpoint {ckpt} is complete")
        return None
    return target
