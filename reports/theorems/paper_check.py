"""The paper's 4D statement, "G_tx, G_ty, G_tz all below 4·10⁻²" at a horizon r_h = 0.211 with
G_tt(0) = +96.5 (L_c = 8, L_f = 0.5, r_tr = 0.20, w = 0.01), against the theorems.  Writes
reports/theorems/paper_check.json and prints the numbers.

    python reports/theorems/paper_check.py

At a G_tt = 0 point with the clamp bound L = L(r_h): |b| ≥ σ_min(G) ≥ e^{−2L} (proven), and
|b| ≥ (3+2√2)e^{−2L} (attained, below, and the numerical minimum).  The project's (and paper's)
t_0 > 0 makes tr H̃ > 0, so |det G| = e^{2 tr H̃} > 1 and the cofactor bound reads
|b|² ≥ 1/(|det S| ‖S⁻¹‖₂) = 1/‖adj S‖₂.  The extremal point is built in closed form: the (t, x) block of
E has eigenvalues e^{−L}, κe^{−L} (κ = 3+2√2) in the frame where G_tt = 0; y, z get e^{μ₃} = e^{μ₄} with
μ₃ + μ₄ = 2L − ln κ (so tr H̃ = 0); then a spatial rotation spreads b over the three axes.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.linalg import expm, logm
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analysis.theorems import KAPPA, MIN_SPREAD, crossing_terms  # noqa: E402
from lorentz.geometry.clamp import ClampConfig  # noqa: E402
from lorentz.train.files import to_jsonable, write_text_atomic  # noqa: E402


def extremal(L: float) -> np.ndarray:
    """E (4 × 4) at the least-|b| crossing allowed by |μ| ≤ L and tr H̃ ≥ 0, b along x."""
    l1, l2 = math.exp(-L), KAPPA * math.exp(-L)
    tau = float(np.real(np.roots([l2, l2 - l1, l1])[0]))  # double root: E_00 = E_01
    th = math.atan(tau)
    v, w = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    E = np.eye(4)
    E[:2, :2] = l1 * np.outer(v, v) + l2 * np.outer(w, w)
    m3 = 0.5 * (2 * L - math.log(KAPPA))
    E[2, 2] = E[3, 3] = math.exp(m3)
    return E


def main() -> int:
    clamp = ClampConfig(L_c=8.0, L_f=0.5, r_tr=0.2, w=0.01)
    import torch

    L = float(clamp.scale(torch.tensor(0.211, dtype=torch.float64)))
    eta = np.diag([-1.0, 1, 1, 1])
    E = extremal(L)
    R = np.eye(4)
    R[1:, 1:] = Rotation.align_vectors([[1, 1, 1]], [[1, 0, 0]])[0].as_matrix()  # b along (1,1,1)/√3
    Er = R @ E @ R.T
    G = Er @ eta @ Er
    mu = np.linalg.eigvalsh(logm(Er).real)
    T = crossing_terms(G, mu)
    # the least |b| for a crossing on a coordinate axis of a spherically symmetric field (b = G_tr r̂):
    # |G_tx| = |b| ≥ κ e^{−2L(r)} < 0.04 needs L(r) ≥ ½ ln(κ/0.04), i.e. r below:
    L_need = 0.5 * math.log(KAPPA / 0.04)
    s = (L_need - clamp.L_f) / (clamp.L_c - clamp.L_f)
    r_need = clamp.r_tr - clamp.w * math.log(s / (1 - s))
    out = {"L_at_r_h": L, "b_floor_proven": math.exp(-2 * L), "b_min": KAPPA * math.exp(-2 * L),
           "b_max_if_each_component_below_0.04": 0.04 * math.sqrt(3),
           "extremal": {"G": G, "mu": mu, "tr_H": float(mu.sum()), "det_G": float(np.linalg.det(G)),
                        "g_tt": float(G[0, 0]), "b": G[0, 1:], "b_norm": float(T["b_norm"]),
                        "bound": float(T["bound"]), "ratio": float(T["ratio"]), "mu_spread": float(mu.max() - mu.min()),
                        "S_eigenvalues": np.linalg.eigvalsh(G[1:, 1:]),
                        "adj_S_norm": float(T["det_S"] * T["inv_S_norm"]), "G_eigenvalues": np.linalg.eigvalsh(G)},
           "min_mu_needed_for_b_0.0693": 0.5 * math.log(0.04 * math.sqrt(3) / KAPPA),
           "adj_S_norm_needed": {"b_0.0693": 1 / (3 * 0.04**2), "b_0.04": 1 / 0.04**2},
           "single_component": {"L_needed": L_need, "r_h_at_most": r_need},
           "min_spread": MIN_SPREAD}
    assert abs(G[0, 0]) < 1e-12 and np.all(np.abs(mu) <= L + 1e-9) and mu.sum() > -1e-9
    write_text_atomic(ROOT / "reports/theorems/paper_check.json", json.dumps(to_jsonable(out), indent=1) + "\n")
    print(json.dumps(to_jsonable(out), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
