"""The planar suite's defaults and the paper's values, light to import: ``SuiteOptions``
(``robotics.planar2d.suite``) takes its defaults from here, and the suite commands show them in
``--help`` without loading the suite (torch, scipy)."""

LEVEL_NAMES = ("L1", "L2", "L3", "L4", "L5")
COUNTS = (10, 10, 10, 10, 50)  # scenes per level
TEST_POS, TEST_NEG = 100, 200  # test paths per scene (separation)

PAPER = {"Pass rate (%)": {c: 100.0 for c in LEVEL_NAMES + ("All",)}}
