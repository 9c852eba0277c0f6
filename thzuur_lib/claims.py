"""The claims Section IV of the paper makes about Figs. 2 to 10, checked on our runs.

Each claim is one sentence of the paper's discussion turned into a rule
that reads the runs of one figure and returns a verdict: ``"holds"``,
``"partly"`` or ``"does not hold"``, with the numbers that decide it.
Everything here is a pure function of the run dicts that
:func:`thzuur_lib.reproduce.reproduce` collects (``results``: figure name ->
list of ``(labels, run)``), so the verdicts change whenever the data do and
can be tested on hand-made runs.

Two tolerances make the paper's words ("about", "slightly", "monotonically")
precise:

* :data:`NOISE` (relative, 0.5 %): a change smaller than this is solver
  noise, not a trend (MSEE wobbles by about 0.35 % across a sweep where
  nothing changes).
* :data:`ABOUT` (relative, 20 %): "about x" holds when our number is within
  20 % of x, and is ``"partly"`` within :data:`ABOUT_PARTLY` (50 %).

A claim whose figure has no runs in ``results`` (for instance the T sweep
under the second reading of C3, which the build does not run) is left out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["NOISE", "ABOUT", "ABOUT_PARTLY", "VERDICTS", "Claim", "CLAIMS", "evaluate_claims",
           "claims_table"]

NOISE = 0.005
ABOUT = 0.20
ABOUT_PARTLY = 0.50
VERDICTS = ("holds", "partly", "does not hold")
HOLDS, PARTLY, FAILS = VERDICTS

JOINT = ("msee-mi", "msee-seq")
BENCH = ("msee-ftrj", "msee-fpow")
MSEE_OPT = ("msee-mi", "msee-seq", "msee-ftrj", "msee-fpow")


@dataclass(frozen=True)
class Claim:
    """One claim of Section IV: ``check(results)`` -> ``(verdict, numbers, note)`` or None."""

    id: str
    figure: str
    text: str
    rule: str
    check: Callable[[dict], tuple | None]


# ------------------------------------------------------------------ helpers
def _msee(r) -> float:
    return float(r["msee_mbit_per_joule"])


def _iters(r) -> int:
    return max(len(r.get("msee_history", [])) - 1, 0)


def _default(results: dict) -> dict:
    """{scheme: run} of the default setup (Figs. 4, 5, 6 and 2 share it)."""
    for fig in ("fig4", "fig5", "fig6", "fig2"):
        if results.get(fig):
            out = {}
            for fig2 in ("fig2", "fig4", "fig5", "fig6"):
                for lab, r in results.get(fig2, []):
                    out.setdefault(lab["scheme"], r)
            return out
    return {}


def _sweep(results: dict, fig: str, x: str) -> dict:
    """{scheme: [(x, run), ...] sorted by x} of a sweep figure."""
    out: dict = {}
    for lab, r in results.get(fig, []):
        out.setdefault(lab["scheme"], []).append((float(lab[x]), r))
    return {s: sorted(v, key=lambda t: t[0]) for s, v in out.items()}


def _have(d: dict, names) -> bool:
    return all(n in d for n in names)


def _close(ours: float, paper: float) -> str:
    rel = abs(ours - paper) / abs(paper)
    return HOLDS if rel <= ABOUT else PARTLY if rel <= ABOUT_PARTLY else FAILS


def _worst(verdicts) -> str:
    verdicts = list(verdicts)
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    if all(v == FAILS for v in verdicts):
        return FAILS
    return PARTLY


def _r(x, nd=4):
    return None if x is None or not math.isfinite(float(x)) else round(float(x), nd)


def _steps_against(ys, direction: int) -> int:
    """Steps of ``ys`` that move against ``direction`` (+1 up, -1 down) by more than NOISE."""
    ys = [float(y) for y in ys]
    return sum(1 for a, b in zip(ys, ys[1:])
               if direction * (b - a) < -NOISE * max(abs(a), 1e-12))


def _gain(r, init) -> float:
    return 100.0 * (_msee(r) / _msee(init) - 1.0)


# -------------------------------------------------------------------- Fig. 2
def _f2_iter(res):
    d = _default(res)
    if not _have(d, JOINT):
        return None
    mi, seq = _iters(d["msee-mi"]), _iters(d["msee-seq"])
    v = HOLDS if mi < seq else FAILS
    return v, {"iterations_msee_mi": mi, "iterations_msee_seq": seq, "paper": [12, 29]}, \
        f"MSEE-MI {mi} against MSEE-Seq {seq} iterations (paper 12 against 29)"


def _f2_mi_above(res):
    d = _default(res)
    if not _have(d, JOINT):
        return None
    mi, seq = _msee(d["msee-mi"]), _msee(d["msee-seq"])
    rel = mi / seq - 1.0
    v = HOLDS if rel > 0 else PARTLY if rel >= -NOISE else FAILS
    return v, {"msee_mi": _r(mi), "msee_seq": _r(seq), "mi_over_seq_pct": _r(100 * rel, 3)}, \
        f"MSEE-MI ends {100 * rel:+.2f} % from MSEE-Seq"


def _gain_claim(schemes, paper):
    def check(res):
        d = _default(res)
        if not _have(d, ("initial", *schemes)):
            return None
        gains = {s: _gain(d[s], d["initial"]) for s in schemes}
        v = _worst(_close(gains[s], paper[s]) for s in schemes)
        note = ", ".join(f"{s} {gains[s]:+.1f} % (paper {paper[s]:+.1f} %)" for s in schemes)
        return v, {"gain_pct": {s: _r(g, 2) for s, g in gains.items()}, "paper_pct": paper}, note
    return check


def _f2_bench_below(res):
    d = _default(res)
    if not _have(d, (*JOINT, *BENCH)):
        return None
    top_b = max(_msee(d[s]) for s in BENCH)
    low_j = min(_msee(d[s]) for s in JOINT)
    gap = 1.0 - top_b / low_j
    v = HOLDS if gap > 0.05 else PARTLY if gap > 0 else FAILS
    return v, {"best_benchmark": _r(top_b), "worst_joint": _r(low_j), "gap_pct": _r(100 * gap, 2)}, \
        f"the better benchmark ends {100 * gap:.1f} % below the worse joint design"


def _f2_bench_fast(res):
    d = _default(res)
    if not _have(d, (*JOINT, *BENCH)):
        return None
    it = {s: _iters(d[s]) for s in (*JOINT, *BENCH)}
    slow_b, fast_j = max(it[s] for s in BENCH), min(it[s] for s in JOINT)
    v = (HOLDS if slow_b < fast_j else
         PARTLY if all(it[s] < it["msee-seq"] for s in BENCH) else FAILS)
    return v, {"iterations": it}, ", ".join(f"{s} {n}" for s, n in it.items()) + " iterations"


# -------------------------------------------------------------------- Fig. 3
def _f3_start(res):
    items = [(lab, r) for lab, r in res.get("fig3", []) if lab["scheme"] == "initial"]
    if not items:
        return None
    paths, ok = {}, []
    for lab, r in items:
        T = float(lab["T"])
        meta = r.get("design_meta", {})
        path = meta.get("path", "?")
        t_cir = float(meta.get("T_min_circle_s", math.nan))
        paths[f"{T:g}"] = path
        ok.append(path == ("piriform" if T < t_cir else "circle"))
    t_cir = float(items[0][1].get("design_meta", {}).get("T_min_circle_s", math.nan))
    need7 = paths.get("7")
    v = HOLDS if all(ok) and (need7 in (None, "piriform")) else FAILS
    return v, {"path_by_T": paths, "T_min_circle_s": _r(t_cir, 3)}, \
        f"start path by T: {paths}; the circle needs T >= {t_cir:.2f} s"


def _roughness(r) -> float:
    """Mean acceleration magnitude ||v[n+1] - v[n]|| / dt (m/s^2) of a run's design."""
    v = np.asarray(r["design"]["v"], dtype=float)
    dt = float(r["params"]["dt"])
    return float(np.linalg.norm(np.diff(v, axis=0), axis=1).mean() / dt)


def _f3_smooth(res):
    d = {}
    for lab, r in res.get("fig3", []):
        if float(lab["T"]) == 10.0:
            d[lab["scheme"]] = r
    if not _have(d, (*JOINT, "masr-seq")):
        d = _default(res)
    if not _have(d, (*JOINT, "masr-seq")):
        return None
    acc = {s: _roughness(d[s]) for s in (*JOINT, "masr-seq")}
    below = [acc[s] < acc["masr-seq"] for s in JOINT]
    v = HOLDS if all(below) else PARTLY if any(below) else FAILS
    return v, {"mean_acceleration_mps2": {s: _r(a, 3) for s, a in acc.items()}}, \
        "mean acceleration magnitude " + ", ".join(f"{s} {a:.2f}" for s, a in acc.items()) + " m/s^2"


# -------------------------------------------------------------------- Fig. 4
def _series(r, key):
    return [float(rec[key]) for rec in r.get("records", [])]


def _f4_monotone(res):
    d = _default(res)
    names = [s for s in MSEE_OPT if s in d]
    if not names or "initial" not in d:
        return None
    init = d["initial"]
    out, verdicts = {}, []
    for s in names:
        masr = [float(init["masr_bps_per_hz"])] + _series(d[s], "masr")
        afpc = [float(init["afpc_w"])] + _series(d[s], "afpc")
        bad_m, bad_a = _steps_against(masr, +1), _steps_against(afpc, -1)
        out[s] = {"masr_steps_down": bad_m, "afpc_steps_up": bad_a,
                  "masr_first_last": [_r(masr[0]), _r(masr[-1])],
                  "afpc_first_last": [_r(afpc[0], 2), _r(afpc[-1], 2)]}
        if bad_m == 0 and bad_a == 0:
            verdicts.append(HOLDS)
        elif masr[-1] >= masr[0] * (1 - NOISE) and afpc[-1] <= afpc[0] * (1 + NOISE):
            verdicts.append(PARTLY)
        else:
            verdicts.append(FAILS)
    note = "; ".join(f"{s}: {o['masr_steps_down']} MASR step(s) down, {o['afpc_steps_up']} "
                     "AFPC step(s) up" for s, o in out.items())
    return _worst(verdicts), out, note


def _f4_masr_top(res):
    d = _default(res)
    if not _have(d, (*JOINT, "masr-seq")):
        return None
    m = {s: float(d[s]["masr_bps_per_hz"]) for s in (*JOINT, "masr-seq")}
    best = max(m[s] for s in JOINT)
    v = HOLDS if m["masr-seq"] >= best else PARTLY if m["masr-seq"] >= best * (1 - NOISE) else FAILS
    return v, {"masr_bps_per_hz": {s: _r(x) for s, x in m.items()}}, \
        "MASR " + ", ".join(f"{s} {x:.3f}" for s, x in m.items()) + " bps/Hz"


def _f4_afpc(res):
    d = _default(res)
    if not _have(d, (*JOINT, "masr-seq")):
        return None
    a = {s: float(d[s]["afpc_w"]) for s in (*JOINT, "masr-seq")}
    top = max(a[s] for s in JOINT)
    v = HOLDS if a["masr-seq"] > 1.05 * top else PARTLY if a["masr-seq"] > top else FAILS
    return v, {"afpc_w": {s: _r(x, 2) for s, x in a.items()}}, \
        "AFPC " + ", ".join(f"{s} {x:.1f}" for s, x in a.items()) + " W"


def _f4_msee(res):
    d = _default(res)
    if not _have(d, (*JOINT, "masr-seq")):
        return None
    m = {s: _msee(d[s]) for s in (*JOINT, "masr-seq")}
    v = HOLDS if m["masr-seq"] < min(m[s] for s in JOINT) else FAILS
    return v, {"msee_mbit_per_joule": {s: _r(x, 3) for s, x in m.items()}, "paper_masr_seq": 43.13}, \
        f"MASR-Seq {m['masr-seq']:.2f} Mbit/J (paper 43.13) against " + \
        ", ".join(f"{s} {m[s]:.2f}" for s in JOINT)


def _f4_dip(res):
    d = _default(res)
    if "masr-seq" not in d or "initial" not in d:
        return None
    a = [float(d["initial"]["afpc_w"])] + _series(d["masr-seq"], "afpc")
    i = int(np.argmin(a))
    fell = a[0] - a[i] > NOISE * a[0]
    rose = a[-1] - a[i] > NOISE * a[i]
    v = HOLDS if (0 < i < len(a) - 1 and fell and rose) else PARTLY if fell else FAILS
    return v, {"afpc_start_w": _r(a[0], 2), "afpc_min_w": _r(a[i], 2), "min_at_iteration": i,
               "afpc_final_w": _r(a[-1], 2), "iterations": len(a) - 1}, \
        f"AFPC {a[0]:.1f} W at the start, {a[i]:.1f} W at iteration {i}, {a[-1]:.1f} W at the end"


def _f4_iter(res):
    d = _default(res)
    if not _have(d, (*JOINT, "masr-seq")):
        return None
    it = {s: _iters(d[s]) for s in (*JOINT, "masr-seq")}
    v = HOLDS if it["masr-seq"] > max(it[s] for s in JOINT) else \
        PARTLY if it["masr-seq"] > min(it[s] for s in JOINT) else FAILS
    return v, {"iterations": it, "paper": {"msee-mi": 12, "msee-seq": 29, "masr-seq": 36}}, \
        ", ".join(f"{s} {n}" for s, n in it.items()) + " iterations (paper 12, 29, 36)"


# -------------------------------------------------------------------- Fig. 5
def _speed(r):
    return np.linalg.norm(np.asarray(r["design"]["v"], dtype=float), axis=1)


def _split(r, t_split=2.0):
    s = _speed(r)
    dt = float(r["params"]["dt"])
    n = max(1, min(len(s) - 1, int(round(t_split / dt))))
    return s[:n], s[n:]


def _f5_fast_start(res):
    d = _default(res)
    names = [s for s in ("msee-mi", "msee-seq", "msee-fpow") if s in d]
    if not names:
        return None
    out = {}
    for s in names:
        a, b = _split(d[s])
        out[s] = {"mean_speed_first_2s": _r(a.mean(), 3), "mean_speed_after_2s": _r(b.mean(), 3)}
    ok = [o["mean_speed_first_2s"] > o["mean_speed_after_2s"] for o in out.values()]
    v = HOLDS if all(ok) else PARTLY if any(ok) else FAILS
    return v, out, "; ".join(f"{s}: {o['mean_speed_first_2s']:.1f} m/s in the first 2 s, "
                             f"{o['mean_speed_after_2s']:.1f} m/s after" for s, o in out.items())


def _f5_steady(res):
    d = _default(res)
    if not _have(d, (*JOINT, "masr-seq")):
        return None
    sd = {s: float(_split(d[s])[1].std()) for s in (*JOINT, "masr-seq")}
    below = [sd[s] < sd["masr-seq"] for s in JOINT]
    v = HOLDS if all(below) else PARTLY if any(below) else FAILS
    return v, {"speed_std_after_2s_mps": {s: _r(x, 3) for s, x in sd.items()}}, \
        "speed std after 2 s " + ", ".join(f"{s} {x:.2f}" for s, x in sd.items()) + " m/s"


def _f5_ftrj(res):
    d = _default(res)
    if not _have(d, ("initial", "msee-ftrj")):
        return None
    dev = float(np.max(np.abs(_speed(d["msee-ftrj"]) - _speed(d["initial"]))))
    v = HOLDS if dev <= 1e-6 else FAILS
    return v, {"max_speed_difference_mps": dev}, f"largest speed difference {dev:.2g} m/s"


# -------------------------------------------------------------------- Fig. 6
def _powers(r):
    dd = r["design"]
    return (np.asarray(dd["zeta"], dtype=float), np.asarray(dd["pk"], dtype=float),
            np.asarray(dd["pu"], dtype=float), np.asarray(dd["pb"], dtype=float))


def _f6_peak(res):
    d = _default(res)
    names = [s for s in JOINT if s in d]
    if not names:
        return None
    out, verdicts = {}, []
    for s in names:
        zeta, pk, _, _ = _powers(d[s])
        pmax = float(d[s]["params"]["pk_max"])
        on = zeta > 0.5
        if on.shape[1] >= 5:
            on[:, 4] = False  # UE 5 is the paper's exception
        frac = float((pk[on] >= 0.95 * pmax).mean()) if on.any() else math.nan
        out[s] = {"share_of_scheduled_slots_at_peak": _r(frac, 3), "slots": int(on.sum())}
        verdicts.append(HOLDS if frac >= 0.9 else PARTLY if frac >= 0.5 else FAILS)
    return _worst(verdicts), out, "; ".join(
        f"{s}: {100 * o['share_of_scheduled_slots_at_peak']:.0f} % of {o['slots']} slots at >= 95 % "
        "of peak" for s, o in out.items())


def _f6_relay(res):
    d = _default(res)
    names = [s for s in JOINT if s in d]
    if not names:
        return None
    out, verdicts = {}, []
    for s in names:
        _, _, pu, _ = _powers(d[s])
        ave = float(d[s]["params"]["pu_ave"])
        mean_rel, cv = pu.mean() / ave - 1.0, pu.std() / ave
        out[s] = {"mean_over_ave_pct": _r(100 * mean_rel, 2), "std_over_ave": _r(cv, 3),
                  "max_over_ave": _r(pu.max() / ave, 3)}
        ok_mean = abs(mean_rel) <= 0.10
        verdicts.append(HOLDS if ok_mean and cv <= 0.5 else PARTLY if ok_mean else FAILS)
    return _worst(verdicts), out, "; ".join(
        f"{s}: mean {o['mean_over_ave_pct']:+.1f} % from p_u^ave, std {o['std_over_ave']:.2f} p_u^ave"
        for s, o in out.items())


def _f6_unequal(res):
    d = _default(res)
    names = [s for s in JOINT if s in d]
    if not names:
        return None
    counts = {s: (_powers(d[s])[0] > 0.5).sum(axis=0).astype(int).tolist() for s in names}
    ok = [max(c) - min(c) > 1 for c in counts.values()]
    v = HOLDS if all(ok) else PARTLY if any(ok) else FAILS
    return v, {"slots_per_user": counts}, "slots per user " + "; ".join(
        f"{s} {c}" for s, c in counts.items())


def _f6_ftrj_jam(res):
    d = _default(res)
    if "msee-ftrj" not in d:
        return None
    _, _, _, pb = _powers(d["msee-ftrj"])
    cv = float(pb.std() / max(pb.mean(), 1e-12))
    v = HOLDS if cv <= 0.05 else PARTLY if cv <= 0.25 else FAILS
    return v, {"pb_std_over_mean": _r(cv, 3), "pb_min_w": _r(pb.min(), 3), "pb_max_w": _r(pb.max(), 3)}, \
        f"MSEE-FTrj's jamming power spans {pb.min():.2f} to {pb.max():.2f} W (std/mean {cv:.2f})"


# ---------------------------------------------------------------- sweeps
def _ys(pts, value=_msee):
    return [value(r) for _, r in pts]


def _f7_falls(res):
    sw = _sweep(res, "fig7", "a_f")
    if len(next(iter(sw.values()), [])) < 2:
        return None
    out, verdicts = {}, []
    for s, pts in sw.items():
        ys = _ys(pts)
        ups = sum(1 for a, b in zip(ys, ys[1:]) if b >= a)
        out[s] = {"first": _r(ys[0], 3), "last": _r(ys[-1], 3), "steps_not_down": ups}
        verdicts.append(HOLDS if ups == 0 else PARTLY if ys[-1] < ys[0] else FAILS)
    return _worst(verdicts), out, "; ".join(
        f"{s} {o['first']:.2f} -> {o['last']:.2f}" + (f" ({o['steps_not_down']} step(s) not down)"
                                                       if o["steps_not_down"] else "")
        for s, o in out.items())


def _joint_top(fig, x):
    def check(res):
        sw = _sweep(res, fig, x)
        if not _have(sw, JOINT) or len(sw) <= 2:
            return None
        others = [s for s in sw if s not in JOINT]
        xs = [px for px, _ in sw["msee-mi"]]
        margins = []
        for i, px in enumerate(xs):
            low = min(_msee(sw[s][i][1]) for s in JOINT)
            high = max(_msee(sw[s][i][1]) for s in others)
            margins.append(low / high - 1.0)
        n_ok = sum(m > 0 for m in margins)
        v = HOLDS if n_ok == len(xs) else PARTLY if n_ok else FAILS
        return v, {x: xs, "margin_pct": [_r(100 * m, 2) for m in margins]}, \
            f"the worse joint design leads the best other scheme by " + \
            ", ".join(f"{100 * m:+.1f} %" for m in margins) + f" at {x} = " + \
            ", ".join(f"{px:g}" for px in xs)
    return check


def _f8_fixed(res):
    sw = _sweep(res, "fig8", "T")
    names = [s for s in ("initial", "msee-ftrj") if s in sw]
    if not names or len(sw[names[0]]) < 2:
        return None
    out, verdicts = {}, []
    for s in names:
        ys = _ys(sw[s])
        down = sum(1 for a, b in zip(ys, ys[1:]) if b <= a)
        out[s] = {"msee": [_r(y, 3) for y in ys], "steps_not_up": down}
        verdicts.append(HOLDS if down == 0 else PARTLY if ys[-1] > ys[0] else FAILS)
    return _worst(verdicts), {"T_s": [px for px, _ in sw[names[0]]], **out}, "; ".join(
        f"{s}: {o['steps_not_up']} step(s) not up" for s, o in out.items())


def _f8_joint(res):
    sw = _sweep(res, "fig8", "T")
    if not _have(sw, JOINT) or len(sw["msee-mi"]) < 2:
        return None
    out, verdicts = {}, []
    for s in JOINT:
        ys = _ys(sw[s])
        dips = [f"{a:g}->{b:g}" for (a, ra), (b, rb) in zip(sw[s], sw[s][1:])
                if _msee(rb) < _msee(ra)]
        out[s] = {"msee": [_r(y, 3) for y in ys], "dips": dips}
        verdicts.append(HOLDS if ys[-1] > ys[0] else FAILS)
    return _worst(verdicts), {"T_s": [px for px, _ in sw["msee-mi"]], **out}, "; ".join(
        f"{s}: {o['msee'][0]:.2f} -> {o['msee'][-1]:.2f} Mbit/J, dips "
        + (", ".join(o["dips"]) if o["dips"] else "none") for s, o in out.items())


def _mi_gap(res):
    sw = _sweep(res, "fig9", "p_ave")
    if not _have(sw, ("msee-mi", "initial")) or len(sw["msee-mi"]) < 2:
        return None
    init = dict(sw["initial"])
    pts = [(x, _msee(r), _msee(init[x])) for x, r in sw["msee-mi"] if x in init]
    return pts


def _f9_rel(res):
    pts = _mi_gap(res)
    if not pts:
        return None
    rel = [(x, 100 * (m / i - 1)) for x, m, i in pts]
    v = HOLDS if rel[-1][1] > rel[0][1] else FAILS
    return v, {"p_ave_w": [x for x, _ in rel], "relative_gain_pct": [_r(g, 2) for _, g in rel]}, \
        "MSEE-MI over initial " + ", ".join(f"{g:+.1f} % at {x:g} W" for x, g in rel)


def _f9_abs(res):
    pts = _mi_gap(res)
    if not pts:
        return None
    diff = {x: m - i for x, m, i in pts}
    paper = {1.0: 16.0, 8.0: 19.0}
    checks = [_close(diff[x], paper[x]) for x in paper if x in diff]
    grows = pts[-1][1] - pts[-1][2] > pts[0][1] - pts[0][2]
    if checks:
        v = _worst(checks)
        if v == FAILS and grows:
            v = PARTLY
    else:
        v = PARTLY if grows else FAILS
    return v, {"msee_mi_minus_initial": {f"{x:g}": _r(g, 3) for x, g in diff.items()},
               "paper": {"1": 16.0, "8": 19.0}, "grows": bool(grows)}, \
        "MSEE-MI minus initial " + ", ".join(f"{g:.1f} Mbit/J at {x:g} W" for x, g in diff.items()) \
        + " (paper 16 at 1 W, 19 at 8 W)"


def _afpcr(r) -> float:
    return float(r["afpc_w"]) / float(r["params"]["P_lim"])


def _f10_below(res):
    sw = _sweep(res, "fig10", "P_lim")
    if "masr-seq" not in sw or not any(s in sw for s in MSEE_OPT):
        return None
    xs = [x for x, _ in sw["masr-seq"]]
    worst = {s: max(_afpcr(r) - _afpcr(m) for (_, r), (_, m) in zip(sw[s], sw["masr-seq"]))
             for s in MSEE_OPT if s in sw}
    ok = {s: w < 0 for s, w in worst.items()}
    v = HOLDS if all(ok.values()) else PARTLY if all(ok.get(s, True) for s in JOINT) else FAILS
    return v, {"P_lim_w": xs, "max_afpcr_minus_masr_seq": {s: _r(w) for s, w in worst.items()}}, \
        "largest AFPCR minus MASR-Seq's over the sweep: " + \
        ", ".join(f"{s} {w:+.3f}" for s, w in worst.items())


def _f10_least(res):
    sw = _sweep(res, "fig10", "P_lim")
    if not _have(sw, JOINT) or len(sw) <= 2:
        return None
    others = [s for s in sw if s not in JOINT]
    xs = [x for x, _ in sw["msee-mi"]]
    n_ok = 0
    for i in range(len(xs)):
        if max(_afpcr(sw[s][i][1]) for s in JOINT) <= min(_afpcr(sw[s][i][1]) for s in others):
            n_ok += 1
    v = HOLDS if n_ok == len(xs) else PARTLY if n_ok else FAILS
    return v, {"P_lim_w": xs, "points_where_joint_lowest": n_ok}, \
        f"MSEE-MI and MSEE-Seq have the lowest AFPCR at {n_ok} of {len(xs)} P_lim values"


def _f10_rises(res):
    sw = _sweep(res, "fig10", "P_lim")
    if not sw or len(next(iter(sw.values()))) < 2:
        return None
    out, verdicts = {}, []
    for s, pts in sw.items():
        ratios = [_afpcr(r) for _, r in pts]  # P_lim ascending, so AFPCR should fall
        afpc = [float(r["afpc_w"]) for _, r in pts]
        bad = sum(1 for a, b in zip(ratios, ratios[1:]) if b >= a)
        lim = pts[0][0]
        out[s] = {"afpcr": [_r(x) for x in ratios], "afpc_span_w": _r(max(afpc) - min(afpc), 3),
                  "binds_at_lowest_P_lim": bool(abs(afpc[0] - lim) <= 1e-3 * lim),
                  "exceeds_lowest_P_lim": bool(afpc[0] > lim * (1 + 1e-3))}
        verdicts.append(HOLDS if bad == 0 else PARTLY if ratios[0] > ratios[-1] else FAILS)
    binding = [s for s, o in out.items() if o["binds_at_lowest_P_lim"]]
    over = [s for s, o in out.items() if o["exceeds_lowest_P_lim"]]
    span = max(o["afpc_span_w"] for o in out.values())
    return _worst(verdicts), {"P_lim_w": [x for x, _ in next(iter(sw.values()))], **out}, \
        (f"AFPC changes by at most {span:.2f} W over the sweep (AFPCR then falls as 1 / P_lim); "
         + ("P_lim binds at its lowest value for " + ", ".join(binding)
            if binding else "P_lim never binds")
         + ("; above the lowest P_lim: " + ", ".join(over) if over else ""))


# ------------------------------------------------------------------ registry
_G2 = {"msee-mi": 52.1, "msee-seq": 52.1}
_GB = {"msee-fpow": 19.7, "msee-ftrj": 10.6}

CLAIMS = [
    Claim("fig2-iterations", "fig2", "MSEE-MI converges in fewer iterations than MSEE-Seq.",
          "holds if MSEE-MI's iteration count is below MSEE-Seq's", _f2_iter),
    Claim("fig2-mi-above-seq", "fig2", "MSEE-MI ends slightly above MSEE-Seq.",
          "holds if MSEE-MI > MSEE-Seq; partly within 0.5 % below", _f2_mi_above),
    Claim("fig2-joint-gain", "fig2", "MSEE-MI and MSEE-Seq both gain about 52.1 % over the initial design.",
          "holds if both gains are within 20 % of 52.1 %, partly within 50 %",
          _gain_claim(JOINT, _G2)),
    Claim("fig2-benchmark-gain", "fig2", "MSEE-FPow gains about 19.7 % and MSEE-FTrj about 10.6 %.",
          "holds if both gains are within 20 % of the paper's, partly within 50 %",
          _gain_claim(BENCH, _GB)),
    Claim("fig2-benchmarks-below", "fig2",
          "MSEE-FTrj and MSEE-FPow end significantly below MSEE-MI and MSEE-Seq.",
          "holds if the better benchmark is more than 5 % below the worse joint design; "
          "partly if below by less", _f2_bench_below),
    Claim("fig2-benchmarks-fast", "fig2", "MSEE-FTrj and MSEE-FPow converge quickly.",
          "holds if both need fewer iterations than both joint designs; partly if fewer than "
          "MSEE-Seq", _f2_bench_fast),
    Claim("fig3-piriform-start", "fig3",
          "At T = 7 s the circle is too long and a piriform start is used; at longer T the circle.",
          "holds if every T below 2 pi R_u / v_max starts on the piriform and every other T on "
          "the circle", _f3_start),
    Claim("fig3-smoother", "fig3", "At T = 10 s the MSEE trajectories are smoother than MASR-Seq's.",
          "holds if MSEE-MI and MSEE-Seq have a lower mean acceleration magnitude than MASR-Seq; partly "
          "if one does", _f3_smooth),
    Claim("fig4-monotone", "fig4",
          "For the MSEE schemes MASR does not decrease and AFPC does not increase over iterations.",
          "holds if no step moves against the trend by more than 0.5 %; partly if only the "
          "end points follow it", _f4_monotone),
    Claim("fig4-masr-top", "fig4", "MASR-Seq reaches a slightly higher MASR than the MSEE schemes.",
          "holds if MASR-Seq's MASR is at least MSEE-MI's and MSEE-Seq's", _f4_masr_top),
    Claim("fig4-masr-afpc", "fig4", "MASR-Seq pays for it with a significantly higher AFPC.",
          "holds if MASR-Seq's AFPC exceeds both joint designs' by more than 5 %", _f4_afpc),
    Claim("fig4-masr-msee", "fig4", "MASR-Seq's MSEE (43.13 Mbit/J in the paper) stays below the "
          "joint MSEE designs'.", "holds if it is below both", _f4_msee),
    Claim("fig4-masr-dip", "fig4", "MASR-Seq's AFPC first falls, then rises until convergence.",
          "holds if the AFPC minimum is inside the run and both ends are more than 0.5 % above it; "
          "partly if it falls but does not rise again", _f4_dip),
    Claim("fig4-masr-iterations", "fig4", "MASR-Seq needs the most iterations (36 against 29 and 12).",
          "holds if it needs more than both joint designs, partly if more than one", _f4_iter),
    Claim("fig5-fast-start", "fig5",
          "The trajectory-optimising schemes start fast and then slow down.",
          "holds if MSEE-MI, MSEE-Seq and MSEE-FPow fly faster on average in the first 2 s "
          "than afterwards", _f5_fast_start),
    Claim("fig5-steady-speed", "fig5", "The MSEE designs keep a steadier speed than MASR-Seq.",
          "holds if MSEE-MI and MSEE-Seq have a smaller speed std after 2 s than MASR-Seq",
          _f5_steady),
    Claim("fig5-ftrj-is-initial", "fig5", "MSEE-FTrj flies the initial velocity profile.",
          "holds if its speeds equal the initial design's", _f5_ftrj),
    Claim("fig6-peak-power", "fig6",
          "Scheduled users other than UE 5 transmit at their peak power.",
          "holds if, for MSEE-MI and MSEE-Seq, at least 90 % of those users' scheduled slots are "
          "at 95 % of p_k^max or more; partly at 50 %", _f6_peak),
    Claim("fig6-relay-average", "fig6", "The relay power fluctuates slightly around p_u^ave.",
          "holds if its time average is within 10 % of p_u^ave and its std below 0.5 p_u^ave; "
          "partly if only the average is", _f6_relay),
    Claim("fig6-unequal-schedule", "fig6", "The joint designs schedule the users unequally.",
          "holds if the slot counts of the users differ by more than one", _f6_unequal),
    Claim("fig6-ftrj-constant-jamming", "fig6", "Under MSEE-FTrj the BS jams at a constant power.",
          "holds if std/mean of p_b is at most 5 %, partly at most 25 %", _f6_ftrj_jam),
    Claim("fig7-msee-falls", "fig7", "The MSEE falls as a_f grows, for every scheme.",
          "holds if every step of every curve goes down; partly if every curve ends lower",
          _f7_falls),
    Claim("fig7-joint-top", "fig7", "MSEE-MI and MSEE-Seq beat every other scheme at every a_f.",
          "holds if the worse joint design is above every other scheme at every point",
          _joint_top("fig7", "a_f")),
    Claim("fig8-fixed-rise", "fig8", "The initial and MSEE-FTrj curves rise monotonically with T.",
          "holds if every step goes up; partly if the curves end higher", _f8_fixed),
    Claim("fig8-joint-trend", "fig8",
          "MSEE-MI and MSEE-Seq rise with T overall, though not necessarily monotonically.",
          "holds if both end higher than they start (dips are listed)", _f8_joint),
    Claim("fig9-joint-top", "fig9", "The joint designs' gap over the benchmarks holds at every p_ave.",
          "holds if the worse joint design is above every other scheme at every point",
          _joint_top("fig9", "p_ave")),
    Claim("fig9-relative-gap-grows", "fig9",
          "The relative gain of MSEE-MI over the initial design grows slightly with p_ave.",
          "holds if it is larger at the highest p_ave than at the lowest", _f9_rel),
    Claim("fig9-absolute-gain", "fig9",
          "MSEE-MI gains about 16 Mbit/J over the initial design at 1 W and about 19 at 8 W.",
          "holds if both are within 20 % of the paper's; partly within 50 % or if the gain grows",
          _f9_abs),
    Claim("fig10-below-masr", "fig10", "The MSEE designs use a smaller share of P_lim than MASR-Seq.",
          "holds if every MSEE design's AFPCR is below MASR-Seq's at every P_lim; partly if "
          "MSEE-MI's and MSEE-Seq's are", _f10_below),
    Claim("fig10-joint-least", "fig10", "MSEE-MI and MSEE-Seq have the lowest AFPCR.",
          "holds if both are at or below every other scheme at every P_lim", _f10_least),
    Claim("fig10-ratio-rises", "fig10", "The AFPCR rises as P_lim falls.",
          "holds if every scheme's AFPCR rises at every step down in P_lim", _f10_rises),
]


def evaluate_claims(results: dict, c3_mode: str = "per-user") -> list:
    """Verdicts of :data:`CLAIMS` on ``results`` (figure -> ``[(labels, run), ...]``).

    Returns a list of dicts with ``id``, ``figure``, ``claim``, ``rule``,
    ``verdict`` (one of :data:`VERDICTS`), ``numbers`` (what decided it),
    ``evidence`` (the same in one sentence) and ``c3_mode``; claims whose
    runs are absent from ``results`` are left out.
    """
    out = []
    for c in CLAIMS:
        got = c.check(results)
        if got is None:
            continue
        verdict, numbers, note = got
        if verdict not in VERDICTS:
            raise ValueError(f"claim {c.id} returned verdict {verdict!r}")
        out.append({"id": c.id, "figure": c.figure, "claim": c.text, "rule": c.rule,
                    "verdict": verdict, "numbers": numbers, "evidence": note,
                    "c3_mode": c3_mode})
    return out


def claims_table(claims: list, figure: str | None = None) -> str:
    """A Markdown table of claims (one figure, or all), both readings side by side."""
    rows: dict = {}
    modes = list(dict.fromkeys(c["c3_mode"] for c in claims))
    for c in claims:
        if figure is None or c["figure"] == figure:
            rows.setdefault(c["id"], {"claim": c["claim"]})[c["c3_mode"]] = c
    head = "| claim | " + " | ".join(f"C3 {m}" for m in modes) + " |"
    lines = [head, "|---|" + "---|" * len(modes)]
    for cid, row in rows.items():
        cells = []
        for m in modes:
            c = row.get(m)
            cells.append("not run" if c is None else f"**{c['verdict']}**: {c['evidence']}")
        lines.append(f"| {row['claim']} | " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    return "\n".join(lines)
