"""python -m analysis.horizon and analyse(): verdicts on references in several forms, the JSON
schema, checkpoints (sampling, --save-field round trip, separation under frozen and reversed
time), --expect, and every bad-input path (exit 2, one line on stderr)."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from analysis.horizon import analyse, main
from analysis.sampled import SampledField
from analysis_fixtures import tiny_checkpoint  # noqa: F401  (fixture)

torch.set_num_threads(1)
FAST = dict(symmetry_samples=200, paths=32)


@pytest.mark.parametrize("name,res,verdict,genuine", [
    ("btz:M=0.25,l=1", 32, "black_hole", True), ("btz-ef:M=0.5,l=1", 32, "black_hole", True),
    ("schwarzschild-ks:M=0.15", 24, "black_hole", True), ("schwarzschild-pg:M=0.15", 24, "black_hole", True),
    ("schwarzschild:M=0.15", 24, "black_hole", True),
    ("rn:M=0.4,Q=0.38", 32, "charged_black_hole", False), ("minkowski:n=3", 17, "no_horizon", False)])
def test_references(name, res, verdict, genuine):
    res_ = analyse(name, resolution=res, slices=2, **FAST)
    assert res_["verdict"] == verdict and res_["genuine_horizon"] is genuine, res_["genuine_reason"]
    assert res_["verdict"] == res_["references"]["source"]["verdict"]  # the reference's own closed-form answer
    assert res_["signature"]["violations"] == 0 and res_["static"]["is_static"] is True
    assert res_["black_hole_horizon"] is (verdict != "no_horizon")
    assert res_["references"]["source"]["name"].startswith(name.split(":")[0].replace("rn", "reissner-nordstrom"))
    json.dumps(res_, allow_nan=False)  # strictly JSON


def test_json_schema_keys():
    res = analyse("btz-ef:M=0.5,l=1", resolution=24, slices=2, **FAST)
    for key in ("verdict", "horizons", "horizon_surfaces", "static_limit", "static_limit_surfaces", "centre",
                "black_hole_horizon", "g_tt_center", "g_tt_far", "genuine_horizon", "genuine_reason", "per_slice",
                "references"):
        assert key in res
    assert {"violations", "points"} <= set(res["signature"])
    assert {"is_static", "is_stationary", "twist", "max_local_change"} <= set(res["static"])
    assert {"max_abs", "radial_max", "tangential_max"} <= set(res["cross_terms"])
    assert "anisotropy" in res["symmetry"]
    assert {"t", "verdict", "horizons", "horizon_surfaces", "centre", "static_limit"} <= set(res["per_slice"][0])
    assert {"kind", "r_median", "r_min", "r_max", "area", "centre", "method"} <= set(res["horizon_surfaces"][0])
    assert {"fits", "invariants"} <= set(res["references"])
    assert res["horizons"] == sorted(res["horizons"]) and res["schema"] == "lorentz-horizon/2"
    assert res["horizons"][0] == pytest.approx(np.sqrt(0.5), abs=0.25 * res["grid"]["spacing"])
    assert res["static_limit"][0] == pytest.approx(np.sqrt(0.5), abs=0.25 * res["grid"]["spacing"])
    with pytest.raises(TypeError, match="unknown option"):
        analyse("btz", colour="red")


def test_a_saved_field_carries_its_horizon(tmp_path):
    """A reference written with --save-field and read back as an .npz (no closed form at hand, ∂_t G from
    differences between slices) still gives BTZ's r_h = ℓ√M within h/4, in memory and on disk."""
    analyse("btz:M=0.25,l=1", resolution=24, slices=2, save_field=tmp_path / "f.npz", **FAST)
    for source in (str(tmp_path / "f.npz"), SampledField.load(tmp_path / "f.npz")):
        res = analyse(source, **FAST)
        assert res["source"]["kind"] == "sampled" and res["verdict"] == "black_hole"
        assert res["horizons"] == [pytest.approx(0.5, abs=0.25 * res["grid"]["spacing"])]
        assert res["static"]["time_derivative"].startswith("finite differences")


def test_checkpoint_analysis(tiny_checkpoint, tmp_path):
    res = analyse(tiny_checkpoint, resolution=9, slices=3, save_field=tmp_path / "ck.npz", **FAST)
    assert res["source"]["kind"] == "checkpoint" and res["grid"]["shape"] == [3, 9, 9]
    assert res["signature"]["det_identity"]["max_abs_log_error"] < 1e-9
    sep = res["static"]["separation"]
    assert sep["paths"] == 32 and sep["fresh"] > 0 and sep["frozen_t0"] > 0 and sep["t_reversed"] > 0
    assert res["clamp"]["L_center"] == pytest.approx(6.0, abs=1e-3)  # L(0) of the default clamp
    assert res["clamp"]["ceiling"] == pytest.approx(-np.exp(2 * res["clamp"]["L_center"]), rel=1e-12)
    assert res["symmetry"]["method"] == "direct"
    assert res["g_tt_center_r"] == 0.0 and res["static"]["geometry"] == "live field"
    assert res["static"]["time_derivative"].startswith("the field itself")
    # the saved field carries mu and L, so the npz analysis repeats the checkpoint's grid numbers; its horizons
    # are read from the grid and its time derivative from differences between slices
    again = analyse(str(tmp_path / "ck.npz"), **FAST)
    assert again["g_tt_center"] == res["g_tt_center"] and again["static_limit"] == res["static_limit"]
    assert again["clamp"]["saturated_share"] == res["clamp"]["saturated_share"]
    assert again["signature"] == res["signature"]
    assert again["static"]["time_derivative"].startswith("finite differences")


def test_frozen_static_field_keeps_its_separation(tiny_checkpoint):
    """A field that ignores t (frozen_axes=(0,)) separates the same with t frozen or reversed."""
    from analysis.checks import separation_check
    from analysis.horizon import _static_section
    from analysis.sampled import LiveField

    live = LiveField(tiny_checkpoint)
    live.field.readout.mask[0] = 0.0  # the grid readout drops t: G(t, x) = G(0, x)
    sep = separation_check(live, paths=32)
    assert sep["frozen_t0"] == pytest.approx(sep["fresh"], rel=1e-12)
    st = {"is_stationary": True, "is_static": True, "tolerance": 0.05, "max_local_change": 0.0, "local_change_p99": 0.0,
          "horizon_spread": None, "centre_drift": 0.0, "twist": 0.0, "twist_tolerance": 0.02, "twist_per_slice": [0.0],
          "rotating": False, "rotation_axis": None, "time_derivative": "", "geometry": ""}
    assert _static_section(st, sep)["separation_from_time"] is False
    # and a separation that vanishes when t is frozen is flagged as coming from time
    made_up = {"fresh": 15.0, "frozen_t0": 1.0, "t_reversed": 0.14, "log_share_retained_frozen": 0.0}
    out = _static_section(st, made_up)
    assert out["separation_from_time"] is True and out["is_static"] is False and "time dependence" in out["reason"]


def run_cli(args, capsys):
    try:
        code = main(list(map(str, args)))
    except SystemExit as e:  # argparse errors
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_table_json_and_expect(capsys, tmp_path):
    code, out, err = run_cli(["btz:M=0.25", "--resolution", "24", "--slices", "2", "--symmetry-samples", "100"], capsys)
    assert code == 0 and "black_hole" in out and "horizons" in out and err == ""
    code, out, _ = run_cli(["btz:M=0.25", "--resolution", "24", "--t", "0", "--json", "-"], capsys)
    data = json.loads(out)
    assert code == 0 and data["verdict"] == "black_hole" and data["grid"]["times"] == [0.0]
    code, out, _ = run_cli(["btz:M=0.25", "--resolution", "24", "--slices", "2", "--json", tmp_path / "r.json"], capsys)
    assert code == 0 and json.loads((tmp_path / "r.json").read_text())["verdict"] == "black_hole" and "verdict" in out
    code, _, err = run_cli(["btz:M=0.25", "--resolution", "24", "--slices", "2", "--expect", "shell_flip"], capsys)
    assert code == 1 and "expected verdict shell_flip, got black_hole" in err
    code, _, _ = run_cli(["rn:M=0.4,Q=0.38", "--resolution", "32", "--slices", "1", "--expect", "charged_black_hole"],
                         capsys)
    assert code == 0


def _bad_npz(path, **arrays):
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)
    return path


def test_every_bad_input_exits_2_with_one_line(capsys, tmp_path):
    analyse("btz:M=0.25", resolution=8, slices=2, save_field=tmp_path / "ok.npz", **FAST)
    ok = SampledField.load(tmp_path / "ok.npz")
    arrays = {"G": ok.G, "signature": np.asarray(ok.signature), **{f"axis_{k}": a for k, a in enumerate(ok.axes)}}
    asym = ok.G.copy()
    asym[0, 1, 1, 0, 2] = 5.0
    nonfinite = ok.G.copy()
    nonfinite[1, 2, 2, 1, 1] = np.inf
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint at all")
    (tmp_path / "junk.npz").write_bytes(b"not an npz")
    torch.save({"format": "something-else"}, tmp_path / "foreign.pt")
    cases = [
        ([tmp_path / "absent.pt"], "no such file"),
        ([tmp_path / "junk.pt"], "not a readable lorentz checkpoint"),
        ([tmp_path / "foreign.pt"], "not a lorentz checkpoint"),
        ([tmp_path / "junk.npz"], "not a readable sampled field"),
        ([_bad_npz(tmp_path / "nokey.npz", G=ok.G)], "missing key"),
        ([_bad_npz(tmp_path / "shape.npz", **{**arrays, "axis_1": ok.axes[1][:3]})], "axis_1"),
        ([_bad_npz(tmp_path / "asym.npz", **{**arrays, "G": asym})], "not symmetric"),
        ([_bad_npz(tmp_path / "inf.npz", **{**arrays, "G": nonfinite})], "non-finite"),
        (["kerr-newman:M=1"], "neither a file nor a known reference"),
        (["btz:Q=1"], "no parameter 'Q'"),
        (["btz:M=x"], "cannot read"),
        (["schwarzschild-ks", "--resolution", "9"], "singular"),
        ([tmp_path / "ok.npz", "--resolution", "9"], "not to a sampled field"),
        (["btz", "--expect", "wormhole"], "unknown verdict"),
        (["btz", "--resolution", "1"], "at least 5"),
        (["btz", "--t", "a,b"], "comma-separated numbers"),
        (["btz", "--bogus"], "unrecognized arguments"),
        ([tmp_path], "directory"),
        (["btz", "--resolution", "8", "--slices", "1", "--save-field", tmp_path / "junk.pt" / "f.npz"], "error"),
    ]
    for args, fragment in cases:
        code, out, err = run_cli(args, capsys)
        assert code == 2, (args, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], (args, err)
        assert out == "", args


def test_the_command_the_scan_runs(tiny_checkpoint):
    """lorentz/scan.py runs `python -m analysis.horizon CKPT --json -` and reads these keys."""
    res = subprocess.run([sys.executable, "-m", "analysis.horizon", str(tiny_checkpoint), "--json", "-",
                          "--resolution", "9", "--slices", "2", "--symmetry-samples", "50", "--paths", "16"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert {"verdict", "horizons", "g_tt_center", "genuine_horizon"} <= set(data)
    bad = subprocess.run([sys.executable, "-m", "analysis.horizon", "nonexistent/ckpt.pt"], capture_output=True,
                         text=True, timeout=300)
    assert bad.returncode == 2 and bad.stdout == "" and len(bad.stderr.strip().splitlines()) == 1
