"""The manipulator6d regime as a plug-in (the ``lorentz.regimes`` entry point): the ``Regime``
alone, its code named as ``"module:attribute"`` (``robotics.manipulator6d.regime``) and its
commands by name and help, so that ``python -m robotics --help`` lists them without importing torch."""

from __future__ import annotations

from lorentz.train.regime import Command, Regime

_CODE = "robotics.manipulator6d.regime:"

MANIPULATOR6D = Regime(
    "manipulator6d", _CODE + "Manipulator6DRun", _CODE + "manipulator6d", _CODE + "Manipulator6DTask",
    _CODE + "make_field", "6D Riemannian joint space of a 6-DOF arm, zero-shot sphere avoidance from one scene",
    program="robotics", evaluate="robotics.manipulator6d.reproduce:evaluate",
    evaluate_options="robotics.manipulator6d.reproduce:evaluation_options",
    paper="robotics.manipulator6d.paper:MANIPULATOR6D_PAPER",
    recorders=("robotics.common.recorder:recorder_factory", "robotics.manipulator6d.recorder:recorder_factory"),
    report="robotics.manipulator6d.recorder:write_report", scene_option=_CODE + "scene_spec",
    run_sets=("paths.pool_dir={out}/pools",),
    commands=(Command("plan6d", "plan a joint path on a trained manipulator6d field (no collision info)",
                      "robotics.manipulator6d.plan_command:add_arguments"),
              Command("suite6d", "the 6D zero-shot suite L0-L5 with the RRTConnect baseline and Fig. 3",
                      "robotics.manipulator6d.reproduce:add_suite_command"),
              Command("reproduce6d", "train manipulator6d on T1 (paper settings), then suite6d",
                      "robotics.manipulator6d.reproduce:add_reproduce_command")))
