"""The spacetime regimes as plug-ins (the ``lorentz.regimes`` entry points btz3d and
schwarzschild4d): the ``Regime`` objects alone, their code named as ``"module:attribute"``
(``lorentz.spacetime.regime``), so that finding a regime imports nothing heavy."""

from __future__ import annotations

from lorentz.train.regime import Regime

_CODE = "lorentz.spacetime.regime:"
_PARTS = dict(config_cls=_CODE + "SpacetimeRun", make_task=_CODE + "SpacetimeTask", make_field=_CODE + "spacetime_field",
              recorders=("lorentz.spacetime.recorder:recorder_factory",), report="lorentz.spacetime.report:write_report",
              evaluate="lorentz.spacetime.evaluate:evaluate",
              evaluate_options="lorentz.spacetime.evaluate:evaluation_options")

BTZ3D = Regime("btz3d", default=_CODE + "btz3d", summary="3D Lorentzian, BTZ-like horizon",
               paper="lorentz.spacetime.reproduction:BTZ3D_PAPER", **_PARTS)
SCHWARZSCHILD4D = Regime("schwarzschild4d", default=_CODE + "schwarzschild4d",
                         summary="4D Lorentzian, Schwarzschild-like horizon",
                         paper="lorentz.spacetime.reproduction:SCH4D_PAPER", **_PARTS)
