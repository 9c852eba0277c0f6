"""The verdict logic of thzuur_lib.reproduce.claims on hand-made runs whose answer is known.

No solver runs here: every run is a small dict with just the fields the
claims read, built so that a claim clearly holds or clearly does not.  The
tests of the rules of issue 24 (the weakest scheme decides, "slightly" needs
more than the noise, a number has no "partly", each claim as the paper
writes it, the four claims that had no verdict) each fail on the rules that
came before them.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from thzuur_lib.reproduce import claims as C
from thzuur_lib.reproduce import verdicts as V

N, K = 20, 5
DT = 0.5
#: The paper's drop: five users 72 degrees apart, UE5 next to the start q_I = (25, 0)
ANGLES = np.radians([72.0, 144.0, -144.0, -72.0, 0.0])
UE = np.c_[np.array([28.4, 29.2, 21.5, 29.3, 26.8]) * np.cos(ANGLES),
           np.array([28.4, 29.2, 21.5, 29.3, 26.8]) * np.sin(ANGLES)]


def inward_path(inner=5.0):
    """From q_I = (25, 0) to a circle of radius ``inner`` around the BS in four slots."""
    r = np.r_[np.linspace(25.0, inner, 5), np.full(N - 5, inner)]
    th = np.linspace(0.0, 2 * np.pi, N)
    return np.c_[r * np.cos(th), r * np.sin(th)]


def run(msee, iters=3, masr=1.0, afpc=130.0, P_lim=200.0, speed=None, pk_level=1.0,
        pu=None, pb=None, zeta=None, afpc_series=None, masr_series=None, path="circle",
        q=None, pk=None):
    """A fake run record (the fields of RunResult.to_json that the claims read)."""
    if zeta is None:
        zeta = np.zeros((N, K))
        zeta[np.arange(N), np.arange(N) % K] = 1.0
    speed = np.full(N, 10.0) if speed is None else np.asarray(speed, dtype=float)
    v = np.c_[speed, np.zeros(N)]
    pk = zeta * 0.4 * pk_level if pk is None else np.asarray(pk, dtype=float)
    pu = np.full(N, 0.4) if pu is None else np.asarray(pu, dtype=float)
    pb = np.full(N, 0.5) if pb is None else np.asarray(pb, dtype=float)
    q = inward_path(24.0) if q is None else np.asarray(q, dtype=float)
    afpc_series = [afpc] * iters if afpc_series is None else list(afpc_series)
    masr_series = [masr] * len(afpc_series) if masr_series is None else list(masr_series)
    return {
        "msee_mbit_per_joule": float(msee), "masr_bps_per_hz": float(masr),
        "afpc_w": float(afpc), "feasible": True,
        "msee_history": [float(msee)] * (iters + 1),
        "records": [{"iteration": i + 1, "masr": m, "afpc": a}
                    for i, (m, a) in enumerate(zip(masr_series, afpc_series))],
        "params": {"dt": DT, "pk_max": 0.4, "pu_ave": 0.4, "P_lim": float(P_lim), "T": N * DT,
                   "q_b": [0.0, 0.0], "v_max": 20.0},
        "ue": UE.tolist(),
        "design": {"zeta": zeta.tolist(), "pk": pk.tolist(), "pu": pu.tolist(),
                   "pb": pb.tolist(), "v": v.tolist(), "q": q.tolist()},
        "design_meta": {"path": path, "T_min_circle_s": 7.85},
    }


def blocks(first, sizes):
    """A schedule: user ``first`` (0-based) for ``sizes[0]`` slots, then the others in turn."""
    zeta, n = np.zeros((N, K)), 0
    order = [first] + [k for k in range(K) if k != first]
    for k, m in zip(order, sizes):
        zeta[n:n + m, k] = 1.0
        n += m
    return zeta


def joint(msee, **over):
    """A joint design as the paper's Fig. 6 describes it: UE5 served first at a low but rising
    power while the relay heads inwards and the jamming falls; the others at peak power."""
    zeta = blocks(4, [4, 8, 3, 3, 2])
    pk = zeta * 0.4
    pk[:4, 4] = [0.05, 0.1, 0.2, 0.3]
    pb = np.r_[[1.2, 1.0, 0.8, 0.6], np.full(N - 4, 0.4)]
    fast_then_slow = np.r_[np.full(4, 15.0), np.full(N - 4, 10.0)]
    kw = dict(zeta=zeta, pk=pk, pb=pb, q=inward_path(), speed=fast_then_slow)
    return run(msee, **{**kw, **over})


#: MASR-Seq: races between its users, hovers while it serves each, races home at the end
MASR_SPEED = [20, 16, 10, 16, 16, 1, 16, 10, 16, 1, 16, 10, 16, 1, 16, 10, 16, 20, 20, 20]


def default_setup(**over):
    """A default setup in which every claim about Figs. 2 to 6 holds."""
    d = {
        "initial": run(10.0, iters=0, masr=0.5, afpc=143.0),
        "msee-mi": joint(15.21, iters=5, masr=0.9, afpc=126.0,
                         afpc_series=[135, 130, 128, 126.5, 126], masr_series=[.6, .7, .8, .85, .9]),
        "msee-seq": joint(15.0, iters=10, masr=0.9, afpc=126.0),
        "msee-ftrj": run(11.06, iters=2, masr=0.6, afpc=143.0),
        "msee-fpow": joint(11.97, iters=1, masr=0.55, afpc=128.0),
        "masr-seq": run(13.0, iters=36, masr=0.92, afpc=158.0, speed=MASR_SPEED,
                        zeta=blocks(0, [4, 4, 4, 4, 4]), q=inward_path(),
                        afpc_series=[140, 130, 140, 150, 158]),
    }
    d.update(over)
    return [({"scheme": s}, r) for s, r in d.items()]


def sweep(fig, x, xs, value):
    """A sweep figure: value(scheme, x) -> run."""
    return [({"scheme": s, x: float(px)}, value(s, px)) for px in xs
            for s in ("initial", "msee-mi", "msee-seq", "msee-ftrj", "msee-fpow", "masr-seq")]


RANK = {"initial": 1.0, "msee-ftrj": 1.1, "msee-fpow": 1.2, "masr-seq": 1.3,
        "msee-mi": 1.5, "msee-seq": 1.49}
FIXED = ("initial", "msee-ftrj")


def fig8_value(s, T):
    """Fixed-path curves rise with T; every other curve falls by 5 % from 8 to 9 s."""
    return run(RANK[s] * (8 * 0.95 if (T == 9.0 and s not in FIXED) else T))


def fig9_value(s, p):
    """MSEE-MI gains the paper's 16 and 19 Mbit/J; its ratio to the initial design grows 3.5 %."""
    base = 20.0 if p == 1.0 else 22.0
    gain = 16.0 if p == 1.0 else 19.0
    return run(base + {"initial": 0.0, "msee-mi": gain, "msee-seq": gain - 0.5}
               .get(s, 5 * (RANK[s] - 1)))


def good_results():
    ent = default_setup()
    at10 = [({"scheme": lab["scheme"], "T": 10.0}, r) for lab, r in ent]
    return {
        "fig2": [e for e in ent if e[0]["scheme"] != "initial" and e[0]["scheme"] != "masr-seq"],
        "fig3": [({"scheme": "initial", "T": 7.0}, run(8.0, iters=0, path="piriform"))] + at10,
        "fig4": ent, "fig5": ent, "fig6": ent,
        "fig7": sweep("fig7", "a_f", (0.005, 0.015, 0.025),
                      lambda s, a: run(RANK[s] * 10 / (1 + 40 * a))),
        "fig8": sweep("fig8", "T", (7.0, 8.0, 9.0, 10.0), fig8_value),
        "fig9": sweep("fig9", "p_ave", (1.0, 8.0), fig9_value),
        "fig10": sweep("fig10", "P_lim", (145.0, 200.0),
                       lambda s, P: run(1.0, afpc={"masr-seq": 158.0, "initial": 143.0,
                                                   "msee-ftrj": 143.0, "msee-fpow": 128.0}
                                        .get(s, 126.0), P_lim=P)),
    }


def by_id(claims):
    return {c["id"]: c for c in claims}


def verdict(res, cid):
    return by_id(C.evaluate_claims(res))[cid]["verdict"]


def setup_with(**over):
    return {"fig4": default_setup(**over)}


# ---------------------------------------------------------------- the whole set
def test_every_claim_holds_on_a_design_made_to_satisfy_them():
    got = C.evaluate_claims(good_results(), "per-user")
    assert len(got) == len(C.CLAIMS) >= 36
    assert len({c["figure"] for c in got}) == 9
    bad = {c["id"]: (c["verdict"], c["evidence"]) for c in got if c["verdict"] != "holds"}
    assert not bad
    for c in got:
        assert c["c3_mode"] == "per-user" and c["claim"] and c["rule"] and c["evidence"]


def test_claims_without_their_figure_are_left_out():
    res = {k: v for k, v in good_results().items() if k in ("fig4", "fig9")}
    got = by_id(C.evaluate_claims(res, "sum"))
    assert "fig7-msee-falls" not in got and "fig3-piriform-start" not in got
    assert "fig3-near-bs" not in got
    assert got["fig2-iterations"]["c3_mode"] == "sum"  # the default setup is shared
    assert "fig9-absolute-gain" in got


# ---------------------------------------------------------------- the combining rules
def test_weakest_verdict_and_the_size_words():
    assert V.weakest(["holds", "does not hold"]) == "does not hold"
    assert V.weakest(["holds", "partly"]) == "partly" and V.weakest([]) == "holds"
    assert V.slightly_above(0.002) == "does not hold"      # inside the noise
    assert V.slightly_above(0.03) == "holds" and V.slightly_above(0.08) == "partly"
    assert V.significantly_above(0.03) == "partly" and V.significantly_above(0.08) == "holds"
    assert V.close_to(35.0, 52.1) == "does not hold" and V.close_to(45.0, 52.1) == "holds"
    assert V.monotone([1, 2, 1.999, 3], +1) == "holds"     # a -0.05 % step is noise
    assert V.monotone([1, 2, 1.5, 3], +1) == "partly"
    assert V.monotone([3, 2, 2.5], +1) == "does not hold"


def test_a_claim_about_two_schemes_does_not_hold_when_it_fails_for_one():
    # MSEE-Seq's MASR falls and ends below its start, MSEE-MI's rises: the old rule said
    # "partly"
    zigzag = setup_with(**{"msee-seq": run(15.0, masr=0.9, afpc=140.0,
                                           afpc_series=[130, 140], masr_series=[0.9, 0.3])})
    c = by_id(C.evaluate_claims(zigzag))["fig4-monotone"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-seq"]["afpc_steps_up"] == 1
    assert c["numbers"]["msee-mi"]["verdict"] == "holds"


def test_fixed_path_rise_does_not_hold_when_ftrj_ends_below_its_start():
    # the build's numbers: MSEE-FTrj 38.50 at 7 s, 27.24 at 8 s, 36.82 at 12 s; the initial
    # design rises at every step.  The old rule said "partly".
    ftrj = {7.0: 38.50, 8.0: 27.24, 9.0: 30.90, 10.0: 33.62, 12.0: 36.82}
    res = {"fig8": sweep("fig8", "T", tuple(ftrj), lambda s, T: run(
        ftrj[T] if s == "msee-ftrj" else 2.0 * T))}
    c = by_id(C.evaluate_claims(res))["fig8-fixed-rise"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["initial"]["verdict"] == "holds"


# ---------------------------------------------------------------- Fig. 2
def test_mi_slightly_above_seq_needs_more_than_the_noise():
    def mi_over_seq(rel):
        return verdict(setup_with(**{"msee-mi": run(15.0 * (1 + rel))}), "fig2-mi-above-seq")
    assert mi_over_seq(0.0022) == "does not hold"  # the shared budget's +0.22 %: the old "holds"
    assert mi_over_seq(-0.003) == "does not hold"  # the old "partly"
    assert mi_over_seq(0.02) == "holds"
    assert mi_over_seq(0.10) == "partly"           # above, but not slightly


def test_gain_is_a_number_within_twenty_percent_or_not():
    half = setup_with(**{"msee-mi": run(13.5)})  # 35 %: within 50 % of 52.1 %, not 20 %
    assert verdict(half, "fig2-joint-gain") == "does not hold"  # the old "partly"
    ok = by_id(C.evaluate_claims(setup_with(**{"msee-mi": run(15.21), "msee-seq": run(15.0)})))
    assert ok["fig2-joint-gain"]["verdict"] == "holds"
    assert ok["fig2-joint-gain"]["numbers"]["msee-mi"]["gain_pct"] == pytest.approx(52.1, abs=0.01)


def test_benchmarks_below_is_judged_for_each_benchmark():
    close = setup_with(**{"msee-fpow": run(14.8)})  # 1.4 % below the worse joint design
    c = by_id(C.evaluate_claims(close))["fig2-benchmarks-below"]
    assert c["verdict"] == "partly" and c["numbers"]["msee-ftrj"]["verdict"] == "holds"


# ---------------------------------------------------------------- Fig. 3
def test_paths_near_the_bs():
    res = good_results()
    c = by_id(C.evaluate_claims(res))["fig3-near-bs"]
    assert c["verdict"] == "holds" and c["numbers"]["msee-mi T=10"]["share_nearer_bs"] == 0.9
    # MSEE-Seq flies the users' ring instead: closer to some user than to the BS throughout
    ring = [(lab, run(15.0, q=inward_path(24.0)) if lab["scheme"] == "msee-seq" else r)
            for lab, r in res["fig3"]]
    c = by_id(C.evaluate_claims({"fig3": ring}))["fig3-near-bs"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-seq T=10"]["share_nearer_bs"] == 0.0


def test_smoother_is_judged_for_every_msee_path():
    res = good_results()
    jerky = [(lab, run(11.97, speed=MASR_SPEED) if lab["scheme"] == "msee-fpow" else r)
             for lab, r in res["fig3"]]
    c = by_id(C.evaluate_claims({"fig3": jerky}))["fig3-smoother"]
    assert c["verdict"] == "does not hold" and c["numbers"]["msee-mi"]["verdict"] == "holds"


# ---------------------------------------------------------------- Fig. 4
def test_afpc_dip_read_as_a_fall_then_a_rise():
    def dip(series):
        return by_id(C.evaluate_claims(setup_with(**{"masr-seq": run(
            13.0, afpc=series[-1], afpc_series=series[1:])})))["fig4-masr-dip"]
    c = dip([143.4, 153.7, 149.2, 156.2])  # the build's curve: up, down, up; the old "fails"
    assert c["verdict"] == "holds" and c["numbers"]["low_at_iteration"] == 2
    c = dip([140, 130, 125, 120])  # falls and never rises again
    assert c["verdict"] == "partly" and c["numbers"]["low_at_iteration"] == 3
    assert dip([143, 150, 156])["verdict"] == "does not hold"  # rises only
    assert dip([143, 143, 143])["verdict"] == "does not hold"
    assert dip([143, 142.9, 150])["verdict"] == "does not hold"  # a fall inside the noise


def test_masr_seq_iterations_read_as_the_paper_writes_them():
    res = setup_with(**{"masr-seq": run(13.0, iters=20)})  # against 5 and 10: the old "holds"
    c = by_id(C.evaluate_claims(res))["fig4-masr-iterations"]
    assert c["verdict"] == "does not hold" and c["numbers"] == {"iterations": 20, "paper": 36}
    many = setup_with(**{"masr-seq": run(13.0, iters=33), "msee-seq": run(15.0, iters=40)})
    assert verdict(many, "fig4-masr-iterations") == "holds"  # fewer than Seq: the old "partly"


def test_masr_top_is_slightly_above_each_joint_design():
    res = setup_with(**{"masr-seq": run(13.0, masr=0.99, afpc=158.0)})  # +10 %: not slightly
    c = by_id(C.evaluate_claims(res))["fig4-masr-top"]
    assert c["verdict"] == "partly" and c["numbers"]["msee-mi"]["masr_seq_above_pct"] == 10.0


# ---------------------------------------------------------------- Fig. 5
def test_masr_seq_hovers_while_relaying_then_races():
    def masr_speed(speed):
        res = setup_with(**{"masr-seq": run(13.0, speed=speed, zeta=blocks(0, [4] * 5))})
        return by_id(C.evaluate_claims(res))["fig5-masr-hover-race"]
    assert masr_speed(MASR_SPEED)["verdict"] == "holds"
    no_race = MASR_SPEED[:16] + [10, 10, 10, 10]
    assert masr_speed(no_race)["verdict"] == "partly"
    c = masr_speed(np.full(N, 10.0))
    assert c["verdict"] == "does not hold" and c["numbers"]["users"] == [2, 3, 4]


# ---------------------------------------------------------------- Fig. 6
def test_ue5_served_first_at_low_power_under_heavy_jamming():
    got = by_id(C.evaluate_claims(setup_with()))
    assert got["fig6-ue5-start"]["verdict"] == "holds"
    assert got["fig6-ue5-start"]["numbers"]["msee-mi"]["user"] == 5
    assert got["fig6-ue5-rises"]["verdict"] == "holds"
    # MSEE-Seq serves UE1 first: neither claim holds for it, so neither holds
    other = setup_with(**{"msee-seq": joint(15.0, zeta=blocks(0, [4, 4, 4, 4, 4]))})
    got = by_id(C.evaluate_claims(other))
    assert got["fig6-ue5-start"]["verdict"] == "partly"  # near UE5, far from the BS, only
    assert got["fig6-ue5-rises"]["verdict"] == "does not hold"
    # the jamming rises while UE5 is served: two parts of three
    pb = np.r_[[0.3, 0.5, 0.7, 0.9], np.full(N - 4, 0.4)]
    got = by_id(C.evaluate_claims(setup_with(**{"msee-mi": joint(15.21, pb=pb)})))
    assert got["fig6-ue5-rises"]["verdict"] == "partly"
    assert got["fig6-ue5-start"]["verdict"] == "partly"  # and p_b starts below its mean


def test_peak_power_of_scheduled_users():
    half = setup_with(**{"msee-mi": run(15.21, pk_level=0.5), "msee-seq": run(15.0, pk_level=0.5)})
    c = by_id(C.evaluate_claims(half))["fig6-peak-power"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-mi"]["share_of_scheduled_slots_at_peak"] == 0.0


def test_relay_power_far_from_its_average_fails():
    high = setup_with(**{"msee-mi": run(15.21, pu=np.full(N, 0.8)),
                         "msee-seq": run(15.0, pu=np.full(N, 0.8))})
    assert verdict(high, "fig6-relay-average") == "does not hold"


# ---------------------------------------------------------------- sweeps
def test_absorption_curve_that_rises_does_not_hold():
    res = {"fig7": sweep("fig7", "a_f", (0.005, 0.025), lambda s, a: run(10 + 100 * a))}
    c = by_id(C.evaluate_claims(res))["fig7-msee-falls"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-mi"]["steps_against"] == 1


def test_a_rise_inside_the_noise_does_not_break_a_falling_curve():
    ys = {0.005: 10.0, 0.015: 10.01, 0.025: 9.0}  # +0.1 % then -10 %: the old "partly"
    res = {"fig7": sweep("fig7", "a_f", tuple(ys), lambda s, a: run(RANK[s] * ys[a]))}
    assert verdict(res, "fig7-msee-falls") == "holds"


def test_joint_designs_must_lead_substantially():
    fig7 = sweep("fig7", "a_f", (0.005, 0.025),  # MSEE-Seq 0.8 % above MASR-Seq: the old "holds"
                 lambda s, a: run({"msee-seq": 1.31}.get(s, RANK[s]) * 10 / (1 + 40 * a)))
    c = by_id(C.evaluate_claims({"fig7": fig7}))["fig7-joint-top"]
    assert c["verdict"] == "partly" and c["numbers"]["msee-mi"]["verdict"] == "holds"


def test_other_schemes_not_monotone_in_mission_time():
    res = good_results()
    c = by_id(C.evaluate_claims(res))["fig8-others-not-monotone"]
    assert c["verdict"] == "holds"
    assert c["numbers"]["msee-mi"]["change_8_to_9_pct"] == pytest.approx(-5.0)
    # MSEE-FPow rises at every step (32.18 to 36.14 in the build), the others dip by -0.16 %
    fpow = {7.0: 32.18, 8.0: 33.70, 9.0: 34.58, 10.0: 36.14}
    small = sweep("fig8", "T", tuple(fpow), lambda s, T: run(
        fpow[T] if s == "msee-fpow" else RANK[s] * 10 * (1 - 0.0016 * (T == 9.0))))
    c = by_id(C.evaluate_claims({"fig8": small}))["fig8-others-not-monotone"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-fpow"]["verdict"] == "does not hold"
    assert c["numbers"]["msee-mi"]["falls"] == []  # a -0.16 % step is noise, not a dip


def test_network_power_gain_far_from_paper():
    res = {"fig9": sweep("fig9", "p_ave", (1.0, 8.0),
                         lambda s, p: run(20.0 + (2.0 if p == 1 else 1.0) * (s == "msee-mi")))}
    got = by_id(C.evaluate_claims(res))
    assert got["fig9-absolute-gain"]["verdict"] == "does not hold"
    assert got["fig9-relative-gap-grows"]["verdict"] == "does not hold"
    assert got["fig9-absolute-gain"]["numbers"]["msee_mi_minus_initial"] == {"1": 2.0, "8": 1.0}


def test_network_power_gain_is_a_number_even_when_one_point_is_close():
    # the build's numbers: 17.3 Mbit/J at 1 W, 11.3 at 8 W (the old rule: "partly")
    res = {"fig9": sweep("fig9", "p_ave", (1.0, 8.0), lambda s, p: run(
        (29.4 if p == 1 else 49.9) + (s == "msee-mi") * (17.3 if p == 1 else 11.3)))}
    c = by_id(C.evaluate_claims(res))["fig9-absolute-gain"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["verdict_by_p_ave"] == {"1": "holds", "8": "does not hold"}


def test_relative_gap_grows_slightly():
    def grow(mi_8w):  # MSEE-MI / initial: 1.8 at 1 W
        res = {"fig9": sweep("fig9", "p_ave", (1.0, 8.0), lambda s, p: run(
            20.0 * ((1.8 if p == 1 else mi_8w) if s == "msee-mi" else 1.0)))}
        return verdict(res, "fig9-relative-gap-grows")
    assert grow(1.86) == "holds"
    assert grow(1.98) == "partly"          # +10 %: grows, not slightly; the old "holds"
    assert grow(1.801) == "does not hold"  # inside the noise; the old "holds"


def test_afpcr_reports_whether_the_limit_binds():
    res = good_results()
    c = by_id(C.evaluate_claims({"fig10": res["fig10"]}))["fig10-ratio-rises"]
    assert c["verdict"] == "holds" and "never binds" in c["evidence"]
    binding = {"fig10": sweep("fig10", "P_lim", (130.0, 200.0),
                              lambda s, P: run(1.0, afpc=min(P, 150.0), P_lim=P))}
    c = by_id(C.evaluate_claims(binding))["fig10-ratio-rises"]
    assert c["numbers"]["msee-mi"]["binds_at_lowest_P_lim"] is True
    above = {"fig10": sweep("fig10", "P_lim", (145.0, 200.0),
                            lambda s, P: run(1.0, afpc=170.0 if s == "msee-mi" else 126.0,
                                             P_lim=P))}
    got = by_id(C.evaluate_claims(above))
    assert got["fig10-below-masr"]["verdict"] == "does not hold"  # MI above MASR-Seq


def test_lowest_afpcr_allows_a_tie_inside_the_noise():
    # MSEE-MI's AFPC 0.2 % above MSEE-FPow's: a tie, not a loss (the old rule: "does not hold")
    res = {"fig10": sweep("fig10", "P_lim", (145.0, 200.0), lambda s, P: run(
        1.0, afpc={"msee-mi": 128.25, "msee-seq": 126.0, "msee-fpow": 128.0,
                    "masr-seq": 158.0}.get(s, 140.0),
        P_lim=P))}
    assert verdict(res, "fig10-joint-least") == "holds"


def test_piriform_start_claim():
    res = {"fig3": [({"scheme": "initial", "T": 7.0}, run(8.0, path="circle"))]}
    assert verdict(res, "fig3-piriform-start") == "does not hold"


def test_table_puts_both_readings_side_by_side():
    res = good_results()
    both = C.evaluate_claims(res, "per-user") + C.evaluate_claims({"fig4": res["fig4"]}, "sum")
    table = C.claims_table(both, "fig2")
    assert "C3 per-user" in table and "C3 sum" in table
    assert table.count("\n") == 1 + sum(c.figure == "fig2" for c in C.CLAIMS)
    assert "not run" in C.claims_table(both, "fig7")


# ---------------------------------------------------------------- incomplete sweeps
def test_schemes_are_compared_at_the_sweep_points_they_share():
    res = good_results()
    fig7 = [e for e in res["fig7"] if not (e[0]["scheme"] == "msee-ftrj" and e[0]["a_f"] == 0.005)]
    c = by_id(C.evaluate_claims({"fig7": fig7}))["fig7-joint-top"]
    assert c["numbers"]["a_f"] == [0.015, 0.025] and c["verdict"] == "holds"
    # MASR-Seq's lowest point missing: MSEE-MI is compared with it at 200 W only
    fig10 = [e for e in sweep("fig10", "P_lim", (145.0, 200.0),
                              lambda s, P: run(1.0, afpc=170.0 if (s == "msee-mi" and P == 145.0)
                                               else 158.0 if s == "masr-seq" else 126.0, P_lim=P))
             if not (e[0]["scheme"] == "masr-seq" and e[0]["P_lim"] == 145.0)]
    c = by_id(C.evaluate_claims({"fig10": fig10}))["fig10-below-masr"]
    assert c["numbers"]["P_lim_w"] == [200.0] and c["verdict"] == "holds"


_ENTRIES = [(fig, i) for fig, ent in good_results().items() for i in range(len(ent))]


@settings(max_examples=60, deadline=None)
@given(st.sets(st.sampled_from(_ENTRIES)))
def test_claims_on_any_subset_of_the_runs_give_verdicts_or_are_left_out(dropped):
    full = good_results()
    res = {fig: [e for i, e in enumerate(ent) if (fig, i) not in dropped]
           for fig, ent in full.items()}
    got = C.evaluate_claims({f: e for f, e in res.items() if e}, "per-user")
    assert {c["verdict"] for c in got} <= set(C.VERDICTS)
    assert len(got) <= len(C.CLAIMS)
    if not dropped:
        assert len(got) == len(C.CLAIMS)
