"""Verdicts: what a slice and a field are, from their horizons, static limits and symmetries.

Only horizon surfaces that count — kind ≠ marginal, resolved and converged (``analysis.horizons``:
a residual below half a grid spacing of radial displacement), and for a null surface G_tt ≥ 0 on it
within that accuracy (``g_tt_consistent``) — decide.

Per slice, from the kinds of its horizon surfaces (trapped surfaces of the slice, and for a
stationary field its null surfaces):

  black_hole + cosmological                   black_hole_and_cosmological_horizon
  black_hole, field stationary and twisting   rotating_black_hole
  black_hole + inner                          charged_black_hole (RN-like: inner and outer horizon)
  black_hole alone, not spherically symmetric distorted_black_hole
  black_hole alone                            black_hole
  white_hole (no black hole)                  white_hole
  cosmological only                           cosmological_horizon
  no counted horizon, but a candidate (not marginal) that is unresolved or not converged
                                              unresolved_horizon (neither a horizon nor its absence)
  no horizon: the sign pattern of G_tt from the centre outwards
      (−)        no_horizon          (−, +, −)  shell_flip (a G_tt > 0 shell with no horizon)
      (+, −)     g_tt_flip (G_tt > 0 inside, no horizon)
      (−, +)     inverted_horizon    (+, −, +)  inverted_shell    (+)  g_tt_positive_everywhere
      more       multiple_crossings  none       degenerate (G_tt zero within tolerance)
  — but where more than 5% of the rays from the centre meet G_tt > 0 and more than 5% never do
    (G_tt < 0 all along them), the G_tt > 0 region is no shell and no ball about the centre, whatever
    the commonest pattern: ``ergoregion`` on a stationary
    field (∂_t spacelike in a region with no horizon: super-extremal Kerr's torus about its ring),
    ``g_tt_patch`` otherwise

For the field: stationary fields take the verdict of their slices (which agree);
``dynamical_black_hole`` when the field is not stationary and every slice has a black-hole horizon
(it moves or grows); ``time_dependent`` when the slices are of different kinds; else the slices'
common verdict.  ``black_hole`` for the field also needs it to be static (stationary and twist-free).

``genuine_horizon`` is the paper's claim: verdict black_hole (static, spherically symmetric, one
future-trapped horizon) on every slice, no signature violations.  ``black_hole_horizon``: an
outermost future-trapped (black-hole) horizon on every slice, whatever else holds.
"""

from __future__ import annotations

BLACK_HOLES = ("black_hole", "rotating_black_hole", "charged_black_hole", "distorted_black_hole",
               "black_hole_and_cosmological_horizon", "dynamical_black_hole")
PATTERNS = {(-1,): "no_horizon", (-1, 1, -1): "shell_flip", (1, -1): "g_tt_flip", (-1, 1): "inverted_horizon",
            (1, -1, 1): "inverted_shell", (1,): "g_tt_positive_everywhere", (): "degenerate"}
VERDICTS = BLACK_HOLES + ("white_hole", "cosmological_horizon", "unresolved_horizon") + tuple(PATTERNS.values()) + (
    "ergoregion", "g_tt_patch", "multiple_crossings", "time_dependent")
OPEN_SHARE = 0.05  # more rays than this with G_tt < 0 throughout: a G_tt > 0 region that is not a closed shell


def counted(surfaces: list[dict]) -> list[dict]:
    return [s for s in surfaces if s.get("kind") not in (None, "marginal") and s.get("resolved", True)
            and s.get("converged", True) and s.get("g_tt_consistent", True)]


def slice_verdict(surfaces: list[dict], g_tt_signs: list[int], rotating: bool, spherical: bool | None,
                  rays_negative: float = 0.0, stationary: bool | None = None) -> str:
    """The slice's verdict (module docstring); rays_negative: the share of rays from the centre on which
    G_tt < 0 throughout (``structure.static_limit_surfaces``)."""
    kinds = {s["kind"] for s in counted(surfaces)}
    if "black_hole" in kinds:
        if "cosmological" in kinds:
            return "black_hole_and_cosmological_horizon"
        if rotating:
            return "rotating_black_hole"
        if "inner" in kinds:
            return "charged_black_hole"
        if spherical is False:
            return "distorted_black_hole"
        return "black_hole"
    if "white_hole" in kinds:
        return "white_hole"
    if "cosmological" in kinds:
        return "cosmological_horizon"
    if any(s.get("kind") not in (None, "marginal") for s in surfaces):
        return "unresolved_horizon"
    if OPEN_SHARE < rays_negative < 1 - OPEN_SHARE:  # some rays meet G_tt > 0, others never: no shell, no ball
        return "ergoregion" if stationary else "g_tt_patch"
    return PATTERNS.get(tuple(g_tt_signs), "multiple_crossings")


def has_black_hole(surfaces: list[dict]) -> bool:
    return any(s["kind"] == "black_hole" for s in counted(surfaces))


def field_verdict(slice_verdicts: list[str], slice_black_holes: list[bool], stationary: bool | None,
                  static: bool | None) -> str:
    kinds = set(slice_verdicts)
    if stationary is False and slice_black_holes and all(slice_black_holes):
        return "dynamical_black_hole"
    if len(kinds) > 1:
        return "time_dependent"
    v = next(iter(kinds))
    if v == "black_hole" and static is False:
        return "dynamical_black_hole" if stationary is False else "rotating_black_hole"
    return v


def genuine(verdict: str, slice_verdicts: list[str], violations: int, static_reason: str | None) -> tuple[bool, str]:
    reasons = []
    if verdict != "black_hole":
        why = {"rotating_black_hole": "the hole rotates (twisting ∂_t, frame dragging)",
               "charged_black_hole": "two horizons (inner and outer, RN-like)",
               "dynamical_black_hole": "the horizon moves or grows (the field is not stationary)",
               "distorted_black_hole": "the horizon is not spherically symmetric about its centre",
               "black_hole_and_cosmological_horizon": "a cosmological horizon beside the black hole",
               "white_hole": "a white hole (past-trapped), not a black hole",
               "time_dependent": "the slices are of different kinds (" + ", ".join(sorted(set(slice_verdicts))) + ")",
               "shell_flip": "a G_tt sign shell with no horizon", "g_tt_flip": "G_tt > 0 inside but no horizon",
               "ergoregion": "∂_t is spacelike in a region that encloses no horizon and not the centre",
               "g_tt_patch": "G_tt > 0 in a region that encloses no horizon and not the centre",
               "unresolved_horizon": "a horizon candidate the grid does not resolve or the search does not converge"}
        reasons.append(f"the verdict is {verdict}, not black_hole" + (f": {why[verdict]}" if verdict in why else ""))
    elif any(v != "black_hole" for v in slice_verdicts):
        reasons.append("not every slice is a black hole")
    if violations:
        reasons.append(f"{violations} signature violations")
    if verdict == "black_hole" and static_reason:
        reasons.append(static_reason)
    if reasons:
        return False, "; ".join(reasons)
    return True, ("one future-trapped horizon on every slice, static and spherically symmetric, Lorentzian signature "
                  "everywhere")
