"""Robotics regimes on the lorentz engine: ``planar2d`` (a point robot in the plane) and
``manipulator6d`` (the joint space of a 6-DOF arm), each in its own folder with the same module
names (scene, collision, paths, regime, suite, figures, …), and ``common`` (search, lattice,
geodesic refinement, the suite runner and page).  The regimes are found through the
``lorentz.regimes`` entry points; importing this package registers nothing.
"""
