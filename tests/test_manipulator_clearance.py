"""paths.clearance of the manipulator6d regime: the inflated checker (closed form against the
plain one), positives that keep the clearance under the dense check, hard queries still
decided by the true arm, and the pool cache key (the paper's pools keep theirs)."""

import numpy as np
import pytest
import torch

from lorentz.train.config import apply_overrides
from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.paths import cache_key, random_free
from robotics.manipulator6d.regime import manipulator6d, pool_payload
from robotics.manipulator6d.scene import Sphere, SphereScene, t1

torch.set_num_threads(1)


def test_inflated_checker_shifts_the_moving_links_only():
    chk = ArmCollision(t1())
    q = torch.from_numpy(np.random.default_rng(0).uniform(-np.pi, np.pi, (64, 6)))
    base, infl = chk.link_sphere_clearance(q), chk.inflated(0.05).link_sphere_clearance(q)
    # link 0 (base → shoulder) is fixed and keeps ρ; links 1..5 lose exactly the margin (float64)
    assert torch.equal(infl[..., 0, :], base[..., 0, :])
    assert torch.allclose(infl[..., 1:, :], base[..., 1:, :] - 0.05, rtol=0, atol=1e-15)
    assert torch.equal(chk.inflated(0.02).inflated(0.03).link_radii, chk.inflated(0.05).link_radii)
    assert torch.equal(chk.inflated(0.0).clearance(q), chk.clearance(q))


def test_positives_keep_the_clearance_and_hard_queries_stay_hard():
    pytest.importorskip("ompl")
    from robotics.manipulator6d.paths import rrt_positives

    c = 0.1
    sc = SphereScene((Sphere((0.4, 0.3, 0.5), 0.15),))
    chk = ArmCollision(sc)
    pos, st = rrt_positives(chk, np.random.default_rng(4), 4, points=20, hard_fraction=1.0, plan_seconds=1.0,
                            simplify_seconds=0.05, seed=3, clearance=c)
    assert pos.shape == (4, 20, 6) and st.queries >= 4
    # every straight segment between the endpoints collides for the true arm (hard queries) ...
    assert bool(chk.label(torch.from_numpy(pos[:, [0, -1]])).all())
    # ... yet the paths keep every moving link ≥ c from the sphere under the dense check.  OMPL
    # checked its own edges at joint steps ≤ 0.01 rad and the dense check subdivides the
    # resampled polyline differently, so between two states OMPL checked a link may dip a little
    # below c: 0.02 is allowed.  (With the option ignored these queries give minimum moving-link
    # clearances 0.0001, 0.02, 0.04; with it, ≥ 0.106.)
    assert all(chk.inflated(c - 0.02).dense_free(torch.from_numpy(p)) for p in pos)
    ends = torch.from_numpy(pos[:, [0, -1]].reshape(-1, 6))
    assert bool((chk.link_sphere_clearance(ends)[..., 1:, :] >= c).all())


def test_cache_key_includes_the_clearance_and_keeps_the_papers():
    paper = manipulator6d()
    clear = apply_overrides(paper, ["paths.clearance=0.05"])
    assert "clearance" not in pool_payload(paper, "train", 4800, 14400)
    # the key of the paper's cached training pool (runs/m6d_paper/pools/pools-train-<key>.npz), built
    # with wall-time budgets (plan_checks=0); the default work budgets make another pool, another key
    timed = apply_overrides(paper, ["paths.plan_checks=0"])
    assert cache_key(pool_payload(timed, "train", 4800, 14400)) == "0e19ac8d549088af"
    work = pool_payload(paper, "train", 4800, 14400)
    assert (work["plan_checks"], work["simplify_checks"]) == (50_000, 6_000) and "plan_seconds" not in work
    assert cache_key(work) != "0e19ac8d549088af"
    assert cache_key(pool_payload(clear, "train", 4800, 14400)) != cache_key(pool_payload(paper, "train", 4800, 14400))
    assert pool_payload(clear, "eval", 200, 400)["clearance"] == 0.05
    with pytest.raises(ValueError, match="clearance"):
        apply_overrides(paper, ["paths.clearance=-0.1"])


def test_random_free_of_the_inflated_arm_is_free_with_margin():
    chk = ArmCollision(t1())
    q = random_free(chk.inflated(0.05), np.random.default_rng(1), 200)
    assert bool((chk.link_sphere_clearance(torch.from_numpy(q))[..., 1:, :] >= 0.05).all())


def test_bent_negatives_collide_keep_their_ends_and_stay_near_a_positive():
    """arm_paths.perturbed_negatives: every path collides by the 20-point label, keeps the two
    ends of the free path it was bent from, stays within the displacement's bound
    (Σ_k |a_k| over 3 modes, a_k ~ N(0, σ²/k²): under 6σ per joint with overwhelming
    probability), and is seeded."""
    from robotics.manipulator6d.paths import free_lines, perturbed_negatives

    chk = ArmCollision(t1())
    free = free_lines(chk, np.random.default_rng(0), 16, 20)
    assert not bool(chk.label(torch.from_numpy(free)).any())
    sigma = 0.4
    bent = perturbed_negatives(chk, free, np.random.default_rng(1), 40, sigma=sigma)
    assert bent.shape == (40, 20, 6) and bool(chk.label(torch.from_numpy(bent)).all())
    ends = {(tuple(p[0]), tuple(p[-1])) for p in free}
    assert all((tuple(b[0]), tuple(b[-1])) in ends for b in bent)
    src = {e: p for e, p in zip([(tuple(p[0]), tuple(p[-1])) for p in free], free)}
    dev = max(np.abs(b - src[(tuple(b[0]), tuple(b[-1]))]).max() for b in bent)
    assert 0 < dev < 6 * sigma
    again = perturbed_negatives(chk, free, np.random.default_rng(1), 40, sigma=sigma)
    assert np.array_equal(bent, again)


def test_grazing_negatives_are_shallow_and_the_label_clearance_is_the_least_over_the_label_points():
    """max_depth = 0.02: every bent negative's deepest label sample is 0–0.02 inside a sphere (its label
    clearance in [−0.02, 0)), where the unrestricted ones reach deeper; the label clearance of a straight
    path is the least ``clearance`` over its 20 equally spaced points, and the label its sign."""
    from robotics.manipulator6d.paths import free_lines, perturbed_negatives

    chk = ArmCollision(t1())
    free = free_lines(chk, np.random.default_rng(0), 16, 20)
    shallow = perturbed_negatives(chk, free, np.random.default_rng(2), 30, sigma=0.3, max_depth=0.02)
    clr = chk.label_clearance(torch.from_numpy(shallow))
    assert shallow.shape == (30, 20, 6) and bool(((clr < 0) & (clr >= -0.02)).all())
    deep = chk.label_clearance(torch.from_numpy(perturbed_negatives(chk, free, np.random.default_rng(2), 30)))
    assert float(deep.min()) < -0.02
    ends = torch.from_numpy(np.random.default_rng(3).uniform(-np.pi, np.pi, (50, 2, 6)))
    t = torch.linspace(0, 1, 20, dtype=torch.float64)[None, :, None]
    direct = chk.clearance(ends[:, :1] + t * (ends[:, 1:] - ends[:, :1])).amin(-1)
    assert torch.equal(chk.label_clearance(ends), direct)
    assert torch.equal(chk.label(ends), direct < 0) and 0 < int((direct < 0).sum()) < 50


def test_perturbed_negatives_option_is_checked_and_leaves_the_pool_key():
    cfg = apply_overrides(manipulator6d(), ["paths.perturbed_negatives=0.25"])
    assert pool_payload(cfg, "train", 10, 10) == pool_payload(manipulator6d(), "train", 10, 10)
    with pytest.raises(ValueError, match="perturbed_negatives"):
        apply_overrides(manipulator6d(), ["paths.perturbed_negatives=1.5"])
    graze = apply_overrides(manipulator6d(), ["paths.perturbed_negatives=0.25", "paths.graze_depth=0.02"])
    assert pool_payload(graze, "train", 10, 10) == pool_payload(manipulator6d(), "train", 10, 10)
    with pytest.raises(ValueError, match="graze_depth"):
        apply_overrides(manipulator6d(), ["paths.graze_depth=-0.1"])


def test_tight_positives_come_from_a_pool_without_the_clearance(tmp_path):
    """paths.tight_positives = 0.5 with clearance 0.05: the first half of the positives are the
    clearance pool's own (bit for bit), the last half come from the "tight" pool, planned without
    the clearance (free under the dense check, some closer than 0.05 to a sphere), with
    a seed and cache key of their own; 0 (the default) leaves the positives as they were."""
    pytest.importorskip("ompl")
    from robotics.manipulator6d.regime import Manipulator6DTask

    small = ["batch_pos=4", "batch_neg=8", "n_pos=12", "n_neg=16", "eval_pos=4", "eval_neg=8", "plan_checks=20000",
             "simplify_checks=2000", "hard_fraction=0.5", "clearance=0.05", f"pool_dir={tmp_path}"]
    base = Manipulator6DTask(apply_overrides(manipulator6d(), small))
    mixed_cfg = apply_overrides(manipulator6d(), small + ["tight_positives=0.5"])
    mixed = Manipulator6DTask(mixed_cfg)
    assert torch.equal(mixed.pool_pos[:6], base.pool_pos[:6]) and torch.equal(mixed.pool_neg, base.pool_neg)
    tight = mixed.pool_pos[6:]
    assert not any(bool((row == base.pool_pos).all(-1).all(-1).any()) for row in tight)
    chk = ArmCollision(t1())
    assert all(chk.dense_free(p) for p in tight)
    # the moving links keep the clearance (less the 0.02 OMPL's edge checks allow, above) on every
    # clearance positive, and come closer on some tight one (here 0.001 from a sphere)
    assert all(chk.inflated(0.03).dense_free(p) for p in base.pool_pos)
    assert not all(chk.inflated(0.03).dense_free(p) for p in tight)
    p_tight = pool_payload(mixed_cfg, "tight", 6, 0)
    assert "clearance" not in p_tight and p_tight["seed"] != pool_payload(mixed_cfg, "train", 6, 0)["seed"]
    assert mixed.pool_info["tight_positives"] == 6
    with pytest.raises(ValueError, match="tight_positives"):
        apply_overrides(manipulator6d(), ["paths.tight_positives=1.5"])


def test_clearance_fallback_plans_for_the_true_arm_only_where_the_clearance_cannot_be_kept():
    """clearance_fallback: ends drawn free for the true arm; a query whose ends are closer than the
    clearance, or that the inflated search cannot solve, is planned for the true arm (counted in
    ``fallback``); every positive is free, some come closer than the clearance, and the option
    enters the cache key only when set."""
    pytest.importorskip("ompl")
    from robotics.manipulator6d.paths import rrt_positives_fresh

    chk = ArmCollision(t1())
    # in a fresh process, as pools are built: OMPL seeds its generator once per process, so the pool
    # (and how many queries fall back) is a function of the seeds alone
    pos, st = rrt_positives_fresh(chk, np.random.default_rng(5), 12, points=20, hard_fraction=0.5, seed=3,
                                  clearance=0.05, plan_checks=20_000, simplify_checks=2_000,
                                  clearance_fallback=True)
    assert pos.shape == (12, 20, 6) and 1 <= st.fallback <= 12  # 3 of 12 with these seeds
    assert all(chk.dense_free(torch.from_numpy(p)) for p in pos)
    near = [not chk.inflated(0.03).dense_free(torch.from_numpy(p)) for p in pos]
    assert 1 <= sum(near) <= st.fallback  # only a fallback positive may come that close (0.02: OMPL's edges)
    paper = manipulator6d()
    on = apply_overrides(paper, ["paths.clearance=0.05", "paths.clearance_fallback=true"])
    off = apply_overrides(paper, ["paths.clearance=0.05"])
    assert pool_payload(on, "train", 48, 96)["clearance_fallback"] is True
    assert "clearance_fallback" not in pool_payload(off, "train", 48, 96)
    assert "clearance_fallback" not in pool_payload(apply_overrides(paper, ["paths.clearance_fallback=true"]),
                                                    "train", 48, 96)  # no clearance: nothing to fall back from
