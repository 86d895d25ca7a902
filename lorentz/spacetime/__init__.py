"""The Lorentzian spacetime regimes (btz3d, schwarzschild4d): worldline pools, probes, the run configuration, their Rerun recorder."""
