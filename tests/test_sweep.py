"""The sweep: grids and seeds, skipping what is done, a killed sweep rerun ≡ an uninterrupted one (local
workers and Ray), the bootstrap intervals and the report.

Tiny btz3d runs (a 6³ grid, small networks, 20 and 60 epochs) judged by the validator at a coarse
resolution; the two points differ in ``epochs``, so the second task is still training when the first
one's result appears.
"""

from __future__ import annotations

import glob
import os
import signal
import subprocess
import sys
import time
from importlib.util import find_spec
from pathlib import Path

import numpy as np
import pytest

from lorentz import __main__ as lorentz_main
from lorentz.sweep.engine import comparable, read_results
from lorentz.sweep.grid import build_sweep, parse_seeds
from lorentz.sweep.report import bootstrap_interval, write_report

FAST = ["grid_shape=6,6,6", "feature_dim=8", "cnn_hidden=8", "mlp_hidden=16", "n_pos=40", "n_neg=80", "eval_paths=32",
        "checkpoint_every=2"]
TAGS = ["epochs20_s0", "epochs60_s0"]


def sweep_args(out, backend="local", workers=2) -> list[str]:
    return (["sweep", "btz3d", "--out", str(out), "--grid", "epochs=20,60", "--seeds", "0", "--quiet", "--eval",
             "resolution=9", "--eval", "slices=2", "--backend", backend, "--workers", str(workers)]
            + [a for s in FAST for a in ("--set", s)])


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    """An uninterrupted local sweep of the two points: (directory, results.jsonl lines)."""
    out = tmp_path_factory.mktemp("baseline")
    assert lorentz_main.main(sweep_args(out)) == 0
    return out, read_results(out)


def killed_then_rerun(out: Path, backend: str, workers: int, until) -> dict:
    """Run the sweep as its own program, SIGKILL it (its whole process group) as soon as ``until()``
    holds, then run it again to the end; returns what was on disk at the kill."""
    cmd = [sys.executable, "-m", "lorentz"] + sweep_args(out, backend, workers)
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while not until() and p.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    at_kill = {t: {"result": (out / t / "result.json").exists(), "ckpt": (out / t / "ckpt.pt").exists()} for t in TAGS}
    if at_kill[TAGS[1]]["ckpt"]:
        from lorentz.train.checkpoint import read_checkpoint

        at_kill[TAGS[1]]["epoch"] = read_checkpoint(out / TAGS[1] / "ckpt.pt")["epoch"]
    time.sleep(0.5)  # a local Ray's watchdog ends what the killed driver left
    if backend == "local":  # the rerun in this process (its workers are spawned anew)
        assert lorentz_main.main(sweep_args(out, backend, workers)) == 0
    else:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)  # a hang guard: 240 s ran out under load
        assert r.returncode == 0, r.stderr[-2000:]
    return at_kill


def test_seeds_take_ranges_and_lists():
    assert parse_seeds("0-4") == (0, 1, 2, 3, 4)
    assert parse_seeds("0,2,5") == (0, 2, 5)
    assert parse_seeds("0-2,7,1") == (0, 1, 2, 7)
    for bad in ("a,b", "-1", "3-1", "", "1,,2"):
        with pytest.raises(ValueError, match="--seeds"):
            parse_seeds(bad)


def test_grid_is_the_cartesian_product_of_checked_values():
    sweep, tasks, configs = build_sweep("btz3d", ["w=0.08,0.02", "r_tr=0.35,0.20", "grid_shape=6,6,6;8,8,8"], (0, 3))
    assert len(tasks) == 16 and tasks[0].tag == "w0.08_rtr0.35_gridshape6x6x6_s0" and tasks[1].tag.endswith("_s3")
    assert tasks[-1].tag == "w0.02_rtr0.2_gridshape8x8x8_s3"
    last = configs[-1]
    assert (last.field.clamp.w, last.field.clamp.r_tr, last.field.grid_shape, last.train.seed) == (0.02, 0.2, (8, 8, 8), 3)
    assert dict(tasks[-1].point) == {"w": 0.02, "r_tr": 0.2, "grid_shape": (8, 8, 8)}
    # the named grid of Table 2 keeps the scan's tags and fixes the table's clamp values
    sweep, tasks, configs = build_sweep("btz3d", ["decay"], (0,))
    assert [t.tag for t in tasks][:2] == ["w0.08_rtr0.35_s0", "w0.08_rtr0.2_s0"] and len(tasks) == 12
    assert sweep.fixed == ("L_c=6.0", "L_f=0.5") and configs[0].field.clamp.w == 0.08


@pytest.mark.parametrize("extra,says", [
    (["--grid", "bogus=1,2"], "unknown configuration key 'bogus'"),
    (["--grid", "w=0.1,zero"], "cannot read 'zero' as float"),
    (["--grid", "w=0.1,0.1"], "given twice"),
    (["--grid", "seed=1,2"], "--seeds"),
    (["--grid", "lc"], "grid of schwarzschild4d"),
    (["--grid", "w=0.1", "--set", "w=0.2"], "swept by --grid"),
    (["--seeds", "x"], "--seeds"),
    (["--eval", "colour=red"], "--eval colour"),
    (["--address", "auto"], "--address is for --backend ray"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, extra, says):
    with pytest.raises(SystemExit) as e:
        lorentz_main.main(["sweep", "btz3d", "--out", str(tmp_path / "s"), "--grid", "r_tr=0.2"] + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and says in err[0], err
    assert not (tmp_path / "s").exists()


def test_ray_missing_is_one_line(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails
    with pytest.raises(SystemExit) as e:
        lorentz_main.main(sweep_args(tmp_path / "s", backend="ray"))
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and err == ["error: the ray backend needs `pip install 'lorentz[cluster]'`"]


def test_a_sweep_writes_every_task_and_a_rerun_trains_nothing(baseline, capsys):
    out, lines = baseline
    assert [ln["tag"] for ln in lines] == TAGS and all(ln["status"] == "done" for ln in lines)
    assert [ln["metrics"]["epochs"] for ln in lines] == [20, 60] and [ln["point"] for ln in lines] == [
        {"epochs": 20}, {"epochs": 60}]
    assert lines[1]["evaluation"]["validator"]["schema"] == "lorentz-horizon/2"
    assert lines[1]["evaluation"]["verdicts"]["verdict"] == lines[1]["evaluation"]["validator"]["verdict"]
    assert "step_seconds" not in lines[0]["metrics"] and lines[0]["timings"]["train_step_seconds"] > 0
    stamps = {p: os.stat(p).st_mtime_ns for p in glob.glob(str(out / "*" / "*.*"))}
    capsys.readouterr()
    assert lorentz_main.main(sweep_args(out)) == 0
    assert "0 run, 2 already done" in capsys.readouterr().out
    assert {p: os.stat(p).st_mtime_ns for p in glob.glob(str(out / "*" / "*.*"))} == stamps
    assert read_results(out) == lines


def test_a_killed_local_sweep_rerun_gives_the_uninterrupted_results(baseline, tmp_path):
    out = tmp_path / "killed"
    # one worker: the 60-epoch task trains while the 20-epoch one's result is written; kill it mid-training
    at_kill = killed_then_rerun(out, "local", 1, lambda: (out / TAGS[0] / "result.json").exists()
                                and (out / TAGS[1] / "ckpt.pt").exists())
    assert at_kill[TAGS[0]]["result"] and not at_kill[TAGS[1]]["result"]
    assert 0 < at_kill[TAGS[1]]["epoch"] < 60  # it resumed from a half-trained checkpoint
    assert comparable(read_results(out)) == comparable(baseline[1])


@pytest.mark.skipif(find_spec("ray") is None, reason="ray is not installed (pip install 'lorentz[cluster]')")
def test_a_killed_ray_sweep_resumed_gives_the_local_results(baseline, tmp_path):
    out = tmp_path / "ray"
    at_kill = killed_then_rerun(out, "ray", 2, lambda: any((out / t / "result.json").exists() for t in TAGS))
    assert sum(v["result"] for v in at_kill.values()) >= 1
    lines = read_results(out)
    assert comparable(lines) == comparable(baseline[1])
    assert all(ln["timings"]["pid"] for ln in lines)


def test_the_bootstrap_interval_contains_the_mean_and_is_the_direct_computation():
    x = np.array([3.0, 1.0, 4.0, 1.0, 5.0])
    lo, hi = bootstrap_interval(x)
    assert lo <= x.mean() <= hi and lo > x.min() and hi < x.max()
    means = x[np.random.default_rng(0).integers(0, 5, size=(4000, 5))].mean(axis=1)
    assert (lo, hi) == tuple(np.quantile(means, [0.025, 0.975]))
    from scipy.stats import bootstrap

    ref = bootstrap((x,), np.mean, method="percentile", n_resamples=4000, random_state=1).confidence_interval
    assert abs(lo - ref.low) < 0.3 and abs(hi - ref.high) < 0.3
    assert bootstrap_interval([2.0]) is None and bootstrap_interval([2.0, 2.0, None]) == (2.0, 2.0)


def test_the_report_has_every_cell_its_verdict_counts_and_the_papers_values(baseline, tmp_path):
    html = (baseline[0] / "report.html").read_text()
    assert "epochs=20" in html and "epochs=60" in html and html.count("<img") >= 3
    clamp = {"kind": "radial", "L": 12.0, "L_c": 6.0, "L_f": 0.5, "r_tr": 0.35, "w": 0.08}
    lines = []
    for r_tr in (0.35, 0.2):
        for seed, verdict in enumerate(("time_dependent", "g_tt_flip", "time_dependent")):
            lines.append({"tag": f"w0.08_rtr{r_tr}_s{seed}", "regime": "btz3d", "point": {"w": 0.08, "r_tr": r_tr},
                          "seed": seed, "status": "done", "error": None, "metrics": {"separation": 10.0 + seed},
                          "evaluation": {"metrics": {}, "verdicts": {"verdict": verdict, "genuine_horizon": False},
                                         "validator": {"profile": {"r": [0.0, 0.5], "g_tt_over_time": [1.0, -1.0]}}},
                          "config": {"field": {"clamp": {**clamp, "r_tr": r_tr}}}, "timings": {}})
    lines[-1].update(status="failed", error="FloatingPointError: loss is not finite at epoch 3")
    path = write_report(tmp_path / "report.html", {"regime": "btz3d", "grid": {"w": [0.08], "r_tr": [0.35, 0.2]},
                                                   "seeds": [0, 1, 2]}, lines)
    html = path.read_text()
    assert "2 of 3 time_dependent, 1 of 3 g_tt_flip" in html and "3 of 3 false" in html
    assert "1 of 2 time_dependent, 1 of 2 g_tt_flip" in html and "loss is not finite" in html and "2 of 3</td>" in html
    assert "Table decay: G_tt(0) 0.291, separation 460" in html and "Table decay: G_tt(0) -2.275" in html
    lo, hi = bootstrap_interval([10.0, 11.0, 12.0])
    assert f"11 [{lo:.4g}, {hi:.4g}] (n=3)" in html and html.count("<img") == 4  # separation × 2 keys, G_tt, map


def test_a_key_added_to_the_code_at_its_default_is_the_same_run():
    """A sweep that spans code versions: a stored configuration without a key the code has since
    gained is the same run when that key is at its default, and another run otherwise."""
    from lorentz.sweep.grid import config_difference

    defaults = {"train": {"lr": 0.003, "loss": "ratio"}, "w": 0.01}
    old = {"train": {"lr": 0.003}, "w": 0.02}
    assert config_difference(old, {"train": {"lr": 0.003, "loss": "ratio"}, "w": 0.02}, defaults) is None
    assert config_difference(old, {"train": {"lr": 0.003, "loss": "hinge"}, "w": 0.02}, defaults) == \
        "train.loss: (absent) → 'hinge'"
    assert config_difference(old, {"train": {"lr": 0.01, "loss": "ratio"}, "w": 0.02}, defaults) == "train.lr: 0.003 → 0.01"
    assert config_difference(old, {"train": {"lr": 0.003}}, defaults) == "w: 0.02 → (absent)"
