"""lorentz: continuous metric fields G(x) = exp(H̃)ᵀ η exp(H̃) trained by a causal contrastive loss."""

__version__ = "0.1.0"
