"""Every documented ``python -m robotics`` command, in-process, with tiny settings: train (and the 6D
recorder and report), config, plan6d, suite6d, compare, reproduce2d, reproduce6d; and the figure
writers' content (axes, series, drawn pixels)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from figure_checks import drawn_share

from robotics.__main__ import main

torch.set_num_threads(1)
pytest.importorskip("ompl")

TINY6D = ["--set", "batch_pos=4", "--set", "batch_neg=8", "--set", "n_pos=8", "--set", "n_neg=16",
          "--set", "eval_pos=4", "--set", "eval_neg=8", "--set", "epochs=2", "--set", "eval_every=1",
          "--set", "plan_seconds=0.1", "--set", "simplify_seconds=0.01", "--set", "grid_shape=8,8,8",
          "--set", "feature_dim=4", "--set", "mlp_hidden=16", "--set", "cnn_hidden=4"]
TINY2D = ["--set", "batch_pos=10", "--set", "batch_neg=20", "--set", "n_pos=20", "--set", "n_neg=40",
          "--set", "eval_pos=10", "--set", "eval_neg=20", "--set", "epochs=2", "--set", "grid_shape=32,32",
          "--set", "roadmap_nodes=24"]
PLAN6D = ["--plan", "nodes=3", "--plan", "segments=8", "--plan", "via=8", "--plan", "iterations=3"]
SUITE6D = ["--levels", "L0", "--test-paths", "20", "--rrt-seconds", "0.5", "--certify-checks", "2000"] + PLAN6D
START, GOAL = "0,0,0,0,0,0", "1,0.5,-0.5,0,0,0"  # both free in T1 (clearance 0.039)


@pytest.fixture(scope="module")
def run6d(tmp_path_factory):
    out = tmp_path_factory.mktemp("m6d") / "run"
    assert main(["train", "manipulator6d", "--scene", "T1", "--out", str(out), "--quiet"] + TINY6D) == 0
    return out


def test_train_6d_writes_checkpoint_pools_recordings_and_report(run6d, capsys):
    for name in ("ckpt.pt", "train.rrd", "arm.rrd", "report.html"):
        assert (run6d / name).is_file(), name
    assert list((run6d / "pools").glob("pools-train*")) and list((run6d / "pools").glob("pools-eval*"))
    page = (run6d / "report.html").read_text()
    # the recorder's report: header, the pools' info, the curves and the arm panels embedded
    assert "manipulator6d training run" in page and "<h2>Pools</h2>" in page
    assert page.count('src="data:image/png;base64,') == 2
    assert "paths.pool_dir" in page and str(run6d / "pools") in page


def test_config_prints_the_documented_keys(capsys):
    assert main(["config", "manipulator6d"]) == 0
    keys = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    for k in ("paths.clearance", "paths.pool_dir", "paths.perturbed_negatives", "paths.n_pos", "train.seed"):
        assert k in keys
    assert main(["config", "planar2d"]) == 0
    keys = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert "pools.clearance" in keys and "pools.segments" in keys


def test_plan6d_json_and_text(run6d, capsys):
    assert main(["plan6d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", START, "--goal", GOAL,
                 "--json", "--no-refine"] + PLAN6D) == 0
    out = json.loads(capsys.readouterr().out)
    path = np.array(out["path"])
    assert path.shape[1] == 6 and np.allclose(path[0], out["start"]) and np.allclose(path[-1], out["goal"])
    assert out["cost"] > 0 and isinstance(out["collision_free"], bool) and not out["refined"]
    assert (out["clearance"] >= 0) == out["collision_free"]  # the least clearance along the densified path
    assert set(out["seconds"]) >= {"field", "search", "refine", "total"}
    assert main(["plan6d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", "-0.5,0,0,0,0,0", "--goal", GOAL,
                 "--no-refine"] + PLAN6D) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("path ") and lines[1].startswith("check ") and lines[2].startswith("time ")
    assert len(lines) == 3 + int(lines[0].split()[1])  # one line per configuration
    assert [float(v) for v in lines[3].split(",")] == [-0.5, 0, 0, 0, 0, 0]


def test_plan6d_rejects_a_planar_checkpoint_and_bad_joints(run6d, tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["plan6d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", "0,0,0", "--goal", GOAL])
    assert e.value.code == 2 and "six joint angles" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["plan6d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", "0,0,0,0,0,3.5", "--goal", GOAL])
    assert e.value.code == 2 and "outside [-pi, pi]" in capsys.readouterr().err
    from robotics.manipulator6d.collision import ArmCollision
    from robotics.manipulator6d.scene import t1

    q = torch.from_numpy(np.random.default_rng(0).uniform(-np.pi, np.pi, (400, 6)))
    hit = q[ArmCollision(t1()).collides(q)][0]  # a configuration in collision with T1
    with pytest.raises(SystemExit) as e:
        main(["plan6d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", START,
              "--goal", ",".join(f"{v:.17g}" for v in hit.tolist())])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and "--goal configuration collides with the scene" in err[0]
    with pytest.raises(SystemExit) as e:
        main(["plan2d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", "0,1", "--goal", "1,1"])
    assert e.value.code == 2 and "needs a planar2d checkpoint" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:  # a table of the workspace metric needs the pull-back readout
        main(["plan6d", str(run6d / "ckpt.pt"), "--scene", "T1", "--start", START, "--goal", GOAL,
              "--plan", "table_nodes=9"] + PLAN6D)
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and "field.readout=pullback" in err[0]
    with pytest.raises(SystemExit) as e:  # the suite refuses it before certifying a case
        main(["suite6d", str(run6d / "ckpt.pt"), "--out", str(tmp_path / "s"), "--plan", "table_nodes=9"] + SUITE6D)
    assert e.value.code == 2 and "field.readout=pullback" in capsys.readouterr().err
    assert not (tmp_path / "s" / "suite.json").exists()


def test_plan6d_on_the_pullbacks_table(tmp_path, capsys):
    out = tmp_path / "pullback"
    assert main(["train", "manipulator6d", "--scene", "T1", "--out", str(out), "--quiet", "--no-rerun", "--no-report",
                 "--set", "field.readout=pullback"] + TINY6D) == 0
    capsys.readouterr()
    args = ["plan6d", str(out / "ckpt.pt"), "--scene", "T1", "--start", START, "--goal", GOAL, "--json"] + PLAN6D
    assert main(args) == 0
    exact = json.loads(capsys.readouterr().out)
    assert main(args + ["--plan", "table_nodes=17", "--plan", "table_spacing=0.2"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["encode_seconds"] > 0 and np.allclose(table["path"][0], exact["path"][0])
    # the same query priced on the table: a metric within a few per cent of the field's, so a cost near its
    assert table["cost"] == pytest.approx(exact["cost"], rel=0.2)


def test_suite6d_with_figures_then_compare(run6d, tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["suite6d", str(run6d / "ckpt.pt"), "--out", str(a), "--quiet"] + SUITE6D) == 0
    printed = capsys.readouterr().out
    assert "Pass rate (%)" in printed and printed.strip().splitlines()[-1].startswith("seconds: suite")
    res = json.loads((a / "suite.json").read_text())
    assert res["format"] == "robotics-suite6d" and len(res["rows"]) == 1
    assert len((a / "rows.jsonl").read_text().splitlines()) == 1
    assert res["figures"] == ["fig3_a.png", "fig3.png"]
    for f in res["figures"]:
        assert drawn_share(a / f) > 0.05, f
    assert main(["suite6d", str(run6d / "ckpt.pt"), "--out", str(b), "--no-figures", "--quiet"] + SUITE6D) == 0
    capsys.readouterr()
    assert main(["compare", str(a), str(b / "suite.json")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("suite") and "on 1 common" in lines[0] and len(lines) == 3
    assert main(["compare", str(a), str(b), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["common_queries"] == 1 and [r["queries"] for r in got["suites"]] == [1, 1]
    with pytest.raises(SystemExit) as e:
        main(["compare", str(run6d / "report.html")])
    assert e.value.code == 2


def test_reproduce6d_trains_then_writes_the_suite_under_suite(run6d, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["reproduce6d", "--out", str(out), "--quiet", "--no-rerun", "--no-report", "--no-figures",
                 "--set", f"paths.pool_dir={run6d / 'pools'}"] + TINY6D + SUITE6D) == 0
    res = json.loads((out / "suite" / "suite.json").read_text())
    assert res["train_scene"] == "T1" and set(res["seconds"]) == {"suite", "train"}
    assert res["rows"][0]["level"] == "L0" and not (out / "pools").exists()  # the shared cache was used
    printed = capsys.readouterr().out
    assert printed.startswith("run        manipulator6d, 2/2 epochs") and "Pass rate (%)" in printed


def test_reproduce2d_trains_on_t1_then_runs_the_suite(tmp_path, capsys):
    out = tmp_path / "p2d"
    assert main(["reproduce2d", "--out", str(out), "--quiet", "--no-rerun", "--no-report", "--no-figures",
                 "--levels", "L1", "--counts", "1", "--test-paths", "5,5", "--no-refine"] + TINY2D) == 0
    res = json.loads((out / "suite.json").read_text())
    assert res["format"] == "robotics-suite2d" and res["train_scene"] == "T1" and len(res["rows"]) == 1
    assert set(res["seconds"]) == {"suite", "train"} and res["options"]["refine"] is False
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("train ") and last.endswith(str(out / "suite.json"))


def test_planar_panels_draw_the_metric_ellipses_and_every_path(tmp_path):
    from matplotlib.collections import EllipseCollection
    from matplotlib.figure import Figure

    from robotics.planar2d.figures import panel, write_panels
    from robotics.planar2d.scene import t1

    def metric(x):
        return torch.eye(2, dtype=torch.float64) * (1.0 + x.norm(dim=-1))[..., None, None]

    paths = {"learned": np.array([[-1.0, -1.0], [0.0, 0.5], [1.0, 1.0]]), "oracle": np.array([[-1.0, -1.0], [1.0, 1.0]]),
             "straight": np.array([[-1.0, -1.0], [1.0, 1.0]])}
    ax = Figure().add_subplot()
    panel(ax, t1(), metric, np.array([-1.0, -1.0]), np.array([1.0, 1.0]), paths, "t", lattice=6, background=16)
    assert len(ax.images) == 1 and len(ax.lines) == 3 + 2  # three paths, start and goal markers
    assert sum(isinstance(c, EllipseCollection) for c in ax.collections) == 1 and len(ax.patches) > 0
    item = {"scene": t1(), "metric": metric, "start": np.array([-1.0, -1.0]), "goal": np.array([1.0, 1.0]),
            "paths": paths, "title": "a\nb"}
    written = write_panels([item, item], tmp_path)
    assert [p.name for p in written] == ["fig2_a.png", "fig2_b.png", "fig2.png"]
    for p in written:
        assert drawn_share(p) > 0.2, p


def test_arm_panels_and_the_shared_grid_writer(tmp_path):
    from matplotlib.figure import Figure

    from robotics.common.figures import write_panel_grid
    from robotics.manipulator6d.figures import draw_panel
    from robotics.manipulator6d.scene import t1

    path = np.linspace(0.0, 1.0, 5)[:, None] * np.ones(6)
    ax = Figure().add_subplot(projection="3d")
    draw_panel(ax, t1(), path, "t", poses=4)
    assert len(ax.lines) == 1 + 4  # the tip trace and four poses
    assert len(ax.collections) == len(t1().radii)  # one surface per sphere
    calls = []

    def draw(fig, ax, it, strip, k):
        calls.append((strip, k))
        ax.plot([0, 1], [0, it["y"]])

    written = write_panel_grid([{"y": 1}, {"y": 2}, {"y": 3}], tmp_path, "g", draw, panel_dpi=40, strip_dpi=40)
    assert calls == [(False, 0), (False, 1), (False, 2), (True, 0), (True, 1), (True, 2)]
    assert [p.name for p in written] == ["g_a.png", "g_b.png", "g_c.png", "g.png"]
    assert all(drawn_share(p) > 0.01 for p in written)
