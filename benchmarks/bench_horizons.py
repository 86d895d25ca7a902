"""Time and memory of the validator on a 5 × 64³ 4D sampled field, against one batched eigvalsh.

    python benchmarks/bench_horizons.py [--resolution 64] [--slices 5]

Two fields are written as ``.npz`` (the form a user brings): Schwarzschild in Kerr–Schild form
(time-independent: every slice is read once) and ingoing Vaidya on Kerr–Schild-like slices
(M(v) grows: every slice and the median-over-time field are read).  Each measurement runs in its
own process with one thread — ``analyse(field.npz)`` and, as the baseline, ``np.linalg.eigvalsh``
over every node of the same file — and reports wall time and peak resident memory (ru_maxrss,
the file's own arrays included: the analyse process reads the file only inside ``analyse``, so
its peak holds the one copy the analysis reads), beside the resident memory of the process just
before the call (interpreter, numpy, torch).  The ratio of the two times is the figure to
compare across machines; the issue's target is 15 s and 1 GB on one core.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, os, resource, sys, time
os.environ["OMP_NUM_THREADS"] = "1"
sys.path.insert(0, {root!r})
import numpy as np
import torch
torch.set_num_threads(1)
from analysis.sampled import SampledField
what, path = sys.argv[1], sys.argv[2]
if what == "eigvalsh":
    sf = SampledField.load(path)
rss = lambda: next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmRSS")) / 1024
base = rss()
t0 = time.perf_counter()
if what == "eigvalsh":
    np.linalg.eigvalsh(sf.G)
    out = {{}}
else:
    from analysis.horizon import analyse
    res = analyse(path)
    out = {{"verdict": res["verdict"], "horizons": res["horizons"]}}
out.update(seconds=time.perf_counter() - t0, peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
           base_mb=base)
print(json.dumps(out))
"""


def measure(what: str, path: Path) -> dict:
    res = subprocess.run([sys.executable, "-c", CHILD.format(root=str(ROOT)), what, str(path)], capture_output=True,
                         text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--resolution", type=int, default=64)
    p.add_argument("--slices", type=int, default=5)
    args = p.parse_args()
    sys.path.insert(0, str(ROOT))
    from analysis.references import parse_reference
    from analysis.sampled import grid_axes, sample_reference

    with tempfile.TemporaryDirectory() as tmp:
        print(f"{args.slices} × {args.resolution}³ 4D fields, one thread per process\n")
        print(f"{'field':<34} {'analyse s':>10} {'eigvalsh s':>11} {'ratio':>7} {'peak MB':>8} {'base MB':>8}  "
              "verdict, horizons")
        for name in ("schwarzschild-ks:M=0.15", "vaidya-ks:M0=0.15,M1=0.2"):
            ref = parse_reference(name)
            sf = sample_reference(ref, grid_axes(4, resolution=args.resolution, slices=args.slices,
                                                 include_origin=ref.regular_at_origin))
            path = Path(tmp) / "field.npz"
            sf.save(path)
            base, full = measure("eigvalsh", path), measure("analyse", path)
            print(f"{name:<34} {full['seconds']:>10.2f} {base['seconds']:>11.2f} {full['seconds'] / base['seconds']:>7.1f} "
                  f"{full['peak_mb']:>8.0f} {full['base_mb']:>8.0f}  {full['verdict']}, {[round(h, 4) for h in full['horizons']]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
