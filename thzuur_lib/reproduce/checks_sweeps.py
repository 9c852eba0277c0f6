"""The checks of the claims about the sweeps, Figs. 7 to 10.

Each ``check(results)`` returns ``(verdict, numbers, note)``, or ``None``
when ``results`` lacks the runs it reads; each carries its claim's words
(:func:`~thzuur_lib.reproduce.claim_registry.claim`).  A claim about
several schemes (or several sweep points) judges each with the claim's own
rule and keeps the weakest verdict.
"""
from __future__ import annotations

import functools

from . import results as rs
from .claim_registry import claim
from .experiments import PAPER_VALUES
from .verdicts import (FAILS, HOLDS, JOINT, MSEE_OPT, NOISE, above, close_to, have, monotone,
                       per_scheme, rel_change, rounded, significantly_above, slightly_above,
                       steps_against, weakest)

#: MSEE-MI minus the initial design (Mbit/J) by p_ave (W), as the paper quotes it
_MI_GAIN = {float(k): v for k, v in PAPER_VALUES["msee_mi_minus_initial_mbit_per_joule"].items()}
#: The fixed-path curves of Fig. 8 (the initial design and MSEE-FTrj fly the initial path)
FIXED = ("initial", "msee-ftrj")

__all__ = ["FIXED", "falls_beyond_noise", "joint_vs_others"]


def _ys(pts, value=rs.msee):
    return [value(r) for _, r in pts]


def _curves(res, fig, x) -> dict:
    """``{scheme: [(x, run), ...]}`` of the schemes with two points or more in sweep ``fig``."""
    return {s: pts for s, pts in rs.sweep(res, fig, x).items() if len(pts) >= 2}


def falls_beyond_noise(pts, value=rs.msee) -> list:
    """``[(x_before, x_after, relative change), ...]``: the steps of a sweep curve
    ``[(x, run), ...]`` that fall by more than NOISE."""
    return [(a, b, rel_change(value(ra), value(rb))) for (a, ra), (b, rb) in zip(pts, pts[1:])
            if rel_change(value(ra), value(rb)) < -NOISE]


def _monotone_check(fig, x, direction, names=None, value=rs.msee):
    """A check that each scheme's curve of sweep ``fig`` is monotone in ``direction``."""
    def check(res):
        sw = _curves(res, fig, x)
        mine = [s for s in (names or sw) if s in sw]
        if not mine:
            return None

        def judge(pts):
            ys = _ys(pts, value)
            return monotone(ys, direction), {"values": [rounded(y, 4) for y in ys],
                                             "steps_against": steps_against(ys, direction)}
        v, out = per_scheme(sw, mine, judge)
        return v, {x: [px for px, _ in sw[mine[0]]], **out}, "; ".join(
            f"{s} {o['values'][0]:.3g} -> {o['values'][-1]:.3g}, {o['steps_against']} step(s) "
            f"against the trend ({o['verdict']})" for s, o in out.items())
    return check


f7_falls = claim(
    "fig7-msee-falls", text="The MSEE falls as a_f grows, for every scheme.",
    rule="each scheme: holds if no step rises by more than the noise and the curve ends more than "
         "the noise lower; partly if only the end points fall; the weakest scheme decides")(
    _monotone_check("fig7", "a_f", -1))


def joint_vs_others(res, fig, x):
    """``(xs, runs at xs, the other schemes)`` of a sweep with both joint designs and at least
    one other scheme, or None."""
    sw = rs.sweep(res, fig, x)
    if not have(sw, JOINT) or len(sw) <= 2:
        return None
    xs, at = rs.aligned(sw)
    return (xs, at, [s for s in sw if s not in JOINT]) if xs else None


#: The rule of both claims that :func:`joint_top` checks
_TOP_RULE = ("at each point, each joint design against the best other scheme: holds if it is "
             "more than 5 % above, partly if above by more than the noise only; the weakest "
             "point and design decide")


def joint_top(fig, x):
    """A check that both joint designs substantially beat every other scheme at every point."""
    def check(res):
        got = joint_vs_others(res, fig, x)
        if got is None:
            return None
        xs, at, others = got
        margins = {s: [rel_change(max(rs.msee(at[o][i]) for o in others), rs.msee(at[s][i]))
                       for i in range(len(xs))] for s in JOINT}
        out = {s: {"verdict": weakest(significantly_above(m) for m in ms),
                   "margin_pct": [rounded(100 * m, 2) for m in ms]} for s, ms in margins.items()}
        return weakest(o["verdict"] for o in out.values()), {x: xs, **out}, \
            "; ".join(f"{s} leads the best other scheme by " + ", ".join(
                f"{100 * m:+.1f} %" for m in margins[s]) for s in JOINT) + f" at {x} = " + \
            ", ".join(f"{px:g}" for px in xs)
    return check


f7_joint_top = claim(
    "fig7-joint-top", text="MSEE-MI and MSEE-Seq substantially outperform every other scheme at "
                           "every a_f.",
    rule=_TOP_RULE)(joint_top("fig7", "a_f"))

f8_fixed = claim(
    "fig8-fixed-rise", text="The initial and MSEE-FTrj curves rise monotonically with T.",
    rule="each of the two: holds if no step falls by more than the noise and the curve ends more "
         "than the noise higher; partly if only the end points rise; the weaker decides")(
    _monotone_check("fig8", "T", +1, FIXED))


@claim("fig8-joint-trend", text="MSEE-MI and MSEE-Seq follow an overall increasing trend with T.",
       rule="each joint design: holds if its curve ends more than the noise above its start; the "
            "weaker decides")
def f8_joint(res):
    sw = _curves(res, "fig8", "T")
    if not have(sw, JOINT):
        return None

    def judge(pts):
        ys = _ys(pts)
        return above(rel_change(ys[0], ys[-1])), {"msee": [rounded(y, 3) for y in ys]}
    v, out = per_scheme(sw, JOINT, judge)
    return v, {"T_s": [px for px, _ in sw["msee-mi"]], **out}, "; ".join(
        f"{s}: {o['msee'][0]:.2f} -> {o['msee'][-1]:.2f} Mbit/J" for s, o in out.items())


@claim("fig8-others-not-monotone", text="Such a monotone rise is not seen for the other schemes "
                                        "(for MSEE-MI and MSEE-Seq, e.g. from 8 to 9 s).",
       rule="each scheme other than the two fixed-path ones: holds if some step of its curve falls "
            "by more than the noise; the weakest scheme decides (falls within the noise are not "
            "listed)")
def f8_not_monotone(res):
    sw = _curves(res, "fig8", "T")
    names = [s for s in sw if s not in FIXED]
    if not names:
        return None

    def judge(pts):
        falls = falls_beyond_noise(pts)
        step = dict(((a, b), rel_change(rs.msee(ra), rs.msee(rb)))
                    for (a, ra), (b, rb) in zip(pts, pts[1:])).get((8.0, 9.0))
        return (HOLDS if falls else FAILS), {
            "falls": [f"{a:g}->{b:g} s {100 * r:+.2f} %" for a, b, r in falls],
            "change_8_to_9_pct": rounded(None if step is None else 100 * step, 3)}
    v, out = per_scheme(sw, names, judge)
    return v, out, "; ".join(
        f"{s}: " + (", ".join(o["falls"]) if o["falls"] else "no fall beyond the noise")
        + f" ({o['verdict']})" for s, o in out.items())


f9_joint_top = claim(
    "fig9-joint-top", text="The joint designs' gap over the benchmarks is significant at every "
                           "p_ave.",
    rule=_TOP_RULE)(joint_top("fig9", "p_ave"))


def _mi_gap(res):
    """``[(p_ave, MSEE-MI, initial), ...]`` of Fig. 9, or None."""
    sw = rs.sweep(res, "fig9", "p_ave")
    if not have(sw, ("msee-mi", "initial")) or len(sw["msee-mi"]) < 2:
        return None
    init = dict(sw["initial"])
    pts = [(x, rs.msee(r), rs.msee(init[x])) for x, r in sw["msee-mi"] if x in init]
    return pts if len(pts) >= 2 else None


def _on_mi_gap(check):
    """``check(pts)`` on the points of :func:`_mi_gap` (None when Fig. 9 lacks them)."""
    @functools.wraps(check)
    def wrapped(res):
        pts = _mi_gap(res)
        return check(pts) if pts else None
    return wrapped


@claim("fig9-relative-gap-grows", text="The relative gain of MSEE-MI over the initial design grows "
                                       "slightly with p_ave.",
       rule="with the ratio MSEE-MI / initial at the lowest and the highest p_ave: holds if it is "
            "higher at the highest by more than the noise and at most 5 %, partly if by more "
            "than 5 %; does not hold within the noise or lower")
@_on_mi_gap
def f9_rel(pts):
    ratio = [(x, m / i) for x, m, i in pts]
    rel = rel_change(ratio[0][1], ratio[-1][1])
    return slightly_above(rel), {"p_ave_w": [x for x, _ in ratio],
                                 "relative_gain_pct": [rounded(100 * (q - 1), 2) for _, q in ratio],
                                 "ratio_change_pct": rounded(100 * rel, 3)}, \
        "MSEE-MI over initial " + ", ".join(f"{100 * (q - 1):+.1f} % at {x:g} W" for x, q in ratio) \
        + f" (the ratio changes by {100 * rel:+.2f} %)"


@claim("fig9-absolute-gain", text="MSEE-MI gains about 16 Mbit/J over the initial design at 1 W "
                                  "and about 19 at 8 W.",
       rule="holds if both gains are within 20 % of the paper's (12.8 to 19.2 and 15.2 to 22.8 "
            "Mbit/J); does not hold otherwise")
@_on_mi_gap
def f9_abs(pts):
    diff = {x: m - i for x, m, i in pts}
    checks = {x: close_to(diff[x], _MI_GAIN[x]) for x in _MI_GAIN if x in diff}
    v = weakest(checks.values()) if checks else FAILS
    paper = ", ".join(f"{g:g} at {x:g} W" for x, g in _MI_GAIN.items())
    return v, {"msee_mi_minus_initial": {f"{x:g}": rounded(g, 3) for x, g in diff.items()},
               "paper": {f"{x:g}": g for x, g in _MI_GAIN.items()},
               "verdict_by_p_ave": {f"{x:g}": c for x, c in checks.items()}}, \
        "MSEE-MI minus initial " + ", ".join(f"{g:.1f} Mbit/J at {x:g} W" for x, g in diff.items()) \
        + f" (paper {paper})"


@claim("fig10-below-masr", text="The MSEE designs use a smaller share of P_lim than MASR-Seq.",
       rule="each MSEE design: holds if its AFPCR is below MASR-Seq's by more than the noise at "
            "every P_lim; the weakest design decides")
def f10_below(res):
    sw = rs.sweep(res, "fig10", "P_lim")
    mine = [s for s in MSEE_OPT if s in sw]
    if "masr-seq" not in sw or not mine:
        return None
    xs, at = rs.aligned(sw, ["masr-seq", *mine])
    if not xs:
        return None
    out = {}
    for s in mine:
        rels = [rel_change(rs.afpcr(r), rs.afpcr(m)) for r, m in zip(at[s], at["masr-seq"])]
        out[s] = {"verdict": weakest(above(x) for x in rels),
                  "least_margin_pct": rounded(100 * min(rels), 2)}
    return weakest(o["verdict"] for o in out.values()), {"P_lim_w": xs, **out}, \
        "MASR-Seq's AFPCR is above, at the closest P_lim, " + ", ".join(
            f"{s}'s by {o['least_margin_pct']:+.1f} % ({o['verdict']})" for s, o in out.items())


@claim("fig10-joint-least", text="MSEE-MI and MSEE-Seq have the lowest AFPCR.",
       rule="each joint design: holds if at every P_lim its AFPCR is at most the noise above the "
            "lowest of the other schemes; the weaker decides")
def f10_least(res):
    got = joint_vs_others(res, "fig10", "P_lim")
    if got is None:
        return None
    xs, at, others = got
    out = {}
    for s in JOINT:
        ok = [rel_change(min(rs.afpcr(at[o][i]) for o in others), rs.afpcr(at[s][i])) <= NOISE
              for i in range(len(xs))]
        out[s] = {"verdict": HOLDS if all(ok) else FAILS, "points_lowest": sum(ok)}
    return weakest(o["verdict"] for o in out.values()), {"P_lim_w": xs, **out}, \
        ", ".join(f"{s} lowest at {o['points_lowest']} of {len(xs)} P_lim values"
                  for s, o in out.items())


@claim("fig10-ratio-rises", text="The AFPCR rises as P_lim falls.",
       rule="each scheme: holds if no step down in P_lim lowers its AFPCR by more than the noise "
            "and the lowest P_lim has the higher AFPCR by more than the noise; the weakest scheme "
            "decides")
def f10_rises(res):
    sw = _curves(res, "fig10", "P_lim")
    if not sw:
        return None

    def judge(pts):
        ratios = [rs.afpcr(r) for _, r in pts]  # P_lim ascending, so AFPCR should fall
        afpc = [rs.afpc(r) for _, r in pts]
        lim = pts[0][0]
        return monotone(ratios, -1), {
            "afpcr": [rounded(x) for x in ratios],
            "afpc_span_w": rounded(max(afpc) - min(afpc), 3),
            "binds_at_lowest_P_lim": bool(abs(afpc[0] - lim) <= 1e-3 * lim),
            "exceeds_lowest_P_lim": bool(afpc[0] > lim * (1 + 1e-3))}
    v, out = per_scheme(sw, list(sw), judge)
    binding = [s for s, o in out.items() if o["binds_at_lowest_P_lim"]]
    over = [s for s, o in out.items() if o["exceeds_lowest_P_lim"]]
    span = max(o["afpc_span_w"] for o in out.values())
    return v, {"P_lim_w": sorted({x for pts in sw.values() for x, _ in pts}), **out}, \
        (f"AFPC changes by at most {span:.2f} W over the sweep (AFPCR then falls as 1 / P_lim); "
         + ("P_lim binds at its lowest value for " + ", ".join(binding)
            if binding else "P_lim never binds")
         + ("; above the lowest P_lim: " + ", ".join(over) if over else ""))
