"""The planar2d regime: a point robot in [−1.5, 1.5]², trained on one scene, tested zero-shot."""
