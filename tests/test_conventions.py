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

    spec = SimpleNamespace(rows_file=True, overwrite=False, command="suite", progress_line=lambda done, total, row: "")
    show, close = _progress(spec, tmp_path, quiet=True, total=2)
    show(1, 2, {"level": "L1", "separation": math.nan, "cost": np.float32(1.5)})
    show(2, 2, {"level": "L1", "separation": math.inf, "cost": 2.0})
    close()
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


# ---------------------------------------------------------------- config REGIME: types, choices, meanings

REGIMES = ("btz3d", "schwarzschild4d", "planar2d", "manipulator6d")


@pytest.mark.parametrize("regime", REGIMES)
def test_every_key_of_every_regime_has_a_type_and_a_meaning(regime):
    from lorentz.train.config import describe, keys
    from lorentz.train.regime import get_regime

    cfg = get_regime(regime).default()
    rows = keys(cfg)
    assert [k.key for k in rows] == [k for k, _ in describe(cfg)]
    assert [k.default for k in rows] == [v for _, v in describe(cfg)]
    missing = [k.key for k in rows if not k.help.strip()]
    assert missing == []
    assert all(k.type in ("int", "float", "str", "bool") or k.type.startswith("tuple[") for k in rows)


def test_config_prints_key_type_default_choices_and_meaning(capsys):
    from lorentz.__main__ import main

    assert main(["config", "btz3d"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["key", "type", "default", "choices", "meaning"]
    radius = next(line for line in lines if line.startswith("paths.radius "))
    assert radius.split()[1:4] == ["str", "spatial", "spatial|spacetime"] and "norm of the spatial" in radius
    epochs = next(line for line in lines if line.startswith("train.epochs "))
    assert epochs.split()[1:4] == ["int", "400", "-"] and "training epochs" in epochs


def test_config_json_is_one_strict_object_with_the_same_facts(capsys):
    from lorentz.__main__ import main
    from lorentz.train.config import describe
    from lorentz.train.regime import get_regime

    assert main(["config", "schwarzschild4d", "--json"]) == 0
    got = _strict(capsys.readouterr().out)
    defaults = dict(describe(get_regime("schwarzschild4d").default()))
    assert list(got) == list(defaults)
    assert got["field.clamp.L_c"] == {"type": "float", "default": 8.0, "choices": None,
                                      "help": got["field.clamp.L_c"]["help"]}
    assert got["paths.time"]["choices"] == ["rising", "constant", "random"]
    assert got["field.grid_shape"]["default"] == [12, 12, 12, 12]
    assert all(v["help"] for v in got.values())


def test_robotics_config_json_lists_the_regimes_own_keys(capsys):
    from robotics.__main__ import main

    assert main(["config", "manipulator6d", "--json"]) == 0
    got = _strict(capsys.readouterr().out)
    assert got["paths.n_pos"]["default"] == 4800 and "positives" in got["paths.n_pos"]["help"]  # inherited meaning
    assert "arm" in got["field.readout"]["choices"]


def test_set_errors_quote_the_meaning_and_the_choices():
    from lorentz.train.config import ConfigError, apply_overrides
    from lorentz.train.regime import get_regime

    cfg = get_regime("btz3d").default()
    with pytest.raises(ConfigError, match=r"time=sideways: must be one of rising, constant, random \(paths.time: "):
        apply_overrides(cfg, ["time=sideways"])
    with pytest.raises(ConfigError, match=r"cannot read 'x' as int for epochs \(train.epochs: training epochs"):
        apply_overrides(cfg, ["epochs=x"])
    with pytest.raises(ConfigError, match="did you mean epochs"):
        apply_overrides(cfg, ["epochz=3"])
    assert apply_overrides(cfg, ["time=random"]).paths.time == "random"


# ---------------------------------------------------------------- --config FILE, OUT/config.json, train --json

FAST = {"epochs": 2, "field": {"grid_shape": [6, 6, 6], "feature_dim": 8, "cnn_hidden": 8, "mlp_hidden": 16},
        "paths": {"n_pos": 40, "n_neg": 80, "eval_paths": 32}}
TOML = """epochs = 3
train.lr = 0.01
[field]
grid_shape = [6, 6, 6]
feature_dim = 8
cnn_hidden = 8
mlp_hidden = 16
clamp.w = 0.02
[paths]
n_pos = 40
n_neg = 80
eval_paths = 32
"""
QUIET = ["--no-rerun", "--no-report", "--quiet"]


def test_config_file_sets_many_keys_set_overrides_it_and_config_json_is_saved(tmp_path, capsys):
    from lorentz.__main__ import main
    from lorentz.train.checkpoint import config_of, read_checkpoint
    from lorentz.train.config import to_dict

    (tmp_path / "c.toml").write_text(TOML)
    out = tmp_path / "run"
    assert main(["train", "btz3d", "--out", str(out), "--config", str(tmp_path / "c.toml"), "--set", "epochs=2"]
                + QUIET) == 0
    cfg = config_of(read_checkpoint(out / "ckpt.pt"))
    assert (cfg.train.epochs, cfg.train.lr, cfg.field.grid_shape, cfg.field.clamp.w, cfg.paths.n_neg) == (
        2, 0.01, (6, 6, 6), 0.02, 80)
    saved = _strict((out / "config.json").read_text())
    assert saved == json.loads(json.dumps(to_dict(cfg)))
    # the saved configuration is itself a --config file: the same run again
    again = tmp_path / "again"
    assert main(["train", "btz3d", "--out", str(again), "--config", str(out / "config.json")] + QUIET) == 0
    assert config_of(read_checkpoint(again / "ckpt.pt")) == cfg
    capsys.readouterr()


@pytest.mark.parametrize("text,name,message", [
    ("epochs = \n", "bad.toml", "bad.toml: not valid TOML"),
    ("epochz = 3\n", "unk.toml", "unk.toml: unknown configuration key 'epochz'; did you mean epochs?"),
    ('[train]\nepochs = "three"\n', "typ.toml", "typ.toml: train.epochs: expected int, got str 'three'"),
    ('{"regime": "planar2d"}', "other.json", "is a configuration of 'planar2d', not 'btz3d'"),
    ("[1, 2]", "list.json", "holds a table of keys, not a list"),
    ('{"epochs": 2,', "broken.json", "not valid JSON"),
])
def test_a_bad_config_file_is_one_line_and_exit_2(tmp_path, capsys, text, name, message):
    from lorentz.__main__ import main

    (tmp_path / name).write_text(text)
    with pytest.raises(SystemExit) as e:
        main(["train", "btz3d", "--out", str(tmp_path / "run"), "--config", str(tmp_path / name)] + QUIET)
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.count("\n") == 1 and err.startswith("error: ") and message in err
    assert not (tmp_path / "run").exists()


def test_train_json_dash_prints_only_json_on_stdout(tmp_path, capsys):
    from lorentz.__main__ import main

    (tmp_path / "c.json").write_text(json.dumps(FAST))
    out = tmp_path / "run"
    assert main(["train", "btz3d", "--out", str(out), "--config", str(tmp_path / "c.json"), "--json", "-"]
                + QUIET) == 0
    captured = capsys.readouterr()
    got = _strict(captured.out)
    assert (got["run_dir"], got["checkpoint"], got["epoch"], got["epochs"]) == (str(out), str(out / "ckpt.pt"), 2, 2)
    assert got["metrics"]["epoch"] == 2 and "loss" in got["metrics"] and got["seconds"] > 0
    assert "run        btz3d, 2/2 epochs" in captured.err  # the human summary went to standard error
    assert main(["train", "btz3d", "--out", str(out), "--resume", "--set", "epochs=3", "--json",
                 str(tmp_path / "s.json")] + QUIET) == 0
    assert _strict((tmp_path / "s.json").read_text())["metrics"]["epoch"] == 3
    assert capsys.readouterr().out.startswith("run        btz3d, 3/3 epochs")


# ---------------------------------------------------------------- analysis.report --csv

@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    from lorentz.__main__ import main

    d = tmp_path_factory.mktemp("tiny")
    (d / "c.json").write_text(json.dumps({**FAST, "epochs": 3, "train": {"eval_every": 2}}))
    assert main(["train", "btz3d", "--out", str(d / "run"), "--config", str(d / "c.json")] + QUIET) == 0
    return d / "run"


def test_report_csv_writes_one_row_per_epoch_with_the_union_of_keys(tiny_run, tmp_path, capsys):
    import csv

    from analysis.report import main
    from lorentz.train.checkpoint import read_checkpoint

    history = read_checkpoint(tiny_run / "ckpt.pt")["history"]
    assert main([str(tiny_run), "--csv", str(tmp_path / "h.csv")]) == 0
    with open(tmp_path / "h.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["epoch"] for r in rows] == ["1", "2", "3"]
    assert list(rows[0])[0] == "epoch" and set(rows[0]) == {k for h in history for k in h}
    assert rows[0]["separation"] == "" and float(rows[1]["separation"]) == history[1]["separation"]  # not evaluated
    assert float(rows[2]["loss"]) == history[2]["loss"]  # full precision
    nan_keys = [k for k, v in history[1].items() if isinstance(v, float) and math.isnan(v)]
    assert all(rows[1][k] == "" for k in nan_keys)
    capsys.readouterr()
    assert main([str(tiny_run / "ckpt.pt"), "--csv", "-"]) == 0
    assert capsys.readouterr().out == (tmp_path / "h.csv").read_text()


@pytest.mark.parametrize("extra,message", [([], "give --out OUT.html, --csv OUT.csv"),
                                           (["--csv", "-"], "--csv takes one run")])
def test_report_csv_refuses_what_is_not_one_run(tmp_path, capsys, extra, message):
    from analysis.report import main

    with pytest.raises(SystemExit) as e:
        main([str(tmp_path)] + extra)
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.startswith("error: ") and message in err and err.count("\n") == 1


# ---------------------------------------------------------------- help text on every option

COMMANDS = ("lorentz.__main__", "robotics.__main__", "analysis.horizon", "analysis.report")


def _undocumented(parser, name: str) -> list[str]:
    import argparse

    out = []
    for a in parser._actions:
        if isinstance(a, (argparse._HelpAction, argparse._VersionAction)):
            continue
        if isinstance(a, argparse._SubParsersAction):
            helps = {c.dest: c.help for c in a._choices_actions}
            for cmd, sub in a.choices.items():
                if not (helps.get(cmd) or "").strip():
                    out.append(f"{name} {cmd}")
                out += _undocumented(sub, f"{name} {cmd}")
            continue
        if a.help in (None, argparse.SUPPRESS) or not a.help.strip():
            out.append(f"{name}: {'/'.join(a.option_strings) or a.dest}")
    return out


@pytest.mark.parametrize("module", COMMANDS)
def test_every_option_of_every_command_has_help(module):
    import importlib

    parser = importlib.import_module(module).build_parser()  # as the command builds it
    assert _count(parser) >= 8  # the walk reaches the options of the subcommands too
    assert _undocumented(parser, module) == []


def _count(parser) -> int:
    import argparse

    return sum(sum(_count(s) for s in a.choices.values()) if isinstance(a, argparse._SubParsersAction) else 1
               for a in parser._actions)


def test_the_help_walker_sees_subcommands_and_missing_help():
    from lorentz.cli import Parser

    p = Parser(prog="x", version=True)
    sub = p.add_subparsers(dest="command")
    s = sub.add_parser("a", help="a command")
    s.add_argument("thing")
    s.add_argument("--ok", help="documented")
    sub.add_parser("b")
    assert _undocumented(p, "x") == ["x a: thing", "x b"]


# ---------------------------------------------------------------- warnings a caller can silence

def _recorder_that_cannot_spawn(tmp_path, monkeypatch):
    import rerun as rr

    from lorentz.train.regime import get_regime
    from lorentz.viz.recording import TrainingRecorder

    def no_viewer(self, *a, **k):
        raise RuntimeError("no viewer binary here\nsecond line")

    monkeypatch.setattr(rr.RecordingStream, "spawn", no_viewer)
    return TrainingRecorder(tmp_path / "t.rrd", get_regime("btz3d").default(), spawn=True)


def test_a_library_warning_is_silenced_by_the_caller(tmp_path, monkeypatch, capsys):
    import warnings

    from lorentz.train.warn import LorentzWarning

    rec = _recorder_that_cannot_spawn(tmp_path, monkeypatch)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rec._open()
    rec.rec.disconnect()
    assert capsys.readouterr().err == ""
    with pytest.warns(LorentzWarning, match=r"could not spawn a Rerun viewer \(no viewer binary here\); recording"):
        rec._open()
    rec.rec.disconnect()


def test_a_command_shows_a_warning_as_one_line(tmp_path, monkeypatch, capsys):
    import warnings

    from lorentz.cli import guarded

    rec = _recorder_that_cannot_spawn(tmp_path, monkeypatch)

    @guarded
    def command(argv=None) -> int:
        rec._open()
        rec.rec.disconnect()
        warnings.warn("numpy said so", RuntimeWarning)
        return 0

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        before = warnings.showwarning
        assert command() == 0
        assert warnings.showwarning is before  # restored after the command
    err = capsys.readouterr().err
    assert err.splitlines() == [f"warning: could not spawn a Rerun viewer (no viewer binary here); recording to "
                                f"{tmp_path / 't.rrd'} only", "warning: numpy said so (RuntimeWarning)"]
