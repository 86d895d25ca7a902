"""The training loop: determinism, resume ≡ uninterrupted, checkpoints, the CLI's errors."""

import os
import subprocess
import sys

import pytest
import torch

from lorentz.train.checkpoint import CheckpointError, load_field, read_checkpoint
from lorentz.cli import run_training

FAST = ["grid_shape=6,6,6", "feature_dim=8", "cnn_hidden=8", "mlp_hidden=16", "n_pos=40", "n_neg=80",
        "eval_paths=32", "checkpoint_every=2"]
OPTS = {"rerun": False, "report": False}


def weights(path):
    return read_checkpoint(path)["model"]


def test_same_seed_same_run_and_resume_is_exact(tmp_path):
    s1, c1 = run_training("btz3d", tmp_path / "a", FAST + ["epochs=6"], quiet=True, options=OPTS)
    s2, c2 = run_training("btz3d", tmp_path / "b", FAST + ["epochs=3"], quiet=True, options=OPTS)
    s3, c3 = run_training("btz3d", tmp_path / "b", FAST + ["epochs=6"], resume=True, quiet=True, options=OPTS)
    assert c2 == c3 and s3.epoch == 6 and len(s3.history) == 6
    w1, w3 = weights(c1), weights(c3)
    assert all(torch.equal(w1[k], w3[k]) for k in w1)
    assert [h["loss"] for h in s1.history] == [h["loss"] for h in s3.history]
    assert not [p for p in os.listdir(tmp_path / "b") if p.endswith(".tmp")]


def test_training_separates_ingoing_from_outgoing(tmp_path):
    """Default network, smaller batches, 20 epochs (~3 s): measured loss 0.95 → 0.06, separation 0.93 → 13.8."""
    sets = ["n_pos=100", "n_neg=200", "eval_paths=64", "epochs=20"]
    state, ckpt = run_training("btz3d", tmp_path / "r", sets, quiet=True, options=OPTS)
    first, last = state.history[0], state.history[-1]
    assert last["loss"] < 0.5 * first["loss"]
    assert last["separation"] > 3.0  # fresh held-out paths: outgoing dearer than ingoing
    field, cfg, data = load_field(ckpt)
    assert data["complete"] and cfg.train.epochs == 20


def test_refuses_to_overwrite_and_checks_regime(tmp_path):
    run_training("btz3d", tmp_path / "r", FAST + ["epochs=1"], quiet=True, options=OPTS)
    with pytest.raises(ValueError, match="--resume"):
        run_training("btz3d", tmp_path / "r", FAST + ["epochs=1"], quiet=True, options=OPTS)
    with pytest.raises(ValueError, match="holds a btz3d run"):
        run_training("schwarzschild4d", tmp_path / "r", [], resume=True, quiet=True, options=OPTS)


def test_damaged_and_foreign_checkpoints(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="not a readable"):
        read_checkpoint(bad)
    torch.save({"hello": 1}, tmp_path / "foreign.pt")
    with pytest.raises(CheckpointError, match="not a lorentz checkpoint"):
        read_checkpoint(tmp_path / "foreign.pt")
    with pytest.raises(CheckpointError, match="no such"):
        read_checkpoint(tmp_path / "missing.pt")
    # a pickle that would run code is refused by weights_only=True
    class Evil:
        def __reduce__(self):
            return (os.system, ("echo pwned",))
    torch.save({"format": "lorentz-checkpoint", "x": Evil()}, tmp_path / "evil.pt")
    with pytest.raises(CheckpointError, match="unsafe"):
        read_checkpoint(tmp_path / "evil.pt")


@pytest.mark.parametrize("args,msg", [
    (["train", "nope", "--out", "X"], "unknown regime"),
    (["train", "btz3d", "--out", "X", "--set", "bogus=1"], "unknown configuration key"),
    (["train", "btz3d", "--out", "X", "--set", "w=zero"], "cannot read"),
    (["scan", "decay", "--out", "X", "--seeds", "a,b"], "--seeds"),
])
def test_cli_errors_are_one_line(tmp_path, args, msg):
    args = [a if a != "X" else str(tmp_path / "x") for a in args]
    r = subprocess.run([sys.executable, "-m", "lorentz", *args], capture_output=True, text=True)
    assert r.returncode == 2
    assert msg in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_the_scan_command_trains_validates_and_tabulates_its_cells(tmp_path, monkeypatch, capsys):
    # one cell of Table 2 at tiny settings, through the scan's worker pool and the validator program
    import json

    from lorentz import __main__ as lorentz_main
    from lorentz import scan

    one = scan.decay_jobs([0])[:1]
    monkeypatch.setattr(scan, "decay_jobs", lambda seeds: one)
    assert lorentz_main.main(["scan", "decay", "--out", str(tmp_path), "--workers", "1"] +
                             [a for s in FAST + ["epochs=2"] for a in ("--set", s)]) == 0
    table = capsys.readouterr().out.splitlines()
    assert len(table) == 2 and table[1].split()[:3] == ["0.08", "0.35", "0"]
    result = json.loads((tmp_path / "scan.json").read_text())
    (row,) = result["rows"]
    assert row["tag"] == one[0].tag and row["validator"]["schema"] == "lorentz-horizon/2"
    assert (tmp_path / one[0].tag / "ckpt.pt").exists()
