"""The catalogue of named reference spacetimes, light to import (no sympy): the static
spherically symmetric (A, B, C) forms (``SPHERICAL_FORMS``, derived in sympy by
``analysis.references``), the others' names (``analysis.spacetimes``), ``FORMS`` listing both,
the aliases, and ``looks_like_reference``.  So ``python -m analysis.horizon --help`` lists the
forms without loading sympy.

A form's ``radial(s)`` gives (A, B, C) of ds² = A dt² + 2B dt dr + C dr² + r² dΩ² from the
symbols ``s`` (its parameters and ``s["r"]``); plain numbers stand for constants (sympified
where it is called).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from analysis.reference_common import FormSpec
from analysis.spacetimes import SPACETIME_FORMS


@dataclass(frozen=True)
class Form(FormSpec):
    radial: Callable[[dict], tuple[Any, Any, Any]]  # symbols (parameters and "r") -> (A, B, C)


def _sqrt(x):
    import sympy as sp

    return sp.sqrt(x)


def _btz_f(s):
    return s["r"]**2 / s["l"] ** 2 - s["M"]


def _btz_charged_f(s):  # Martínez–Teitelboim–Zanelli, the log's scale r₀ = ℓ
    import sympy as sp

    return s["r"]**2 / s["l"] ** 2 - s["M"] - s["Q"] ** 2 / 2 * sp.log(s["r"] / s["l"])


def _sch_f(s):
    return 1 - 2 * s["M"] / s["r"]


def _rn_f(s):
    return 1 - 2 * s["M"] / s["r"] + s["Q"] ** 2 / s["r"]**2


def _ds_f(s):
    return 1 - s["r"]**2 / s["l"] ** 2


def _sds_f(s):
    return 1 - 2 * s["M"] / s["r"] - s["r"]**2 / s["l"] ** 2


def _ks(H):
    """(A, B, C) of G = η + H l⊗l, l = (1, x̂)."""
    return -1 + H, H, 1 + H


def _static(f):
    return -f, 0, 1 / f


SPHERICAL_FORMS: dict[str, Form] = {f.name: f for f in [
    Form("btz", 3, ("M", "l"), (("M", 0.25), ("l", 1.0)), "BTZ, static (Schwarzschild-like) coordinates",
         lambda s: _static(_btz_f(s))),
    Form("btz-ef", 3, ("M", "l"), (("M", 0.25), ("l", 1.0)), "BTZ, ingoing Eddington–Finkelstein coordinates",
         lambda s: (-_btz_f(s), 1, 0)),
    Form("btz-charged", 3, ("M", "Q", "l"), (("M", 0.41), ("Q", 0.68), ("l", 1.0)),
         "charged BTZ, static coordinates", lambda s: _static(_btz_charged_f(s))),
    Form("btz-charged-ef", 3, ("M", "Q", "l"), (("M", 0.41), ("Q", 0.68), ("l", 1.0)),
         "charged BTZ, ingoing Eddington–Finkelstein coordinates", lambda s: (-_btz_charged_f(s), 1, 0)),
    Form("schwarzschild", 4, ("M",), (("M", 0.15),), "Schwarzschild, static coordinates",
         lambda s: _static(_sch_f(s))),
    Form("schwarzschild-pg", 4, ("M",), (("M", 0.15),), "Schwarzschild, Painlevé–Gullstrand coordinates",
         lambda s: (-_sch_f(s), _sqrt(2 * s["M"] / s["r"]), 1)),
    Form("schwarzschild-ks", 4, ("M",), (("M", 0.15),), "Schwarzschild, ingoing Kerr–Schild coordinates",
         lambda s: _ks(2 * s["M"] / s["r"])),
    Form("reissner-nordstrom", 4, ("M", "Q"), (("M", 0.25), ("Q", 0.2)), "Reissner–Nordström, static coordinates",
         lambda s: _static(_rn_f(s))),
    Form("reissner-nordstrom-ks", 4, ("M", "Q"), (("M", 0.25), ("Q", 0.2)),
         "Reissner–Nordström, ingoing Kerr–Schild coordinates",
         lambda s: _ks(2 * s["M"] / s["r"] - s["Q"] ** 2 / s["r"]**2)),
    Form("de-sitter", None, ("l", "n"), (("l", 0.8), ("n", 4.0)), "de Sitter, static coordinates",
         lambda s: _static(_ds_f(s))),
    Form("de-sitter-pg", None, ("l", "n"), (("l", 0.8), ("n", 4.0)),
         "de Sitter, flat (Painlevé–Gullstrand) slicing, expanding", lambda s: (-_ds_f(s), -s["r"] / s["l"], 1)),
    Form("schwarzschild-de-sitter", 4, ("M", "l"), (("M", 0.1), ("l", 0.9)), "Schwarzschild–de Sitter, static coordinates",
         lambda s: _static(_sds_f(s))),
    Form("schwarzschild-de-sitter-ks", 4, ("M", "l"), (("M", 0.1), ("l", 0.9)),
         "Schwarzschild–de Sitter, Kerr–Schild coordinates",
         lambda s: _ks(2 * s["M"] / s["r"] + s["r"]**2 / s["l"] ** 2)),
    Form("minkowski", None, ("n",), (("n", 4.0),), "Minkowski, inertial coordinates", lambda s: (-1, 0, 1)),
]}
FORMS: dict[str, FormSpec] = dict(sorted({**SPHERICAL_FORMS, **SPACETIME_FORMS}.items()))
ALIASES = {"btz-static": "btz", "schwarzschild-static": "schwarzschild", "rn": "reissner-nordstrom",
           "reissner-nordstrom-static": "reissner-nordstrom", "kerr-schild": "schwarzschild-ks",
           "painleve-gullstrand": "schwarzschild-pg", "rn-ks": "reissner-nordstrom-ks", "sds": "schwarzschild-de-sitter",
           "sds-ks": "schwarzschild-de-sitter-ks", "kerr-bl": "kerr"}


def looks_like_reference(text: str) -> bool:
    """Whether the text before ':' names a form (or an alias) of either module."""
    name = text.strip().partition(":")[0].strip().lower()
    return ALIASES.get(name, name) in FORMS
