"""The planar2d part of the paper's reproduction (``Regime.paper``): Table 1, the zero-shot suite L1–L5
at the paper's settings (trained on T1), one training seed per ``--seeds`` entry, the full suite for
each (``robotics.planar2d.reproduce.evaluate``).  Light to import: data only."""

from __future__ import annotations

from lorentz.train.reproduction import PaperPart, PaperSweep
from robotics.common.paper_tables import suite_table
from robotics.planar2d import suite_defaults as defaults

MEASURED = ("Pass rate (%)", "Median sep (×)", "Strong sep (≥2×, %)", "Pass after refinement (%)",
            "Length / oracle (median)")
BASELINES = ("Euclidean A* pass (%)", "Oracle A* pass (%)")

PLANAR2D_PAPER = PaperPart(
    "2d", 1, "Table 1: the planar 2D zero-shot suite (planar2d, trained on T1)",
    (PaperSweep("planar2d", "planar2d"),), "robotics.planar2d.paper:table",
    note="Every seed of --seeds trains one field at the paper's settings; each runs the whole suite "
         "(L1–L4: 10 scenes, L5: 50). The paper reports no 2D separation.")


def table(cells: list[dict]) -> list[dict]:
    """Table 1 over the seeds (``robotics.common.paper_tables.suite_table``)."""
    return suite_table(cells, defaults.LEVEL_NAMES, defaults.PAPER, MEASURED, BASELINES)
