# Diagnostic (not part of the validator): on the t = 0 slice of a stationary checkpoint, the null-surface
# and trapped-surface finders (analysis.horizons) and the static limit G_tt = 0 (analysis.structure,
# live G_tt), each about the validator's field centre (JSON "centre") and about the grid origin.
# Run from a directory holding the validator version that wrote the JSONs (so that `analysis` is that
# version, not the editable install), e.g.
#   cd /tmp/validator_snap_f2adbc4 && python /work/main/reports/validator/diag_null_centre.py main/btz3d_static_s0 …
# Output: one line per checkpoint and centre; surfaces as (kind, r_median, method, orientation,
# residual_max, converged, g_tt_min, g_tt_max); "counted" as analysis.verdicts.counted.  Also writes
# reports/validator/diag_null_centre.json (read by tabulate.py).
import json, os, sys, time
sys.path.insert(0, os.getcwd())
import numpy as np, torch
torch.set_num_threads(1)
from analysis.horizon import load_source, DEFAULTS
from analysis.horizons import null_surfaces, trapped_surfaces, FinderOptions
from analysis.slicing import LiveGeometry
from analysis.structure import static_limit_surfaces
from analysis.verdicts import counted
REPORTS = os.path.join(os.path.dirname(os.path.abspath(__file__)))


def brief(s):
    return (s["kind"], round(s["r_median"], 3), s["method"][:4], s.get("orientation"), round(s["residual_max"], 2),
            bool(s["converged"]), round(s["g_tt_min"], 3), round(s["g_tt_max"], 3))


records = []
for tag in sys.argv[1:]:
    t0 = time.time()
    sf, live, *_ = load_source(f"runs/{tag}/ckpt.pt", dict(DEFAULTS))
    d = json.load(open(os.path.join(REPORTS, f"{tag}.json")))
    k0 = int(np.argmin(np.abs(sf.times)))
    geom = LiveGeometry(live.metric, tuple(sf.axes[1:]), float(sf.times[k0]))
    for name, c in (("validator centre", np.array(d["centre"])), ("grid origin", np.zeros(sf.d - 1))):
        ns = null_surfaces(geom, c, FinderOptions())
        ts = trapped_surfaces(geom, c, FinderOptions())
        sl = static_limit_surfaces(sf.G[k0, ..., 0, 0], sf.axes[1:], c, g_tt_at=geom.g_tt_at)
        keep = ("kind", "method", "condition", "r_median", "r_min", "r_max", "orientation", "residual_max", "converged",
                "resolved", "resolution", "g_tt_min", "g_tt_max", "inside_sign", "outside_sign")
        records.append({"run": tag, "centre_kind": name, "centre": c.tolist(), "t": float(sf.times[k0]),
                        "g_tt_signs": sl["signs"], "static_limit": [x["r_median"] for x in sl["surfaces"]],
                        "null": [{k: (np.asarray(s[k]).tolist() if k in s else None) for k in keep} for s in ns],
                        "trapped": [{k: (np.asarray(s[k]).tolist() if k in s else None) for k in keep} for s in ts]})
        print(f"{tag} | {name} {np.round(c, 3).tolist()} | G_tt signs {sl['signs']} static limit "
              f"{[round(x['r_median'], 3) for x in sl['surfaces']]} | null {[brief(s) for s in ns]} | trapped "
              f"{[brief(s) for s in ts]} | counted {[(s['kind'], round(s['r_median'], 3), s['method'][:4]) for s in counted(ns + ts)]}"
              f" | {time.time() - t0:.0f}s", flush=True)
with open(os.path.join(REPORTS, "diag_null_centre.json"), "w") as fh:
    json.dump({"validator": os.getcwd(), "records": records}, fh, indent=1)
