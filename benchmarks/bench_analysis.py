"""Time the validator: the analysis of a 3D checkpoint and of a 64³ sampled field.

    python benchmarks/bench_analysis.py [CKPT] [--repeats 3]

Without CKPT a 40-epoch btz3d run is trained into a temporary directory first.  Each figure is
the median of ``--repeats`` runs, set beside a baseline measured in the same run:

* checkpoint: ``analyse(CKPT)`` at the default grid (5 × 65 × 65) against one float64
  evaluation of the field on that grid (the sampling the analysis cannot avoid);
* 64³ field: ``analyse(field.npz)`` for the checkpoint sampled on 64 × 64 × 64 nodes (t, x, y)
  against one batched ``np.linalg.eigvalsh`` over all its nodes (the cheapest full pass),
  with a per-check breakdown.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis import checks, curvature, fits, horizon, profiles, validate  # noqa: E402
from analysis.sampled import LiveField, SampledField, grid_axes, sample_live  # noqa: E402


def timed(fn, repeats: int) -> tuple[float, object]:
    out, times = None, []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("ckpt", nargs="?", default=None)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    torch.set_num_threads(1)
    tmp = tempfile.TemporaryDirectory()
    ckpt = args.ckpt
    if ckpt is None:
        from lorentz.cli import run_training

        t0 = time.perf_counter()
        _, ckpt = run_training("btz3d", tmp.name, ["epochs=40"], quiet=True, options={"rerun": False, "report": False})
        print(f"trained btz3d for 40 epochs in {time.perf_counter() - t0:.1f} s -> {ckpt}")
    n = args.repeats
    print(f"torch threads 1, median of {n} runs\n")

    live = LiveField(ckpt)
    axes = grid_axes(3, live.box)
    t_sample, _ = timed(lambda: sample_live(live, axes), n)
    t_ckpt, res = timed(lambda: horizon.analyse(str(ckpt)), n)
    pts = int(np.prod([len(a) for a in axes]))
    print(f"3D checkpoint, default grid {' x '.join(str(len(a)) for a in axes)} ({pts} nodes)")
    print(f"  baseline: one float64 field evaluation on the grid   {t_sample:8.3f} s")
    print(f"  analyse(checkpoint), all checks                      {t_ckpt:8.3f} s   ratio {t_ckpt / t_sample:6.1f}x")
    print(f"  verdict {res['verdict']}, genuine {res['genuine_horizon']}\n")

    axes64 = (np.linspace(-1, 1, 64),) * 3
    t_s64, sf = timed(lambda: sample_live(live, axes64), 1)
    path = Path(tmp.name) / "field64.npz"
    sf.save(path)
    t_load, _ = timed(lambda: SampledField.load(path), n)
    t_eig, _ = timed(lambda: np.linalg.eigvalsh(sf.G), n)
    t_npz, res64 = timed(lambda: horizon.analyse(str(path)), n)
    print(f"64^3 sampled field (64 x 64 x 64 nodes, {path.stat().st_size / 1e6:.1f} MB .npz; sampling it took {t_s64:.2f} s)")
    print(f"  baseline: np.linalg.eigvalsh over all nodes          {t_eig:8.3f} s")
    print(f"  analyse(field.npz), all checks incl. load            {t_npz:8.3f} s   ratio {t_npz / t_eig:6.1f}x")
    bins = profiles.radial_bins(sf)
    stages = {
        "load + validate": lambda: SampledField.load(path),
        "radial bins": lambda: profiles.radial_bins(sf),
        "G_tt profiles, signs, verdicts": lambda: profiles.g_tt_profiles(sf, bins=bins),
        "signature (eigvalsh + det)": lambda: checks.signature_check(sf),
        "horizons (centre, trapped + null surfaces, static limit, twist, verdicts)":
            lambda: validate.analyse_horizons(sf),
        "cross terms": lambda: checks.cross_terms(sf, bins, (0.85, 0.95)),
        "symmetry (2000 rotations, interp.)": lambda: checks.symmetry_check(sf),
        "curvature (one slice, FD)": lambda: curvature.field_invariants(sf, bins),
        "fits": lambda: fits.reference_fits(3, bins.r, bins.median(sf.G[..., 0, 0]).mean(0), [], 0.1, bins.r),
    }
    for name, fn in stages.items():
        t, _ = timed(fn, n)
        print(f"    {name[:40]:<40} {t:8.3f} s   ratio {t / t_eig:6.1f}x")
    print(f"  verdict {res64['verdict']}, genuine {res64['genuine_horizon']}")
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
