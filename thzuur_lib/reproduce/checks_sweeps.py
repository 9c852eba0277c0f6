"""The checks of the claims about the sweeps, Figs. 7 to 10.

Each ``check(results)`` returns ``(verdict, numbers, note)``, or ``None``
when ``results`` lacks the runs it reads; each carries its claim's words
(:func:`~thzuur_lib.reproduce.claim_registry.claim`).
"""
from __future__ import annotations

import functools

from . import results as rs
from .claim_registry import claim
from .experiments import PAPER_VALUES
from .verdicts import (FAILS, HOLDS, JOINT, MSEE_OPT, PARTLY, close_to, have, per_scheme,
                       rounded, worst)

#: MSEE-MI minus the initial design (Mbit/J) by p_ave (W), as the paper quotes it
_MI_GAIN = {float(k): v for k, v in PAPER_VALUES["msee_mi_minus_initial_mbit_per_joule"].items()}


def _ys(pts, value=rs.msee):
    return [value(r) for _, r in pts]


@claim("fig7-msee-falls", text="The MSEE falls as a_f grows, for every scheme.",
       rule="holds if every step of every curve goes down; partly if every curve ends lower")
def f7_falls(res):
    sw = rs.sweep(res, "fig7", "a_f")
    if len(next(iter(sw.values()), [])) < 2:
        return None

    def judge(pts):
        ys = _ys(pts)
        ups = sum(1 for a, b in zip(ys, ys[1:]) if b >= a)
        v = HOLDS if ups == 0 else PARTLY if ys[-1] < ys[0] else FAILS
        return v, {"first": rounded(ys[0], 3), "last": rounded(ys[-1], 3), "steps_not_down": ups}
    v, out = per_scheme(sw, list(sw), judge)
    return v, out, "; ".join(
        f"{s} {o['first']:.2f} -> {o['last']:.2f}" + (f" ({o['steps_not_down']} step(s) not down)"
                                                       if o["steps_not_down"] else "")
        for s, o in out.items())


#: The rule of both claims that :func:`joint_top` checks
_TOP_RULE = "holds if the worse joint design is above every other scheme at every point"


def joint_top(fig, x):
    """A check that both joint designs beat every other scheme at every point of a sweep."""
    def check(res):
        sw = rs.sweep(res, fig, x)
        if not have(sw, JOINT) or len(sw) <= 2:
            return None
        others = [s for s in sw if s not in JOINT]
        xs, at = rs.aligned(sw)
        if not xs:
            return None
        margins = []
        for i in range(len(xs)):
            low = min(rs.msee(at[s][i]) for s in JOINT)
            high = max(rs.msee(at[s][i]) for s in others)
            margins.append(low / high - 1.0)
        n_ok = sum(m > 0 for m in margins)
        v = HOLDS if n_ok == len(xs) else PARTLY if n_ok else FAILS
        return v, {x: xs, "margin_pct": [rounded(100 * m, 2) for m in margins]}, \
            "the worse joint design leads the best other scheme by " + \
            ", ".join(f"{100 * m:+.1f} %" for m in margins) + f" at {x} = " + \
            ", ".join(f"{px:g}" for px in xs)
    return check


f7_joint_top = claim(
    "fig7-joint-top", text="MSEE-MI and MSEE-Seq beat every other scheme at every a_f.",
    rule=_TOP_RULE)(joint_top("fig7", "a_f"))


@claim("fig8-fixed-rise", text="The initial and MSEE-FTrj curves rise monotonically with T.",
       rule="holds if every step goes up; partly if the curves end higher")
def f8_fixed(res):
    sw = rs.sweep(res, "fig8", "T")
    names = [s for s in ("initial", "msee-ftrj") if s in sw]
    if not names or len(sw[names[0]]) < 2:
        return None

    def judge(pts):
        ys = _ys(pts)
        down = sum(1 for a, b in zip(ys, ys[1:]) if b <= a)
        v = HOLDS if down == 0 else PARTLY if ys[-1] > ys[0] else FAILS
        return v, {"msee": [rounded(y, 3) for y in ys], "steps_not_up": down}
    v, out = per_scheme(sw, names, judge)
    return v, {"T_s": [px for px, _ in sw[names[0]]], **out}, "; ".join(
        f"{s}: {o['steps_not_up']} step(s) not up" for s, o in out.items())


@claim("fig8-joint-trend", text="MSEE-MI and MSEE-Seq rise with T overall, though not necessarily "
                                "monotonically.",
       rule="holds if both end higher than they start (dips are listed)")
def f8_joint(res):
    sw = rs.sweep(res, "fig8", "T")
    if not have(sw, JOINT) or len(sw["msee-mi"]) < 2:
        return None

    def judge(pts):
        ys = _ys(pts)
        dips = [f"{a:g}->{b:g}" for (a, ra), (b, rb) in zip(pts, pts[1:])
                if rs.msee(rb) < rs.msee(ra)]
        return HOLDS if ys[-1] > ys[0] else FAILS, {"msee": [rounded(y, 3) for y in ys],
                                                    "dips": dips}
    v, out = per_scheme(sw, JOINT, judge)
    return v, {"T_s": [px for px, _ in sw["msee-mi"]], **out}, "; ".join(
        f"{s}: {o['msee'][0]:.2f} -> {o['msee'][-1]:.2f} Mbit/J, dips "
        + (", ".join(o["dips"]) if o["dips"] else "none") for s, o in out.items())


f9_joint_top = claim(
    "fig9-joint-top", text="The joint designs' gap over the benchmarks holds at every p_ave.",
    rule=_TOP_RULE)(joint_top("fig9", "p_ave"))


def _mi_gap(res):
    """``[(p_ave, MSEE-MI, initial), ...]`` of Fig. 9, or None."""
    sw = rs.sweep(res, "fig9", "p_ave")
    if not have(sw, ("msee-mi", "initial")) or len(sw["msee-mi"]) < 2:
        return None
    init = dict(sw["initial"])
    return [(x, rs.msee(r), rs.msee(init[x])) for x, r in sw["msee-mi"] if x in init]


def _on_mi_gap(check):
    """``check(pts)`` on the points of :func:`_mi_gap` (None when Fig. 9 lacks them)."""
    @functools.wraps(check)
    def wrapped(res):
        pts = _mi_gap(res)
        return check(pts) if pts else None
    return wrapped


@claim("fig9-relative-gap-grows", text="The relative gain of MSEE-MI over the initial design grows "
                                       "slightly with p_ave.",
       rule="holds if it is larger at the highest p_ave than at the lowest")
@_on_mi_gap
def f9_rel(pts):
    rel = [(x, 100 * (m / i - 1)) for x, m, i in pts]
    v = HOLDS if rel[-1][1] > rel[0][1] else FAILS
    return v, {"p_ave_w": [x for x, _ in rel], "relative_gain_pct": [rounded(g, 2) for _, g in rel]}, \
        "MSEE-MI over initial " + ", ".join(f"{g:+.1f} % at {x:g} W" for x, g in rel)


@claim("fig9-absolute-gain", text="MSEE-MI gains about 16 Mbit/J over the initial design at 1 W "
                                  "and about 19 at 8 W.",
       rule="holds if both are within 20 % of the paper's; partly within 50 % or if the gain grows")
@_on_mi_gap
def f9_abs(pts):
    diff = {x: m - i for x, m, i in pts}
    checks = [close_to(diff[x], _MI_GAIN[x]) for x in _MI_GAIN if x in diff]
    grows = pts[-1][1] - pts[-1][2] > pts[0][1] - pts[0][2]
    if checks:
        v = worst(checks)
        if v == FAILS and grows:
            v = PARTLY
    else:
        v = PARTLY if grows else FAILS
    paper = ", ".join(f"{g:g} at {x:g} W" for x, g in _MI_GAIN.items())
    return v, {"msee_mi_minus_initial": {f"{x:g}": rounded(g, 3) for x, g in diff.items()},
               "paper": {f"{x:g}": g for x, g in _MI_GAIN.items()}, "grows": bool(grows)}, \
        "MSEE-MI minus initial " + ", ".join(f"{g:.1f} Mbit/J at {x:g} W" for x, g in diff.items()) \
        + f" (paper {paper})"


@claim("fig10-below-masr", text="The MSEE designs use a smaller share of P_lim than MASR-Seq.",
       rule="holds if every MSEE design's AFPCR is below MASR-Seq's at every P_lim; partly if "
            "MSEE-MI's and MSEE-Seq's are")
def f10_below(res):
    sw = rs.sweep(res, "fig10", "P_lim")
    if "masr-seq" not in sw or not any(s in sw for s in MSEE_OPT):
        return None
    mine = [s for s in MSEE_OPT if s in sw]
    xs, at = rs.aligned(sw, ["masr-seq", *mine])
    if not xs:
        return None
    gap = {s: max(rs.afpcr(r) - rs.afpcr(m) for r, m in zip(at[s], at["masr-seq"]))
           for s in mine}
    ok = {s: w < 0 for s, w in gap.items()}
    v = HOLDS if all(ok.values()) else PARTLY if all(ok.get(s, True) for s in JOINT) else FAILS
    return v, {"P_lim_w": xs, "max_afpcr_minus_masr_seq": {s: rounded(w) for s, w in gap.items()}}, \
        "largest AFPCR minus MASR-Seq's over the sweep: " + \
        ", ".join(f"{s} {w:+.3f}" for s, w in gap.items())


@claim("fig10-joint-least", text="MSEE-MI and MSEE-Seq have the lowest AFPCR.",
       rule="holds if both are at or below every other scheme at every P_lim")
def f10_least(res):
    sw = rs.sweep(res, "fig10", "P_lim")
    if not have(sw, JOINT) or len(sw) <= 2:
        return None
    others = [s for s in sw if s not in JOINT]
    xs, at = rs.aligned(sw)
    if not xs:
        return None
    n_ok = sum(1 for i in range(len(xs))
               if max(rs.afpcr(at[s][i]) for s in JOINT)
               <= min(rs.afpcr(at[s][i]) for s in others))
    v = HOLDS if n_ok == len(xs) else PARTLY if n_ok else FAILS
    return v, {"P_lim_w": xs, "points_where_joint_lowest": n_ok}, \
        f"MSEE-MI and MSEE-Seq have the lowest AFPCR at {n_ok} of {len(xs)} P_lim values"


@claim("fig10-ratio-rises", text="The AFPCR rises as P_lim falls.",
       rule="holds if every scheme's AFPCR rises at every step down in P_lim")
def f10_rises(res):
    sw = rs.sweep(res, "fig10", "P_lim")
    if not sw or len(next(iter(sw.values()))) < 2:
        return None

    def judge(pts):
        ratios = [rs.afpcr(r) for _, r in pts]  # P_lim ascending, so AFPCR should fall
        afpc = [rs.afpc(r) for _, r in pts]
        bad = sum(1 for a, b in zip(ratios, ratios[1:]) if b >= a)
        lim = pts[0][0]
        v = HOLDS if bad == 0 else PARTLY if ratios[0] > ratios[-1] else FAILS
        return v, {"afpcr": [rounded(x) for x in ratios],
                   "afpc_span_w": rounded(max(afpc) - min(afpc), 3),
                   "binds_at_lowest_P_lim": bool(abs(afpc[0] - lim) <= 1e-3 * lim),
                   "exceeds_lowest_P_lim": bool(afpc[0] > lim * (1 + 1e-3))}
    v, out = per_scheme(sw, list(sw), judge)
    binding = [s for s, o in out.items() if o["binds_at_lowest_P_lim"]]
    over = [s for s, o in out.items() if o["exceeds_lowest_P_lim"]]
    span = max(o["afpc_span_w"] for o in out.values())
    return v, {"P_lim_w": [x for x, _ in next(iter(sw.values()))], **out}, \
        (f"AFPC changes by at most {span:.2f} W over the sweep (AFPCR then falls as 1 / P_lim); "
         + ("P_lim binds at its lowest value for " + ", ".join(binding)
            if binding else "P_lim never binds")
         + ("; above the lowest P_lim: " + ", ".join(over) if over else ""))
