"""Meanings (and choices) of configuration keys whose classes do not declare them as field
metadata (``lorentz.train.config.setting``), keyed by ``module.Class``: the spacetime run's
``regime`` name.  Moving an entry into ``setting(..., help=...)`` on its
field (and deleting it here) changes nothing else.
Only strings: this module imports nothing.
"""

from __future__ import annotations

TABLES: dict[str, dict[str, tuple]] = {
    "lorentz.spacetime.regime.SpacetimeRun": {
        "regime": ("the regime's name (fixed by the command's REGIME argument)",),
    },
}
