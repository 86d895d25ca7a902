"""The 6D arm's forward kinematics at the planner's batch (8,208 configurations: 513 via candidates × 16
points) and the training batch (4,560), float64, one thread: frame origins by 4×4 products
(``DHArm.origins``) against the elementwise chain (``DHArm.chain_origins``), and the readout points by
``link_points`` link by link against one weight product (``regime.arm_points``); and the collision
check of RRTConnect's callbacks (one state, a motion of 8, a batch of 64, on an L5 scene):
``ArmCollision.collides`` (torch) against ``collides_numpy``.  Prints each median, the ratio, and the
largest difference (of the clearance, for the check).

    python benchmarks/bench_kinematics.py [--repeats 20]
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from bench_conv import median_ms  # benchmarks/, beside this script
from robotics.manipulator6d.collision import ArmCollision
from robotics.manipulator6d.kinematics import PAPER_ARM, link_points
from robotics.manipulator6d.regime import READOUT_LINKS, arm_points
from robotics.manipulator6d.scene import level_scene


def links_one_by_one(q: torch.Tensor) -> torch.Tensor:
    o = PAPER_ARM.origins(q)
    return torch.cat([link_points(o, fr, (k,)) for k, fr in READOUT_LINKS], dim=-2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    torch.set_num_threads(1)
    print(f"torch {torch.__version__}, 1 thread, float64, median of {args.repeats}")
    print(f"{'batch':>6} {'what':<26} {'before ms':>10} {'after ms':>9} {'ratio':>7} {'max |diff|':>11}")
    for n in (4560, 8208):
        q = (torch.rand(n, 6, dtype=torch.float64, generator=torch.Generator().manual_seed(0)) * 2 - 1) * torch.pi
        for what, before, after in (("frame origins", PAPER_ARM.origins, PAPER_ARM.chain_origins),
                                    ("readout points", links_one_by_one, arm_points)):
            diff = float((before(q) - after(q)).abs().max())
            a, b = median_ms(lambda: before(q), args.repeats), median_ms(lambda: after(q), args.repeats)
            print(f"{n:>6} {what:<26} {a:>10.2f} {b:>9.2f} {b / a:>6.2f}× {diff:>11.1e}")
    chk = ArmCollision(level_scene("L5", np.random.default_rng(3)))
    for n in (1, 8, 64):
        q = np.random.default_rng(n).uniform(-np.pi, np.pi, (n, 6) if n > 1 else (6,))
        diff = float(np.abs(chk.clearance(torch.from_numpy(q)).numpy() - chk.clearance_numpy(q)).max())
        a = median_ms(lambda: chk.collides(torch.from_numpy(q)), 20 * args.repeats)
        b = median_ms(lambda: chk.collides_numpy(q), 20 * args.repeats)
        print(f"{n:>6} {'collision check':<26} {a:>10.3f} {b:>9.3f} {b / a:>6.2f}× {diff:>11.1e}")


if __name__ == "__main__":
    main()
