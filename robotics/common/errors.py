"""The robotics regimes' one error type for unusable scenes (planar2d and manipulator6d alike)."""


class SceneError(ValueError):
    """A scene (file) that cannot be used; the message is one line for the user."""
