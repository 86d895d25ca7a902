"""HTML reports: content, escaping, the multi-run table beside the paper's values, the post-train
hook through the real command line, and a real browser (headless Chromium over the DevTools
protocol) that loads a report offline."""

from __future__ import annotations

import io
import json
import os
import shlex
import subprocess
import sys
from dataclasses import dataclass, field as dc_field
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import torch

from analysis import report
from analysis.references import parse_reference
from analysis.sampled import grid_axes, sample_reference
from lorentz import cli
from lorentz.field.metric_field import FieldConfig, MetricField
from lorentz.train.regime import Regime, regime_names, register_regime
from lorentz.spacetime.paper import PAPER_DECAY
from lorentz.train.loop import TrainConfig

sys.path.insert(0, str(Path(__file__).parent))
from browser import chromium, inspect_page  # noqa: E402
from figure_checks import colours, drawn_share  # noqa: E402

FAST = ["n_pos=24", "n_neg=48", "eval_paths=32", "segments=8", "cnn_hidden=8", "mlp_hidden=16", "feature_dim=8"]
OFF = {"rerun": False, "report": False}
HOSTILE = '<img src=x onerror="console.error(1)">&"'


class Cells(HTMLParser):
    """Text of every table cell, row by row, plus the <img> sources."""

    def __init__(self):
        super().__init__()
        self.rows, self.images, self.pre, self._cell = [], [], [], None

    def handle_starttag(self, tag, attrs):
        if tag == "pre":
            self.pre.append("")
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self._cell = ""
        elif tag == "img":
            self.images.append(dict(attrs).get("src", ""))

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.rows[-1].append(self._cell)
            self._cell = None

    def handle_data(self, data):
        if self.pre and self.lasttag == "pre":
            self.pre[-1] += data
        if self._cell is not None:
            self._cell += data


def parse(text: str) -> Cells:
    c = Cells()
    c.feed(text)
    return c


# ---- a planar Riemannian regime, registered for these tests only (robotics brings the real one)


@dataclass(frozen=True)
class PlaneRun:
    regime: str = "test_plane2d"
    field: FieldConfig = dc_field(default_factory=lambda: FieldConfig(
        n=2, signature="riemannian", grid_shape=(8, 8), box=(-1.5, 1.5), feature_dim=4, cnn_hidden=4,
        mlp_hidden=8, pe_frequencies=2))
    train: TrainConfig = dc_field(default_factory=lambda: TrainConfig(epochs=3, seed=1))
    note: str = "plain"


class PlaneTask:
    def __init__(self, cfg):
        self.cfg = cfg

    def scene(self):
        return None

    def batch(self, gen):
        a = 3.0 * torch.rand(16, 2, generator=gen, dtype=torch.float64) - 1.5
        s = torch.linspace(0, 1, 5, dtype=torch.float64).view(1, -1, 1)
        return a.unsqueeze(1) + s * (0.3 * a).unsqueeze(1), a.unsqueeze(1) + s * (-2 * a).unsqueeze(1)

    def evaluate(self, field, fmap):
        return {"pass_rate": 1.0}


@pytest.fixture(scope="module")
def plane_regime():
    if "test_plane2d" not in regime_names():
        register_regime(Regime("test_plane2d", PlaneRun, PlaneRun, PlaneTask, lambda cfg: MetricField(cfg.field)))
    yield "test_plane2d"


@pytest.fixture(scope="module")
def plane_run(plane_regime, tmp_path_factory):
    out = tmp_path_factory.mktemp("plane")
    state, ckpt = cli.run_training(plane_regime, out, [f"note={HOSTILE}"], quiet=True, options=OFF)
    text = report.run_report(ckpt)
    (out / "report.html").write_text(text)
    return state, ckpt, text


def test_riemannian_run_report(plane_run):
    state, ckpt, text = plane_run
    c = parse(text)
    assert len(c.images) == 2 and all(s.startswith("data:image/png;base64,") for s in c.images)
    for src in c.images:  # drawn figures (a colour map, ellipses, curves, text), not blank canvases
        assert drawn_share(src) > 0.05 and colours(src) > 50
    assert "½ log det G" in text and "Verdict" not in text  # no horizon analysis for a Riemannian field
    cells = {r[0]: r[1:] for r in c.rows if r}
    assert cells["train.epochs"] == ["3"] and cells["field.signature"] == ["riemannian"]
    assert cells["pass_rate"] == ["1"]  # the last history entry, a regime's own metric
    assert cells["loss"] == [report.fmt(state.history[-1]["loss"])]
    assert cells["torch"][0] == torch.__version__


def test_strings_are_escaped(plane_run):
    _, ckpt, text = plane_run
    assert HOSTILE not in text
    assert "&lt;img src=x onerror=&quot;console.error(1)&quot;&gt;&amp;&quot;" in text
    cells = {r[0]: r[1:] for r in parse(text).rows if r}
    assert cells["note"] == [HOSTILE]  # the parser unescapes: the text survives intact
    assert "--set " + report.E(shlex.quote("note=" + HOSTILE)) in text  # the reproducing command, shell-quoted


def test_multi_run_table_beside_paper(tmp_path):
    runs = {"w0.02_rtr0.2_s0": ["w=0.02", "r_tr=0.2"], "w0.01_rtr0.1_s0": ["w=0.01", "r_tr=0.1"]}
    states = {}
    for tag, sets in runs.items():
        states[tag], _ = cli.run_training("btz3d", tmp_path / tag, FAST + sets + ["epochs=1"], quiet=True, options=OFF)
    scan = {"kind": "decay", "rows": [{"tag": "w0.02_rtr0.2_s0", "validator": {
        "verdict": "black_hole", "horizons": [0.1, 0.25], "g_tt_center": 0.5, "genuine_horizon": False}}]}
    (tmp_path / "scan.json").write_text(json.dumps(scan))
    text = report.multi_report(tmp_path, analyse=False)
    rows = [r for r in parse(text).rows if r and r[0] in ("0.02", "0.01")]
    assert len(rows) == 2
    by = {(r[0], r[1]): r for r in rows}
    p = PAPER_DECAY[(0.02, 0.2)]
    a = by[("0.02", "0.2")]
    assert a[3:7] == [report.fmt(p[0]), report.fmt(p[1]), report.fmt(p[2]), "✓"]
    assert a[7:12] == ["0.5", report.fmt(states["w0.02_rtr0.2_s0"].history[-1]["separation"]), "0.25", "black_hole", "no"]
    p = PAPER_DECAY[(0.01, 0.1)]
    b = by[("0.01", "0.1")]
    assert b[3:7] == [report.fmt(p[0]), report.fmt(p[1]), "—", ""]
    assert b[7] == report.fmt(states["w0.01_rtr0.1_s0"].history[-1]["g_tt_center"])  # no validator: the probe
    assert b[10] == "(training probe)"


def test_bad_sources(tmp_path, capsys):
    for src in (tmp_path / "missing.pt", tmp_path):
        with pytest.raises(SystemExit) as e:
            report.main([str(src), "--out", str(tmp_path / "r.html")])
        assert e.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(SystemExit) as e:
        report.main([str(bad), "--out", str(tmp_path / "r.html")])
    assert e.value.code == 2 and not (tmp_path / "r.html").exists()


@pytest.fixture(scope="module")
def reference_report(tmp_path_factory):
    """A Lorentzian field report of the BTZ reference (exact G_tt = M − r²)."""
    out = tmp_path_factory.mktemp("ref") / "btz.html"
    sf = sample_reference(parse_reference("btz:M=0.2"), grid_axes(3, resolution=34, slices=3))
    from analysis.profiles import g_tt_profiles

    prof = g_tt_profiles(sf)
    result = {"verdict": prof["verdict"], "horizons": prof["horizons"], "g_tt_center": prof["g_tt_center"],
              "g_tt_far": prof["g_tt_far"], "per_slice": prof["per_slice"],
              "references": {"fits": [{"spec": "btz:M=0.2,l=1"}]}}
    out.write_text(report.field_report("btz:M=0.2", result, sf))
    return out, prof


def test_field_report_figures(reference_report):
    path, prof = reference_report
    text = path.read_text()
    c = parse(text)
    assert len(c.images) == 3  # profiles, rubber sheet, signature/cross-term maps
    for src in c.images:
        assert drawn_share(src) > 0.05 and colours(src) > 50
    cells = {r[0]: r[1:] for r in c.rows if r}
    assert cells["verdict"] == ["black_hole"]
    assert float(cells["horizons (median radii about the centre)"][0]) == pytest.approx(np.sqrt(0.2), abs=0.5 * 2 / 33)


# ---- the command line: every training run writes train.rrd and report.html


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    """python -m lorentz train btz3d …, as a user runs it: checkpoint, recording and report."""
    base = tmp_path_factory.mktemp("cli")
    home = base / "home"
    home.mkdir()
    env = dict(os.environ, HOME=str(home), CI="1", OMP_NUM_THREADS="1")
    out = base / "run"
    sets = [a for s in FAST + ["epochs=2"] for a in ("--set", s)]
    res = subprocess.run([sys.executable, "-m", "lorentz", "train", "btz3d", "--out", str(out), "--quiet", *sets],
                         capture_output=True, text=True, env=env, timeout=600)
    return res, out, home


def test_train_writes_recording_and_report(cli_run):
    """Training writes the run report without the validator: the probe's G_tt(r) and the training
    curves, and the command that validates the checkpoint."""
    res, out, home = cli_run
    assert res.returncode == 0, res.stderr
    assert (out / "ckpt.pt").exists() and (out / "train.rrd").exists() and (out / "report.html").exists()
    assert f"report     {out / 'report.html'}" in res.stdout
    text = (out / "report.html").read_text()
    c = parse(text)
    assert len(c.images) == 2  # the probe's G_tt(r) per slice, training curves
    assert all(drawn_share(src) > 0.02 and colours(src) > 20 for src in c.images)
    assert "verdict" not in {r[0] for r in c.rows if r}  # no validator ran
    assert report.E(shlex.join(["python", "-m", "analysis.horizon", str(out / "ckpt.pt"), "--html",
                                str(out / "analysis.html")])) in text
    assert report.E(shlex.join(["python", "-m", "lorentz", "train", "btz3d", "--out", str(out)])) in text
    assert not (home / ".local" / "share" / "rerun").exists()  # no Rerun analytics data written


def test_run_report_with_the_validator(cli_run, tmp_path):
    """``analysis.report RUN`` (without --no-analyse) embeds the validator's verdict and JSON."""
    res, out, _ = cli_run
    assert res.returncode == 0, res.stderr
    page = tmp_path / "r.html"
    assert report.main([str(out), "--out", str(page), "--resolution", "17", "--slices", "3"]) == 0
    c = parse(page.read_text())
    assert len(c.images) == 5  # profiles, curvature invariants, rubber sheet, maps, training curves
    cells = {r[0]: r[1:] for r in c.rows if r}
    result = json.loads(c.pre[0])  # the validator's JSON, embedded whole
    assert result["schema"] == "lorentz-horizon/2" and result["source"]["name"] == str(out / "ckpt.pt")
    assert cells["verdict"] == [result["verdict"]]
    assert cells["signature violations"] == [str(result["signature"]["violations"])]
    assert cells["G_tt at the centre"] == [report.fmt(result["g_tt_center"])]


def test_no_report_option(tmp_path):
    from lorentz.viz.report import write_report

    assert write_report(tmp_path, tmp_path / "ckpt.pt", {"report": False}) is None
    assert not (tmp_path / "report.html").exists()


# ---- a real browser


def _nonblank(png: bytes) -> float:
    """Share of screenshot pixels that differ from the most common colour (the background)."""
    from matplotlib.image import imread

    px = (imread(io.BytesIO(png), format="png")[..., :3] * 255).round().astype(np.int64)
    flat = px.reshape(-1, 3) @ np.array([1, 256, 65536])
    values, counts = np.unique(flat, return_counts=True)
    return 1.0 - counts.max() / flat.size


@pytest.mark.skipif(chromium() is None, reason="chromium is not installed (Debian: apt-get install -y chromium)")
@pytest.mark.parametrize("which", ["checkpoint", "plane"])
def test_report_in_chromium(which, cli_run, plane_run, tmp_path):
    path = cli_run[1] / "report.html" if which == "checkpoint" else plane_run[1].parent / "report.html"
    page = inspect_page(path, height=2400)
    assert page.errors == []
    assert len(page.images) >= 2
    for im in page.images:
        assert im["complete"] and im["width"] > 100 and im["height"] > 100, im
    assert page.screenshot[:8] == b"\x89PNG\r\n\x1a\n"
    assert _nonblank(page.screenshot) > 0.05
    (tmp_path / f"{which}.png").write_bytes(page.screenshot)


@pytest.mark.skipif(chromium() is None, reason="chromium is not installed (Debian: apt-get install -y chromium)")
def test_browser_sees_failures(tmp_path):
    """The harness itself: a broken image, a console error and an exception are all reported."""
    bad = tmp_path / "bad.html"
    bad.write_text('<!doctype html><html><body><img src="missing.png" alt="m">'
                   '<script>console.error("boom"); undefinedFunction();</script></body></html>')
    page = inspect_page(bad, height=300)
    assert page.images == [{"complete": True, "width": 0, "height": 0, "alt": "m"}]
    kinds = sorted(e.split(":")[0] for e in page.errors)
    assert kinds == ["console", "exception", "log"], page.errors
    assert _nonblank(page.screenshot) < 0.05  # a page with nothing on it




def test_horizon_writes_html_and_recording(tmp_path, capsys):
    from analysis import horizon
    from rerun_reader import read_recording

    html_path, rrd = tmp_path / "a.html", tmp_path / "a.rrd"
    argv = ["btz:M=0.2", "--resolution", "32", "--slices", "2", "--html", str(html_path), "--rerun", str(rrd)]
    assert horizon.main(argv) == 0
    text = html_path.read_text()
    cells = {r[0]: r[1:] for r in parse(text).rows if r}
    assert cells["verdict"] == ["black_hole"] and cells["genuine horizon"] == ["yes"]
    assert report.E(shlex.join(["python", "-m", "analysis.horizon", *argv])) in text
    data = read_recording(rrd, timeline="slice")
    assert [k for k, _ in data["/profile/slice"]["BarChart:values"]] == [0, 1]
    assert "/profile/fit/0" in data  # the BTZ fit


def test_a_failed_report_is_a_warning_not_a_lost_run(tmp_path):
    """The post-training report of a directory it cannot read warns (LorentzWarning, which a caller
    can silence) and returns None: the checkpoint is the run's result, the report only a view."""
    import warnings

    from lorentz.train.warn import LorentzWarning
    from lorentz.viz.report import write_report

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert write_report(tmp_path, tmp_path / "ckpt.pt", {}) is None
    assert [w.category for w in caught] == [LorentzWarning]
    assert "report failed" in str(caught[0].message) and str(tmp_path / "ckpt.pt") in str(caught[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", LorentzWarning)
        assert write_report(tmp_path, tmp_path / "ckpt.pt", {}) is None
