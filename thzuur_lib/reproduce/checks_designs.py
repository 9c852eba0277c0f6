"""The checks of the claims about the designs themselves: paths (Fig. 3), speeds (Fig. 5),
powers and schedule (Fig. 6).

Each ``check(results)`` returns ``(verdict, numbers, note)``, or ``None``
when ``results`` lacks the runs it reads; a claim about several schemes
judges each with its own rule and keeps the weakest verdict.  The measures
the rules use (:func:`mean_acceleration`, :func:`share_nearer_bs`,
:func:`hover_then_race`, :func:`start_stretch`) are public so that the
results chapter can quote the same numbers.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from . import results as rs
from .checks_setup import on_joint_and_masr, on_setup
from .claim_registry import claim
from .verdicts import (FAILS, HOLDS, JOINT, PARTLY, above, all_hold, have, parts, per_scheme,
                       rel_change, rounded, weakest)

#: The MSEE designs that optimise the path (MSEE-FTrj flies the initial one)
TRAJ = ("msee-mi", "msee-seq", "msee-fpow")
#: "Hovers": slower than this share of v_max; "races": at least this share of v_max
HOVER, RACE = 0.10, 0.90

__all__ = ["TRAJ", "HOVER", "RACE", "mean_acceleration", "share_nearer_bs", "hover_then_race",
           "start_stretch"]


def mean_acceleration(r) -> float:
    """Mean acceleration magnitude ||v[n+1] - v[n]|| / dt (m/s^2) of a run's design."""
    v = rs.design_array(r, "v")
    return float(np.linalg.norm(np.diff(v, axis=0), axis=1).mean() / float(rs.param(r, "dt")))


def share_nearer_bs(r) -> float:
    """Share of the slots in which the relay is nearer the BS than every user."""
    q, ue = rs.design_array(r, "q"), rs.users(r)
    d_bs = np.linalg.norm(q - np.asarray(rs.param(r, "q_b"), dtype=float), axis=1)
    d_ue = np.linalg.norm(q[:, None, :] - ue[None, :, :], axis=2).min(axis=1)
    return float((d_bs < d_ue).mean())


def _stretches(user) -> list:
    """``[(user, first slot, last slot + 1), ...]``: the runs of one scheduled user (0: none)."""
    out, start = [], 0
    for n in range(1, len(user) + 1):
        if n == len(user) or user[n] != user[start]:
            if user[start] > 0:
                out.append((int(user[start]), start, n))
            start = n
    return out


def _scheduled(r) -> np.ndarray:
    """The scheduled user of each slot, 1..K (0: nobody)."""
    zeta = rs.design_array(r, "zeta")
    return np.where(zeta.max(axis=1) > 0.5, zeta.argmax(axis=1) + 1, 0)


def hover_then_race(r) -> dict:
    """How a design flies while it relays: the slowest speed (m/s) in each stretch of one
    scheduled user between the first and the last stretch, and the top speed after the
    last of those stretches."""
    speed, vmax = rs.speeds(r), float(rs.param(r, "v_max"))
    inner = _stretches(_scheduled(r))[1:-1]
    slowest = [float(speed[a:b].min()) for _, a, b in inner]
    after = inner[-1][2] if inner else 0
    return {"slowest_per_stretch_mps": [rounded(x, 2) for x in slowest],
            "users": [u for u, _, _ in inner], "v_max": vmax,
            "top_after_mps": rounded(float(speed[after:].max()), 2)}


def start_stretch(r) -> dict | None:
    """The user nearest the relay's start and the first stretch of slots that serve it.

    Returns ``user`` (1..K), the distances at the start (m), whether it is
    scheduled first, and at the first and last slot of its first stretch its
    power ``pk`` (W), the jamming power ``pb`` (W) and the relay's distance to
    the BS (m); None for a design that never schedules that user.
    """
    q, ue = rs.design_array(r, "q"), rs.users(r)
    qb = np.asarray(rs.param(r, "q_b"), dtype=float)
    k = int(np.argmin(np.linalg.norm(ue - q[0], axis=1)))
    user = _scheduled(r)
    mine = [(a, b) for u, a, b in _stretches(user) if u == k + 1]
    if not mine:
        return None
    a, b = mine[0]
    pk, pb = rs.design_array(r, "pk")[:, k], rs.design_array(r, "pb")
    d_bs = np.linalg.norm(q - qb, axis=1)
    return {"user": k + 1, "d_user_m": float(np.linalg.norm(ue[k] - q[0])), "d_bs_m": float(d_bs[0]),
            "first": bool(a == int(np.flatnonzero(user > 0)[0])), "slots": (a, b),
            "pk": (float(pk[a]), float(pk[b - 1])), "pb": (float(pb[a]), float(pb[b - 1])),
            "pb_mean": float(pb.mean()), "pk_max": float(rs.param(r, "pk_max")),
            "d_bs": (float(d_bs[a]), float(d_bs[b - 1]))}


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


def _panels(res) -> dict:
    """``{T: {scheme: run}}`` of Fig. 3."""
    out: dict = {}
    for lab, r in res.get("fig3", []):
        out.setdefault(float(lab["T"]), {})[lab["scheme"]] = r
    return out


@claim("fig3-smoother", text="At T = 10 s the MSEE trajectories are smoother than MASR-Seq's.",
       rule="each of MSEE-MI, MSEE-Seq and MSEE-FPow (MSEE-FTrj flies the initial circle): holds "
            "if its mean acceleration magnitude is below MASR-Seq's by more than the noise; the "
            "weakest scheme decides")
def f3_smooth(res):
    d = _panels(res).get(10.0, {})
    if not have(d, (*JOINT, "masr-seq")):
        d = rs.default_setup(res)
    names = [s for s in TRAJ if s in d]
    if "masr-seq" not in d or not have(d, JOINT):
        return None
    top = mean_acceleration(d["masr-seq"])

    def judge(r):
        a = mean_acceleration(r)
        return above(rel_change(a, top)), {"mean_acceleration_mps2": rounded(a, 3)}
    v, out = per_scheme(d, names, judge)
    return v, {"masr_seq_mean_acceleration_mps2": rounded(top, 3), **out}, \
        "mean acceleration magnitude " + ", ".join(
            f"{s} {o['mean_acceleration_mps2']:.1f} ({o['verdict']})" for s, o in out.items()) \
        + f", MASR-Seq {top:.1f} m/s^2"


@claim("fig3-near-bs", text="The MSEE paths stay not too far from the BS, rather than flying to "
                            "the users.",
       rule="for MSEE-MI and MSEE-Seq (the designs that trade the users' power against the "
            "path, as the paper's sentence does) in every panel: holds if the relay is nearer "
            "the BS than every user in more than half of the slots; the weakest scheme and "
            "panel decide (MSEE-FPow, with fixed powers, is reported, not judged)")
def f3_near_bs(res):
    panels = _panels(res)
    got = {f"{s} T={T:g}": share_nearer_bs(d[s]) for T, d in sorted(panels.items())
           for s in JOINT if s in d}
    if not got:
        return None
    out = {k: {"verdict": HOLDS if x > 0.5 else FAILS, "share_nearer_bs": rounded(x, 3)}
           for k, x in got.items()}
    aside = {f"msee-fpow T={T:g}": rounded(share_nearer_bs(d["msee-fpow"]), 3)
             for T, d in sorted(panels.items()) if "msee-fpow" in d}
    return weakest(o["verdict"] for o in out.values()), {**out, "not_judged": aside}, \
        "share of the slots nearer the BS than every user: " + ", ".join(
            f"{k} {100 * o['share_nearer_bs']:.0f} %" for k, o in out.items()) + (
            "; not judged: " + ", ".join(f"{k} {100 * x:.0f} %" for k, x in aside.items())
            if aside else "")


# -------------------------------------------------------------------- Fig. 5
def _split(r, t_split=2.0):
    """The speeds of the first ``t_split`` seconds and of the rest (m/s)."""
    s = rs.speeds(r)
    n = max(1, min(len(s) - 1, int(round(t_split / float(rs.param(r, "dt"))))))
    return s[:n], s[n:]


@claim("fig5-fast-start", text="The trajectory-optimising schemes start fast and then slow down.",
       rule="each of MSEE-MI, MSEE-Seq and MSEE-FPow: holds if its mean speed in the first 2 s is "
            "above its mean speed afterwards by more than the noise; the weakest scheme decides")
def f5_fast_start(res):
    d = rs.default_setup(res)
    names = [s for s in TRAJ if s in d]
    if not names:
        return None

    def judge(r):
        a, b = (float(x.mean()) for x in _split(r))
        return above(rel_change(b, a)), {"mean_speed_first_2s": rounded(a, 3),
                                         "mean_speed_after_2s": rounded(b, 3)}
    v, out = per_scheme(d, names, judge)
    return v, out, "; ".join(f"{s}: {o['mean_speed_first_2s']:.1f} m/s in the first 2 s, "
                             f"{o['mean_speed_after_2s']:.1f} m/s after ({o['verdict']})"
                             for s, o in out.items())


@claim("fig5-steady-speed", text="The MSEE designs keep a steadier speed than MASR-Seq.",
       rule="each joint design: holds if its speed std after 2 s is below MASR-Seq's by more than "
            "the noise; the weaker decides")
@on_joint_and_masr(lambda r: float(_split(r)[1].std()))
def f5_steady(sd):
    out = {s: {"verdict": above(rel_change(sd[s], sd["masr-seq"])),
               "speed_std_after_2s_mps": rounded(sd[s], 3)} for s in JOINT}
    return weakest(o["verdict"] for o in out.values()), \
        {"masr_seq_speed_std_after_2s_mps": rounded(sd["masr-seq"], 3), **out}, \
        "speed std after 2 s " + ", ".join(f"{s} {x:.2f}" for s, x in sd.items()) + " m/s"


@claim("fig5-ftrj-is-initial", text="MSEE-FTrj flies the initial velocity profile.",
       rule="holds if its speeds equal the initial design's")
@on_setup("initial", "msee-ftrj")
def f5_ftrj(d):
    dev = float(np.max(np.abs(rs.speeds(d["msee-ftrj"]) - rs.speeds(d["initial"]))))
    return HOLDS if dev <= 1e-6 else FAILS, {"max_speed_difference_mps": dev}, \
        f"largest speed difference {dev:.2g} m/s"


@claim("fig5-masr-hover-race", text="MASR-Seq's speed is minimal while it relays for the "
                                    "scheduled user, then changes drastically to finish the "
                                    "mission in time.",
       rule="two parts: in every stretch of one scheduled user between the first and the last, "
            "MASR-Seq slows below 10 % of v_max; after the last of them it reaches 90 % of v_max "
            "or more. Holds if both, partly if one")
@on_setup("masr-seq")
def f5_hover_race(d):
    h = hover_then_race(d["masr-seq"])
    vmax = h["v_max"]
    hovers = bool(h["slowest_per_stretch_mps"]) and all(
        x < HOVER * vmax for x in h["slowest_per_stretch_mps"])
    races = h["top_after_mps"] >= RACE * vmax
    slow = ", ".join(f"UE{u} {x:.1f}" for u, x in zip(h["users"], h["slowest_per_stretch_mps"]))
    return parts([hovers, races]), {**h, "hovers": hovers, "races": races}, \
        f"slowest speed while serving {slow or 'nobody'} m/s (hover: below {HOVER * vmax:.1f}); " \
        f"then up to {h['top_after_mps']:.1f} m/s (v_max {vmax:g})"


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
        return v, out, "; ".join(f"{s}: {got[s][2]} ({out[s]['verdict']})" for s in names)
    return check


@claim("fig6-peak-power", text="Scheduled users other than UE 5 transmit at their peak power.",
       rule="each joint design: holds if at least 90 % of those users' scheduled slots are at "
            "95 % of p_k^max or more, partly at 50 %; the weaker decides")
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
       rule="each joint design: holds if its time average is within 10 % of p_u^ave and its std "
            "below 0.5 p_u^ave, partly if only the average is; the weaker decides")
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
       rule="each joint design: holds if the slot counts of its users differ by more than one")
@_per_joint
def f6_unequal(r):
    c = (rs.design_array(r, "zeta") > 0.5).sum(axis=0).astype(int).tolist()
    return all_hold([max(c) - min(c) > 1]), {"slots_per_user": c}, f"slots per user {c}"


@claim("fig6-ftrj-constant-jamming", text="Under MSEE-FTrj the BS jams at a constant power.",
       rule="holds if std/mean of p_b is at most 5 %, partly at most 25 %")
@on_setup("msee-ftrj")
def f6_ftrj_jam(d):
    pb = rs.design_array(d["msee-ftrj"], "pb")
    cv = float(pb.std() / max(pb.mean(), 1e-12))
    v = HOLDS if cv <= 0.05 else PARTLY if cv <= 0.25 else FAILS
    return v, {"pb_std_over_mean": rounded(cv, 3), "pb_min_w": rounded(pb.min(), 3),
               "pb_max_w": rounded(pb.max(), 3)}, \
        f"MSEE-FTrj's jamming power spans {pb.min():.2f} to {pb.max():.2f} W (std/mean {cv:.2f})"


@claim("fig6-ue5-start", text="Initially the relay is very close to UE5 and far from the BS; UE5 "
                              "is scheduled first, the BS jams at high power and UE5 keeps a low "
                              "power.",
       rule="each joint design, on the user nearest the start (UE5 on the paper's drop), three "
            "parts: the start is at most half as far from it as from the BS; it is the first "
            "user scheduled; in its first slot p_b is above its mission mean and its power below "
            "half of p_k^max. Holds if all three, partly if some; the weaker design decides")
@_per_joint
def f6_ue5_start(r):
    st = start_stretch(r)
    if st is None:
        return FAILS, {"user": None}, "the user nearest the start is never scheduled"
    a = st["slots"][0]
    close = st["d_user_m"] <= 0.5 * st["d_bs_m"]
    loud = st["pb"][0] > st["pb_mean"] and st["pk"][0] < 0.5 * st["pk_max"]
    return parts([close, st["first"], loud]), {
        "user": st["user"], "start_to_user_m": rounded(st["d_user_m"], 2),
        "start_to_bs_m": rounded(st["d_bs_m"], 2), "scheduled_first": st["first"],
        "first_slot": a, "pb_w": rounded(st["pb"][0], 3), "pb_mean_w": rounded(st["pb_mean"], 3),
        "pk_w": rounded(st["pk"][0], 3)}, \
        (f"UE{st['user']} {st['d_user_m']:.1f} m from the start (BS {st['d_bs_m']:.1f} m), "
         + ("scheduled first" if st["first"] else "not scheduled first")
         + f"; p_b {st['pb'][0]:.2f} W (mean {st['pb_mean']:.2f}), p_k {st['pk'][0]:.2f} W")


@claim("fig6-ue5-rises", text="Then UE5 raises its power as the relay heads to the BS, and the BS "
                              "lowers its jamming.",
       rule="each joint design, over the first stretch of slots that serve the user nearest the "
            "start (it must be the first user scheduled), three parts: its power ends above its "
            "start, the relay's distance to the BS ends below it, p_b ends below it, each by more "
            "than the noise. Holds if all three, partly if some; the weaker design decides")
@_per_joint
def f6_ue5_rises(r):
    st = start_stretch(r)
    if st is None or not st["first"] or st["slots"][1] - st["slots"][0] < 2:
        return FAILS, {"user": None if st is None else st["user"]}, \
            "no first stretch of the user nearest the start"
    pk, pb, dbs = st["pk"], st["pb"], st["d_bs"]
    oks = [above(rel_change(pk[0], pk[1])) == HOLDS, above(rel_change(dbs[1], dbs[0])) == HOLDS,
           above(rel_change(pb[1], pb[0])) == HOLDS]
    a, b = st["slots"]
    return parts(oks), {"user": st["user"], "slots": [a, b],
                        "pk_w": [rounded(x, 3) for x in pk], "pb_w": [rounded(x, 3) for x in pb],
                        "d_bs_m": [rounded(x, 2) for x in dbs]}, \
        (f"over slots {a + 1} to {b}: UE{st['user']}'s power {pk[0]:.2f} -> {pk[1]:.2f} W, "
         f"distance to the BS {dbs[0]:.1f} -> {dbs[1]:.1f} m, p_b {pb[0]:.2f} -> {pb[1]:.2f} W")
