"""``python -m lorentz reproduce``: the paper's plan (every table, the seeds per cell), a tiny reproduction
through the sweep engine (the page and JSON hold every planned cell, a rerun trains nothing, a cell with
missing seeds says so, the page's intervals are the sweep report's, summary.md holds the page's
tables), the Ray split's schedule, a killed sitting's record, and one-line refusals.

The tiny reproduction runs two parts of the real kinds with the real table functions, on tiny
configurations: a 3D part (btz3d, grid w = 0.01, 0.02, 6³ grid, 10 epochs, validator at resolution 9
with 2 slices; the headline w = 0.01 gets both seeds, w = 0.02 one; a static sweep of w = 0.01, one
seed) and a 2D part (planar2d, 2 epochs on small pools, a one-scene suite), seeds 0 and 1: 6 tasks.
The 6D and 4D parts are not run here (their table functions are the 2D's and the 3D's).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from lorentz import __main__ as lorentz_main
from lorentz.sweep.reproduce.page import cluster_estimate, entry_text, fmt
from lorentz.sweep.reproduce.plan import paper_parts, planned_tasks
from lorentz.sweep.reproduce.run import run_reproduction
from lorentz.sweep.report import bootstrap_interval
from lorentz.train.reproduction import PaperPart, PaperSweep

FAST3D = ("grid_shape=6,6,6", "feature_dim=8", "cnn_hidden=8", "mlp_hidden=16", "n_pos=40", "n_neg=80",
          "eval_paths=32", "checkpoint_every=5", "epochs=10")
EVAL3D = ("resolution=9", "slices=2")
TINY2D = ("batch_pos=10", "batch_neg=20", "n_pos=20", "n_neg=40", "eval_pos=10", "eval_neg=20", "epochs=2",
          "grid_shape=32,32", "roadmap_nodes=24")
EVAL2D = ("levels=L1", "counts=1", "test_paths=10,10")
SEEDS = (0, 1)

TINY_PARTS = [
    PaperPart("2d", 1, "tiny Table 1", (PaperSweep("planar2d", "planar2d", sets=TINY2D, eval=EVAL2D),),
              "robotics.planar2d.paper:table"),
    PaperPart("3d", 3, "tiny Table 2",
              (PaperSweep("btz3d_decay", "btz3d", ("w=0.01,0.02",), FAST3D, EVAL3D, "default", full=({"w": 0.01},),
                          rest_seeds=1),
               PaperSweep("btz3d_decay_static", "btz3d", ("w=0.01,0.02",), FAST3D + ("frozen_axes=0",), EVAL3D,
                          "static", only=({"w": 0.01},), full=(), rest_seeds=1)),
              "lorentz.spacetime.reproduction:spacetime_table"),
]
TASKS = {"planar2d": ["s0", "s1"], "btz3d_decay": ["w0.01_s0", "w0.02_s0", "w0.01_s1"],
         "btz3d_decay_static": ["w0.01_s0"]}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny reproduction, run once: (directory, run_reproduction's result, paper.json)."""
    out = tmp_path_factory.mktemp("paper")
    res = run_reproduction(TINY_PARTS, out, SEEDS, workers=2, quiet=True)
    return out, res, json.loads((out / "paper.json").read_text())


def _part(paper: dict, key: str) -> dict:
    return next(p for p in paper["parts"] if p["key"] == key)


def _entries(paper: dict):
    for p in paper["parts"]:
        for t in p["tables"]:
            for r in t["rows"]:
                for e in r["cells"]:
                    if e and "values" in e:
                        yield e


def test_the_papers_plan_has_every_table_and_the_seeds_per_cell(tmp_path):
    parts = paper_parts()
    assert list(parts) == ["2d", "6d", "3d", "4d"]
    seeds = (0, 1, 2, 3, 4)
    counts = {}
    for part in parts.values():
        for sw in part.sweeps:
            _, tasks, configs = planned_tasks(sw, tmp_path, seeds)
            per_point: dict = {}
            for t in tasks:
                per_point.setdefault(t.tag.rsplit("_s", 1)[0], []).append(t.seed)
            counts[sw.name] = per_point
            assert [t.seed for t in tasks] == sorted(t.seed for t in tasks)  # seed-major
    assert counts["planar2d"] == {"s0": [0], "s1": [1], "s2": [2], "s3": [3], "s4": [4]} == {k: [int(k[1])] for k in counts["manipulator6d"]}
    for name in ("btz3d_decay", "btz3d_decay_static"):
        assert len(counts[name]) == 12 and counts[name]["w0.01_rtr0.35"] == list(seeds)
        assert all(v == [0, 1, 2] for k, v in counts[name].items() if k != "w0.01_rtr0.35")
    assert len(counts["sch4d_lc"]) == 6 and counts["sch4d_lc"]["Lc8.0"] == list(seeds)
    assert all(v == [0, 1, 2] for k, v in counts["sch4d_lc"].items() if k != "Lc8.0")
    assert counts["sch4d_static"] == {"Lc8.0": list(seeds)}
    _, _, configs = planned_tasks(parts["4d"].sweeps[1], tmp_path, seeds)
    assert configs[0].field.frozen_axes == (0,)
    _, _, configs = planned_tasks(parts["6d"].sweeps[0], tmp_path, seeds)
    assert {c.paths.pool_dir for c in configs} == {str(tmp_path.resolve() / "manipulator6d" / "pools")}  # one cache


def test_the_page_and_json_hold_every_planned_cell(tiny):
    out, res, paper = tiny
    assert res["ran"] == 6 and res["failed"] == 0
    for name, tags in TASKS.items():
        assert sorted(p.name for p in (out / name).iterdir() if p.is_dir()) == sorted(tags)
        assert (out / name / "report.html").is_file() and (out / name / "results.jsonl").is_file()
    html = (out / "index.html").read_text()
    rows = {r["label"]: r for t in _part(paper, "3d")["tables"] for r in t["rows"]}
    assert set(rows) == {"w = 0.01 (default)", "w = 0.02 (default)", "w = 0.01 (static)"}
    assert [(rows[k]["done"], rows[k]["planned"]) for k in sorted(rows)] == [(2, 2), (1, 1), (1, 1)]
    columns = _part(paper, "3d")["tables"][0]["columns"]
    verdicts = rows["w = 0.01 (default)"]["cells"][columns.index("verdicts")]
    assert verdicts["n"] == 2 and sum(verdicts["counts"].values()) == 2 and set(verdicts["flags"]) == {
        "genuine", "black_hole_horizon"}
    assert rows["w = 0.01 (default)"]["cells"][columns.index("sep fresh")]["n"] == 2
    # the paper's values of the cells (r_tr = 0.35, L_c = 6, L_f = 0.5: Table 2's rows)
    assert rows["w = 0.01 (default)"]["cells"][columns.index("paper: G_tt(0)")] == {"value": 0.189}
    assert rows["w = 0.02 (default)"]["cells"][columns.index("paper: separation")] == {"value": 560.0}
    t2d = _part(paper, "2d")["tables"][0]
    assert t2d["columns"] == ["L1", "L2", "L3", "L4", "L5", "All"]
    labels = [r["label"] for r in t2d["rows"]]
    assert {"Pass rate (%)", "paper: Pass rate (%)", "Median sep (×)", "Strong sep (≥2×, %)",
            "Euclidean A* pass (%)", "Oracle A* pass (%)"} <= set(labels)
    pass_rate = t2d["rows"][labels.index("Pass rate (%)")]["cells"]
    assert pass_rate[0]["n"] == 2 and pass_rate[-1]["n"] == 2 and pass_rate[1]["n"] == 0  # L1 only was run
    for text in ("w = 0.01 (default)", "w = 0.01 (static)", "tiny Table 1", "Euclidean A* pass (%)", "Wall time",
                 "Ray, 8 CPUs", "2 of 2", "1 of 1"):
        assert text in html, text
    assert html.count("<img") >= 2 and "seeds done" not in html
    sweeps = {s["name"]: s for p in paper["parts"] for s in p["sweeps"]}
    assert sweeps["btz3d_decay"]["done"] == 3 and sweeps["btz3d_decay"]["task_seconds"] > 0
    assert sweeps["btz3d_decay"]["sittings"] == 1 and sweeps["btz3d_decay"]["wall_seconds"] > 0


def test_the_pages_intervals_are_the_sweep_reports(tiny):
    out, _, paper = tiny
    html = (out / "index.html").read_text()
    checked = 0
    for e in _entries(paper):
        assert e["interval"] == (list(bootstrap_interval(e["values"])) if e["n"] >= 2 else None)
        if e["n"] >= 2:
            lo, hi = e["interval"]
            assert f"{fmt(e['mean'])} [{fmt(lo)}, {fmt(hi)}]" in html
            checked += 1
    assert checked >= 5


def test_the_markdown_summary_holds_the_pages_tables(tiny):
    out, _, paper = tiny
    md = (out / "summary.md").read_text()
    for p in paper["parts"]:
        assert f"## {p['title']}" in md
        for t in p["tables"]:
            for r in t["rows"]:
                line = next(ln for ln in md.splitlines() if ln.startswith(f"| {r['label']} |"))
                assert line.count(" | ") == len(r["cells"]) + 1  # label, seeds, one per column
                for e in r["cells"]:
                    assert entry_text(e) in line
    assert "## Wall time" in md and "| 3d | btz3d_decay | 3 / 3 |" in md


def test_the_ray_split_schedules_the_measured_tasks_longest_first():
    # LPT on 2 CPUs: 5 | 4, then 3 → 4+3, 3 → 5+3, 3 → 7+3: makespan 10 (the best schedule is 9)
    sweep = {"task_durations": [3.0, 5.0, 3.0, 4.0, 3.0], "tasks": 5}
    assert cluster_estimate([sweep], 2) == 10.0
    assert cluster_estimate([sweep], 8) == 5.0  # a CPU a task: the longest
    assert cluster_estimate([sweep], 1) == 18.0  # one CPU: the sum
    # a planned task not yet done counts as the mean (3.6): 5 | 4, 3.6 → 7.6, 3 → 8, 3 → 10.6, 3 → 11
    assert cluster_estimate([{**sweep, "tasks": 6}], 2) == pytest.approx(11.0)
    assert cluster_estimate([{"task_durations": [], "tasks": 3}], 2) is None


def test_a_sitting_is_recorded_before_its_sweep_runs(tmp_path, monkeypatch):
    """A sitting killed outright (no ``finally``) must still show in reproduce.json, as interrupted with no
    wall time; the page then reads its sweep's wall time as a lower bound."""
    import lorentz.sweep.engine as engine
    from lorentz.sweep.reproduce.page import write_paper

    seen = []

    def killed(*args, **kwargs):
        seen.append(json.loads((tmp_path / "reproduce.json").read_text())["runs"]["planar2d"])
        raise SystemExit(9)

    monkeypatch.setattr(engine, "run_sweep", killed)
    with pytest.raises(SystemExit):
        run_reproduction(TINY_PARTS[:1], tmp_path, (0,), quiet=True)
    assert seen and seen[0][-1]["status"] == "interrupted" and seen[0][-1]["seconds"] is None
    state = json.loads((tmp_path / "reproduce.json").read_text())
    state["runs"]["planar2d"][-1]["seconds"] = None  # as a SIGKILL leaves it
    (tmp_path / "reproduce.json").write_text(json.dumps(state))
    sweep = write_paper(tmp_path)["paper"]["parts"][0]["sweeps"][0]
    assert sweep["sittings"] == 1 and sweep["untimed_sittings"] == 1
    assert "| 2d | planar2d | 0 / 1 | 0 s | — | ≥ 0 s (1, 1 untimed) |" in (tmp_path / "summary.md").read_text()


def test_a_rerun_trains_nothing(tiny, capsys):
    out, _, paper = tiny
    stamps = {p: os.stat(p).st_mtime_ns for p in out.glob("*/*/*.*")}
    assert any(p.name == "ckpt.pt" for p in stamps) and any(p.name == "result.json" for p in stamps)
    res = run_reproduction(TINY_PARTS, out, SEEDS, workers=2, quiet=True)
    assert (res["ran"], res["skipped"], res["failed"]) == (0, 6, 0)
    assert {p: os.stat(p).st_mtime_ns for p in out.glob("*/*/*.*")} == stamps
    said = capsys.readouterr().out
    assert "part 3d started" in said and "part 3d ended: 4 of 4 tasks done" in said
    assert "sweep btz3d_decay ended: 0 run, 3 already done" in said
    again = json.loads((out / "paper.json").read_text())
    assert [list(_entries(again))] == [list(_entries(paper))]
    state = json.loads((out / "reproduce.json").read_text())
    assert len(state["runs"]["btz3d_decay"]) == 2 and state["seeds"] == list(SEEDS)


def test_a_cell_with_missing_seeds_says_so_and_page_only_publishes(tiny, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(tiny[0], copy)
    (copy / "btz3d_decay" / "w0.01_s1" / "result.json").unlink()  # a seed not finished yet
    publish = tmp_path / "reports" / "paper"
    assert lorentz_main.main(["reproduce", "--page-only", "--out", str(copy), "--to", str(publish)]) == 0
    assert "5 of 6 tasks done" in capsys.readouterr().out
    html = (publish / "index.html").read_text()
    paper = json.loads((publish / "paper.json").read_text())
    assert html == (copy / "index.html").read_text()
    rows = {r["label"]: r for t in _part(paper, "3d")["tables"] for r in t["rows"]}
    assert (rows["w = 0.01 (default)"]["done"], rows["w = 0.01 (default)"]["planned"]) == (1, 2)
    assert "<b>1 of 2 seeds done</b>" in html
    assert all(e["interval"] is None for e in rows["w = 0.01 (default)"]["cells"] if e and "values" in e)


@pytest.mark.parametrize("extra,says", [
    (["--parts", "3d,5d"], "--parts: unknown part '5d'; known: 2d, 6d, 3d, 4d"),
    (["--parts", "3d,3d"], "--parts names a part twice"),
    (["--seeds", "1-x"], "--seeds"),
    (["--address", "auto"], "--address is for --backend ray"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, extra, says):
    with pytest.raises(SystemExit) as e:
        lorentz_main.main(["reproduce", "--out", str(tmp_path / "r")] + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and says in err[0], err
    assert not (tmp_path / "r").exists()


def test_page_only_without_a_reproduction_is_one_line(capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        lorentz_main.main(["reproduce", "--page-only", "--out", str(tmp_path / "none")])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and "no such directory" in err[0]
    assert Path(tmp_path).exists()
