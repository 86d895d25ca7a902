"""The planar2d regime as a plug-in (the ``lorentz.regimes`` entry point): the ``Regime`` alone,
its code named as ``"module:attribute"`` (``robotics.planar2d.regime``) and its commands by name
and help, so that ``python -m robotics --help`` lists them without importing torch."""

from __future__ import annotations

from lorentz.train.regime import Command, Regime

_CODE = "robotics.planar2d.regime:"

PLANAR2D = Regime(
    "planar2d", _CODE + "Planar2DRun", _CODE + "planar2d", _CODE + "Planar2DTask", _CODE + "make_field",
    "2D Riemannian, zero-shot obstacle avoidance from one scene",
    program="robotics", evaluate="robotics.planar2d.reproduce:evaluate",
    evaluate_options="robotics.planar2d.reproduce:evaluation_options",
    paper="robotics.planar2d.paper:PLANAR2D_PAPER",
    recorders=("robotics.common.recorder:recorder_factory",),
    report="lorentz.viz.report:write_report", scene_option="robotics.planar2d.scene:scene_spec",
    commands=(Command("plan2d", "plan a path on a trained planar field (no obstacle knowledge)",
                      "robotics.planar2d.plan:add_arguments"),
              Command("suite", "the planar zero-shot suite L1-L5 with baselines and Fig. 2",
                      "robotics.planar2d.reproduce:add_suite_command"),
              Command("reproduce2d", "train planar2d on T1 (paper settings) and run the suite",
                      "robotics.planar2d.reproduce:add_reproduce_command")))
