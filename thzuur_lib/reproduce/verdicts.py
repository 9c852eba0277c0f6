"""How a claim of Section IV becomes a verdict: tolerances and the rules that combine them.

Three tolerances make the paper's words precise:

* :data:`NOISE` (relative, 0.5 %): a change smaller than this is solver
  noise, not a trend (MSEE wobbles by about 0.35 % across a sweep where
  nothing changes).  "Above", "falls", "rises" need more than it.
* :data:`SLIGHT` (relative, 5 %): "slightly above" is above by more than
  :data:`NOISE` and at most :data:`SLIGHT`; "significantly above" is above
  by more than :data:`SLIGHT`.
* :data:`ABOUT` (relative, 20 %): a claim on a number ("about 52.1 %",
  "36 iterations") holds when ours is within 20 % of it, and does not hold
  otherwise: a number has no "partly".

A claim about several schemes is judged scheme by scheme with the claim's
own rule, and its verdict is the weakest of theirs (:func:`weakest`): a
claim about "A and B" does not hold when it fails for B.  ``"partly"`` is
kept for a claim of several parts of which some hold, or whose direction
holds but not its size ("above, but not slightly").
"""
from __future__ import annotations

import math

__all__ = ["NOISE", "SLIGHT", "ABOUT", "VERDICTS", "HOLDS", "PARTLY", "FAILS", "JOINT",
           "BENCH", "MSEE_OPT", "close_to", "weakest", "all_hold", "parts", "rounded",
           "rel_change", "slightly_above", "significantly_above", "above", "steps_against",
           "monotone", "have", "per_scheme"]

NOISE = 0.005
SLIGHT = 0.05
ABOUT = 0.20
VERDICTS = ("holds", "partly", "does not hold")
HOLDS, PARTLY, FAILS = VERDICTS

JOINT = ("msee-mi", "msee-seq")
BENCH = ("msee-ftrj", "msee-fpow")
MSEE_OPT = ("msee-mi", "msee-seq", "msee-ftrj", "msee-fpow")


def close_to(ours: float, paper: float) -> str:
    """HOLDS within :data:`ABOUT` (relative) of the paper's number, FAILS otherwise."""
    rel = abs(ours - paper) / abs(paper)
    return HOLDS if rel <= ABOUT else FAILS


def weakest(verdicts) -> str:
    """The weakest of ``verdicts`` (FAILS < PARTLY < HOLDS); HOLDS for none."""
    rank = {HOLDS: 2, PARTLY: 1, FAILS: 0}
    return min(verdicts, key=rank.__getitem__, default=HOLDS)


def all_hold(oks) -> str:
    """HOLDS if every test passed, FAILS otherwise (a claim about all, not some)."""
    return HOLDS if all(oks) else FAILS


def parts(oks) -> str:
    """A claim of several parts: HOLDS if every part holds, PARTLY if some do, FAILS if none."""
    oks = [bool(o) for o in oks]
    return HOLDS if all(oks) else PARTLY if any(oks) else FAILS


def rounded(x, nd=4):
    """``x`` rounded for the summary; None for a missing or non-finite number."""
    return None if x is None or not math.isfinite(float(x)) else round(float(x), nd)


def rel_change(ref: float, x: float) -> float:
    """``x / ref - 1``: how far ``x`` is above ``ref``, as a fraction of ``ref``
    (+-inf for ``ref = 0``, by the sign of ``x``)."""
    ref, x = float(ref), float(x)
    if ref == 0.0:
        return 0.0 if x == 0.0 else math.copysign(math.inf, x)
    return x / ref - 1.0


def slightly_above(rel: float) -> str:
    """"Slightly above" for ``rel`` = ours / theirs - 1: HOLDS for NOISE < rel <= SLIGHT,
    PARTLY above SLIGHT (above, but not slightly), FAILS within the noise or below."""
    return HOLDS if NOISE < rel <= SLIGHT else PARTLY if rel > SLIGHT else FAILS


def significantly_above(rel: float) -> str:
    """"Significantly above": HOLDS for rel > SLIGHT, PARTLY for NOISE < rel <= SLIGHT
    (above, but only slightly), FAILS within the noise or below."""
    return HOLDS if rel > SLIGHT else PARTLY if rel > NOISE else FAILS


def above(rel: float) -> str:
    """"Above" (no size word): HOLDS for rel > NOISE, FAILS otherwise."""
    return HOLDS if rel > NOISE else FAILS


def steps_against(ys, direction: int) -> int:
    """Steps of ``ys`` that move against ``direction`` (+1 up, -1 down) by more than NOISE."""
    ys = [float(y) for y in ys]
    return sum(1 for a, b in zip(ys, ys[1:])
               if direction * (b - a) < -NOISE * max(abs(a), 1e-12))


def monotone(ys, direction: int) -> str:
    """"Rises (falls) monotonically" for ``direction`` +1 (-1).

    HOLDS if no step moves against the trend by more than NOISE and the last
    point is beyond the first, in the trend's direction, by more than NOISE;
    PARTLY if only the end points follow the trend; FAILS otherwise.
    """
    ys = [float(y) for y in ys]
    ends = direction * (ys[-1] - ys[0]) > NOISE * max(abs(ys[0]), 1e-12)
    if not ends:
        return FAILS
    return HOLDS if steps_against(ys, direction) == 0 else PARTLY


def have(d: dict, names) -> bool:
    """Whether ``d`` has every one of ``names``."""
    return all(n in d for n in names)


def per_scheme(runs: dict, names, judge) -> tuple:
    """``(weakest verdict, {scheme: numbers})`` of ``judge(run) -> (verdict, numbers)``
    over the schemes ``names`` of ``runs``; each scheme's verdict is in its numbers."""
    out, verdicts = {}, []
    for s in names:
        verdict, numbers = judge(runs[s])
        out[s] = {"verdict": verdict, **numbers}
        verdicts.append(verdict)
    return weakest(verdicts), out
