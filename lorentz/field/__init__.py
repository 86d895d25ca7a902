"""The metric field: scene encoders (CNN, Fourier features, interpolation) and MetricField, x ↦ G(x)."""
