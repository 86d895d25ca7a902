"""A short manipulator6d training run on small pools: the pools (cache, labels), the loss
going down, a held-out separation above 1, and the checkpoint rebuilding the same field."""

import math

import numpy as np
import pytest
import torch

from lorentz.train.checkpoint import build_field, load_field, save_checkpoint
from lorentz.train.config import apply_overrides
from lorentz.train.loop import new_state, train

pytest.importorskip("ompl")

from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.regime import Manipulator6DTask, build_pools, manipulator6d  # noqa: E402
from robotics.manipulator6d.scene import t1  # noqa: E402

SMALL = ["batch_pos=8", "batch_neg=16", "n_pos=16", "n_neg=48", "eval_pos=12", "eval_neg=24", "epochs=25",
         "eval_every=25", "checkpoint_every=25", "plan_checks=20000", "simplify_checks=2000"]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("m6d")
    cfg = apply_overrides(manipulator6d(), SMALL + [f"pool_dir={d / 'pools'}"])
    task = Manipulator6DTask(cfg)
    state = new_state(cfg, build_field(cfg), torch.device("cpu"))
    train(state, task)
    return cfg, task, state, d


def test_pools_are_labelled_and_cached(small_run):
    cfg, task, _, _ = small_run
    chk = ArmCollision(t1())
    assert task.pool_pos.shape == (16, 20, 6) and task.pool_neg.shape == (48, 20, 6)
    assert all(chk.dense_free(p) for p in task.pool_pos)
    assert bool(chk.label(task.pool_neg).all())
    again = Manipulator6DTask(cfg)
    assert again.pool_info["cached"] and torch.equal(again.pool_pos, task.pool_pos)


def test_short_training_separates_and_round_trips(small_run):
    cfg, task, state, d = small_run
    h = state.history
    assert np.mean([e["loss"] for e in h[-5:]]) < h[0]["loss"]
    assert h[-1]["separation"] > 1.0
    ckpt = save_checkpoint(state, d / "ckpt.pt")
    field, cfg2, _ = load_field(ckpt)
    assert cfg2 == cfg
    q = task.eval_pos[:3].reshape(-1, 6)
    with torch.no_grad():
        G1 = state.field(q, state.field.encode())
        G2 = field(q, field.encode())
    assert torch.equal(G1, G2)
    assert torch.allclose(G1, G1.transpose(-1, -2)) and bool((torch.linalg.eigvalsh(G1) >= 0.05 - 1e-12).all())


def test_suite6d_end_to_end_with_two_searches(small_run, tmp_path):
    """suite6d on the short run's checkpoint, L0 only, lattice + via: the table and rows are
    written, and the final path's pass is that of the search whose path it is (the cheaper)."""
    import json

    from robotics.__main__ import main

    cfg, task, state, d = small_run
    ckpt = save_checkpoint(state, d / "ckpt_suite.pt")
    out = tmp_path / "suite"
    rc = main(["suite6d", str(ckpt), "--out", str(out), "--levels", "L0", "--test-paths", "40",
               "--rrt-seconds", "1", "--search", "lattice+via", "--plan", "nodes=4", "--plan", "segments=16",
               "--no-figures"])
    assert rc == 0
    result = json.loads((out / "suite.json").read_text())
    (row,) = result["rows"]
    assert result["options"]["plan"]["nodes"] == 4
    cheaper = min(("lattice", "via"), key=lambda m: row[f"{m}_only_cost"])
    assert row["learned_cost"] == pytest.approx(row[f"{cheaper}_only_cost"], rel=1e-12)
    assert row["pass"] == row[f"{cheaper}_only_pass"]
    assert row["pass"] == (row["min_clearance"] >= 0) and ("penetration" in row) == (not row["pass"])
    assert "lattice alone: pass (%)" in (out / "table.txt").read_text()
    assert row["test_pos"] + row["test_neg"] == 40
    # the fine prices: finite, and no path is cheaper than its length at the metric's eigenvalue floor
    from lorentz.geometry.metric import MIN_EIGENVALUE
    assert row["straight_fine_cost"] >= math.sqrt(MIN_EIGENVALUE) * row["straight_length"] * (1 - 1e-9)
    assert row["learned_fine_cost"] >= math.sqrt(MIN_EIGENVALUE) * row["learned_length"] * (1 - 1e-9)
    assert math.isfinite(row["rrt_fine_cost"]) and row["rrt_pass"]
    page = (out / "report.html").read_text()
    assert "lattice alone: pass (%)" in page and "python -m robotics suite6d" in page


def _burn(seconds: float) -> None:
    import time

    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


def test_pools_are_bit_identical_under_load():
    """Work budgets (collision checks), not wall time, bound RRTConnect and the simplification,
    and each pool is planned in a fresh process (OMPL seeds its generator once per process), so
    the same configuration gives the same pool twice in one process, once on an idle machine and
    once with three processes spinning on its two cores."""
    import multiprocessing

    # hard queries only (the straight segment collides): with plan_checks=0, plan_seconds=0.03 and
    # simplify_seconds=0.02 instead, the two pools differ
    cfg = apply_overrides(manipulator6d(), ["batch_pos=2", "batch_neg=2", "n_pos=4", "n_neg=4", "hard_fraction=1.0",
                                            "plan_checks=5000", "simplify_checks=2000"])
    quiet = build_pools(cfg, "train", 4, 4)
    ctx = multiprocessing.get_context("spawn")
    burners = [ctx.Process(target=_burn, args=(120.0,), daemon=True) for _ in range(3)]
    for b in burners:
        b.start()
    try:
        loaded = build_pools(cfg, "train", 4, 4)
    finally:
        for b in burners:
            b.terminate()
    assert torch.equal(quiet[0], loaded[0]) and torch.equal(quiet[1], loaded[1])


def test_several_training_scenes_split_the_pools_and_feed_their_grids(tmp_path):
    """scenes=3: T1 and two suite-like scenes (L1: T1's spheres moved; L2: two random spheres),
    deterministic; the pools split 16 → 6/5/5 and 48 → 16 each, every scene's positives free and
    negatives colliding in *its* scene; every batch comes from one scene with that scene's grid,
    and the loop encodes the grid it is given (the step's field map is that scene's)."""
    from robotics.manipulator6d.regime import scene_grid, training_scenes

    cfg = apply_overrides(manipulator6d(), SMALL + ["batch_pos=4", "scenes=3", "epochs=6", f"pool_dir={tmp_path / 'pools'}"])
    scenes = training_scenes(cfg)
    assert scenes[0] == t1() and len(scenes) == 3 and scenes == training_scenes(cfg)
    assert len(scenes[1].spheres) == len(t1().spheres) and scenes[1] != t1() and len(scenes[2].spheres) == 2
    task = Manipulator6DTask(cfg)
    assert [len(p[0]) for p in task.pools] == [6, 5, 5] and [len(p[1]) for p in task.pools] == [16, 16, 16]
    for scene, (pos, neg, grid) in zip(scenes, task.pools):
        chk = ArmCollision(scene)
        assert all(chk.dense_free(p) for p in pos) and bool(chk.label(neg).all())
        assert torch.equal(grid, scene_grid(scene, cfg.field))
    seen = set()
    for e in range(12):
        pos, neg, grid = task.batch(torch.Generator().manual_seed(e))
        k = next(i for i, p in enumerate(task.pools) if p[2] is grid)
        seen.add(k)
        pool_pos, pool_neg, _ = task.pools[k]
        assert all(any(torch.equal(p, q) for q in pool_pos) for p in pos)
        assert all(any(torch.equal(p, q) for q in pool_neg) for p in neg)
    assert seen == {0, 1, 2}
    state = new_state(cfg, build_field(cfg), torch.device("cpu"))
    encoded = []
    encode = state.field.encode
    state.field.encode = lambda g=None: (encoded.append(g), encode(g))[1]
    train(state, task)
    grids = [g for g in encoded if g is not None]
    assert any(torch.equal(g, task.pools[1][2]) or torch.equal(g, task.pools[2][2]) for g in grids)
    assert state.epoch == 6 and all(np.isfinite(h["loss"]) for h in state.history)
    with pytest.raises(ValueError, match="smaller than a batch"):
        apply_overrides(manipulator6d(), SMALL + ["scenes=4"])
