"""The engine's geometry: signatures η, the Sym(n) basis, the Cartan clamp, the symmetric exponential, G = EᵀηE."""
