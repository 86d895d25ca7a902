"""The planar2d regime end to end: pools, a short training run on the core loop, zero-shot
encoding, plan2d and suite commands, and their errors."""

import json

import numpy as np
import pytest
import torch

from figure_checks import colours, drawn_share
from lorentz.train.checkpoint import load_field
from lorentz.cli import run_training
from lorentz.geometry.cost import path_costs
from robotics.__main__ import main
from robotics.planar2d.collision import path_clearance, path_collides, point_distance
from robotics.planar2d.regime import PlanarPoolConfig, Planar2DRun, Planar2DTask
from robotics.common.planning import polyline_cost
from robotics.planar2d.raster import density_grid, scene_tensor
from robotics.planar2d.scene import Circle, Rectangle, Scene, read_scene, scene_from_json, t1, write_scene
from robotics.common.suites import Level, Stat, aggregate, reduce

torch.set_num_threads(1)

SMALL = ["batch_pos=30", "batch_neg=60", "n_pos=60", "n_neg=120", "eval_pos=30", "eval_neg=60"]


def test_pools_are_what_they_claim():
    cfg = Planar2DRun(pools=PlanarPoolConfig(n_pos=50, n_neg=80, batch_pos=10, batch_neg=20, eval_pos=10, eval_neg=10))
    task = Planar2DTask(cfg)
    sc = t1()
    pos, neg = task.pool_pos.numpy(), task.pool_neg.numpy()
    assert pos.shape == (50, 65, 2) and neg.shape == (80, 65, 2)
    assert not path_collides(sc, pos).any()
    assert path_clearance(sc, pos).min() > 0
    assert np.linalg.norm(pos[:, -1] - pos[:, 0], axis=1).min() >= cfg.pools.min_length - 1e-12
    assert path_collides(sc, neg).all()
    assert point_distance(sc, np.concatenate([neg[:, 0], neg[:, -1]])).min() > 0  # free endpoints
    np.testing.assert_allclose(np.diff(neg, 2, axis=1), 0, atol=1e-12)  # straight, evenly sampled
    again = Planar2DTask(cfg)
    assert torch.equal(again.pool_pos, task.pool_pos) and torch.equal(again.pool_neg, task.pool_neg)
    p, n = task.batch(torch.Generator().manual_seed(3))
    assert p.shape == (10, 65, 2) and n.shape == (20, 65, 2)
    assert len({tuple(x.flatten().tolist()) for x in p}) == 10  # drawn without replacement


def test_short_training_run_learns_and_encodes_new_scenes(tmp_path):
    state, ckpt = run_training("planar2d", tmp_path / "run", SMALL + ["epochs=25"], quiet=True)
    last = state.history[-1]
    assert state.epoch == 25 and last["separation"] > 2.0  # penetrating lines already much dearer
    field, cfg, data = load_field(ckpt)
    assert cfg.field.n == 2 and cfg.field.clamp.kind == "uniform" and cfg.field.clamp.L == 12.0
    assert cfg.train.grad_clip == 10.0
    np.testing.assert_array_equal(field.scene[0].numpy(), density_grid(t1()).astype(np.float32))
    other = Scene((Rectangle((-0.4, -1.0), (0.4, 1.0)),))
    with torch.no_grad():
        f_own, f_new = field.encode(), field.encode(scene_tensor(other))
        x = torch.tensor([[0.0, 0.0], [0.0, 0.9]], dtype=torch.float64)
        G_own, G_new = field(x, f_own), field(x, f_new)
    assert not torch.allclose(G_own[1], G_new[1])  # (0, 0.9): free in T1, inside the new wall
    assert torch.all(torch.linalg.eigvalsh(G_new) >= 0.05 - 1e-12)  # the Riemannian floor
    # evaluate() is the regime's own held-out separation
    task = Planar2DTask(cfg)
    with torch.no_grad():
        ev = task.evaluate(field, f_own)
        cp = path_costs(lambda z: field(z, f_own), task.eval_pos)
        cn = path_costs(lambda z: field(z, f_own), task.eval_neg)
    assert ev["separation"] == pytest.approx(float(cn.mean() / cp.mean()), rel=1e-12)


@pytest.fixture(scope="module")
def ckpt(tmp_path_factory):
    out = tmp_path_factory.mktemp("p2d")
    _, path = run_training("planar2d", out / "run", SMALL + ["epochs=15"], quiet=True)
    return path


def test_plan2d_json(ckpt, tmp_path, capsys):
    scene = write_scene(Scene((Circle((0.0, 0.0), 0.4),)), tmp_path / "s.json")
    assert main(["plan2d", str(ckpt), "--scene", str(scene), "--start", "-1,-0.1", "--goal", "1,0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    path = np.asarray(out["path"])
    assert np.allclose(path[0], [-1, -0.1]) and np.allclose(path[-1], [1, 0.1])
    field, _, _ = load_field(ckpt)
    fmap = field.encode(scene_tensor(read_scene(scene)))
    assert out["cost"] == pytest.approx(polyline_cost(lambda x: field(x, fmap), path), rel=1e-9)
    assert out["collision_free"] == (not path_collides(read_scene(scene), path))


@pytest.mark.parametrize("args,message", [
    (["--start", "2,0", "--goal", "0,0"], "--start (2, 0) is outside the world [-1.5, 1.5]²"),
    (["--start", "0,0", "--goal", "0,-1.6"], "--goal (0, -1.6) is outside the world"),
    (["--start", "0,0,1", "--goal", "1,1"], "--start takes x,y"),
    (["--start", "a,b", "--goal", "1,1"], "--start takes x,y"),
])
def test_plan2d_bad_points(ckpt, capsys, args, message):
    with pytest.raises(SystemExit) as e:
        main(["plan2d", str(ckpt), "--scene", "T1"] + args)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and message in err and "\n" not in err


def test_plan2d_bad_scene_and_checkpoint(ckpt, tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"obstacles": [{"type": "circle", "center": [0, 0]}]}')
    with pytest.raises(SystemExit) as e:
        main(["plan2d", str(ckpt), "--scene", str(bad), "--start", "0,1", "--goal", "1,1"])
    assert e.value.code == 2 and "missing \"radius\"" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["plan2d", str(tmp_path / "none.pt"), "--scene", "T1", "--start", "0,1", "--goal", "1,1"])
    assert e.value.code == 2 and "no such checkpoint" in capsys.readouterr().err


def test_suite_command_writes_json_table_and_figures(ckpt, tmp_path, capsys):
    out = tmp_path / "suite"
    assert main(["suite", str(ckpt), "--out", str(out), "--levels", "L1,L4", "--counts", "1,1",
                 "--test-paths", "10,20", "--quiet"]) == 0
    res = json.loads((out / "suite.json").read_text())
    assert [r["level"] for r in res["rows"]] == ["L1", "L4"]
    for r in res["rows"]:
        assert isinstance(r["pass"], bool) and r["separation"] > 0 and r["oracle_pass"]
        assert r["separation"] == pytest.approx(r["neg_cost"] / r["pos_cost"], rel=1e-12)
        # the query is non-trivial: the straight segment meets an obstacle
        sc = scene_from_json(r["scene"])
        assert path_collides(sc, np.array([r["start"], r["goal"]]))
    assert res["table"]["All"]["scenes"] == 2
    assert set(res["figures"]) == {"fig2_a.png", "fig2.png"}  # panels come from L4/L5 only
    for f in res["figures"]:  # drawn panels (scene, paths, colour map), not blank canvases
        assert drawn_share(out / f) > 0.05 and colours(out / f) > 50, f
    assert (out / "table.md").exists() and (out / "scenes" / "L4_0.json").exists()
    page = (out / "report.html").read_text()
    # one offline page: the figure strip embedded, the failing cases listed, the command that made it
    assert page.count('src="data:image/png;base64,') == 1 and "<script" not in page
    assert f"Failing cases ({sum(not r['pass'] for r in res['rows'])} of 2)" in page
    assert "python -m robotics suite " in page and "--counts 1,1" in page
    printed = capsys.readouterr().out
    assert "Pass rate (%)" in printed and "paper" in printed


def test_suite_in_worker_processes_gives_the_rows_of_one_process(ckpt, tmp_path):
    """--workers 2: the cases run in two spawned processes and come back in level and index order,
    every row's value (timings apart) and the figure the same as in one process."""
    res = {}
    for w in (1, 2):
        out = tmp_path / f"w{w}"
        assert main(["suite", str(ckpt), "--out", str(out), "--levels", "L1,L4", "--counts", "2,2",
                     "--test-paths", "10,20", "--quiet", "--workers", str(w)]) == 0
        res[w] = json.loads((out / "suite.json").read_text())
        assert res[w]["workers"] == w
    timing = lambda k: k.endswith(("_ms", "_seconds"))
    strip = lambda rows: [{k: v for k, v in r.items() if not timing(k)} for r in rows]
    assert [(r["level"], r["index"]) for r in res[2]["rows"]] == [("L1", 0), ("L1", 1), ("L4", 0), ("L4", 1)]
    assert strip(res[2]["rows"]) == strip(res[1]["rows"])
    assert (tmp_path / "w1" / "fig2.png").read_bytes() == (tmp_path / "w2" / "fig2.png").read_bytes()


def test_aggregate_closed_form():
    rows = [{"level": "A", "pass": True, "separation": 1.0}, {"level": "A", "pass": False, "separation": 3.0},
            {"level": "A", "pass": True, "separation": 5.0}, {"level": "B", "pass": True, "separation": 2.0}]
    agg = aggregate(rows, [Level("A", "", 3), Level("B", "", 1)])
    assert agg["A"]["Pass rate (%)"] == pytest.approx(200 / 3)
    assert agg["A"]["Median sep (×)"] == 3.0 and agg["All"]["Median sep (×)"] == 2.5
    assert agg["A"]["Strong sep (≥2×, %)"] == pytest.approx(200 / 3) and agg["All"]["Strong sep (≥2×, %)"] == 75.0
    assert reduce(rows, Stat("s", "separation", "sum")) == 11.0
    assert np.isnan(reduce(rows, Stat("x", "missing", "median")))


def test_compare_results_counts_the_common_queries():
    """Two results share the queries (L1, 0) and (L1, 1); B's (L1, 2) is another query (another
    start), so the common pass rates are over two queries each."""
    from robotics.common.suites import compare_results

    def row(i, start, ok, sep):
        return {"level": "L1", "index": i, "start": [start, 0.0], "goal": [1.0, 1.0], "pass": ok, "separation": sep}

    a = {"rows": [row(0, 0.0, True, 2.0), row(1, 0.0, False, 4.0), row(2, 0.0, True, 6.0)]}
    b = {"rows": [row(0, 0.0, True, 1.0), row(1, 0.0, True, 3.0), row(2, 0.5, False, float("nan"))]}
    common, (ra, rb) = compare_results({"A": a, "B": b})
    assert common == 2
    assert (ra["pass"], ra["common_pass"], ra["median_sep"]) == (2, 1, 4.0)
    assert (rb["pass"], rb["common_pass"], rb["median_sep"]) == (2, 2, 2.0)
    assert ra["pass_pct"] == pytest.approx(200 / 3) and rb["common_pct"] == 100.0
    with pytest.raises(ValueError):
        compare_results({})
