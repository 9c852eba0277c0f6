"""How a claim of Section IV becomes a verdict: tolerances and the rules that combine them.

Two tolerances make the paper's words ("about", "slightly", "monotonically")
precise:

* :data:`NOISE` (relative, 0.5 %): a change smaller than this is solver
  noise, not a trend (MSEE wobbles by about 0.35 % across a sweep where
  nothing changes).
* :data:`ABOUT` (relative, 20 %): "about x" holds when our number is within
  20 % of x, and is ``"partly"`` within :data:`ABOUT_PARTLY` (50 %).
"""
from __future__ import annotations

import math

__all__ = ["NOISE", "ABOUT", "ABOUT_PARTLY", "VERDICTS", "HOLDS", "PARTLY", "FAILS", "JOINT",
           "BENCH", "MSEE_OPT", "close_to", "worst", "all_any", "rounded", "steps_against",
           "have", "per_scheme"]

NOISE = 0.005
ABOUT = 0.20
ABOUT_PARTLY = 0.50
VERDICTS = ("holds", "partly", "does not hold")
HOLDS, PARTLY, FAILS = VERDICTS

JOINT = ("msee-mi", "msee-seq")
BENCH = ("msee-ftrj", "msee-fpow")
MSEE_OPT = ("msee-mi", "msee-seq", "msee-ftrj", "msee-fpow")


def close_to(ours: float, paper: float) -> str:
    """HOLDS within :data:`ABOUT` of the paper's number, PARTLY within :data:`ABOUT_PARTLY`."""
    rel = abs(ours - paper) / abs(paper)
    return HOLDS if rel <= ABOUT else PARTLY if rel <= ABOUT_PARTLY else FAILS


def worst(verdicts) -> str:
    """HOLDS if every verdict holds, FAILS if none holds in any part, else PARTLY."""
    verdicts = list(verdicts)
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    if all(v == FAILS for v in verdicts):
        return FAILS
    return PARTLY


def all_any(oks) -> str:
    """HOLDS if every test passed, PARTLY if some did, FAILS if none did."""
    return worst(HOLDS if ok else FAILS for ok in oks)


def rounded(x, nd=4):
    """``x`` rounded for the summary; None for a missing or non-finite number."""
    return None if x is None or not math.isfinite(float(x)) else round(float(x), nd)


def steps_against(ys, direction: int) -> int:
    """Steps of ``ys`` that move against ``direction`` (+1 up, -1 down) by more than NOISE."""
    ys = [float(y) for y in ys]
    return sum(1 for a, b in zip(ys, ys[1:])
               if direction * (b - a) < -NOISE * max(abs(a), 1e-12))


def have(d: dict, names) -> bool:
    """Whether ``d`` has every one of ``names``."""
    return all(n in d for n in names)


def per_scheme(runs: dict, names, judge) -> tuple:
    """``(worst verdict, {scheme: numbers})`` of ``judge(run) -> (verdict, numbers)``
    over the schemes ``names`` of ``runs``."""
    out, verdicts = {}, []
    for s in names:
        verdict, out[s] = judge(runs[s])
        verdicts.append(verdict)
    return worst(verdicts), out
