"""The checks of the claims about Figs. 2 to 6 (the default setup and the T panels of Fig. 3).

Each ``check(results)`` returns ``(verdict, numbers, note)``, or ``None``
when ``results`` lacks the runs it reads.  Runs are read through
:mod:`~thzuur_lib.reproduce.results`.  Each check carries its claim's
words (:func:`~thzuur_lib.reproduce.claim_registry.claim`).
"""
from __future__ import annotations

import functools
import math

import numpy as np

from . import results as rs
from .claim_registry import claim
from .experiments import PAPER_VALUES
from .summary import gain_pct
from .verdicts import (BENCH, FAILS, HOLDS, JOINT, MSEE_OPT, NOISE, PARTLY, all_any, close_to,
                       have, per_scheme, rounded, steps_against, worst)

_ITERS = PAPER_VALUES["iterations"]
_MASR_SEQ = PAPER_VALUES["masr_seq_msee_mbit_per_joule"]


def _on_setup(*needs):
    """A decorator: ``check(d)`` on the default setup ``d``, None unless it has all of ``needs``."""
    def deco(check):
        @functools.wraps(check)
        def wrapped(res):
            d = rs.default_setup(res)
            return check(d) if have(d, needs) else None
        return wrapped
    return deco


# -------------------------------------------------------------------- Fig. 2
@claim("fig2-iterations", text="MSEE-MI converges in fewer iterations than MSEE-Seq.",
       rule="holds if MSEE-MI's iteration count is below MSEE-Seq's")
@_on_setup(*JOINT)
def f2_iter(d):
    mi, seq = rs.iterations(d["msee-mi"]), rs.iterations(d["msee-seq"])
    paper = [_ITERS["msee-mi"], _ITERS["msee-seq"]]
    return HOLDS if mi < seq else FAILS, \
        {"iterations_msee_mi": mi, "iterations_msee_seq": seq, "paper": paper}, \
        f"MSEE-MI {mi} against MSEE-Seq {seq} iterations (paper {paper[0]} against {paper[1]})"


@claim("fig2-mi-above-seq", text="MSEE-MI ends slightly above MSEE-Seq.",
       rule="holds if MSEE-MI > MSEE-Seq; partly within 0.5 % below")
@_on_setup(*JOINT)
def f2_mi_above(d):
    mi, seq = rs.msee(d["msee-mi"]), rs.msee(d["msee-seq"])
    rel = mi / seq - 1.0
    v = HOLDS if rel > 0 else PARTLY if rel >= -NOISE else FAILS
    return v, {"msee_mi": rounded(mi), "msee_seq": rounded(seq),
               "mi_over_seq_pct": rounded(100 * rel, 3)}, \
        f"MSEE-MI ends {100 * rel:+.2f} % from MSEE-Seq"


def gain_claim(schemes):
    """A check that the gains of ``schemes`` over the initial design are about the paper's."""
    paper = {s: PAPER_VALUES["gain_pct"][s] for s in schemes}

    @_on_setup("initial", *schemes)
    def check(d):
        gains = {s: gain_pct(d[s], d["initial"]) for s in schemes}
        v = worst(close_to(gains[s], paper[s]) for s in schemes)
        note = ", ".join(f"{s} {gains[s]:+.1f} % (paper {paper[s]:+.1f} %)" for s in schemes)
        return v, {"gain_pct": {s: rounded(g, 2) for s, g in gains.items()},
                   "paper_pct": paper}, note
    return check


f2_joint_gain = claim(
    "fig2-joint-gain", text="MSEE-MI and MSEE-Seq both gain about 52.1 % over the initial design.",
    rule="holds if both gains are within 20 % of 52.1 %, partly within 50 %")(gain_claim(JOINT))

f2_bench_gain = claim(
    "fig2-benchmark-gain", text="MSEE-FPow gains about 19.7 % and MSEE-FTrj about 10.6 %.",
    rule="holds if both gains are within 20 % of the paper's, "
         "partly within 50 %")(gain_claim(BENCH))


@claim("fig2-benchmarks-below", text="MSEE-FTrj and MSEE-FPow end significantly below MSEE-MI and "
                                     "MSEE-Seq.",
       rule="holds if the better benchmark is more than 5 % below the worse joint design; partly "
            "if below by less")
@_on_setup(*JOINT, *BENCH)
def f2_bench_below(d):
    top_b = max(rs.msee(d[s]) for s in BENCH)
    low_j = min(rs.msee(d[s]) for s in JOINT)
    gap = 1.0 - top_b / low_j
    v = HOLDS if gap > 0.05 else PARTLY if gap > 0 else FAILS
    return v, {"best_benchmark": rounded(top_b), "worst_joint": rounded(low_j),
               "gap_pct": rounded(100 * gap, 2)}, \
        f"the better benchmark ends {100 * gap:.1f} % below the worse joint design"


@claim("fig2-benchmarks-fast", text="MSEE-FTrj and MSEE-FPow converge quickly.",
       rule="holds if both need fewer iterations than both joint designs; partly if fewer than "
            "MSEE-Seq")
@_on_setup(*JOINT, *BENCH)
def f2_bench_fast(d):
    it = {s: rs.iterations(d[s]) for s in (*JOINT, *BENCH)}
    slow_b, fast_j = max(it[s] for s in BENCH), min(it[s] for s in JOINT)
    v = (HOLDS if slow_b < fast_j else
         PARTLY if all(it[s] < it["msee-seq"] for s in BENCH) else FAILS)
    return v, {"iterations": it}, ", ".join(f"{s} {n}" for s, n in it.items()) + " iterations"


# -------------------------------------------------------------------- Fig. 3
@claim("fig3-piriform-start", text="At T = 7 s the circle is too long and a piriform start is "
                                   "used; at longer T the circle.",
       rule="holds if every T below 2 pi R_u / v_max starts on the piriform and every other T on "
            "the circle")
def f3_start(res):
    items = [(lab, r) for lab, r in res.get("fig3", []) if lab["scheme"] == "initial"]
    if not items:
        return None
    paths, ok = {}, []
    for lab, r in items:
        T = float(lab["T"])
        meta = rs.design_meta(r)
        path = meta.get("path", "?")
        paths[f"{T:g}"] = path
        ok.append(path == ("piriform" if T < float(meta.get("T_min_circle_s", math.nan))
                           else "circle"))
    t_cir = float(rs.design_meta(items[0][1]).get("T_min_circle_s", math.nan))
    v = HOLDS if all(ok) and (paths.get("7") in (None, "piriform")) else FAILS
    return v, {"path_by_T": paths, "T_min_circle_s": rounded(t_cir, 3)}, \
        f"start path by T: {paths}; the circle needs T >= {t_cir:.2f} s"


def _roughness(r) -> float:
    """Mean acceleration magnitude ||v[n+1] - v[n]|| / dt (m/s^2) of a run's design."""
    v = rs.design_array(r, "v")
    return float(np.linalg.norm(np.diff(v, axis=0), axis=1).mean() / float(rs.param(r, "dt")))


@claim("fig3-smoother", text="At T = 10 s the MSEE trajectories are smoother than MASR-Seq's.",
       rule="holds if MSEE-MI and MSEE-Seq have a lower mean acceleration magnitude than MASR-Seq; "
            "partly if one does")
def f3_smooth(res):
    d = {lab["scheme"]: r for lab, r in res.get("fig3", []) if float(lab["T"]) == 10.0}
    if not have(d, (*JOINT, "masr-seq")):
        d = rs.default_setup(res)
    if not have(d, (*JOINT, "masr-seq")):
        return None
    acc = {s: _roughness(d[s]) for s in (*JOINT, "masr-seq")}
    return all_any(acc[s] < acc["masr-seq"] for s in JOINT), \
        {"mean_acceleration_mps2": {s: rounded(a, 3) for s, a in acc.items()}}, \
        "mean acceleration magnitude " + ", ".join(f"{s} {a:.2f}" for s, a in acc.items()) + " m/s^2"


# -------------------------------------------------------------------- Fig. 4
@claim("fig4-monotone", text="For the MSEE schemes MASR does not decrease and AFPC does not "
                             "increase over iterations.",
       rule="holds if no step moves against the trend by more than 0.5 %; partly if only the end "
            "points follow it")
def f4_monotone(res):
    d = rs.default_setup(res)
    names = [s for s in MSEE_OPT if s in d]
    if not names or "initial" not in d:
        return None
    init = d["initial"]

    def judge(r):
        masr = [rs.masr(init)] + rs.record_series(r, "masr")
        afpc = [rs.afpc(init)] + rs.record_series(r, "afpc")
        bad_m, bad_a = steps_against(masr, +1), steps_against(afpc, -1)
        v = (HOLDS if bad_m == 0 and bad_a == 0 else
             PARTLY if masr[-1] >= masr[0] * (1 - NOISE) and afpc[-1] <= afpc[0] * (1 + NOISE)
             else FAILS)
        return v, {"masr_steps_down": bad_m, "afpc_steps_up": bad_a,
                   "masr_first_last": [rounded(masr[0]), rounded(masr[-1])],
                   "afpc_first_last": [rounded(afpc[0], 2), rounded(afpc[-1], 2)]}
    v, out = per_scheme(d, names, judge)
    return v, out, "; ".join(f"{s}: {o['masr_steps_down']} MASR step(s) down, "
                             f"{o['afpc_steps_up']} AFPC step(s) up" for s, o in out.items())


def _on_joint_and_masr(value):
    """A decorator: ``check(m)`` on ``m = {scheme: value(run)}`` of MSEE-MI, MSEE-Seq and
    MASR-Seq in the default setup, None unless it has all three."""
    trio = (*JOINT, "masr-seq")

    def deco(check):
        @_on_setup(*trio)
        @functools.wraps(check)
        def wrapped(d):
            return check({s: value(d[s]) for s in trio})
        return wrapped
    return deco


@claim("fig4-masr-top", text="MASR-Seq reaches a slightly higher MASR than the MSEE schemes.",
       rule="holds if MASR-Seq's MASR is at least MSEE-MI's and MSEE-Seq's")
@_on_joint_and_masr(rs.masr)
def f4_masr_top(m):
    best = max(m[s] for s in JOINT)
    v = HOLDS if m["masr-seq"] >= best else PARTLY if m["masr-seq"] >= best * (1 - NOISE) else FAILS
    return v, {"masr_bps_per_hz": {s: rounded(x) for s, x in m.items()}}, \
        "MASR " + ", ".join(f"{s} {x:.3f}" for s, x in m.items()) + " bps/Hz"


@claim("fig4-masr-afpc", text="MASR-Seq pays for it with a significantly higher AFPC.",
       rule="holds if MASR-Seq's AFPC exceeds both joint designs' by more than 5 %")
@_on_joint_and_masr(rs.afpc)
def f4_afpc(a):
    top = max(a[s] for s in JOINT)
    v = HOLDS if a["masr-seq"] > 1.05 * top else PARTLY if a["masr-seq"] > top else FAILS
    return v, {"afpc_w": {s: rounded(x, 2) for s, x in a.items()}}, \
        "AFPC " + ", ".join(f"{s} {x:.1f}" for s, x in a.items()) + " W"


@claim("fig4-masr-msee", text="MASR-Seq's MSEE (43.13 Mbit/J in the paper) stays below the joint "
                              "MSEE designs'.",
       rule="holds if it is below both")
@_on_joint_and_masr(rs.msee)
def f4_msee(m):
    v = HOLDS if m["masr-seq"] < min(m[s] for s in JOINT) else FAILS
    return v, {"msee_mbit_per_joule": {s: rounded(x, 3) for s, x in m.items()},
               "paper_masr_seq": _MASR_SEQ}, \
        f"MASR-Seq {m['masr-seq']:.2f} Mbit/J (paper {_MASR_SEQ}) against " + \
        ", ".join(f"{s} {m[s]:.2f}" for s in JOINT)


@claim("fig4-masr-dip", text="MASR-Seq's AFPC first falls, then rises until convergence.",
       rule="holds if the AFPC minimum is inside the run and both ends are more than 0.5 % above "
            "it; partly if it falls but does not rise again")
@_on_setup("masr-seq", "initial")
def f4_dip(d):
    a = [rs.afpc(d["initial"])] + rs.record_series(d["masr-seq"], "afpc")
    i = int(np.argmin(a))
    fell = a[0] - a[i] > NOISE * a[0]
    rose = a[-1] - a[i] > NOISE * a[i]
    v = HOLDS if (0 < i < len(a) - 1 and fell and rose) else PARTLY if fell else FAILS
    return v, {"afpc_start_w": rounded(a[0], 2), "afpc_min_w": rounded(a[i], 2),
               "min_at_iteration": i, "afpc_final_w": rounded(a[-1], 2),
               "iterations": len(a) - 1}, \
        f"AFPC {a[0]:.1f} W at the start, {a[i]:.1f} W at iteration {i}, {a[-1]:.1f} W at the end"


@claim("fig4-masr-iterations", text="MASR-Seq needs the most iterations (36 against 29 and 12).",
       rule="holds if it needs more than both joint designs, partly if more than one")
@_on_joint_and_masr(rs.iterations)
def f4_iter(it):
    v = HOLDS if it["masr-seq"] > max(it[s] for s in JOINT) else \
        PARTLY if it["masr-seq"] > min(it[s] for s in JOINT) else FAILS
    return v, {"iterations": it, "paper": dict(_ITERS)}, \
        ", ".join(f"{s} {n}" for s, n in it.items()) + " iterations (paper " + \
        ", ".join(str(_ITERS[s]) for s in (*JOINT, "masr-seq")) + ")"


# -------------------------------------------------------------------- Fig. 5
def _split(r, t_split=2.0):
    """The speeds of the first ``t_split`` seconds and of the rest (m/s)."""
    s = rs.speeds(r)
    n = max(1, min(len(s) - 1, int(round(t_split / float(rs.param(r, "dt"))))))
    return s[:n], s[n:]


@claim("fig5-fast-start", text="The trajectory-optimising schemes start fast and then slow down.",
       rule="holds if MSEE-MI, MSEE-Seq and MSEE-FPow fly faster on average in the first 2 s than "
            "afterwards")
def f5_fast_start(res):
    d = rs.default_setup(res)
    names = [s for s in ("msee-mi", "msee-seq", "msee-fpow") if s in d]
    if not names:
        return None

    def judge(r):
        a, b = (rounded(x.mean(), 3) for x in _split(r))
        return all_any([a > b]), {"mean_speed_first_2s": a, "mean_speed_after_2s": b}
    v, out = per_scheme(d, names, judge)
    return v, out, "; ".join(f"{s}: {o['mean_speed_first_2s']:.1f} m/s in the first 2 s, "
                             f"{o['mean_speed_after_2s']:.1f} m/s after" for s, o in out.items())


@claim("fig5-steady-speed", text="The MSEE designs keep a steadier speed than MASR-Seq.",
       rule="holds if MSEE-MI and MSEE-Seq have a smaller speed std after 2 s than MASR-Seq")
@_on_joint_and_masr(lambda r: float(_split(r)[1].std()))
def f5_steady(sd):
    return all_any(sd[s] < sd["masr-seq"] for s in JOINT), \
        {"speed_std_after_2s_mps": {s: rounded(x, 3) for s, x in sd.items()}}, \
        "speed std after 2 s " + ", ".join(f"{s} {x:.2f}" for s, x in sd.items()) + " m/s"


@claim("fig5-ftrj-is-initial", text="MSEE-FTrj flies the initial velocity profile.",
       rule="holds if its speeds equal the initial design's")
@_on_setup("initial", "msee-ftrj")
def f5_ftrj(d):
    dev = float(np.max(np.abs(rs.speeds(d["msee-ftrj"]) - rs.speeds(d["initial"]))))
    return HOLDS if dev <= 1e-6 else FAILS, {"max_speed_difference_mps": dev}, \
        f"largest speed difference {dev:.2g} m/s"


# -------------------------------------------------------------------- Fig. 6
def _on_joint(check):
    """``check(d, names)`` on the default setup ``d`` and the joint designs ``names`` it has
    (None when it has none)."""
    @functools.wraps(check)
    def wrapped(res):
        d = rs.default_setup(res)
        names = [s for s in JOINT if s in d]
        return check(d, names) if names else None
    return wrapped


def _per_joint(judge):
    """The check that judges each joint design with ``judge(run) -> (verdict, numbers, note)``."""
    @_on_joint
    @functools.wraps(judge)
    def check(d, names):
        got = {s: judge(d[s]) for s in names}
        v, out = per_scheme(got, names, lambda g: g[:2])
        return v, out, "; ".join(f"{s}: {got[s][2]}" for s in names)
    return check


@claim("fig6-peak-power", text="Scheduled users other than UE 5 transmit at their peak power.",
       rule="holds if, for MSEE-MI and MSEE-Seq, at least 90 % of those users' scheduled slots are "
            "at 95 % of p_k^max or more; partly at 50 %")
@_per_joint
def f6_peak(r):
    zeta, pk = rs.design_array(r, "zeta"), rs.design_array(r, "pk")
    on = zeta > 0.5
    if on.shape[1] >= 5:
        on[:, 4] = False  # UE 5 is the paper's exception
    frac = float((pk[on] >= 0.95 * float(rs.param(r, "pk_max"))).mean()) if on.any() \
        else math.nan
    v = HOLDS if frac >= 0.9 else PARTLY if frac >= 0.5 else FAILS
    share, slots = rounded(frac, 3), int(on.sum())
    return v, {"share_of_scheduled_slots_at_peak": share, "slots": slots}, \
        f"{100 * share:.0f} % of {slots} slots at >= 95 % of peak"


@claim("fig6-relay-average", text="The relay power fluctuates slightly around p_u^ave.",
       rule="holds if its time average is within 10 % of p_u^ave and its std below 0.5 p_u^ave; "
            "partly if only the average is")
@_per_joint
def f6_relay(r):
    pu, ave = rs.design_array(r, "pu"), float(rs.param(r, "pu_ave"))
    mean_rel, cv = pu.mean() / ave - 1.0, pu.std() / ave
    ok_mean = abs(mean_rel) <= 0.10
    o = {"mean_over_ave_pct": rounded(100 * mean_rel, 2), "std_over_ave": rounded(cv, 3),
         "max_over_ave": rounded(pu.max() / ave, 3)}
    return HOLDS if ok_mean and cv <= 0.5 else PARTLY if ok_mean else FAILS, o, \
        f"mean {o['mean_over_ave_pct']:+.1f} % from p_u^ave, std {o['std_over_ave']:.2f} p_u^ave"


@claim("fig6-unequal-schedule", text="The joint designs schedule the users unequally.",
       rule="holds if the slot counts of the users differ by more than one")
@_on_joint
def f6_unequal(d, names):
    counts = {s: (rs.design_array(d[s], "zeta") > 0.5).sum(axis=0).astype(int).tolist()
              for s in names}
    return all_any(max(c) - min(c) > 1 for c in counts.values()), {"slots_per_user": counts}, \
        "slots per user " + "; ".join(f"{s} {c}" for s, c in counts.items())


@claim("fig6-ftrj-constant-jamming", text="Under MSEE-FTrj the BS jams at a constant power.",
       rule="holds if std/mean of p_b is at most 5 %, partly at most 25 %")
@_on_setup("msee-ftrj")
def f6_ftrj_jam(d):
    pb = rs.design_array(d["msee-ftrj"], "pb")
    cv = float(pb.std() / max(pb.mean(), 1e-12))
    v = HOLDS if cv <= 0.05 else PARTLY if cv <= 0.25 else FAILS
    return v, {"pb_std_over_mean": rounded(cv, 3), "pb_min_w": rounded(pb.min(), 3),
               "pb_max_w": rounded(pb.max(), 3)}, \
        f"MSEE-FTrj's jamming power spans {pb.min():.2f} to {pb.max():.2f} W (std/mean {cv:.2f})"
