"""Helpers for the analysis tests: one tiny trained btz3d checkpoint per test process."""

import atexit
import shutil
import tempfile
from functools import lru_cache
from pathlib import Path

import pytest
import torch


@lru_cache(maxsize=None)
def tiny_checkpoint_path() -> Path:
    """A 3-epoch btz3d run with small batches (~1 s), trained once per process."""
    from lorentz.cli import run_training

    torch.set_num_threads(1)
    out = Path(tempfile.mkdtemp(prefix="analysis_tiny_btz3d_"))
    atexit.register(shutil.rmtree, out, True)
    _, ckpt = run_training("btz3d", out, ["epochs=3", "n_pos=24", "n_neg=48", "eval_paths=16"], quiet=True,
                           options={"rerun": False, "report": False})
    return ckpt


@pytest.fixture
def tiny_checkpoint() -> Path:
    return tiny_checkpoint_path()
