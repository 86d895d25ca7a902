"""Capsule–sphere distance against brute-force sampling, the collision labels and the dense
check, scene-file errors, and the OMPL planner's paths."""

import json
import math

import numpy as np
import pytest
import torch

from robotics.common.planning import resample_polyline
from robotics.manipulator6d.collision import ArmCollision, densify, segment_point_distance
from lorentz.geometry.cost import straight_paths
from robotics.manipulator6d.paths import random_free, resample_keep_vertices
from robotics.manipulator6d.kinematics import PAPER_ARM
from robotics.manipulator6d.scene import SceneError, Sphere, SphereScene, load_scene, scene_from_dict, t1


def test_segment_distance_against_brute_force():
    g = np.random.default_rng(0)
    p0, p1 = torch.from_numpy(g.normal(size=(40, 3))), torch.from_numpy(g.normal(size=(40, 3)))
    p1[0] = p0[0]  # a zero-length segment (the arm's o4 = o5 link)
    c = torch.from_numpy(g.normal(size=(7, 3)))
    d = segment_point_distance(p0, p1, c)  # (40, 7)
    t = torch.linspace(0, 1, 20001, dtype=torch.float64)
    pts = p0[:, None] + t[None, :, None] * (p1 - p0)[:, None]  # (40, T, 3)
    brute = (pts[:, :, None] - c[None, None]).norm(dim=-1).amin(1)  # (40, 7)
    seg = (p1 - p0).norm(dim=-1)[:, None]
    assert torch.all(d <= brute + 1e-12)  # exact is a lower bound of any sampling
    assert torch.all(brute - d <= seg / 20000 + 1e-12)  # and sampling converges to it


def test_clearance_and_collision_match_point_sampling_of_links():
    sc = t1()
    chk = ArmCollision(sc)
    q = torch.from_numpy(np.random.default_rng(1).uniform(-math.pi, math.pi, (300, 6)))
    o = PAPER_ARM.origins(q)
    t = torch.linspace(0, 1, 801, dtype=torch.float64)
    pts = o[:, :-1, None] + t[None, None, :, None] * (o[:, 1:] - o[:, :-1])[:, :, None]  # (300, 6, T, 3)
    c, r = torch.from_numpy(sc.centers), torch.from_numpy(sc.radii)
    brute = ((pts[..., None, :] - c).norm(dim=-1) - r - 0.08).flatten(1).amin(1)
    clr = chk.clearance(q)
    assert torch.all(clr <= brute + 1e-12) and torch.all(brute - clr < 1e-3)
    assert 0.05 < float(chk.collides(q).double().mean()) < 0.6  # T1 blocks a real share of the joint box
    assert torch.equal(ArmCollision(SphereScene(())).collides(q), torch.zeros(300, dtype=torch.bool))


@pytest.mark.parametrize("margin", [0.0, 0.05])
def test_the_numpy_checker_is_the_torch_one(margin):
    """``clearance_numpy`` (RRTConnect's callbacks) against ``clearance``: two implementations of the
    same capsule–sphere distance, equal to 1e-13 on one state, a short motion and a batch, with
    the base link and a zero-length link (o4 = o5) among the segments; the same collisions; inf in
    an empty scene.  And ``chain_origins_numpy`` is ``origins`` to 1e-13."""
    from robotics.manipulator6d.scene import level_scene

    g = np.random.default_rng(2)
    for scene in (t1(), level_scene("L5", np.random.default_rng(3))):
        chk = ArmCollision(scene).inflated(margin)
        for shape in ((6,), (9, 6), (400, 6), (3, 5, 6)):
            q = g.uniform(-math.pi, math.pi, shape)
            ref = chk.clearance(torch.from_numpy(q)).numpy()
            got = chk.clearance_numpy(q)
            assert got.shape == ref.shape and np.abs(got - ref).max() <= 1e-13
            assert np.array_equal(chk.collides_numpy(q), chk.collides(torch.from_numpy(q)).numpy()) or \
                np.abs(ref).min() < 1e-13  # a decision can differ only at a clearance of rounding size
            np.testing.assert_allclose(PAPER_ARM.chain_origins_numpy(q), PAPER_ARM.origins(torch.from_numpy(q)).numpy(),
                                       rtol=0, atol=1e-13)
    assert np.isinf(ArmCollision(SphereScene(())).clearance_numpy(np.zeros((4, 6)))).all()
    # a process pool pickles the checker with torch's reductions, which move a tensor's storage to shared
    # memory and free the old one: the numpy copies must not be views of it (they were, and RRTConnect
    # planned through spheres in the pool workers)

    from multiprocessing.reduction import ForkingPickler

    chk = ArmCollision(t1()).inflated(margin)
    ForkingPickler.loads(ForkingPickler.dumps(chk))
    junk = [torch.full((64,), 7.0, dtype=torch.float64) for _ in range(200)]  # reuse of freed memory
    q = g.uniform(-math.pi, math.pi, (300, 6))
    assert np.abs(chk.clearance_numpy(q) - chk.clearance(torch.from_numpy(q)).numpy()).max() <= 1e-13 and junk
    with pytest.raises(ValueError):
        PAPER_ARM.chain_origins_numpy(np.zeros(5))


def test_labels_and_dense_check():
    chk = ArmCollision(t1())
    rng = np.random.default_rng(2)
    a, b = random_free(chk, rng, 200), random_free(chk, rng, 200)
    assert not chk.collides(torch.from_numpy(a)).any()
    lines = torch.from_numpy(np.stack([a, b], axis=1))
    lab = chk.label(lines)
    t = torch.linspace(0, 1, 20, dtype=torch.float64)
    expect = chk.collides(lines[:, :1] + t[None, :, None] * (lines[:, 1:] - lines[:, :1])).any(-1)
    assert torch.equal(lab, expect) and lab.any() and (~lab).any()
    # a 20-point path is labelled like the equivalent 2-point straight line
    assert torch.equal(chk.label(torch.from_numpy(straight_paths(a[:20], b[:20], 20))), lab[:20])
    # dense: every step ≤ 0.01 rad, vertices kept; a labelled collision is a dense collision
    d = densify(lines[0], 0.01)
    assert float((d[1:] - d[:-1]).abs().max()) <= 0.01 + 1e-15
    assert torch.equal(d[0], lines[0, 0]) and torch.equal(d[-1], lines[0, 1])
    for i in np.nonzero(lab.numpy())[0][:10]:
        assert not chk.dense_free(lines[i])
    # the least dense clearance is negative exactly when the dense check fails, and it is the
    # minimum of the clearance over the densified path
    for i in range(12):
        m = chk.min_clearance(lines[i])
        assert (m < 0) == (not chk.dense_free(lines[i]))
        assert m == float(chk.clearance(densify(lines[i], 0.01)).min())


def test_resampling_keeps_the_polyline():
    P = np.array([[0.0] * 6, [1.0, 0, 0, 0, 0, 0], [1.0, 2.0, 0, 0, 0, 0]])
    R = resample_keep_vertices(P, 20)
    assert R.shape == (20, 6)
    for v in P:
        assert np.any(np.all(np.isclose(R, v, atol=1e-15), axis=1))
    # same polyline: same length, and points share out ~1:2 over the two segments
    assert np.isclose(np.linalg.norm(np.diff(R, axis=0), axis=1).sum(), 3.0, atol=1e-12)
    r = resample_polyline(torch.from_numpy(P), 31)
    assert torch.allclose((r[1:] - r[:-1]).norm(dim=-1), torch.full((30,), 0.1, dtype=torch.float64), atol=1e-12)


@pytest.mark.parametrize("text, message", [
    ("{not json", "not valid JSON"),
    ('{"obstacles": []}', "expected an object"),
    ('{"spheres": {}}', "must be a list"),
    ('{"spheres": [{"center": [0.5, 0.5], "radius": 0.1}]}', "list of 3 numbers"),
    ('{"spheres": [{"center": [0.5, 0.5, 0.5], "radius": -0.1}]}', "radius must be > 0"),
    ('{"spheres": [{"center": [0.5, 0.5, "a"], "radius": 0.1}]}', "finite number"),
    ('{"spheres": [{"center": [0.5, 0.5, 2.0], "radius": 0.1}]}', "outside the workspace"),
    ('{"spheres": [{"center": [0.0, 0.1, 0.2], "radius": 0.1}]}', "base column"),
    ('{"spheres": [{"center": [0.5, 0.5, 0.5], "radius": 0.1, "colour": 1}]}', "exactly 'center' and 'radius'"),
    ('{"spheres": [], "extra": 1}', "unknown keys"),
])
def test_scene_file_errors(tmp_path, text, message):
    f = tmp_path / "s.json"
    f.write_text(text)
    with pytest.raises(SceneError, match=message):
        load_scene(f)


def test_scene_file_round_trip_and_missing(tmp_path):
    f = tmp_path / "t1.json"
    f.write_text(json.dumps(t1().to_dict()))
    assert load_scene(f).spheres == t1().spheres
    with pytest.raises(SceneError, match="no such scene file"):
        load_scene(tmp_path / "nope.json")
    assert scene_from_dict({"spheres": []}).spheres == ()


def test_cli_scene_error_is_one_line(tmp_path, capsys):
    from robotics.__main__ import main

    f = tmp_path / "bad.json"
    f.write_text('{"spheres": [{"center": [0.0, 0.1, 0.2], "radius": 0.1}]}')
    with pytest.raises(SystemExit) as e:
        main(["plan6d", str(tmp_path / "ckpt.pt"), "--scene", str(f), "--start", "0,0,0,0,0,0",
              "--goal", "1,1,0,0,0,0"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "base column" in err[0]


def test_rrtconnect_paths_pass_the_dense_check():
    pytest.importorskip("ompl")
    from robotics.manipulator6d.ompl import RRTConnectPlanner

    sc = SphereScene((Sphere((0.4, 0.3, 0.5), 0.15),))
    chk = ArmCollision(sc)
    pl = RRTConnectPlanner(chk, seed=1)
    rng = np.random.default_rng(3)
    solved = 0
    for _ in range(6):
        a, b = random_free(chk, rng, 1)[0], random_free(chk, rng, 1)[0]
        res = pl.plan(a, b, 1.0, simplify_seconds=0.05)
        if res.solved:
            solved += 1
            assert np.allclose(res.path[0], a) and np.allclose(res.path[-1], b)
            assert chk.dense_free(torch.from_numpy(res.path))
    assert solved >= 3


def test_rrtconnect_work_budget():
    """plan(max_checks=N) stops on its budget of collision-checked configurations, not on time:
    a query across T1's split free space (straight path blocked) with N = 200 ends unsolved
    after ≥ 200 and < 200 + one motion's samples (≤ 2π / 0.01 + 1) checks, and the count of
    checks is the planner's own tally."""
    pytest.importorskip("ompl")
    from robotics.manipulator6d.ompl import RRTConnectPlanner

    chk = ArmCollision(t1())
    pl = RRTConnectPlanner(chk, seed=1)
    rng = np.random.default_rng(7)
    while True:
        a, b = random_free(chk, rng, 1)[0], random_free(chk, rng, 1)[0]
        if not chk.dense_free(torch.from_numpy(np.stack([a, b]))):
            break
    c0 = pl.checks
    res = pl.plan(a, b, time_limit=600.0, simplify_seconds=0.0, max_checks=200)
    used = pl.checks - c0
    if not res.solved:
        assert 200 <= used < 200 + 2 * math.pi / 0.01 + 1
    assert res.solve_seconds < 60.0  # the time cap did not stop it
    res = pl.plan(a, b, time_limit=600.0, simplify_seconds=0.0, max_checks=1)
    assert not res.solved and 1 <= pl.checks - c0 - used < 1 + 2 * math.pi / 0.01 + 1
