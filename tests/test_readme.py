"""The README's Python API example runs as written, on tiny runs of the two regimes it names."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from analysis.verdicts import VERDICTS
from lorentz.cli import run_training

ROOT = Path(__file__).resolve().parents[1]


def _api_block() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python API"):]
    section = section[: section.index("\n## ", 1)]
    (block,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    return block


@pytest.mark.slow
def test_the_python_api_example_runs(tmp_path, monkeypatch, capsys):
    run_training("btz3d", tmp_path / "runs" / "btz", ["epochs=2", "n_pos=24", "n_neg=48", "eval_paths=16", "segments=8",
                                                      "cnn_hidden=8", "mlp_hidden=16", "feature_dim=8"], quiet=True)
    run_training("planar2d", tmp_path / "runs" / "p2d", ["scene=T1", "batch_pos=20", "batch_neg=40", "n_pos=40",
                                                         "n_neg=80", "eval_pos=10", "eval_neg=20", "epochs=2"], quiet=True)
    monkeypatch.chdir(tmp_path)
    exec(compile(_api_block(), "README.md (Python API)", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    verdict, *_ = out[0].split()
    assert verdict in VERDICTS
    points, cost, length = out[1].split()
    assert int(points) >= 2 and float(cost) > 0 and float(length) >= (2.4**2 + 2.0**2) ** 0.5 - 1e-9
    assert (tmp_path / "btz_field.npz").stat().st_size > 0
