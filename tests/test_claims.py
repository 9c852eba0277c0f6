"""The verdict logic of thzuur_lib.reproduce.claims on hand-made runs whose answer is known.

No solver runs here: every run is a small dict with just the fields the
claims read, built so that a claim clearly holds or clearly does not.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from thzuur_lib.reproduce import claims as C

N, K = 20, 5
DT = 0.5


def run(msee, iters=3, masr=1.0, afpc=130.0, P_lim=200.0, speed=None, pk_level=1.0,
        pu=None, pb=None, zeta=None, afpc_series=None, masr_series=None, path="circle"):
    """A fake run record (the fields of RunResult.to_json that the claims read)."""
    if zeta is None:
        zeta = np.zeros((N, K))
        zeta[np.arange(N), np.arange(N) % K] = 1.0
    speed = np.full(N, 10.0) if speed is None else np.asarray(speed, dtype=float)
    v = np.c_[speed, np.zeros(N)]
    pk = zeta * 0.4 * pk_level
    pu = np.full(N, 0.4) if pu is None else np.asarray(pu, dtype=float)
    pb = np.full(N, 0.5) if pb is None else np.asarray(pb, dtype=float)
    afpc_series = [afpc] * iters if afpc_series is None else list(afpc_series)
    masr_series = [masr] * len(afpc_series) if masr_series is None else list(masr_series)
    return {
        "msee_mbit_per_joule": float(msee), "masr_bps_per_hz": float(masr),
        "afpc_w": float(afpc), "feasible": True,
        "msee_history": [float(msee)] * (iters + 1),
        "records": [{"iteration": i + 1, "masr": m, "afpc": a}
                    for i, (m, a) in enumerate(zip(masr_series, afpc_series))],
        "params": {"dt": DT, "pk_max": 0.4, "pu_ave": 0.4, "P_lim": float(P_lim), "T": N * DT},
        "design": {"zeta": zeta.tolist(), "pk": pk.tolist(), "pu": pu.tolist(),
                   "pb": pb.tolist(), "v": v.tolist()},
        "design_meta": {"path": path, "T_min_circle_s": 7.85},
    }


def default_setup(**over):
    """A default setup in which every claim about Figs. 2 to 6 holds."""
    fast_then_slow = np.r_[np.full(4, 15.0), np.full(N - 4, 10.0)]
    uneven = np.zeros((N, K))
    uneven[np.arange(N), np.r_[np.zeros(8, int), np.arange(N - 8) % K]] = 1.0
    jerky = 10.0 + 6.0 * (np.arange(N) % 2)
    d = {
        "initial": run(10.0, iters=0, masr=0.5, afpc=143.0),
        "msee-mi": run(15.21, iters=5, masr=0.9, afpc=126.0, speed=fast_then_slow, zeta=uneven,
                       afpc_series=[135, 130, 128, 126.5, 126], masr_series=[.6, .7, .8, .85, .9]),
        "msee-seq": run(15.20, iters=10, masr=0.9, afpc=126.0, speed=fast_then_slow, zeta=uneven),
        "msee-ftrj": run(11.06, iters=2, masr=0.6, afpc=143.0),
        "msee-fpow": run(11.97, iters=1, masr=0.55, afpc=128.0, speed=fast_then_slow),
        "masr-seq": run(13.0, iters=12, masr=1.0, afpc=158.0, speed=jerky,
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


def good_results():
    ent = default_setup()
    return {
        "fig2": [e for e in ent if e[0]["scheme"] != "initial" and e[0]["scheme"] != "masr-seq"],
        "fig3": [({"scheme": "initial", "T": 7.0}, run(8.0, iters=0, path="piriform")),
                 ({"scheme": "initial", "T": 10.0}, run(10.0, iters=0, path="circle"))],
        "fig4": ent, "fig5": ent, "fig6": ent,
        "fig7": sweep("fig7", "a_f", (0.005, 0.015, 0.025),
                      lambda s, a: run(RANK[s] * 10 / (1 + 40 * a))),
        "fig8": sweep("fig8", "T", (7.0, 8.0, 9.0, 10.0),
                      lambda s, T: run(RANK[s] * T - (0.3 if (s == "msee-mi" and T == 9.0) else 0))),
        "fig9": sweep("fig9", "p_ave", (1.0, 8.0),
                      lambda s, p: run(20.0 + (16.0 if p == 1.0 else 19.0)
                                       * (s == "msee-mi") + (RANK[s] - 1) * (s != "msee-mi"))),
        "fig10": sweep("fig10", "P_lim", (145.0, 200.0),
                       lambda s, P: run(1.0, afpc={"masr-seq": 158.0, "initial": 143.0,
                                                   "msee-ftrj": 143.0, "msee-fpow": 128.0}
                                        .get(s, 126.0), P_lim=P)),
    }


def by_id(claims):
    return {c["id"]: c for c in claims}


# ---------------------------------------------------------------- the whole set
def test_every_claim_holds_on_a_design_made_to_satisfy_them():
    got = C.evaluate_claims(good_results(), "per-user")
    assert len(got) == len(C.CLAIMS) >= 12
    assert len({c["figure"] for c in got}) >= 7
    bad = {c["id"]: (c["verdict"], c["evidence"]) for c in got if c["verdict"] != "holds"}
    assert not bad
    for c in got:
        assert c["c3_mode"] == "per-user" and c["claim"] and c["rule"] and c["evidence"]


def test_claims_without_their_figure_are_left_out():
    res = {k: v for k, v in good_results().items() if k in ("fig4", "fig9")}
    got = by_id(C.evaluate_claims(res, "sum"))
    assert "fig7-msee-falls" not in got and "fig3-piriform-start" not in got
    assert got["fig2-iterations"]["c3_mode"] == "sum"  # the default setup is shared
    assert "fig9-absolute-gain" in got


# ---------------------------------------------------------------- single claims
def test_iterations_claim_holds_and_fails():
    ok = by_id(C.evaluate_claims({"fig4": default_setup()}))["fig2-iterations"]
    assert ok["verdict"] == "holds" and ok["numbers"]["iterations_msee_mi"] == 5
    rev = default_setup(**{"msee-mi": run(15.21, iters=30)})
    no = by_id(C.evaluate_claims({"fig4": rev}))["fig2-iterations"]
    assert no["verdict"] == "does not hold"


def test_gain_about_paper_value():
    ok = by_id(C.evaluate_claims({"fig4": default_setup()}))["fig2-joint-gain"]
    assert ok["verdict"] == "holds"
    assert ok["numbers"]["gain_pct"]["msee-mi"] == pytest.approx(52.1, abs=0.01)
    small = default_setup(**{"msee-mi": run(10.5), "msee-seq": run(10.4)})
    assert by_id(C.evaluate_claims({"fig4": small}))["fig2-joint-gain"]["verdict"] == "does not hold"
    half = default_setup(**{"msee-mi": run(13.5)})  # 35 %: within 50 % of 52.1 %, not 20 %
    assert by_id(C.evaluate_claims({"fig4": half}))["fig2-joint-gain"]["verdict"] == "partly"


def test_mi_above_seq_within_noise_is_partly():
    res = {"fig4": default_setup(**{"msee-mi": run(15.19)})}  # 0.07 % below Seq
    assert by_id(C.evaluate_claims(res))["fig2-mi-above-seq"]["verdict"] == "partly"
    res = {"fig4": default_setup(**{"msee-mi": run(14.0)})}
    assert by_id(C.evaluate_claims(res))["fig2-mi-above-seq"]["verdict"] == "does not hold"


def test_afpc_dip_needs_a_fall_and_a_rise():
    falling = default_setup(**{"masr-seq": run(13.0, afpc=120.0,
                                               afpc_series=[140, 130, 125, 120])})
    c = by_id(C.evaluate_claims({"fig4": falling}))["fig4-masr-dip"]
    assert c["verdict"] == "partly" and c["numbers"]["min_at_iteration"] == 4
    flat = default_setup(**{"masr-seq": run(13.0, afpc=143.0, afpc_series=[143, 143, 143])})
    assert by_id(C.evaluate_claims({"fig4": flat}))["fig4-masr-dip"]["verdict"] == "does not hold"


def test_monotone_masr_and_afpc():
    zigzag = default_setup(**{"msee-seq": run(15.2, masr=0.9, afpc=140.0,
                                              afpc_series=[130, 140], masr_series=[0.9, 0.3])})
    c = by_id(C.evaluate_claims({"fig4": zigzag}))["fig4-monotone"]
    assert c["verdict"] == "partly"  # MSEE-MI still holds, MSEE-Seq does not
    assert c["numbers"]["msee-seq"]["afpc_steps_up"] == 1


def test_peak_power_of_scheduled_users():
    half = default_setup(**{"msee-mi": run(15.21, pk_level=0.5),
                            "msee-seq": run(15.2, pk_level=0.5)})
    c = by_id(C.evaluate_claims({"fig4": half}))["fig6-peak-power"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-mi"]["share_of_scheduled_slots_at_peak"] == 0.0


def test_relay_power_far_from_its_average_fails():
    high = default_setup(**{"msee-mi": run(15.21, pu=np.full(N, 0.8)),
                            "msee-seq": run(15.2, pu=np.full(N, 0.8))})
    assert by_id(C.evaluate_claims({"fig4": high}))["fig6-relay-average"]["verdict"] == "does not hold"


def test_absorption_curve_that_rises_does_not_hold():
    res = {"fig7": sweep("fig7", "a_f", (0.005, 0.025), lambda s, a: run(10 + 100 * a))}
    c = by_id(C.evaluate_claims(res))["fig7-msee-falls"]
    assert c["verdict"] == "does not hold"
    assert c["numbers"]["msee-mi"]["steps_not_down"] == 1


def test_network_power_gain_far_from_paper():
    res = {"fig9": sweep("fig9", "p_ave", (1.0, 8.0),
                         lambda s, p: run(20.0 + (2.0 if p == 1 else 1.0) * (s == "msee-mi")))}
    got = by_id(C.evaluate_claims(res))
    assert got["fig9-absolute-gain"]["verdict"] == "does not hold"
    assert got["fig9-relative-gap-grows"]["verdict"] == "does not hold"
    assert got["fig9-absolute-gain"]["numbers"]["msee_mi_minus_initial"] == {"1": 2.0, "8": 1.0}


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


def test_piriform_start_claim():
    res = {"fig3": [({"scheme": "initial", "T": 7.0}, run(8.0, path="circle"))]}
    assert by_id(C.evaluate_claims(res))["fig3-piriform-start"]["verdict"] == "does not hold"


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
