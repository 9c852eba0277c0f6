"""The checks of the claims about the default setup's convergence: Figs. 2 and 4.

Each ``check(results)`` returns ``(verdict, numbers, note)``, or ``None``
when ``results`` lacks the runs it reads.  Runs are read through
:mod:`~thzuur_lib.reproduce.results`.  Each check carries its claim's
words (:func:`~thzuur_lib.reproduce.claim_registry.claim`); a claim about
several schemes judges each with its own rule and keeps the weakest verdict
(:func:`~thzuur_lib.reproduce.verdicts.per_scheme`).  The decorators here
(:func:`on_setup`, :func:`on_joint_and_masr`) serve
:mod:`~thzuur_lib.reproduce.checks_designs` too.
"""
from __future__ import annotations

import functools

from . import results as rs
from .claim_registry import claim
from .experiments import PAPER_VALUES
from .summary import gain_pct
from .verdicts import (BENCH, FAILS, HOLDS, JOINT, MSEE_OPT, NOISE, PARTLY, above, close_to,
                       have, per_scheme, rel_change, rounded, significantly_above,
                       slightly_above, steps_against, weakest)

_ITERS = PAPER_VALUES["iterations"]


def on_setup(*needs):
    """A decorator: ``check(d)`` on the default setup ``d``, None unless it has all of ``needs``."""
    def deco(check):
        @functools.wraps(check)
        def wrapped(res):
            d = rs.default_setup(res)
            return check(d) if have(d, needs) else None
        return wrapped
    return deco


def on_joint_and_masr(value):
    """A decorator: ``check(m)`` on ``m = {scheme: value(run)}`` of MSEE-MI, MSEE-Seq and
    MASR-Seq in the default setup, None unless it has all three."""
    trio = (*JOINT, "masr-seq")

    def deco(check):
        @on_setup(*trio)
        @functools.wraps(check)
        def wrapped(d):
            return check({s: value(d[s]) for s in trio})
        return wrapped
    return deco


def _listing(numbers: dict, fmt) -> str:
    """``"msee-mi 1.2 (holds), msee-seq ..."``: each scheme's number and verdict."""
    return ", ".join(f"{s} {fmt(o)} ({o['verdict']})" for s, o in numbers.items())


# -------------------------------------------------------------------- Fig. 2
@claim("fig2-iterations", text="MSEE-MI converges in fewer iterations than MSEE-Seq (12 against "
                               "29 in the paper).",
       rule="holds if MSEE-MI's iteration count is below MSEE-Seq's")
@on_setup(*JOINT)
def f2_iter(d):
    mi, seq = rs.iterations(d["msee-mi"]), rs.iterations(d["msee-seq"])
    paper = [_ITERS["msee-mi"], _ITERS["msee-seq"]]
    return HOLDS if mi < seq else FAILS, \
        {"iterations_msee_mi": mi, "iterations_msee_seq": seq, "paper": paper}, \
        f"MSEE-MI {mi} against MSEE-Seq {seq} iterations (paper {paper[0]} against {paper[1]})"


@claim("fig2-mi-above-seq", text="MSEE-MI ends slightly above MSEE-Seq.",
       rule="holds if MSEE-MI is above MSEE-Seq by more than the noise (0.5 %) and at most 5 %; "
            "partly if above by more than 5 %; does not hold within the noise or below")
@on_setup(*JOINT)
def f2_mi_above(d):
    mi, seq = rs.msee(d["msee-mi"]), rs.msee(d["msee-seq"])
    rel = rel_change(seq, mi)
    return slightly_above(rel), {"msee_mi": rounded(mi), "msee_seq": rounded(seq),
                                 "mi_over_seq_pct": rounded(100 * rel, 3)}, \
        f"MSEE-MI ends {100 * rel:+.2f} % from MSEE-Seq (noise: +-{100 * NOISE:.1f} %)"


def gain_claim(schemes):
    """A check that the gain of each of ``schemes`` over the initial design is about the paper's."""
    paper = {s: PAPER_VALUES["gain_pct"][s] for s in schemes}

    @on_setup("initial", *schemes)
    def check(d):
        def judge(s):
            g = gain_pct(d[s], d["initial"])
            return close_to(g, paper[s]), {"gain_pct": rounded(g, 2), "paper_pct": paper[s]}
        v, out = per_scheme({s: s for s in schemes}, schemes, judge)
        return v, out, ", ".join(f"{s} {o['gain_pct']:+.1f} % (paper {o['paper_pct']:+.1f} %)"
                                 for s, o in out.items())
    return check


f2_joint_gain = claim(
    "fig2-joint-gain", text="MSEE-MI and MSEE-Seq both gain about 52.1 % over the initial design.",
    rule="holds if each gain is within 20 % of 52.1 % (41.7 to 62.5 %); does not hold "
         "otherwise")(gain_claim(JOINT))

f2_bench_gain = claim(
    "fig2-benchmark-gain", text="MSEE-FPow gains about 19.7 % and MSEE-FTrj about 10.6 %.",
    rule="holds if each gain is within 20 % of the paper's; does not hold "
         "otherwise")(gain_claim(BENCH))


@claim("fig2-benchmarks-below", text="MSEE-FTrj and MSEE-FPow end significantly below MSEE-MI and "
                                     "MSEE-Seq.",
       rule="each benchmark against the worse joint design: holds if that design is more than "
            "5 % above it, partly if above by more than the noise only; the weaker benchmark "
            "decides")
@on_setup(*JOINT, *BENCH)
def f2_bench_below(d):
    low_j = min(rs.msee(d[s]) for s in JOINT)

    def judge(r):
        rel = rel_change(rs.msee(r), low_j)
        return significantly_above(rel), {"msee": rounded(rs.msee(r)),
                                          "worse_joint_above_pct": rounded(100 * rel, 2)}
    v, out = per_scheme(d, BENCH, judge)
    return v, {"worst_joint": rounded(low_j), **out}, \
        "the worse joint design ends above " + _listing(
            out, lambda o: f"by {o['worse_joint_above_pct']:.1f} %")


@claim("fig2-benchmarks-fast", text="MSEE-FTrj and MSEE-FPow converge quickly.",
       rule="each benchmark: holds if it needs fewer iterations than both joint designs, partly "
            "if fewer than one of them; the weaker benchmark decides")
@on_setup(*JOINT, *BENCH)
def f2_bench_fast(d):
    it = {s: rs.iterations(d[s]) for s in (*JOINT, *BENCH)}

    def judge(r):
        n = rs.iterations(r)
        fewer = sum(n < it[s] for s in JOINT)
        return (HOLDS if fewer == len(JOINT) else PARTLY if fewer else FAILS), {"iterations": n}
    v, out = per_scheme(d, BENCH, judge)
    return v, {"iterations": it, **out}, \
        ", ".join(f"{s} {n}" for s, n in it.items()) + " iterations"


# -------------------------------------------------------------------- Fig. 4
@claim("fig4-monotone", text="For the MSEE schemes MASR does not decrease and AFPC does not "
                             "increase over iterations.",
       rule="each MSEE scheme: holds if no step moves against the trend by more than 0.5 %; "
            "partly if some do but the end points follow it; the weakest scheme decides")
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
                             f"{o['afpc_steps_up']} AFPC step(s) up ({o['verdict']})"
                             for s, o in out.items())


def _against_masr(value, rel, rule, key, unit):
    """A check on ``m = {scheme: value(run)}`` that judges each joint design ``j`` with
    ``rule(rel(m["masr-seq"], m[j]))``; the weaker joint design decides."""
    @on_joint_and_masr(value)
    def check(m):
        out = {s: {"verdict": rule(rel(m["masr-seq"], m[s])),
                   key: rounded(100 * rel(m["masr-seq"], m[s]), 2)} for s in JOINT}
        return weakest(o["verdict"] for o in out.values()), \
            {"values": {s: rounded(x, 4) for s, x in m.items()}, **out}, \
            f"{unit.split()[1]} " + ", ".join(f"{s} {x:.4g}" for s, x in m.items()) + \
            f" {unit.split()[0]}; " + \
            _listing(out, lambda o: f"{o[key]:+.2f} %")
    return check


def _masr_seq_above(masr_seq, j):
    return rel_change(j, masr_seq)


#: The claims that set MASR-Seq against each joint design: (id, text, rule, value of a run,
#: relative difference, its verdict, the key of that difference in the numbers, "unit name")
_VS_MASR_SEQ = (
    ("fig4-masr-top", "MASR-Seq reaches a slightly higher MASR than MSEE-MI and MSEE-Seq.",
     "each joint design: holds if MASR-Seq's MASR is above it by more than the noise and at most "
     "5 %, partly if above by more than 5 %; the weaker comparison decides",
     rs.masr, _masr_seq_above, slightly_above, "masr_seq_above_pct", "bps/Hz MASR"),
    ("fig4-masr-afpc", "MASR-Seq pays for it with a significantly higher AFPC.",
     "each joint design: holds if MASR-Seq's AFPC is above it by more than 5 %, partly if above "
     "by more than the noise only; the weaker comparison decides",
     rs.afpc, _masr_seq_above, significantly_above, "masr_seq_above_pct", "W AFPC"),
    ("fig4-masr-msee", "MASR-Seq's MSEE (43.13 Mbit/J in the paper) stays below the joint MSEE "
                       "designs'.",
     "holds if each joint design's MSEE is above MASR-Seq's by more than the noise",
     rs.msee, rel_change, above, "joint_above_masr_seq_pct", "Mbit/J MSEE"),
)
for _id, _text, _rule, *_how in _VS_MASR_SEQ:
    claim(_id, text=_text, rule=_rule)(_against_masr(*_how))


def fall_then_rise(a) -> tuple:
    """``(verdict, i)`` of "first decreases down to some level, then increases until the end".

    ``i`` is the lowest point that lies more than NOISE below an earlier point
    (a fall); HOLDS if the last point is more than NOISE above it (a rise to the
    end), PARTLY if the curve falls but does not rise again, FAILS if it never
    falls.  ``i`` is None without a fall.
    """
    a = [float(x) for x in a]
    falls = [j for j in range(1, len(a)) if max(a[:j]) - a[j] > NOISE * max(a[:j])]
    if not falls:
        return FAILS, None
    i = min(falls, key=lambda j: a[j])
    return (HOLDS if a[-1] - a[i] > NOISE * a[i] else PARTLY), i


@claim("fig4-masr-dip", text="MASR-Seq's AFPC first decreases down to some level, then increases "
                             "until convergence.",
       rule="holds if the AFPC falls by more than the noise below an earlier value and then ends "
            "more than the noise above that low point; partly if it falls but does not rise "
            "again")
@on_setup("masr-seq", "initial")
def f4_dip(d):
    a = [rs.afpc(d["initial"])] + rs.record_series(d["masr-seq"], "afpc")
    v, i = fall_then_rise(a)
    low = None if i is None else a[i]
    note = (f"AFPC {a[0]:.1f} W at the start, " +
            ("no fall beyond the noise" if i is None else
             f"{max(a[:i]):.1f} W at its highest before the fall, {low:.1f} W at iteration {i}")
            + f", {a[-1]:.1f} W at the end")
    return v, {"afpc_start_w": rounded(a[0], 2), "afpc_low_w": rounded(low, 2),
               "low_at_iteration": i, "afpc_final_w": rounded(a[-1], 2),
               "afpc_w": [rounded(x, 2) for x in a], "iterations": len(a) - 1}, note


@claim("fig4-masr-iterations", text="MASR-Seq converges in 36 iterations.",
       rule="holds if its iteration count is within 20 % of 36 (29 to 43); does not hold otherwise")
@on_setup("masr-seq")
def f4_iter(d):
    n, paper = rs.iterations(d["masr-seq"]), _ITERS["masr-seq"]
    return close_to(n, paper), {"iterations": n, "paper": paper}, \
        f"MASR-Seq {n} iterations (paper {paper})"
