"""A corpus of bad inputs through the four commands, each run as a user would (its own process).

    python benchmarks/bad_inputs.py [--workers 2] [--out reports/bad_inputs.md]

Every case is classified: **refused** (exit 2, exactly one stderr line ``error: …``, nothing
written), **traceback**, **several lines** (exit 2 but more than one line), **accepted** (exit 0;
listed so a reader can judge whether the input was in fact valid), **wrote** (refused but left
files behind), **timeout** (over 60 s).  The table of counts and every non-refused case go to
the report.
"""

from __future__ import annotations

import argparse
import io
import itertools
import os
import subprocess
import sys
import tempfile
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable
TINY = ["--set", "epochs=1", "--set", "grid_shape=6,6,6", "--set", "n_pos=24", "--set", "n_neg=48",
        "--set", "eval_paths=16", "--set", "segments=8", "--no-report", "--no-rerun", "--quiet"]


def bad_files(d: Path) -> dict[str, Path]:
    eye = np.tile(np.diag([-1.0, 1, 1]), (2, 5, 5, 1, 1))
    axes = {"axis_0": np.linspace(-1, 1, 2), "axis_1": np.linspace(-1, 1, 5), "axis_2": np.linspace(-1, 1, 5)}
    sig = np.array([-1, 1, 1])
    f = {}

    def npz(name, **arrays):
        f[name] = d / f"{name}.npz"
        np.savez(f[name], **arrays)

    npz("zero_G", G=np.zeros_like(eye), signature=sig, **axes)
    npz("nan_G", G=np.where(eye == 1, np.nan, eye), signature=sig, **axes)
    npz("asymmetric_G", G=eye + np.triu(np.ones((3, 3)), 1), signature=sig, **axes)
    npz("signature_1.5", G=eye, signature=np.array([-1.5, 1, 1.5]), **axes)
    npz("riemannian_signature", G=eye, signature=np.array([1, 1, 1]), **axes)
    npz("complex_axes", G=eye, signature=sig, **{**axes, "axis_0": axes["axis_0"] + 1j})
    npz("empty_time", G=np.zeros((0, 5, 5, 3, 3)), signature=sig, **{**axes, "axis_0": np.zeros(0)})
    npz("deep_meta", G=eye, signature=sig, meta=np.asarray("[" * 100_000 + "]" * 100_000), **axes)
    npz("meta_not_json", G=eye, signature=sig, meta=np.asarray("{nope"), **axes)
    npz("missing_axis", G=eye, signature=sig, axis_0=axes["axis_0"], axis_1=axes["axis_1"])
    npz("decreasing_axis", G=eye, signature=sig, **{**axes, "axis_1": axes["axis_1"][::-1]})
    npz("wrong_shape", G=eye[..., :2], signature=sig, **axes)
    npz("float32_G", G=eye.astype(np.float32), signature=sig, **axes)
    npz("extra_key", G=eye, signature=sig, junk=np.zeros(1), **axes)
    npz("object_G", G=np.array([None] * 4, dtype=object), signature=sig, **axes)
    npz("two_nodes_7d", G=np.tile(np.diag([-1.0] + [1.0] * 6), (1,) + (2,) * 6 + (1, 1)),
        signature=np.array([-1] + [1] * 6), **{f"axis_{k}": np.linspace(-1, 1, 2 if k else 1) for k in range(7)})
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (5, 4096, 4096, 4096, 4, 4)})
    f["bomb"] = d / "bomb.npz"
    with zipfile.ZipFile(f["bomb"], "w") as z:
        z.writestr("G.npy", header.getvalue() + bytes(64))
    f["text_pt"] = d / "text.pt"
    f["text_pt"].write_text("hello\n")
    f["empty_pt"] = d / "empty.pt"
    f["empty_pt"].write_bytes(b"")
    f["random_pt"] = d / "random.pt"
    f["random_pt"].write_bytes(np.random.default_rng(0).bytes(5000))
    f["zip_pt"] = d / "zip.pt"
    with zipfile.ZipFile(f["zip_pt"], "w") as z:
        z.writestr("x", "y")
    f["a_file"] = d / "a_file"
    f["a_file"].write_text("x")
    f["dir"] = d / "a_dir"
    f["dir"].mkdir()
    f["bad_scene"] = d / "scene.json"
    f["bad_scene"].write_text('{"obstacles": [{"type": "circle", "center": [0, 0], "radius": 1e400}]}')
    f["not_json_scene"] = d / "scene2.json"
    f["not_json_scene"].write_text("{obstacles")
    return f


def corpus(d: Path) -> list[tuple[str, list[str]]]:
    f = bad_files(d)
    cases: list[tuple[str, list[str]]] = []
    keys = ["lr", "epochs", "seed", "grad_clip", "mlp_hidden", "feature_dim", "pe_frequencies", "L_c", "L_f", "w",
            "r_tr", "n_pos", "segments", "grid_shape", "checkpoint_every", "cnn_layers", "signature", "n",
            "no_such_key"]
    values = ["nan", "inf", "-1", "0", "1e300", "abc", "", "1,2", "1e400", "-inf", "1e-300", "2.5"]
    for k, v in itertools.product(keys, values):
        cases.append((f"train --set {k}={v}", ["-m", "lorentz", "train", "btz3d", "--out", "{work}/run"]
                      + TINY + ["--set", f"{k}={v}"]))
    for name, extra in [("--device cuda", ["--device", "cuda"]), ("--device bogus", ["--device", "bogus"]),
                        ("--threads -3", ["--threads", "-3"]), ("--resume (none)", ["--resume"]),
                        ("--max-memory 0", ["--max-memory", "0"]), ("--max-memory 1K", ["--max-memory", "1K"]),
                        ("unknown regime", None), ("--out a file", ["--out", str(f["a_file"])]),
                        ("--out under a file", ["--out", str(f["a_file"] / "x")]), ("--out /proc", ["--out", "/proc/x"])]:
        argv = ["-m", "lorentz", "train", "nope" if extra is None else "btz3d", "--out", "{work}/run"] + TINY
        cases.append((f"train {name}", argv + (extra or [])))
    for name, argv in [("scan --workers 0", ["scan", "decay", "--out", "{work}/scan", "--workers", "0"]),
                       ("scan --seeds -1", ["scan", "decay", "--out", "{work}/scan", "--seeds", "-1"]),
                       ("scan --seeds a", ["scan", "decay", "--out", "{work}/scan", "--seeds", "a"]),
                       ("scan bogus", ["scan", "bogus", "--out", "{work}/scan"]),
                       ("config nope", ["config", "nope"]), ("no command", [])]:
        cases.append((name, ["-m", "lorentz"] + argv))
    for name in [k for k in f if k not in ("a_file", "bad_scene", "not_json_scene")]:
        cases.append((f"horizon {name}", ["-m", "analysis.horizon", str(f[name])]))
    for ref in ["btz:M=1,M=2", "btz:M=-1", "btz:M=nan", "btz:x=1", "kerr-ks:a=2", "kerr-ks:M=0.25,a=0.3",
                "schwarzschild:M=inf", "minkowski:n=1", "minkowski:n=2.5", "minkowski:n=6", "vaidya-ks:M0=0,M1=1.2",
                "de-sitter:l=0", "reissner-nordstrom:M=0.1,Q=0.5", "nosuch:M=1", "btz:M", "btz:M=1e9",
                "schwarzschild-isotropic:M=-1", "btz-rotating:J=5"]:
        cases.append((f"horizon {ref}", ["-m", "analysis.horizon", ref]))
    options = [("--resolution", ["0", "2", "4", "-5", "1000000000", "x"]), ("--slices", ["0", "-1", "10000000", "x"]),
               ("--t", ["5", "nan", "", "a,b"]), ("--margin", ["-1", "nan", "inf"]), ("--zero-tol", ["-1", "nan"]),
               ("--static-tol", ["-1", "nan", "inf"]), ("--symmetry-samples", ["0", "1000000000"]),
               ("--paths", ["0", "1000000000"]), ("--fit-core", ["nan", "-1", "0"]), ("--expect", ["bogus"]),
               ("--json", ["/proc/x.json", str(f["dir"])]), ("--rerun", ["/proc/x.rrd"]), ("--html", ["/proc/x.html"]),
               ("--save-field", ["/proc/x.npz"]), ("--max-memory", ["0", "lots", "1K"]), ("--device", ["cuda", "bogus"])]
    for opt, vals in options:
        for v in vals:
            cases.append((f"horizon {opt} {v}", ["-m", "analysis.horizon", "schwarzschild-ks:M=0.15", opt, v]))
    cases.append(("horizon --t with --slices", ["-m", "analysis.horizon", "btz:M=0.25", "--t", "0", "--slices", "3"]))
    for name, argv in [("plan2d text.pt", ["plan2d", str(f["text_pt"]), "--scene", "T1", "--start", "0,0", "--goal", "1,1"]),
                       ("plan2d no ckpt", ["plan2d", str(d / "none.pt"), "--scene", "T1", "--start", "0,0", "--goal", "1,1"]),
                       ("suite text.pt", ["suite", str(f["text_pt"]), "--out", "{work}/suite"]),
                       ("suite6d text.pt", ["suite6d", str(f["text_pt"]), "--out", "{work}/suite"]),
                       ("plan6d text.pt", ["plan6d", str(f["text_pt"]), "--scene", "T1", "--start", "0,0,0,0,0,0",
                                           "--goal", "1,1,1,1,1,1"]),
                       ("train --scene radius 1e400", ["train", "planar2d", "--scene", str(f["bad_scene"]), "--out",
                                                        "{work}/run"] + TINY[:2]),
                       ("train --scene not json", ["train", "planar2d", "--scene", str(f["not_json_scene"]), "--out",
                                                    "{work}/run"] + TINY[:2]),
                       ("train --scene missing", ["train", "planar2d", "--scene", str(d / "none.json"), "--out",
                                                   "{work}/run"] + TINY[:2]),
                       ("train 6d --scene T9", ["train", "manipulator6d", "--scene", "T9", "--out", "{work}/run"]),
                       ("compare nothing", ["compare", str(d / "nothing")]), ("compare a file", ["compare", str(f["a_file"])]),
                       ("suite --levels L9", ["suite", str(f["text_pt"]), "--out", "{work}/suite", "--levels", "L9"]),
                       ("suite --counts x", ["suite", str(f["text_pt"]), "--out", "{work}/suite", "--counts", "x"]),
                       ("config nope", ["config", "nope"]), ("bogus command", ["bogus"])]:
        cases.append((f"robotics {name}", ["-m", "robotics"] + argv))
    return cases


def run_case(index: int, case: tuple[str, list[str]], d: Path) -> tuple[str, str, str]:
    """Run one case with its own work folder (its outputs); what it leaves there, or among the
    shared bad files, counts as written."""
    name, argv = case
    work = d / "work" / str(index)
    work.mkdir(parents=True)
    argv = [a.replace("{work}", str(work)) for a in argv]
    shared = d / "files"
    before = {p for p in shared.rglob("*")}
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    try:
        r = subprocess.run([PY] + argv, cwd=ROOT, capture_output=True, text=True, timeout=60, env=env)
    except subprocess.TimeoutExpired:
        return name, "timeout", ""
    err = r.stderr.strip().splitlines()
    after = {p for p in shared.rglob("*")} | set(work.rglob("*"))
    if "Traceback" in r.stderr:
        return name, "traceback", err[-1] if err else ""
    if r.returncode == 0:
        return name, "accepted", (r.stdout.strip().splitlines() or [""])[0]
    if r.returncode == 2 and len(err) == 1 and err[0].startswith("error:"):
        return name, ("wrote" if after - before else "refused"), err[0]
    return name, "several lines", f"exit {r.returncode}: " + " / ".join(err[-3:])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default=str(ROOT / "reports" / "bad_inputs.md"))
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "files").mkdir()
        cases = corpus(d / "files")
        with ThreadPoolExecutor(max(1, args.workers)) as pool:
            results = list(pool.map(lambda ic: run_case(ic[0], ic[1], d), enumerate(cases)))
    counts: dict[str, int] = {}
    for _, kind, _ in results:
        counts[kind] = counts.get(kind, 0) + 1
    lines = [f"# Bad inputs: {len(results)} cases through the commands (`python benchmarks/bad_inputs.py`)", "",
             "| outcome | cases |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in sorted(counts.items(), key=lambda kv: -kv[1])]
    lines += ["", "## Every case that was not a clean refusal", "", "| case | outcome | first line |", "|---|---|---|"]
    lines += [f"| `{n}` | {k} | {m.replace('|', '/')[:160]} |" for n, k, m in results if k != "refused"]
    lines += ["", "## The refusals (first 400 characters of each line)", ""]
    lines += [f"- `{n}`: {m[:400]}" for n, k, m in results if k == "refused"]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines[:4 + len(counts)]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
