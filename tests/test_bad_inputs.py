"""Nothing gets past: every bad input to a command is one line ``error: …``, exit 2, nothing written.

Named regression cases (the reproducers of the hardening issue) run in-process through each
command's ``main``; property tests (hypothesis) generate bad ``--set`` values, reference strings,
``.npz`` files and checkpoint bytes and assert the same rule for each.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, given, settings, strategies as st

from analysis import horizon
from lorentz import __main__ as lorentz_main
from lorentz.cli import run_training
from lorentz.train.checkpoint import read_checkpoint
from robotics import __main__ as robotics_main

FAST = ["grid_shape=6,6,6", "feature_dim=8", "cnn_hidden=8", "mlp_hidden=16", "n_pos=24", "n_neg=48",
        "eval_paths=16", "segments=8", "epochs=1"]
MAINS = {"lorentz": lorentz_main.main, "horizon": horizon.main, "robotics": robotics_main.main}


BUDGET = 1 << 30  # the memory budget of every command run here: 1 GiB


@pytest.fixture(autouse=True)
def _budget():
    from lorentz.train.budget import set_budget

    set_budget(BUDGET)
    yield
    set_budget(None)


def _peak() -> int:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: KiB


def refused(capsys, command: str, argv: list[str]) -> str:
    """Run ``command argv``; assert exit 2, exactly one stderr line ``error: …``, and a peak memory
    that grew by less than the budget (nothing was allocated before the refusal); return the line."""
    before = _peak()
    with pytest.raises(SystemExit) as e:
        MAINS[command](argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2, (argv, err)
    assert len(err) == 1 and err[0].startswith("error: "), (argv, err)
    assert _peak() - before < BUDGET, (argv, "peak memory grew past the budget")
    return err[0]


def _files(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file())


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    eye = np.tile(np.diag([-1.0, 1, 1]), (2, 5, 5, 1, 1))
    axes = {"axis_0": np.linspace(-1, 1, 2), "axis_1": np.linspace(-1, 1, 5), "axis_2": np.linspace(-1, 1, 5)}
    sig = np.array([-1, 1, 1])
    np.savez(d / "zero_G.npz", G=np.zeros_like(eye), signature=sig, **axes)  # degenerate at every node
    np.savez(d / "signature_1.5.npz", G=eye, signature=np.array([-1.5, 1, 1.5]), **axes)
    np.savez(d / "complex_axes.npz", G=eye, signature=sig, **{**axes, "axis_0": axes["axis_0"] + 1j})
    np.savez(d / "empty_time.npz", G=np.zeros((0, 5, 5, 3, 3)), signature=sig, **{**axes, "axis_0": np.zeros(0)})
    np.savez(d / "deep_meta.npz", G=eye, signature=sig, meta=np.asarray("[" * 100_000 + "]" * 100_000), **axes)
    np.savez(d / "two_nodes_7d.npz", G=np.tile(np.diag([-1.0] + [1.0] * 6), (1,) + (2,) * 6 + (1, 1)),
             signature=np.array([-1] + [1] * 6), **{f"axis_{k}": np.linspace(-1, 1, 2 if k else 1) for k in range(7)})
    header = io.BytesIO()  # a 1 KB file whose header declares 240 TiB
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (5, 4096, 4096, 4096, 4, 4)})
    with zipfile.ZipFile(d / "bomb.npz", "w") as z:
        z.writestr("G.npy", header.getvalue() + bytes(64))
    header = io.BytesIO()  # a real bomb: 1.5 GiB of zeros behind a header that says so, deflated to ~1.5 MB;
    # inflating it would grow the peak past the budget, which refused() checks
    shape = (3, 64, 64, 64, 16, 4, 4)
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": shape})
    with zipfile.ZipFile(d / "deflated_bomb.npz", "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        with z.open("G.npy", "w", force_zip64=True) as fh:
            fh.write(header.getvalue())
            block = bytes(1 << 24)
            for _ in range(int(np.prod(shape)) * 8 // len(block)):
                fh.write(block)
    (d / "text.pt").write_text("hello, I am not a checkpoint\n")
    (d / "a_file").write_text("x")
    return d


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    run_training("btz3d", out, FAST, quiet=True)
    return out


NPZ_CASES = ["zero_G", "signature_1.5", "complex_axes", "empty_time", "deep_meta", "two_nodes_7d", "bomb",
             "deflated_bomb", "text.pt"]


@pytest.mark.parametrize("name", NPZ_CASES)
def test_bad_files_are_refused_by_the_validator(capsys, bad_files, name, tmp_path):
    path = bad_files / (name if "." in name and not name.startswith("signature") else f"{name}.npz")
    refused(capsys, "horizon", [str(path), "--json", str(tmp_path / "out.json")])
    assert _files(tmp_path) == []


OPTION_CASES = [
    (["minkowski:n=6"], "memory budget"),
    (["schwarzschild-ks:M=0.15", "--resolution", "1000000000"], "memory budget"),
    (["btz:M=0.25", "--slices", "10000000"], "memory budget"),
    (["schwarzschild-ks:M=0.15", "--paths", "1000000000"], "memory budget"),
    (["schwarzschild-ks:M=0.15", "--symmetry-samples", "1000000000"], "memory budget"),
    (["schwarzschild-ks:M=0.15", "--resolution", "2"], "at least 5"),
    (["schwarzschild-ks:M=0.15", "--resolution", "4", "--slices", "1"], "at least 5"),
    (["btz:M=1,M=2"], "given twice"),
    (["btz:M=0.25", "--t", "5"], "in the box"),
    (["btz:M=0.25", "--t", "0", "--slices", "3"], "not both"),
    (["btz:M=0.25", "--fit-core", "nan"], "--fit-core"),
    (["btz:M=0.25", "--static-tol", "inf"], "--static-tol"),
    (["btz:M=0.25", "--rerun", "/proc/x.rrd"], "cannot be written"),
    (["btz:M=0.25", "--resolution", "x"], "invalid int value"),
    (["btz:M=0.25", "--max-memory", "lots"], "memory size"),
]


@pytest.mark.parametrize("argv,says", OPTION_CASES, ids=[" ".join(a)[:40] for a, _ in OPTION_CASES])
def test_bad_validator_options_are_refused(capsys, argv, says):
    assert says in refused(capsys, "horizon", argv)


TRAIN_CASES = [
    (["--set", "grid_shape=1000,1000,1000"], "memory budget"),
    (["--set", "segments=100000000"], "memory budget"),
    (["--set", "lr=inf"], "lr must be"), (["--set", "lr=1e300"], "lr must be"),
    (["--set", "feature_dim=0"], "feature_dim"), (["--set", "mlp_hidden=0"], "mlp_hidden"),
    (["--set", "pe_frequencies=-1"], "pe_frequencies"), (["--set", "grad_clip=nan"], "grad_clip"),
    (["--set", "L_c=0.1"], "L_c >= L_f"), (["--set", "seed=-1"], "seed"), (["--set", "epochs=abc"], "epochs"),
    (["--device", "bogus"], "device"), (["--resume"], "no checkpoint"), (["--max-memory", "0"], "memory size"),
]


@pytest.mark.parametrize("extra,says", TRAIN_CASES, ids=[" ".join(a)[:40] for a, _ in TRAIN_CASES])
def test_bad_training_requests_are_refused_and_write_nothing(capsys, tmp_path, extra, says):
    out = tmp_path / "run"
    assert says in refused(capsys, "lorentz", ["train", "btz3d", "--out", str(out), "--quiet"] + extra)
    assert not out.exists()


def test_out_must_be_a_writable_directory(capsys, bad_files):
    assert "is a file" in refused(capsys, "lorentz", ["train", "btz3d", "--out", str(bad_files / "a_file")])
    refused(capsys, "lorentz", ["train", "btz3d", "--out", str(bad_files / "a_file" / "sub")])
    assert "--workers" in refused(capsys, "lorentz", ["scan", "decay", "--out", str(bad_files / "s"), "--workers", "0"])
    assert "--seeds" in refused(capsys, "lorentz", ["scan", "decay", "--out", str(bad_files / "s"), "--seeds", "-1"])


def test_resume_refuses_a_change_that_would_orphan_the_weights(capsys, tiny_run):
    before = read_checkpoint(tiny_run / "ckpt.pt")
    line = refused(capsys, "lorentz", ["train", "btz3d", "--out", str(tiny_run), "--resume", "--quiet"]
                   + [a for s in FAST + ["mlp_hidden=8"] for a in ("--set", s)])
    assert "field.mlp_hidden: 16 → 8" in line
    after = read_checkpoint(tiny_run / "ckpt.pt")
    assert after["digest"] == before["digest"] and after["epoch"] == before["epoch"]


def test_a_damaged_weight_is_refused_by_its_digest(capsys, tiny_run, tmp_path):
    raw = bytearray((tiny_run / "ckpt.pt").read_bytes())
    with zipfile.ZipFile(tiny_run / "ckpt.pt") as z:
        member = max((i for i in z.infolist() if "/data/" in i.filename), key=lambda i: i.file_size)
    start = member.header_offset + 30 + len(member.filename.encode()) + len(member.extra) + 16
    for k in range(64):
        raw[start + k] ^= 0xFF
    bad = tmp_path / "ckpt.pt"
    bad.write_bytes(bytes(raw))
    assert "digest" in refused(capsys, "horizon", [str(bad)])
    assert "digest" in refused(capsys, "lorentz", ["train", "btz3d", "--out", str(tmp_path), "--resume"])


def test_a_second_writer_is_refused_while_the_first_holds_the_run(capsys, tmp_path):
    from lorentz.train.files import RunLock

    with RunLock(tmp_path / "run"):
        line = refused(capsys, "lorentz", ["train", "btz3d", "--out", str(tmp_path / "run"), "--quiet"]
                       + [a for s in FAST for a in ("--set", s)])
    assert "being written by another run (pid" in line
    assert not (tmp_path / "run" / "ckpt.pt").exists()


def test_orphaned_temporary_files_are_swept_when_a_run_starts(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "ckpt.pt.abc123.tmp").write_bytes(b"half a checkpoint")
    run_training("btz3d", out, FAST, quiet=True)
    assert sorted(p.name for p in out.iterdir()) == [".lock", "ckpt.pt", "config.json"]


def test_robotics_commands_refuse_foreign_checkpoints(capsys, bad_files):
    assert "not a readable lorentz checkpoint" in refused(
        capsys, "robotics", ["plan2d", str(bad_files / "text.pt"), "--scene", "T1", "--start", "0,0", "--goal", "1,1"])


# ---------------------------------------------------------------- generated inputs

KEYS = ["lr", "epochs", "seed", "grad_clip", "mlp_hidden", "feature_dim", "pe_frequencies", "L_c", "L_f", "w",
        "r_tr", "n_pos", "segments", "grid_shape", "checkpoint_every", "bogus_key"]
BAD_VALUES = st.one_of(st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e300", "-1e300", "abc", "", "1,2", "[]",
                                        "None", "True", "0x10", "1e400"]),
                       st.text(alphabet="abc!@#-,.=", min_size=1, max_size=6))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from(KEYS), value=BAD_VALUES)
def test_generated_set_values_are_refused_or_valid(capsys, tmp_path_factory, key, value):
    """A --set value is either refused with one line, or a valid configuration (checked by
    building it, not training it)."""
    from lorentz.cli import prepare_config
    from lorentz.train.budget import require, training_bytes

    try:
        cfg = prepare_config("btz3d", FAST + [f"{key}={value}"], None)
        require(training_bytes(cfg), "run")
    except (ValueError, KeyError):
        out = tmp_path_factory.mktemp("gen") / "run"
        refused(capsys, "lorentz", ["train", "btz3d", "--out", str(out), "--quiet"]
                + [a for s in FAST + [f"{key}={value}"] for a in ("--set", s)])
        assert not out.exists()


REFERENCE_TEXT = st.one_of(
    st.builds(lambda f, k, v: f"{f}:{k}={v}", st.sampled_from(["btz", "schwarzschild", "kerr-ks", "vaidya", "de-sitter",
                                                                 "minkowski", "reissner-nordstrom", "nosuch"]),
              st.sampled_from(["M", "a", "Q", "l", "n", "J", "M0", "x", ""]),
              st.sampled_from(["-1", "nan", "1e9", "0", "abc", "2,M=1", "1e-300", "inf"])),
    st.text(alphabet="btzschwar:=,M0.-", min_size=1, max_size=12))


@settings(max_examples=60, deadline=None)
@given(text=REFERENCE_TEXT)
def test_generated_reference_strings_are_refused_or_parsed(text):
    """A reference string either parses into a reference or is refused with one line."""
    from analysis.reference_common import ReferenceError
    from analysis.references import looks_like_reference, parse_reference

    if not looks_like_reference(text):
        return
    try:
        parse_reference(text)
    except ReferenceError as e:
        assert str(e) and "\n" not in str(e)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(min_size=0, max_size=400), keep=st.integers(0, 2000))
def test_damaged_checkpoint_bytes_are_refused(capsys, tiny_run, tmp_path_factory, data, keep):
    """A checkpoint cut short and/or overwritten with arbitrary bytes is refused with one line."""
    raw = (tiny_run / "ckpt.pt").read_bytes()
    mangled = raw[:keep] + data if keep < len(raw) - 1 else data + raw[len(data):]
    if mangled == raw:
        return
    path = tmp_path_factory.mktemp("ck") / "ckpt.pt"
    path.write_bytes(mangled)
    refused(capsys, "horizon", [str(path)])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(shape=st.lists(st.integers(0, 7), min_size=1, max_size=4), dtype=st.sampled_from(["<f8", "<c16", "<i8", "|b1"]),
       value=st.sampled_from(["eta", 0.0, np.nan, np.inf, 1.0]))
def test_generated_npz_fields_are_refused_or_read(capsys, tmp_path_factory, shape, dtype, value):
    """An .npz of arbitrary shape, dtype and content is read as a sampled field or refused with one line."""
    d, dirpath = len(shape), tmp_path_factory.mktemp("npz")
    node = np.diag([-1.0] + [1.0] * (d - 1)) if value == "eta" else np.full((d, d), value)
    with np.errstate(invalid="ignore"):  # NaN cast to an integer dtype is part of the input
        G = np.broadcast_to(node, tuple(shape) + (d, d)).astype(dtype)
    arrays = {"G": G, "signature": np.array([-1] + [1] * (d - 1))}
    arrays.update({f"axis_{k}": np.linspace(-1, 1, n) for k, n in enumerate(shape)})
    np.savez(dirpath / "f.npz", **arrays)
    out = dirpath / "out.json"
    try:
        horizon.main([str(dirpath / "f.npz"), "--json", str(out)])
    except SystemExit as e:
        err = capsys.readouterr().err.strip().splitlines()
        assert e.code == 2 and len(err) == 1 and err[0].startswith("error: "), err
        assert not out.exists()
    else:
        assert json.loads(out.read_text())["schema"] == "lorentz-horizon/2"


def test_sigterm_is_handled_as_ctrl_c_and_the_run_resumes(tmp_path):
    """SIGTERM mid-run: one line, exit 143, the last checkpoint complete, --resume continues it."""
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    sets = [a for s in FAST[:-1] + ["epochs=100000", "checkpoint_every=1"] for a in ("--set", s)]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "lorentz", "train", "btz3d", "--out", str(out), "--quiet",
                             "--no-rerun", "--no-report"] + sets, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.time() + 120
    while not (out / "ckpt.pt").exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143
    assert err.strip().splitlines() == ["terminated; every file written so far is complete (a training run "
                                        "continues with --resume)"]
    epoch = read_checkpoint(out / "ckpt.pt")["epoch"]
    assert epoch >= 1
    state, _ = run_training("btz3d", out, FAST[:-1] + [f"epochs={epoch + 1}", "checkpoint_every=1"], resume=True,
                            quiet=True)
    assert state.epoch == epoch + 1


def test_nan_weights_and_mistyped_fields_are_refused(capsys, tiny_run, tmp_path):
    from lorentz.train.checkpoint import tensor_digest

    data = torch.load(tiny_run / "ckpt.pt", weights_only=True)
    key = next(k for k, v in data["model"].items() if v.is_floating_point())
    nan = {**data, "model": {**data["model"], key: data["model"][key] * float("nan")}}
    nan["digest"] = tensor_digest({"model": nan["model"], "optimizer": nan["optimizer"]})  # a consistent file
    torch.save(nan, tmp_path / "nan.pt")
    assert "NaN or inf" in refused(capsys, "horizon", [str(tmp_path / "nan.pt")])
    torch.save({**data, "epoch": "abc"}, tmp_path / "epoch.pt")
    assert "wrong type" in refused(capsys, "horizon", [str(tmp_path / "epoch.pt")])


def test_an_optimizer_state_that_does_not_fit_is_refused_on_resume(capsys, tiny_run, tmp_path):
    """A consistent file (its digest recomputed) whose Adam moments have the wrong shape: one line on --resume."""
    from lorentz.train.checkpoint import tensor_digest

    data = torch.load(tiny_run / "ckpt.pt", weights_only=True)
    opt = data["optimizer"]
    state = {**opt["state"], 0: {**opt["state"][0], "exp_avg": torch.zeros(3, 1)}}
    bad = {**data, "optimizer": {**opt, "state": state}}
    bad["digest"] = tensor_digest({"model": bad["model"], "optimizer": bad["optimizer"]})
    torch.save(bad, tmp_path / "ckpt.pt")
    line = refused(capsys, "lorentz", ["train", "btz3d", "--out", str(tmp_path), "--resume", "--quiet"]
                   + [a for s in FAST for a in ("--set", s)])
    assert "optimizer state does not fit" in line and "shape" in line


def test_deeply_nested_scene_json_is_refused(capsys, tmp_path):
    scene = tmp_path / "scene.json"
    scene.write_text("[" * 100_000 + "]" * 100_000)
    assert "nested too deeply" in refused(capsys, "robotics", ["train", "planar2d", "--scene", str(scene), "--out",
                                                               str(tmp_path / "run")])


OBSTACLE = st.fixed_dictionaries({}, optional={
    "type": st.sampled_from(["circle", "rectangle", "triangle", "polygon", "corridor", "lshape", "hexagon", 3]),
    "center": st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=2)), max_size=3),
    "radius": st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.none(), st.text(max_size=2)),
    "size": st.lists(st.floats(-2, 2), max_size=3),
    "vertices": st.lists(st.lists(st.floats(-2, 2, allow_nan=False), min_size=2, max_size=3), max_size=6),
    "angle": st.floats(allow_nan=True), "extra": st.integers()})


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(obstacles=st.lists(OBSTACLE, max_size=4), name=st.one_of(st.text(max_size=3), st.integers()))
def test_generated_scenes_are_refused_with_one_line_or_read(capsys, tmp_path_factory, obstacles, name):
    """A scene file is either a Scene or refused with one line, by the library and by the command."""
    from robotics.planar2d.scene import SceneError, scene_from_json

    try:
        scene_from_json({"obstacles": obstacles, "name": name})
    except SceneError as e:
        assert str(e) and "\n" not in str(e)
        d = tmp_path_factory.mktemp("scene")
        (d / "scene.json").write_text(json.dumps({"obstacles": obstacles, "name": name}))
        refused(capsys, "robotics", ["train", "planar2d", "--scene", str(d / "scene.json"), "--out", str(d / "run")])
        assert not (d / "run").exists()


VALIDATOR_OPTIONS = ["--resolution", "--slices", "--t", "--margin", "--zero-tol", "--static-tol", "--symmetry-samples",
                     "--paths", "--fit-core", "--seed", "--threads", "--device", "--expect", "--max-memory"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(option=st.sampled_from(VALIDATOR_OPTIONS), value=BAD_VALUES)
def test_generated_validator_options_are_refused_or_run(capsys, tmp_path_factory, option, value):
    """An option value is refused with one line, or the validator runs and writes its JSON."""
    out = tmp_path_factory.mktemp("opt") / "out.json"
    argv = ["btz:M=0.25", "--json", str(out), option, value]
    if option not in ("--resolution", "--t", "--slices"):
        argv += ["--resolution", "8", "--slices", "1"]
    try:
        code = horizon.main(argv)
    except SystemExit as e:
        err = capsys.readouterr().err.strip().splitlines()
        assert e.code == 2 and len(err) == 1 and err[0].startswith("error: "), (argv, err)
        assert not out.exists()
    else:
        assert code in (0, 1) and json.loads(out.read_text())["schema"] == "lorentz-horizon/2"


def test_suite_requests_over_their_limits_are_refused(capsys, tmp_path):
    # before any field is loaded: the options are checked first (the checkpoint here is not even read)
    missing = str(tmp_path / "none.pt")
    assert "memory budget" in refused(capsys, "robotics", ["suite", missing, "--out", str(tmp_path / "s"),
                                                           "--test-paths", "1000000000,1000000000"])
    assert "[0, 10000] per level" in refused(capsys, "robotics", ["suite", missing, "--out", str(tmp_path / "s"),
                                                                   "--levels", "L1", "--counts", "100000000"])
    assert not (tmp_path / "s").exists()
