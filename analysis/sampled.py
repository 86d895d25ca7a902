"""SampledField: a Lorentzian metric on a grid, its ``.npz`` format, and sampling onto a grid.

A sampled field of dimension d holds

  G          float64 (N_0, …, N_{d−1}, d, d)   the metric at every grid node; axis 0 is time
  axis_k     float64 (N_k,), k = 0 … d−1        strictly increasing node coordinates
  signature  int (d,), entries ±1, time first   e.g. (−1, 1, 1, 1)
  meta       optional str                       a JSON object (source, regime, config, …)
  mu         optional float64 (N_0, …, N_{d−1}, d)  eigenvalues of H̃ (written for checkpoints)
  clamp_L    optional float64 (N_0, …, N_{d−1})     the clamp scale L(r) at each node

The spatial origin is the centre: every spatial axis must contain 0 strictly inside its
range, and r is the Euclidean radius of the spatial coordinates.  Files are read with
``np.load(..., allow_pickle=False)``; anything unusable raises ``FieldError`` with one line.

Sampling: ``sample_reference`` evaluates an analytic reference on the grid (every slice when
it is time dependent, otherwise one slice repeated),
``load_live`` + ``sample_live`` evaluate a checkpoint's MetricField in float64, in chunks.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from dataclasses import dataclass, field as dc_field
from pathlib import Path
from typing import Any

import numpy as np

from lorentz.train.files import atomic_write, require_file, strict_json

REQUIRED = ("G", "signature")
OPTIONAL = ("meta", "mu", "clamp_L")
SYMMETRY_RTOL = 1e-10
VALIDATE_CHUNK = 65536  # nodes per block of the finiteness and symmetry checks
EXP = 60
MAX_MAGNITUDE = 10.0 ** EXP  # |G| per node within [1e-60, 1e60]: curvature multiplies four components
MIN_NODES = 5  # per spatial axis: fourth-order differences and a surface between the faces


class FieldError(ValueError):
    """A sampled field (or its file) that cannot be used; the message is one line."""


def _node(sf_axes, idx) -> str:
    return "(" + ", ".join(f"{a[i]:.4g}" for a, i in zip(sf_axes, idx)) + ")"


@dataclass(frozen=True, eq=False)
class SampledField:
    G: np.ndarray  # (N_0, …, N_{d−1}, d, d) float64
    axes: tuple[np.ndarray, ...]  # d arrays (N_k,)
    signature: tuple[int, ...]
    meta: dict = dc_field(default_factory=dict)
    mu: np.ndarray | None = None  # (N_0, …, d)
    clamp_L: np.ndarray | None = None  # (N_0, …)

    def __post_init__(self) -> None:
        for k, a in enumerate(self.axes):
            if not np.isrealobj(np.asarray(a)) or np.asarray(a).dtype.kind not in "iuf":
                raise FieldError(f"axis_{k} must hold real numbers, got dtype {np.asarray(a).dtype}")
        sig = np.asarray(self.signature).ravel()
        if sig.dtype.kind not in "iuf" or not np.all(np.isin(sig, (-1, 1))):
            raise FieldError(f"signature entries must be exactly -1 or +1, got {sig.tolist()}")
        object.__setattr__(self, "axes", tuple(np.asarray(a, dtype=np.float64) for a in self.axes))
        object.__setattr__(self, "signature", tuple(int(s) for s in sig))
        self.validate()

    # ------------------------------------------------------------ validation
    def validate(self) -> None:
        G = self.G
        if not isinstance(G, np.ndarray) or G.dtype != np.float64:
            raise FieldError(f"G must be a float64 array, got {getattr(G, 'dtype', type(G).__name__)}")
        if G.ndim < 4 or G.shape[-1] != G.shape[-2] or G.shape[-1] != G.ndim - 2:
            raise FieldError(f"G must have shape (N_0, …, N_(d-1), d, d) with d >= 2, got {G.shape}")
        d = G.shape[-1]
        if len(self.axes) != d:
            raise FieldError(f"G is {d}-dimensional but {len(self.axes)} axes were given")
        for k, a in enumerate(self.axes):
            if a.ndim != 1 or len(a) != G.shape[k]:
                raise FieldError(f"axis_{k} must be 1-D of length {G.shape[k]}, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise FieldError(f"axis_{k} has non-finite coordinates")
            if len(a) > 1 and not np.all(np.diff(a) > 0):
                raise FieldError(f"axis_{k} must be strictly increasing")
            if k == 0 and len(a) < 1:
                raise FieldError("the time axis (axis_0) has no slices")
            if k > 0 and (len(a) < MIN_NODES or not a[0] < 0 < a[-1]):
                raise FieldError(f"spatial axis_{k} must have >= {MIN_NODES} nodes (the validator's differences and "
                                 "surfaces need them) and contain the origin inside its range")
        sig = self.signature
        if len(sig) != d or any(s not in (-1, 1) for s in sig):
            raise FieldError(f"signature must have {d} entries of ±1, got {list(sig)}")
        if sig[0] != -1 or any(s != 1 for s in sig[1:]):
            raise FieldError(f"signature must be Lorentzian with time first, (-1, 1, …), got {list(sig)}")
        # node by node, VALIDATE_CHUNK nodes at a time: no temporary of G's size
        lead = G.shape[:-2]
        nodes = G.reshape(-1, d, d)
        chunks = [slice(s, s + VALIDATE_CHUNK) for s in range(0, len(nodes), VALIDATE_CHUNK)]
        # one pass: non-finite entries, magnitude, degeneracy, asymmetry; reported in that order
        count = degenerate = 0
        first = loud = None
        worst, at = -np.inf, 0
        for c in chunks:
            block = nodes[c]
            bad = ~np.isfinite(block)
            count += int(bad.sum())
            if first is None and count:
                first = c.start + int(np.argmax(bad.any(axis=(-1, -2))))
            scale = np.abs(block).max(axis=(-1, -2))  # float64 products of four components must stay finite
            out = (scale > MAX_MAGNITUDE) | ((scale < 1.0 / MAX_MAGNITUDE) & (scale > 0))
            if loud is None and out.any():
                loud = (c.start + int(np.argmax(out)), float(scale[np.argmax(out)]))
            with np.errstate(all="ignore"):
                det = np.abs(np.linalg.det(block / np.where(scale > 0, scale, 1.0)[:, None, None]))
            degenerate += int((~(det > 0) | (scale == 0)).sum())
            rel = (np.abs(block - np.swapaxes(block, -1, -2)) / (1.0 + scale[:, None, None])).max(axis=(-1, -2))
            if rel.max() > worst:  # the first node of the largest asymmetry, as argmax over all of them
                worst, at = float(rel.max()), c.start + int(rel.argmax())
        if count:
            idx = np.unravel_index(first, lead)
            raise FieldError(f"G has {count} non-finite entries (first at node {_node(self.axes, idx)})")
        if loud is not None:
            raise FieldError(f"G reaches |G| = {loud[1]:.3g} at node {_node(self.axes, np.unravel_index(loud[0], lead))}: "
                             f"outside [1e-{EXP}, 1e{EXP}], where the validator's float64 arithmetic is exact enough; "
                             "rescale the field")
        if degenerate == len(nodes):  # single degenerate nodes are findings of the checks; all of them is no metric
            raise FieldError("G is degenerate (det G = 0) at every node: it is not a metric")
        if worst > SYMMETRY_RTOL:
            idx = np.unravel_index(at, lead)
            raise FieldError(f"G is not symmetric (relative asymmetry {worst:.3g} at node {_node(self.axes, idx)})")
        if self.mu is not None:
            if not isinstance(self.mu, np.ndarray) or self.mu.shape != G.shape[:-1] or not np.all(np.isfinite(self.mu)):
                raise FieldError(f"mu must be finite with shape {G.shape[:-1]}")
        if self.clamp_L is not None:
            L = self.clamp_L
            if not isinstance(L, np.ndarray) or L.shape != G.shape[:-2] or not np.all(np.isfinite(L)) or not np.all(L > 0):
                raise FieldError(f"clamp_L must be positive and finite with shape {G.shape[:-2]}")
        if not isinstance(self.meta, dict):
            raise FieldError("meta must be a JSON object")

    # ------------------------------------------------------------ geometry
    @property
    def d(self) -> int:
        return self.G.shape[-1]

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (N_0, …, N_{d−1})."""
        return self.G.shape[:-2]

    @property
    def times(self) -> np.ndarray:
        return self.axes[0]

    @property
    def spatial_spacing(self) -> float:
        """h: the largest node spacing over the spatial axes."""
        return float(max(np.diff(a).max() for a in self.axes[1:]))

    @property
    def r_max(self) -> float:
        """Radius of the largest origin-centred ball inside the spatial box."""
        return float(min(min(-a[0], a[-1]) for a in self.axes[1:]))

    def spatial_points(self) -> np.ndarray:
        """x: (N_1, …, N_{d−1}, d−1) spatial coordinates of the nodes of one slice."""
        return np.stack(np.meshgrid(*self.axes[1:], indexing="ij"), axis=-1)

    def radius(self) -> np.ndarray:
        """r: (N_1, …, N_{d−1}) spatial radius of the nodes of one slice."""
        return np.linalg.norm(self.spatial_points(), axis=-1)

    # ------------------------------------------------------------ files
    def save(self, path: str | os.PathLike) -> Path:
        """Write the .npz format atomically (temporary file beside the target, then rename)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, Any] = {"G": self.G, "signature": np.asarray(self.signature, dtype=np.int64),
                                  "meta": np.asarray(strict_json(self.meta, indent=None))}
        arrays.update({f"axis_{k}": a for k, a in enumerate(self.axes)})
        if self.mu is not None:
            arrays["mu"] = self.mu
        if self.clamp_L is not None:
            arrays["clamp_L"] = self.clamp_L
        return atomic_write(path, lambda fh: np.savez(fh, **arrays))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "SampledField":
        """Read an .npz written by ``save`` (or by hand), after checking the shapes its array
        headers declare against the memory budget: nothing is inflated before that."""
        path = require_file(path, "sampled field", FieldError)
        G_shape, total = npz_declared(path)
        from lorentz.train.budget import grid_bytes, require

        d = G_shape[-1] if len(G_shape) >= 2 else 1
        require(max(total, grid_bytes(G_shape[:-2], d) if len(G_shape) >= 4 else 0.0), f"{path}")
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
        except (ValueError, OSError, EOFError, zipfile.BadZipFile, KeyError) as e:
            why = "holds objects that need pickle" if "pickle" in str(e) else "not an .npz file, or damaged"
            raise FieldError(f"{path} is not a readable sampled field ({why})") from None
        if not isinstance(data, dict) or not data:
            raise FieldError(f"{path} is not a sampled field (no arrays)")
        missing = [k for k in REQUIRED if k not in data]
        if missing:
            raise FieldError(f"{path} is missing key(s) {', '.join(missing)}")
        G = data["G"]
        if G.ndim < 4:
            raise FieldError(f"{path}: G must have shape (N_0, …, N_(d-1), d, d), got {G.shape}")
        d = G.ndim - 2
        axis_keys = [f"axis_{k}" for k in range(d)]
        missing = [k for k in axis_keys if k not in data]
        if missing:
            raise FieldError(f"{path} is missing key(s) {', '.join(missing)}")
        extra = sorted(set(data) - set(REQUIRED) - set(OPTIONAL) - set(axis_keys))
        if extra:
            raise FieldError(f"{path} has unexpected key(s) {', '.join(extra)}")
        for k in axis_keys + ["signature"]:
            if not np.issubdtype(data[k].dtype, np.number):
                raise FieldError(f"{path}: {k} must be numeric, got dtype {data[k].dtype}")
        meta: dict = {}
        if "meta" in data:
            m = data["meta"]
            if m.dtype.kind != "U" or m.ndim != 0:
                raise FieldError(f"{path}: meta must be a JSON string")
            try:
                meta = json.loads(str(m))
            except (json.JSONDecodeError, RecursionError):
                raise FieldError(f"{path}: meta is not valid JSON (or nested too deeply)") from None
            if not isinstance(meta, dict):
                raise FieldError(f"{path}: meta must be a JSON object")
        try:
            return cls(G, tuple(data[k] for k in axis_keys), tuple(data["signature"].ravel()), meta,
                       data.get("mu"), data.get("clamp_L"))
        except FieldError as e:
            raise FieldError(f"{path}: {e}") from None


def npz_declared(path: Path) -> tuple[tuple[int, ...], int]:
    """(shape of G, total bytes of every array) as the .npz's own headers declare them, read
    without inflating any array; FieldError for a file that is not an .npz of plain arrays."""
    total, G_shape = 0, ()
    try:
        with zipfile.ZipFile(path) as z:
            # zipfile inflates a member to at most its recorded size, and numpy reads what the array
            # header declares: both are budgeted, so a member that inflates further is never held
            total = sum(info.file_size for info in z.infolist())
            for info in z.infolist():
                with z.open(info) as fh:
                    version = np.lib.format.read_magic(fh)
                    read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
                    shape, _, dtype = read(fh, max_header_size=100_000)
                if dtype.hasobject:
                    raise FieldError(f"{path} holds objects that need pickle")
                size = math.prod(shape) * dtype.itemsize
                if size > info.file_size:
                    raise FieldError(f"{path} is damaged: {info.filename} declares {size} bytes of data but its "
                                     f"record holds {info.file_size}")
                if info.filename in ("G.npy", "G"):
                    G_shape = tuple(shape)
    except FieldError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as e:
        raise FieldError(f"{path} is not a readable sampled field (not an .npz file, or damaged: "
                         f"{str(e).splitlines()[0][:120] if str(e) else type(e).__name__})") from None
    return G_shape, total


# ---------------------------------------------------------------- grids

def default_resolution(d: int, include_origin: bool = True) -> int:
    """Nodes per spatial axis: 65 for d ≤ 3, 33 for d ≥ 4 (one fewer when the origin must be avoided)."""
    n = 65 if d <= 3 else 33
    return n if include_origin else n - 1


def grid_axes(d: int, box: tuple[float, float] = (-1.0, 1.0), resolution: int | None = None,
              slices: int = 5, times: list[float] | None = None, include_origin: bool = True) -> tuple[np.ndarray, ...]:
    """(axis_0 = times, axis_1 … axis_{d−1}) over the box; odd resolutions put a node at r = 0."""
    lo, hi = box
    if resolution is None:
        resolution = default_resolution(d, include_origin)
    if resolution < MIN_NODES:
        raise FieldError(f"the resolution needs at least {MIN_NODES} nodes per spatial axis")
    if times is None:
        if slices < 1:
            raise FieldError("at least one time slice is needed")
        count = slices
    else:
        t = np.unique(np.asarray(times, dtype=np.float64))
        if len(t) == 0 or not np.all(np.isfinite(t)):
            raise FieldError("time slices must be finite numbers")
        if t.min() < lo or t.max() > hi:
            raise FieldError(f"time slices must lie in the box [{lo:g}, {hi:g}], got {', '.join(f'{v:g}' for v in t)}")
        count = len(t)
    from lorentz.train.budget import grid_bytes, require

    shape = (count,) + (resolution,) * (d - 1)
    require(grid_bytes(shape, d), f"a {' × '.join(map(str, shape))} grid of {d} × {d} metrics")
    if times is None:
        t = np.array([0.5 * (lo + hi)]) if slices == 1 else np.linspace(lo, hi, slices)
    space = np.linspace(lo, hi, resolution)
    return (t,) + tuple(space.copy() for _ in range(d - 1))


def grid_points(axes: tuple[np.ndarray, ...]) -> np.ndarray:
    """x: (N_0, …, N_{d−1}, d) node coordinates."""
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def sample_reference(ref, axes: tuple[np.ndarray, ...], chunk: int = 65536) -> SampledField:
    """A reference (``references.Reference`` or ``spacetimes.Spacetime``) sampled on the grid.

    When ``ref.time_dependent`` every node (t_k, x) is evaluated, ``chunk`` points at a time;
    otherwise one slice is evaluated and repeated over the times.  A node where G is not finite
    raises FieldError (one line)."""
    d = ref.dimension
    if len(axes) != d:
        raise FieldError(f"{ref.name} is {d}-dimensional, the grid has {len(axes)} axes")
    timed = bool(ref.time_dependent)
    x = grid_points(tuple(axes) if timed else (np.zeros(1),) + tuple(axes[1:]))  # (T or 1, N_1, …, d)
    flat = x.reshape(-1, d)
    G1 = np.empty((len(flat), d, d))
    with np.errstate(all="ignore"):
        for s in range(0, len(flat), chunk):
            G1[s:s + chunk] = ref.metric(flat[s:s + chunk])
    G1 = G1.reshape(x.shape[:-1] + (d, d))
    bad = ~np.isfinite(G1).all(axis=(-1, -2))
    if bad.any():
        idx = tuple(np.argwhere(bad)[0])
        r = float(np.linalg.norm(x[idx][1:]))
        when = f", t = {x[idx][0]:.4g}" if timed else ""
        hint = " (use an even --resolution so that no node sits at r = 0)" if r == 0 else ""
        raise FieldError(f"{ref.name} is singular at {int(bad.sum())} grid node(s), first at r = {r:.4g}{when}{hint}")
    G = G1 if timed else np.broadcast_to(G1, (len(axes[0]),) + G1.shape[1:]).copy()
    meta = {"source": "reference", "reference": ref.name, "parameters": dict(ref.params), "time_dependent": timed}
    return SampledField(G, axes, (-1,) + (1,) * (d - 1), meta)


# ---------------------------------------------------------------- checkpoints

class LiveField:
    """A checkpoint's MetricField with its feature map, for sampling and for checks that
    evaluate off the grid (rotations, paths).  Evaluation is float64 from H on, chunked."""

    def __init__(self, path: str | os.PathLike, device: str = "cpu", chunk: int = 32768):
        import torch

        from lorentz.train.checkpoint import load_field

        self.torch = torch
        self.path = Path(path)
        self.field, self.cfg, self.data = load_field(path, device)
        if not self.field.sig.is_lorentzian:
            raise FieldError(f"{path} holds a {self.field.cfg.signature} field; the horizon analysis needs a Lorentzian one")
        self.device = device
        self.chunk = chunk
        with torch.no_grad():
            self.fmap = self.field.encode()

    @property
    def d(self) -> int:
        return self.field.cfg.n

    @property
    def box(self) -> tuple[float, float]:
        return tuple(self.field.cfg.box)

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(G: (P, d, d), mu: (P, d), L: (P,)) float64 at points x: (P, d)."""
        torch = self.torch
        x = np.asarray(x, dtype=np.float64).reshape(-1, self.d)
        G, mu, L = np.empty((len(x), self.d, self.d)), np.empty((len(x), self.d)), np.empty(len(x))
        with torch.no_grad():
            for s in range(0, len(x), self.chunk):
                xt = torch.as_tensor(x[s:s + self.chunk], dtype=torch.float64, device=self.device)
                smp = self.field.evaluate(xt, self.fmap)
                G[s:s + len(xt)] = smp.G.cpu().numpy()
                mu[s:s + len(xt)] = smp.mu.cpu().numpy()
                L[s:s + len(xt)] = smp.L.cpu().numpy()
        return G, mu, L

    def metric(self, x: np.ndarray) -> np.ndarray:
        """G: (P, d, d) at x: (P, d)."""
        return self.evaluate(x)[0]

    def meta(self) -> dict:
        from lorentz.train.config import to_dict

        return {"source": "checkpoint", "path": str(self.path), "regime": self.data["regime"],
                "epoch": int(self.data["epoch"]), "config": to_dict(self.cfg),
                "clamp": to_dict(self.cfg.field.clamp)}


def sample_live(live: LiveField, axes: tuple[np.ndarray, ...]) -> SampledField:
    """The checkpoint's field on the grid, with mu and clamp_L for the clamp checks."""
    d = live.d
    if len(axes) != d:
        raise FieldError(f"the checkpoint is {d}-dimensional, the grid has {len(axes)} axes")
    shape = tuple(len(a) for a in axes)
    G, mu, L = live.evaluate(grid_points(axes).reshape(-1, d))
    return SampledField(G.reshape(shape + (d, d)), axes, (-1,) + (1,) * (d - 1), live.meta(),
                        mu.reshape(shape + (d,)), L.reshape(shape))
