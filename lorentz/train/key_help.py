"""Meanings (and choices) of configuration keys whose classes do not declare them as field
metadata (``lorentz.train.config.setting``), keyed by ``module.Class``: the training options
(``lorentz.train.loop.TrainConfig``) and the spacetime regimes' own keys.  The classes' modules
were being changed by a concurrent piece of work when the meanings were written; moving an entry
into ``setting(..., help=...)`` on its field (and deleting it here) changes nothing else.
Only strings: this module imports nothing.
"""

from __future__ import annotations

TABLES: dict[str, dict[str, tuple]] = {
    "lorentz.train.loop.TrainConfig": {
        "epochs": ("training epochs (one batch of positives and negatives each); --resume may raise it",),
        "lr": ("Adam learning rate, in (0, 1]",),
        "grad_clip": ("clip the gradient norm to this value; 0: no clipping",),
        "seed": ("seeds the network weights and every epoch's batch",),
        "checkpoint_every": ("write OUT/ckpt.pt every this many epochs (and at the end)",),
        "eval_every": ("held-out evaluation and probes every this many epochs",),
        "device": ("auto (CUDA when present), cpu, cuda or cuda:K; --device sets it too",),
    },
    "lorentz.spacetime.regime.SpacetimeRun": {
        "regime": ("the regime's name (fixed by the command's REGIME argument)",),
    },
    "lorentz.spacetime.paths.PathConfig": {
        "n_pos": ("ingoing (positive) worldlines per batch",),
        "n_neg": ("outgoing (negative) worldlines per batch",),
        "segments": ("K, the segments per path (K + 1 points)",),
        "r_outer": ("the far end of a path lies at spatial radius r > r_outer",),
        "r_inner": ("the near end of a path lies at spatial radius r < r_inner (0 < r_inner < r_outer < 1)",),
        "radius": ("r is the norm of the spatial coordinates (spatial) or of all of them, t included (spacetime)",
                   ("spatial", "spacetime")),
        "time": ("how t runs along a path: rises by duration, stays constant, or moves by a random ±δt",
                 ("rising", "constant", "random")),
        "duration": ("how far t advances along a path, in (0, 2]",),
        "shape": ("straight worldlines, or bent by a spatial sine bump of relative amplitude bend",
                  ("straight", "bent")),
        "bend": ("amplitude of the bump of bent paths, relative to the chord length",),
        "pool": ("0: fresh paths every epoch; N > 0: a fixed pool of N per kind drawn once",),
        "eval_paths": ("held-out fresh paths per kind (another seed) for the separation metric",),
    },
}
