"""What every analytic reference shares: the error type, form descriptions, parameter reading,
the truth dictionary and its summary (``facts``).

Both ``references`` (static spherically symmetric (A, B, C) forms, sympy) and ``spacetimes``
(closed-form metrics on Cartesian points) import this module and nothing of each other except
that ``references`` dispatches names to ``spacetimes``; so the import graph has no cycle.

The truth of a reference on the slice at time t (what a horizon validator must reproduce):

    {"horizons":     [{"kind": "black_hole" | "inner" | "white_hole" | "cosmological",
                       "centre": ndarray (D,), "radius": callable n: (P, D) → (P,),
                       ["degenerate": True]}],
     "static_limit": [{"centre": ndarray (D,), "radius": callable}],
     "verdict":      str}

D = d − 1 spatial dimensions; ``radius(n)`` is the Euclidean distance from ``centre`` to the
surface along the unit directions n (every surface here is star-shaped about its centre).
``static_limit`` lists the closed surfaces G_tt = 0 across which G_tt changes sign.
``degenerate`` marks an extremal horizon (a double root: the sign of g^{rr} does not change).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

VERDICTS = ("black_hole", "charged_black_hole", "rotating_black_hole", "dynamical_black_hole",
            "black_hole_and_cosmological_horizon", "cosmological_horizon", "white_hole", "no_horizon")
KINDS = ("black_hole", "inner", "white_hole", "cosmological")
FACT_DIRECTIONS = 2000  # directions on S^{D−1} over which facts() summarises a surface


class ReferenceError(ValueError):
    """An unknown reference name or parameter; the message is one line for the user."""


@dataclass(frozen=True)
class FormSpec:
    """One named family of references: its parameters (in order) with defaults."""

    name: str
    dimension: int | None  # None: taken from the parameter n
    params: tuple[str, ...]
    defaults: tuple[tuple[str, float], ...]
    description: str


def read_values(spec: FormSpec, rest: str) -> dict[str, float]:
    """'M=0.1,a=0.05' → {M: 0.1, a: 0.05, + defaults}; ReferenceError on a bad item."""
    values = dict(spec.defaults)
    given: set[str] = set()
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq:
            raise ReferenceError(f"reference parameter {item!r} is not key=value")
        if key in given:
            raise ReferenceError(f"{spec.name} parameter {key} is given twice")
        given.add(key)
        if key not in spec.params:
            raise ReferenceError(f"{spec.name} has no parameter {key!r}; it takes {', '.join(spec.params)}")
        try:
            values[key] = float(val)
        except ValueError:
            raise ReferenceError(f"cannot read {val.strip()!r} as a number for {spec.name} parameter {key}") from None
        if not math.isfinite(values[key]):
            raise ReferenceError(f"{spec.name} parameter {key} must be finite")
    return values


class NamedForm:
    """What every reference at parameter values shares: ``form``, ``params`` ((key, value), …), its
    name ``form:key=value,…`` and its values as a dict (dataclasses supply the two fields)."""

    form: str
    params: tuple[tuple[str, float], ...]

    @property
    def name(self) -> str:
        return self.form + ":" + ",".join(f"{k}={v:g}" for k, v in self.params)

    @property
    def values(self) -> dict[str, float]:
        return dict(self.params)


# ---------------------------------------------------------------- surfaces and verdicts

def sphere(radius: float, D: int, centre: np.ndarray | None = None, **extra) -> dict:
    """A round sphere of the given Euclidean radius: {centre, radius, **extra}."""
    c = np.zeros(D) if centre is None else np.asarray(centre, dtype=np.float64)
    rad = float(radius)
    return {**extra, "centre": c, "radius": lambda n, rad=rad: np.full(np.asarray(n).shape[0], rad)}


def radial_kinds(roots: list[float], sign_between: Callable[[np.ndarray], np.ndarray],
                 shift: Callable[[float], float]) -> list[tuple[float, str, bool]]:
    """Classify the positive roots (ascending) of g^{rr} of a spherical form by its sign outwards.

    sign_between(r) gives g^{rr} at radii r (evaluated between consecutive roots, inside the
    first and outside the last); shift(r) is B(r), the dt dr coefficient.  A root where g^{rr}
    goes − → + outward is a black_hole (white_hole if B < 0 there: a past, outgoing chart), one
    where it goes + → − is inner when a − → + root lies outside it, else cosmological.  A double
    root with g^{rr} ≥ 0 on both sides is a degenerate (extremal) black or white hole; one with
    g^{rr} ≤ 0 on both sides (the Nariai limit) separates no untrapped regions and is left out.
    Returns [(r, kind, degenerate)]."""
    if not roots:
        return []
    probes = [roots[0] / 2] + [(a + b) / 2 for a, b in zip(roots, roots[1:])] + [2 * roots[-1]]
    s = np.sign(np.asarray(sign_between(np.asarray(probes, dtype=np.float64)), dtype=np.float64))
    out: list[tuple[float, str, bool]] = []
    for k, r in enumerate(roots):
        s_in, s_out = s[k], s[k + 1]
        if s_in < 0 < s_out or (s_in > 0 and s_out > 0):
            out.append((r, "white_hole" if shift(r) < 0 else "black_hole", bool(s_in > 0)))
        elif s_in > 0 > s_out:
            outer = any(s[j] < 0 < s[j + 1] for j in range(k + 1, len(roots)))
            out.append((r, "inner" if outer else "cosmological", False))
    return out


def sign_change_roots(roots: list[float], value: Callable[[np.ndarray], np.ndarray]) -> list[float]:
    """The roots (ascending, positive) across which value(r) changes sign."""
    if not roots:
        return []
    probes = [roots[0] / 2] + [(a + b) / 2 for a, b in zip(roots, roots[1:])] + [2 * roots[-1]]
    s = np.sign(np.asarray(value(np.asarray(probes, dtype=np.float64)), dtype=np.float64))
    return [r for k, r in enumerate(roots) if s[k] * s[k + 1] < 0]


def verdict_of(kinds: list[str]) -> str:
    """The expected verdict of a static (or stationary non-rotating) spacetime from its horizon
    kinds: white_hole → white_hole; black_hole + cosmological → black_hole_and_cosmological_horizon;
    black_hole + inner → charged_black_hole; black_hole → black_hole; cosmological →
    cosmological_horizon; none → no_horizon."""
    k = set(kinds)
    if "white_hole" in k:
        return "white_hole"
    if "black_hole" in k:
        if "cosmological" in k:
            return "black_hole_and_cosmological_horizon"
        return "charged_black_hole" if "inner" in k else "black_hole"
    return "cosmological_horizon" if "cosmological" in k else "no_horizon"


def fact_directions(D: int, count: int = FACT_DIRECTIONS) -> np.ndarray:
    """(P, D) unit directions: near-uniform (equally spaced angles for D = 2, a Fibonacci lattice
    for D = 3, ±1 for D = 1) plus the ± coordinate axes, so that extremes along the axes are exact."""
    if D == 1:
        return np.array([[1.0], [-1.0]])
    if D == 2:
        a = 2 * np.pi * (np.arange(count) + 0.5) / count
        n = np.stack([np.cos(a), np.sin(a)], -1)
    elif D == 3:
        k = np.arange(count) + 0.5
        z = 1 - 2 * k / count
        phi = np.pi * (1 + 5**0.5) * k
        s = np.sqrt(1 - z * z)
        n = np.stack([s * np.cos(phi), s * np.sin(phi), z], -1)
    else:
        n = np.random.default_rng(0).normal(size=(count, D))
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.concatenate([n, np.eye(D), -np.eye(D)])


def surface_facts(surface: dict, D: int) -> dict:
    """{r_median, r_min, r_max, centre} of a truth surface over ``fact_directions(D)``."""
    rad = np.asarray(surface["radius"](fact_directions(D)), dtype=np.float64)
    out = {k: v for k, v in surface.items() if k not in ("centre", "radius")}
    out.update(r_median=float(np.median(rad)), r_min=float(rad.min()), r_max=float(rad.max()),
               centre=[float(c) for c in surface["centre"]])
    return out


def truth_facts(ref, description: str, ricci: str, kretschmann: str, horizons_exact: list[str],
                g_tt_center: float | None = None, g_tt_center_exact: str | None = None) -> dict:
    """The JSON-ready summary of a reference at t = 0 (see ``Reference.facts``)."""
    tr = ref.truth(0.0)
    D = ref.dimension - 1
    return {"name": ref.name, "description": description, "dimension": ref.dimension,
            "time_dependent": bool(ref.time_dependent), "regular_at_origin": bool(ref.regular_at_origin),
            "horizons": [surface_facts(h, D) for h in tr["horizons"]],
            "static_limit": [surface_facts(s, D) for s in tr["static_limit"]],
            "verdict": tr["verdict"], "horizons_exact": list(horizons_exact),
            "g_tt_center": g_tt_center, "g_tt_center_exact": g_tt_center_exact,
            "ricci": ricci, "kretschmann": kretschmann}
