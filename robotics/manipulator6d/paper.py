"""The manipulator6d part of the paper's reproduction (``Regime.paper``): the 6D zero-shot suite L0–L5
at the paper's settings (trained on T1), one training seed per ``--seeds`` entry, the full suite for
each (``robotics.manipulator6d.reproduce.evaluate``).  The path pools depend on ``paths.pool_seed``,
not on the training seed, so every seed shares one pool cache in the sweep's directory (built by the
first task, read by the others).  Light to import: data only."""

from __future__ import annotations

from lorentz.train.reproduction import PaperPart, PaperSweep
from robotics.common.paper_tables import suite_table
from robotics.manipulator6d import suite_defaults as defaults

MEASURED = ("Pass rate (%)", "Median sep (×)", "Strong sep (≥2×, %)", "Pass, paper's 20-point check (%)",
            "Initial path pass (%)", "Learned / RRTConnect length (median)")
BASELINES = ("RRTConnect success (%)", "RRTConnect length (median)", "Straight line pass (%)")

MANIPULATOR6D_PAPER = PaperPart(
    "6d", 2, "The 6D manipulator's zero-shot suite (manipulator6d, trained on T1)",
    (PaperSweep("manipulator6d", "manipulator6d", sets=("paths.pool_dir={dir}/pools",)),),
    "robotics.manipulator6d.paper:table",
    note="Every seed of --seeds trains one field at the paper's settings on the same path pools; each runs "
         "the whole suite (L0: 1 scene, L1–L4: 10, L5: 50).")


def table(cells: list[dict]) -> list[dict]:
    """The 6D table over the seeds (``robotics.common.paper_tables.suite_table``)."""
    return suite_table(cells, defaults.LEVEL_NAMES, defaults.PAPER, MEASURED, BASELINES)
