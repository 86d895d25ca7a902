"""The planner's own failures as negatives (``paths.mine_every``, robotics.manipulator6d.mining) on
small pools: off, training is what it was; on, the mined paths collide under the dense check, come
from training-scene queries and enter the batches; a resumed run equals the uninterrupted one."""

import pytest
import torch

from lorentz.train.checkpoint import build_field, read_checkpoint
from lorentz.train.config import apply_overrides
from lorentz.train.loop import new_state, train

pytest.importorskip("ompl")

from lorentz.cli import run_training  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.regime import Manipulator6DTask, manipulator6d  # noqa: E402
from robotics.manipulator6d.scene import t1  # noqa: E402

torch.set_num_threads(1)

SMALL = ["batch_pos=8", "batch_neg=16", "n_pos=16", "n_neg=48", "eval_pos=12", "eval_neg=24", "eval_every=2",
         "checkpoint_every=1", "plan_checks=20000", "simplify_checks=2000", "hard_fraction=0.5"]
MINE = ["mine_every=2", "mine_queries=3", "mine_refine=false"]
OPTS = {"rerun": False, "report": False}


@pytest.fixture(scope="module")
def pools(tmp_path_factory):
    """A pool directory holding the small pools (built once; the mining keys do not enter their cache key)."""
    d = tmp_path_factory.mktemp("mine") / "pools"
    Manipulator6DTask(config(["epochs=1"], d))
    return d


def config(extra, pool_dir):
    return apply_overrides(manipulator6d(), SMALL + extra + [f"pool_dir={pool_dir}"])


class BareTask:
    """The task as the loop saw every task before it had hooks: batch, evaluate, scene, nothing else."""

    def __init__(self, task):
        self.task = task

    def batch(self, gen):
        return self.task.batch(gen)

    def evaluate(self, field, fmap):
        return self.task.evaluate(field, fmap)

    def scene(self):
        return self.task.scene()


def trained(cfg, task):
    state = new_state(cfg, build_field(cfg), torch.device("cpu"))
    return train(state, task)


@pytest.mark.parametrize("bad", ["mine_every=-1", "mine_queries=0", "mine_max=0", "mine_share=1.5",
                                 "mine_share=-0.1"])
def test_bad_mining_values_are_refused(bad):
    with pytest.raises(ValueError, match="mine_"):
        apply_overrides(manipulator6d(), [bad])


def test_mining_off_trains_exactly_as_before(pools):
    cfg = config(["epochs=4"], pools)
    assert cfg.paths.mine_every == 0  # the default: off
    task = Manipulator6DTask(cfg)
    hooked = trained(cfg, task)
    bare = trained(cfg, BareTask(Manipulator6DTask(cfg)))
    assert task.state_dict() is None and hooked.task_state is None and len(task.mined) == 0
    assert all(task.on_epoch(e, hooked.field) is None for e in range(1, 5))
    w1, w2 = hooked.field.state_dict(), bare.field.state_dict()
    assert all(torch.equal(w1[k], w2[k]) for k in w1)
    assert hooked.history[-1].keys() == bare.history[-1].keys()
    assert [h["loss"] for h in hooked.history] == [h["loss"] for h in bare.history]


def test_mined_paths_collide_come_from_training_queries_and_enter_the_batches(pools):
    cfg = config(["epochs=4"] + MINE, pools)
    task = Manipulator6DTask(cfg)
    state = trained(cfg, task)
    chk = ArmCollision(t1())
    mined = task.mined
    assert mined.dim() == 3 and mined.shape[1:] == (20, 6) and len(mined) >= 1
    assert not any(chk.dense_free(p) for p in mined)  # every mined path collides (dense check)
    ends = torch.cat([task.pool_pos[:, 0], task.pool_pos[:, -1]])
    for p in mined:  # its ends are a training positive's: a solved query of the training scene
        assert bool(torch.isclose(p[0], ends, rtol=0, atol=1e-12).all(-1).any())
        assert bool(torch.isclose(p[-1], ends, rtol=0, atol=1e-12).all(-1).any())
        assert not bool(chk.collides(p[[0, -1]]).any())
    rounds = [h for h in state.history if "mined" in h]
    assert [h["epoch"] for h in rounds] == [2, 4]
    assert rounds[-1]["mined_total"] == len(mined) == sum(h["mined"] for h in rounds)
    assert all(h["mined"] <= 3 * h["mine_fail_rate"] for h in rounds)
    assert torch.equal(state.task_state["mined"], mined)
    # mine_share 0.25 of 16: the last min(4, M) negatives of a batch are mined, the rest the pool's
    m = min(4, len(mined))
    _, neg = task.batch(torch.Generator().manual_seed(7))
    assert neg.shape == (16, 20, 6)
    assert all(bool((row == mined).all(-1).all(-1).any()) for row in neg[16 - m:])
    assert all(bool((row == task.pool_neg).all(-1).all(-1).any()) for row in neg[:16 - m])
    # and the training changed: the same run without mining ends elsewhere
    off = trained(config(["epochs=4"], pools), Manipulator6DTask(config(["epochs=4"], pools)))
    assert not torch.equal(next(iter(off.field.parameters())), next(iter(state.field.parameters())))


def test_mined_negatives_are_capped_newest_first_and_share_zero_joins_the_pool(pools):
    """With refinement (the suite's planner): the cap keeps the newest, rounds are reproducible."""
    cfg = config(["epochs=1", "mine_max=2", "mine_share=0", "mine_every=2", "mine_queries=3"], pools)
    task = Manipulator6DTask(cfg)
    field = build_field(cfg).eval()
    with torch.no_grad():
        first = task.on_epoch(2, field)
        after_first = task.mined.clone()
        assert task.on_epoch(3, field) is None  # not a mining epoch
        second = task.on_epoch(4, field)
    assert first["mined"] >= 1 and second["mined"] >= 1
    assert len(task.mined) == min(2, len(after_first) + int(second["mined"]))
    with torch.no_grad():  # epoch 4 alone, uncapped: the same queries and field give the same paths
        again = Manipulator6DTask(config(["epochs=1", "mine_max=100", "mine_every=2", "mine_queries=3"], pools))
        again.on_epoch(4, field)
    assert len(again.mined) == second["mined"]
    assert torch.equal(task.mined, torch.cat([after_first, again.mined])[-2:])  # the newest two
    # share 0: the batch is drawn from the pool and the mined together, as draw_from_pools does
    from lorentz.train.loop import draw_from_pools

    g1, g2 = torch.Generator().manual_seed(3), torch.Generator().manual_seed(3)
    _, neg = task.batch(g1)
    _, expect = draw_from_pools(task.pool_pos, torch.cat([task.pool_neg, task.mined]), 8, 16, g2)
    assert torch.equal(neg, expect)
    with pytest.raises(ValueError, match="mined"):
        task.load_state_dict({"mined": torch.zeros(3, 5, 6)})


def test_resumed_mining_run_equals_the_uninterrupted_one(pools, tmp_path):
    sets = SMALL + MINE + [f"pool_dir={pools}"]
    s1, c1 = run_training("manipulator6d", tmp_path / "a", sets + ["epochs=6"], quiet=True, options=OPTS)
    s2, c2 = run_training("manipulator6d", tmp_path / "b", sets + ["epochs=3"], quiet=True, options=OPTS)
    kept = read_checkpoint(c2)["task"]["mined"]
    assert len(kept) >= 1  # the epoch-2 round rides in the checkpoint, and epochs 4-6 draw from it
    s3, c3 = run_training("manipulator6d", tmp_path / "b", sets + ["epochs=6"], resume=True, quiet=True,
                          options=OPTS)
    w1, w3 = read_checkpoint(c1)["model"], read_checkpoint(c3)["model"]
    assert all(torch.equal(w1[k], w3[k]) for k in w1)
    assert [h["loss"] for h in s1.history] == [h["loss"] for h in s3.history]
    assert torch.equal(read_checkpoint(c1)["task"]["mined"], read_checkpoint(c3)["task"]["mined"])


def test_scene_counts_take_the_scenes_in_turn():
    from robotics.manipulator6d.mining import scene_counts

    assert scene_counts(0, 5, 1) == [5] and scene_counts(7, 5, 1) == [5]
    assert scene_counts(0, 3, 4) == [1, 1, 1, 0] and scene_counts(1, 3, 4) == [1, 1, 0, 1]
    # over S rounds every scene gets Q queries
    assert [sum(c) for c in zip(*(scene_counts(r, 3, 4) for r in range(4)))] == [3, 3, 3, 3]


def test_mining_on_several_scenes_keeps_each_path_with_its_scene(tmp_path):
    """scenes = 2: a round plans queries of both scenes; every mined path collides in its own scene,
    is a query of that scene's positives, and joins that scene's batches only; the scene index rides
    in the task state and a state without it is read as the first scene's."""
    cfg = apply_overrides(manipulator6d(), SMALL + ["scenes=2", "epochs=1", "mine_every=1", "mine_queries=6",
                                                    "mine_refine=false", f"pool_dir={tmp_path}"])
    task = Manipulator6DTask(cfg)
    field = build_field(cfg).eval()
    with torch.no_grad():
        for epoch in (1, 2, 3):
            task.on_epoch(epoch, field)
    scenes = task.mined_scene
    assert len(scenes) == len(task.mined) and set(scenes.tolist()) == {0, 1}
    for k in (0, 1):
        chk = ArmCollision(task.scenes[k])
        pos = task.pools[k][0]
        ends = torch.cat([pos[:, 0], pos[:, -1]])
        for p in task.mined[scenes == k]:
            assert not chk.dense_free(p)
            assert bool(torch.isclose(p[0], ends, rtol=0, atol=1e-12).all(-1).any())
            assert bool(torch.isclose(p[-1], ends, rtol=0, atol=1e-12).all(-1).any())
    for seed in range(6):  # a batch of scene k holds scene k's mined paths and pool negatives only
        _, neg, grid = task.batch(torch.Generator().manual_seed(seed))
        k = next(i for i, (_, _, g) in enumerate(task.pools) if g is grid)
        own = torch.cat([task.pools[k][1], task.mined[scenes == k]])
        assert all(bool((row == own).all(-1).all(-1).any()) for row in neg)
        assert any(bool((row == task.mined[scenes == k]).all(-1).all(-1).any()) for row in neg)
    state = task.state_dict()
    fresh = Manipulator6DTask(cfg)
    fresh.load_state_dict(state)
    assert torch.equal(fresh.mined, task.mined) and torch.equal(fresh.mined_scene, scenes)
    fresh.load_state_dict({"mined": task.mined})
    assert (fresh.mined_scene == 0).all()
    with pytest.raises(ValueError, match="mined_scene"):
        fresh.load_state_dict({"mined": task.mined, "mined_scene": torch.full((len(scenes),), 2)})
