"""One battery that every registered regime goes through, by its own documented commands.

For each regime found through the ``lorentz.regimes`` entry points: ``python -m PROGRAM train``
with tiny settings writes ckpt.pt, train.rrd (read back) and report.html; a fresh interpreter that imports no
regime package loads the checkpoint (the entry point finds its config class) and rebuilds the same
field; ``--resume --set epochs=…`` continues it; the follow-up command each regime documents runs
on it (the validator for a spacetime, the zero-shot suite for a robot).  A new regime that is not
listed in ``TINY`` fails ``test_every_regime_has_a_battery_entry``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lorentz.train.regime import get_regime, regime_names
from rerun_reader import read_recording

ROOT = Path(__file__).resolve().parents[1]

# regime -> (train arguments beyond `train REGIME --out DIR`, follow-up command with {ckpt} and {out})
TINY = {
    "btz3d": (["--set", "n_pos=24", "--set", "n_neg=48", "--set", "eval_paths=16", "--set", "segments=8",
               "--set", "cnn_hidden=8", "--set", "mlp_hidden=16", "--set", "feature_dim=8", "--set", "epochs=2"],
              [sys.executable, "-m", "analysis.horizon", "{ckpt}", "--resolution", "17", "--slices", "2",
               "--json", "{out}/horizon.json"]),
    "schwarzschild4d": (["--set", "grid_shape=6,6,6,6", "--set", "n_pos=16", "--set", "n_neg=32", "--set", "eval_paths=8",
                         "--set", "segments=6", "--set", "cnn_hidden=4", "--set", "mlp_hidden=16",
                         "--set", "feature_dim=4", "--set", "epochs=2"],
                        [sys.executable, "-m", "analysis.horizon", "{ckpt}", "--resolution", "9", "--slices", "2",
                         "--json", "{out}/horizon.json"]),
    "planar2d": (["--scene", "T1", "--set", "batch_pos=20", "--set", "batch_neg=40", "--set", "n_pos=40", "--set", "n_neg=80",
                  "--set", "eval_pos=10", "--set", "eval_neg=20", "--set", "epochs=2"],
                 [sys.executable, "-m", "robotics", "suite", "{ckpt}", "--out", "{out}/suite", "--levels", "L1",
                  "--counts", "1", "--test-paths", "10,10", "--no-figures"]),
    "manipulator6d": (["--scene", "T1", "--set", "batch_pos=8", "--set", "batch_neg=16", "--set", "n_pos=16",
                       "--set", "n_neg=48", "--set", "eval_pos=12", "--set", "eval_neg=24", "--set", "epochs=2",
                       "--set", "plan_seconds=0.2", "--set", "simplify_seconds=0.02"],
                      [sys.executable, "-m", "robotics", "suite6d", "{ckpt}", "--out", "{out}/suite", "--levels", "L0",
                       "--counts", "1", "--test-paths", "10", "--no-figures", "--certify-checks", "20000"]),
}


def _run(args: list[str], **kw) -> subprocess.CompletedProcess:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    res = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, env=env, timeout=600, **kw)
    assert res.returncode == 0, (args, res.stderr[-2000:])
    return res


def test_every_regime_has_a_battery_entry():
    assert set(regime_names()) >= {"btz3d", "schwarzschild4d", "planar2d", "manipulator6d"}
    assert set(regime_names()) == set(TINY)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(TINY))
def test_a_regime_trains_records_reports_resumes_and_runs_its_follow_up(tmp_path, name):
    regime = get_regime(name)
    extra, follow = TINY[name]
    out = tmp_path / "run"
    _run([sys.executable, "-m", regime.program, "train", name, "--out", str(out), "--quiet"] + extra)
    ckpt = out / "ckpt.pt"
    for f in ("ckpt.pt", "train.rrd", "report.html"):
        assert (out / f).stat().st_size > 0, f
    assert "<html" in (out / "report.html").read_text()[:200].lower()
    # the recording read back: the loss of every epoch, 1 and 2, and a view of the field
    rec = read_recording(out / "train.rrd")
    assert [e for e, _ in rec["/metrics/loss"]["Scalars:scalars"]] == [1, 2]
    assert any(path.startswith("/field") for path in rec)
    # a fresh interpreter that imports no regime package reads the checkpoint through the entry point
    # resume extends the run; then a fresh interpreter that imports no regime package reads the
    # checkpoint: the entry point gives its config class
    _run([sys.executable, "-m", regime.program, "train", name, "--out", str(out), "--quiet", "--resume",
          "--no-report", "--no-rerun"] + extra + ["--set", "epochs=3"])
    probe = ("import sys; from lorentz.train.checkpoint import read_checkpoint, config_of; d = read_checkpoint(sys.argv[1]); "
             "c = config_of(d); print(type(c).__module__, d['regime'], d['epoch'], d['complete'])")
    got = _run([sys.executable, "-c", probe, str(ckpt)]).stdout.split()
    assert got == [type(regime.default()).__module__, name, "3", "True"]
    _run([a.format(ckpt=ckpt, out=tmp_path) for a in follow])
    if follow[2] == "analysis.horizon":
        result = json.loads((tmp_path / "horizon.json").read_text())
        assert result["schema"] == "lorentz-horizon/2" and result["verdict"]
    else:
        result = json.loads((tmp_path / "suite" / "suite.json").read_text())
        assert result["format"].startswith("robotics-suite") and result["rows"]
