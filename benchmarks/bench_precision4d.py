"""Float32/float64 split of the 4D (schwarzschild4d) field: accuracy and epoch time.

    python benchmarks/bench_precision4d.py [--ckpt A.pt B.pt …] [--points 131072] [--reps 6]

Accuracy.  For each field (the given checkpoints, or, without --ckpt, fields trained here for
--train-epochs epochs at L_c = 6, 7, 8) the same weights are evaluated four ways on the same
points (half uniform in [−1, 1]⁴, half with spatial radius < 0.3, where L(r) is large):

    ref       network float64, assembly float64   (the reference)
    n32/a64   network float32, assembly float64   (the default: FieldConfig.network_dtype)
    n32/a32   network float32, assembly float32   (H, eigh, clamp, exp, EηE all in float32)
    n64/a32   network float64, assembly float32   (isolates the assembly's share)

and compared with the reference: the fraction of points whose float64 eigenvalues of G are
not (1 negative, 3 positive) (for the float32-assembled G also with float32 eigenvalues,
which is what a float32 pipeline would see), the G_tt error (max absolute, and relative to
max(|G_tt|, 1)), the fraction of points where sign(G_tt) differs from the reference, the
largest cross-term error max|ΔG_ti|, and the shift of the horizon r_h read from the probe
profile (median over 16 directions of G_tt on 48 radii, as in lorentz.probes) on the slices
t = −0.5 and t = 0 (trained 4D fields are not static: the horizon may exist on one only).

Time.  One training epoch at the paper's batch (200 + 400 paths, 16 segments) with the network
in float32 and in float64 (assembly float64 in both), interleaved epoch by epoch on one
thread; the median step time of each and their ratio.  Also the shares of one float32 epoch:
encoder (Conv4d ×3, forward + backward), interpolation at the 9600 midpoints (16 corners),
cartan_exp (eigh of 9600 4×4 matrices, forward + backward).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import sys
import time
from pathlib import Path

import torch

from lorentz.geometry.basis import assemble, positive_trace
from lorentz.train.checkpoint import build_field, load_field
from lorentz.train.config import apply_overrides
from lorentz.field.encoders import multilinear_interpolate
from lorentz.field.metric_field import MetricField
from lorentz.train.loss import causal_contrastive_loss
from lorentz.geometry.cost import midpoints_and_steps
from lorentz.geometry.metric import assemble_metric
from lorentz.spacetime.probes import first_crossing, sphere_directions
from lorentz.spacetime.regime import SpacetimeTask, schwarzschild4d
from lorentz.geometry.symexp import cartan_exp
from lorentz.train.loop import batch_costs, epoch_generator, new_state, train

PROBE_TIMES = (-0.5, 0.0)  # the horizon is read on these slices
VARIANTS = (("n32/a64", torch.float32, torch.float64), ("n32/a32", torch.float32, torch.float32),
            ("n64/a32", torch.float64, torch.float32))


def with_network_dtype(field: MetricField, dtype: str) -> MetricField:
    """The same weights (and latent grid) in a field whose network runs in ``dtype``."""
    cfg = dataclasses.replace(field.cfg, network_dtype=dtype)
    other = MetricField(cfg)
    other.load_state_dict(field.state_dict())  # copy_ casts float32 ↔ float64 (float32 → 64 is exact)
    return other.eval()


@torch.no_grad()
def metric_in(field: MetricField, x: torch.Tensor, fmap: torch.Tensor, assembly: torch.dtype,
              chunk: int = 32768) -> torch.Tensor:
    """G: (P, n, n) by field's network, then H, clamp, exp and EηE in ``assembly``; x: (P, n) float64."""
    out = []
    for xc in x.split(chunk):
        raw = field.head(field.readout(fmap, xc))
        H = assemble(positive_trace(raw.to(assembly)), field.cfg.n)
        xa = xc.to(assembly)
        E, mu, _ = cartan_exp(H, field.cfg.clamp.scale(field.spatial_radius(xa)))
        out.append(assemble_metric(E, mu, field.sig))
    return torch.cat(out)


def sample_points(count: int, seed: int = 0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    box = 2 * torch.rand(count // 2, 4, generator=g, dtype=torch.float64) - 1
    d = torch.randn(count - count // 2, 3, generator=g, dtype=torch.float64)
    r = 0.3 * torch.rand(len(d), 1, generator=g, dtype=torch.float64) ** (1 / 3)
    core = torch.cat([2 * torch.rand(len(d), 1, generator=g, dtype=torch.float64) - 1,
                      r * d / d.norm(dim=-1, keepdim=True)], -1)
    return torch.cat([box, core])


def probe_points(t: float, radii: int = 48, directions: int = 16) -> tuple[torch.Tensor, torch.Tensor]:
    """(r: (radii,), x: (radii·directions, 4)) on the slice t, as lorentz.probes samples it."""
    r = torch.linspace(0.0, 0.95, radii, dtype=torch.float64)
    dirs = sphere_directions(3, directions)
    x = torch.zeros(radii, directions, 4, dtype=torch.float64)
    x[..., 0] = t
    x[..., 1:] = r.view(-1, 1, 1) * dirs.unsqueeze(0)
    return r, x.reshape(-1, 4)


def bad_signature(G: torch.Tensor) -> float:
    ev = torch.linalg.eigvalsh(G)
    ok = ((ev < 0).sum(-1) == 1) & ((ev > 0).sum(-1) == 3)
    return float((~ok).double().mean())


def horizon(r: torch.Tensor, G: torch.Tensor) -> float:
    gtt = G[..., 0, 0].double().reshape(len(r), -1).median(dim=1).values
    h = first_crossing(r, gtt)
    return float("nan") if h is None else h


def accuracy_rows(field: MetricField, points: int) -> tuple[dict, list[dict]]:
    f32, f64 = with_network_dtype(field, "float32"), with_network_dtype(field, "float64")
    with torch.no_grad():
        nets = {torch.float32: (f32, f32.encode()), torch.float64: (f64, f64.encode())}
    x = sample_points(points)
    probes = {t: probe_points(t) for t in PROBE_TIMES}
    ref = metric_in(f64, x, nets[torch.float64][1], torch.float64)
    ref_h = {t: horizon(r, metric_in(f64, xp, nets[torch.float64][1], torch.float64)) for t, (r, xp) in probes.items()}
    # the default path must be exactly what MetricField.evaluate computes
    with torch.no_grad():
        assert torch.equal(metric_in(f32, x[:4096], nets[torch.float32][1], torch.float64), f32(x[:4096]))
    gtt_ref = ref[:, 0, 0]
    core = x[:, 1:].norm(dim=-1) < 0.3
    info = {"points": len(x), "core_points": int(core.sum()), "G_tt ref range": (float(gtt_ref.min()), float(gtt_ref.max())),
            "max |G| ref": float(ref.abs().max()), "bad signature ref": bad_signature(ref), "r_h ref": ref_h}
    rows = []
    for name, ndt, adt in VARIANTS:
        net, fmap = nets[ndt]
        G = metric_in(net, x, fmap, adt)
        G64 = G.double()
        d = (G64 - ref).abs()
        rel = d[:, 0, 0] / gtt_ref.abs().clamp_min(1.0)
        flip = torch.sign(G64[:, 0, 0]) != torch.sign(gtt_ref)
        row = {
            "variant": name,
            "bad sig (eig f64)": bad_signature(G64),
            "bad sig (eig own)": bad_signature(G) if adt == torch.float32 else float("nan"),
            "max|dG_tt|": float(d[:, 0, 0].max()),
            "max rel G_tt": float(rel.max()),
            "median rel G_tt": float(rel.median()),
            "max rel G_tt core": float(rel[core].max()),
            "sign flips": float(flip.double().mean()),
            "max|dG_ti|": float(d[:, 0, 1:].max()),
        }
        for t, (r, xp) in probes.items():
            row[f"dr_h t={t:g}"] = horizon(r, metric_in(net, xp, fmap, adt)) - ref_h[t]
        rows.append(row)
    return info, rows


def trained_field(L_c: float, epochs: int) -> MetricField:
    cfg = apply_overrides(schwarzschild4d(), [f"L_c={L_c}", f"epochs={epochs}"])
    state = new_state(cfg, build_field(cfg), torch.device("cpu"))
    train(state, SpacetimeTask(cfg))
    return state.field.eval()


def epoch_times(reps: int) -> dict[str, list[float]]:
    """Step seconds of single epochs, float32 and float64 network, interleaved."""
    states = {}
    for dt in ("float32", "float64"):
        cfg = apply_overrides(schwarzschild4d(), [f"network_dtype={dt}", "epochs=1", "eval_paths=1"])
        states[dt] = (new_state(cfg, build_field(cfg), torch.device("cpu")), SpacetimeTask(cfg))
    times = {dt: [] for dt in states}
    for rep in range(reps + 1):
        for dt, (st, task) in states.items():
            st.cfg = apply_overrides(st.cfg, [f"epochs={st.epoch + 1}"])
            train(st, task)
            if rep > 0:  # the first epoch of each warms up allocators and kernels
                times[dt].append(st.history[-1]["step_seconds"])
    return times


def parts_of_an_epoch(reps: int) -> dict[str, float]:
    cfg = schwarzschild4d()
    field = build_field(cfg)
    task = SpacetimeTask(cfg)
    pos, neg = task.batch(epoch_generator(0, 1))
    x = torch.cat([midpoints_and_steps(pos)[0], midpoints_and_steps(neg)[0]]).reshape(-1, 4)
    fm = field.encode().detach().requires_grad_(True)
    xq = x.float()
    with torch.no_grad():
        H = assemble(field.coefficients(x, fm.detach()), 4).requires_grad_(True)
    L = cfg.field.clamp.scale(field.spatial_radius(x))

    def full():
        field.zero_grad()
        cp, cn = batch_costs(field, field.encode(), pos, neg)
        causal_contrastive_loss(cp, cn).backward()

    parts = {"epoch (fwd+bw)": full,
             "encoder Conv4d×3": lambda: field.encode().sum().backward(),
             "interpolation": lambda: multilinear_interpolate(fm, xq, -1.0, 1.0).sum().backward(),
             "cartan_exp": lambda: cartan_exp(H, L)[0].sum().backward()}
    out = {}
    for name, f in parts.items():
        f()
        ts = []
        for _ in range(reps):
            t = time.perf_counter()
            f()
            ts.append(time.perf_counter() - t)
        out[name] = statistics.median(ts)
    return out


def fmt(v: float) -> str:
    if isinstance(v, float) and math.isnan(v):
        return "—"
    return f"{v:.3g}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ckpt", nargs="*", default=[], help="schwarzschild4d checkpoints to measure")
    p.add_argument("--points", type=int, default=131072)
    p.add_argument("--train-epochs", type=int, default=60, help="without --ckpt: epochs of the fields trained here")
    p.add_argument("--reps", type=int, default=6, help="timed epochs per network dtype")
    p.add_argument("--skip-time", action="store_true")
    args = p.parse_args(argv)
    torch.set_num_threads(1)

    fields = []
    for c in args.ckpt:
        f, cfg, data = load_field(c)
        if cfg.regime != "schwarzschild4d":
            print(f"error: {c} is a {cfg.regime} checkpoint, not schwarzschild4d", file=sys.stderr)
            return 2
        fields.append((f"{Path(c).parent.name} (L_c={cfg.field.clamp.L_c:g}, epoch {data['epoch']})", f))
    if not args.ckpt:
        for lc in (6.0, 7.0, 8.0):
            fields.append((f"trained here {args.train_epochs} epochs, L_c={lc:g}", trained_field(lc, args.train_epochs)))

    cols = ["variant", "bad sig (eig f64)", "bad sig (eig own)", "max|dG_tt|", "max rel G_tt", "median rel G_tt",
            "max rel G_tt core", "sign flips", "max|dG_ti|"] + [f"dr_h t={t:g}" for t in PROBE_TIMES]
    for label, f in fields:
        info, rows = accuracy_rows(f, args.points)
        print(f"\n== {label}: {info['points']} points ({info['core_points']} with r < 0.3); reference G_tt ∈ "
              f"[{info['G_tt ref range'][0]:.4g}, {info['G_tt ref range'][1]:.4g}], max|G| {info['max |G| ref']:.4g}, "
              f"bad signature {info['bad signature ref']:.3g}, probe r_h " + ", ".join(
                  f"t={t:g}: {fmt(h)}" for t, h in info['r_h ref'].items()))
        print(" | ".join(f"{c:>17}" for c in cols))
        for row in rows:
            print(" | ".join(f"{row[c]:>17}" if c == "variant" else f"{fmt(row[c]):>17}" for c in cols))

    if not args.skip_time:
        times = epoch_times(args.reps)
        m32, m64 = statistics.median(times["float32"]), statistics.median(times["float64"])
        print(f"\n== 4D epoch (step: encode, {9600} midpoints, loss, backward, Adam), one thread, median of {args.reps}")
        print(f"network float32: {m32:.3f} s   network float64: {m64:.3f} s   ratio float64/float32: {m64 / m32:.2f}")
        parts = parts_of_an_epoch(max(3, args.reps // 2))
        tot = parts["epoch (fwd+bw)"]
        print("shares of a float32 epoch's forward+backward: " + ", ".join(
            f"{k} {v * 1e3:.0f} ms ({v / tot:.0%})" for k, v in parts.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
