"""The conventions every command keeps: strict JSON, typed and documented configuration keys,
--config files, machine-readable summaries, CSV export, help on every option, silenceable warnings."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from lorentz.train.files import strict_json, to_jsonable, write_json

torch.set_num_threads(1)


def _strict(text: str):
    """json.loads that refuses NaN / Infinity / -Infinity, as strict parsers do."""
    def refuse(name):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


# ---------------------------------------------------------------- strict JSON

def test_to_jsonable_turns_every_non_finite_number_into_null_recursively():
    obj = {"a": math.nan, "b": [math.inf, -math.inf, np.float32("nan"), torch.tensor(float("nan")),
                                np.int64(3), (1, 2.5)], "c": np.array([1.0, np.nan]), 4: {"d": np.bool_(True)},
           "e": torch.tensor([[1.0, float("inf")]]), "f": np.float64(0.25)}
    got = to_jsonable(obj)
    assert got == {"a": None, "b": [None, None, None, None, 3, [1, 2.5]], "c": [1.0, None], "4": {"d": True},
                   "e": [[1.0, None]], "f": 0.25}
    assert type(got["b"][4]) is int and type(got["f"]) is float and type(got["4"]["d"]) is bool
    with pytest.raises(TypeError):
        to_jsonable({"x": object()})


def test_write_json_is_strict_and_nan_round_trips_to_null(tmp_path):
    p = write_json(tmp_path / "r.json", {"loss": float("nan"), "sep": np.float64(2.0), "rows": [{"x": -math.inf}]})
    text = p.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert _strict(text) == {"loss": None, "sep": 2.0, "rows": [{"x": None}]}
    assert _strict(strict_json([math.nan], indent=None)) == [None]


def test_the_suite_rows_stream_is_strict_json(tmp_path):
    from robotics.common.suite_report import _progress

    spec = SimpleNamespace(rows_file=True, overwrite=False, progress_line=lambda done, total, row: "")
    show, stream = _progress(spec, tmp_path, quiet=True)
    show(1, 2, {"level": "L1", "separation": math.nan, "cost": np.float32(1.5)})
    show(2, 2, {"level": "L1", "separation": math.inf, "cost": 2.0})
    stream.close()
    rows = [_strict(line) for line in (tmp_path / "rows.jsonl").read_text().splitlines()]
    assert rows == [{"level": "L1", "separation": None, "cost": 1.5}, {"level": "L1", "separation": None, "cost": 2.0}]


def test_a_sampled_fields_meta_is_strict_json(tmp_path):
    from analysis.sampled import SampledField

    axes = (np.array([0.0, 1.0]), np.linspace(-1, 1, 5), np.linspace(-1, 1, 5))
    G = np.broadcast_to(np.diag([-1.0, 1.0, 1.0]), (2, 5, 5, 3, 3)).copy()
    path = SampledField(G, axes, (-1, 1, 1), {"source": "test", "r_h": float("nan"), "L": np.float64(3.0)}).save(
        tmp_path / "f.npz")
    with np.load(path) as z:
        assert _strict(str(z["meta"])) == {"source": "test", "r_h": None, "L": 3.0}
    assert SampledField.load(path).meta["r_h"] is None


def _suite(path, separation, passed=True):
    path.mkdir()
    (path / "suite.json").write_text(strict_json({"format": "robotics-suite2d", "rows": [
        {"level": "L1", "index": 0, "start": [0.0, 0.0], "goal": [1.0, 1.0], "pass": passed,
         "separation": separation}]}))
    return path


def test_compare_reads_null_separations_and_prints_strict_json(tmp_path, capsys):
    from robotics.__main__ import main

    a, b = _suite(tmp_path / "a", None), _suite(tmp_path / "b", 2.5, passed=False)
    assert main(["compare", str(a), str(b), "--json"]) == 0
    got = _strict(capsys.readouterr().out)
    assert got["common_queries"] == 1
    assert [(r["pass"], r["median_sep"]) for r in got["suites"]] == [(1, None), (0, 2.5)]
    assert main(["compare", str(a), str(b)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].rstrip().endswith("–") and lines[2].rstrip().endswith("2.50")
