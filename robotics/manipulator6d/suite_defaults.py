"""The 6D suite's defaults and the paper's values, light to import: ``SuiteOptions6D``
(``robotics.manipulator6d.suite``) takes its defaults from here, and the suite commands show them
in ``--help`` without loading the suite (torch, scipy, OMPL)."""

LEVEL_NAMES = ("L0", "L1", "L2", "L3", "L4", "L5")
COUNTS = (1, 10, 10, 10, 10, 50)  # scenes per level
TEST_PATHS = 1000  # straight test paths per scene (separation)
CERTIFY_CHECKS = 250_000  # the certifying RRTConnect's budget in collision checks (0: certify_seconds)
RRT_SECONDS = 10.0  # the RRTConnect baseline's budget per query

PAPER = {
    "Pass rate (%)": {c: 100.0 for c in LEVEL_NAMES + ("All",)},
    "Median sep (×)": {"L0": 6.16, "L1": 3.25, "L2": 2.80, "L3": 2.77, "L4": 2.83, "L5": 3.34, "All": 3.07},
    "Strong sep (≥2×, %)": {"L0": 100.0, "L1": 100.0, "L2": 90.0, "L3": 90.0, "L4": 90.0, "L5": 86.0, "All": 89.0},
}
