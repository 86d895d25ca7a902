"""Training: typed configs, the regime plug-in interface, the causal contrastive loss, the one loop, checkpoints, atomic files."""
