"""Robotics regimes on the lorentz core: planar2d (zero-shot obstacle avoidance in the plane).

Importing the package registers its regimes with ``lorentz.regimes``.
"""

from . import planar  # noqa: F401  (registers planar2d)
from . import manipulator  # noqa: F401  (registers manipulator6d)
