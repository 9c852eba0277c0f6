"""The model of Section II against hand-worked values, properties and bad input."""
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import thzuur_lib as tl
from thzuur_lib.params import Params

P = Params()


# --------------------------------------------------------------- parameters
def test_table1_derived_constants():
    # Table 1: P0 = 79.856 W, Pi = 88.63 W, nu0 = 4.03 m/s, N = T/dt = 100
    assert P.P0 == pytest.approx(79.856, abs=5e-4)
    assert P.Pi == pytest.approx(88.63, abs=5e-3)
    assert P.nu0 == pytest.approx(4.03, abs=5e-3)
    assert P.N == 100
    # hover power P0 + Pi ~ 168.5 W, and Eq. (11) at V = 0 gives the same
    assert P.P_hover == pytest.approx(168.5, abs=0.05)
    assert tl.flight_power(np.array(0.0), P) == pytest.approx(P.P_hover, rel=1e-12)


def test_hand_worked_constants():
    # P0 = (0.012/8) * 1.225 * 0.05 * 0.503 * 300^3 * 0.4^3, by hand
    assert P.P0 == pytest.approx(0.0015 * 1.225 * 0.05 * 0.503 * 27e6 * 0.064, rel=1e-12)
    # N0 = 10^(-19.6) mW/Hz * 1e10 Hz = 2.5119e-13 W
    assert P.N0 == pytest.approx(2.5118864e-13, rel=1e-6)
    # beta0: the table's -71 dB, the formula's -90.5 dB at 0.8 THz
    assert 10 * math.log10(P.beta0) == pytest.approx(-71.0)
    formula = Params(beta0_mode="formula")
    assert 10 * math.log10(formula.beta0) == pytest.approx(-90.51, abs=0.01)


def test_params_is_frozen():
    with pytest.raises(Exception):
        P.T = 3.0


@pytest.mark.parametrize("change, word", [
    ({"pk_ave": 0.0}, "pk_ave"), ({"pu_ave": -1.0}, "pu_ave"), ({"pb_max": 0.1}, "pb_max"),
    ({"pk_max": 0.05}, "pk_max"), ({"T": 10.05}, "multiple of dt"), ({"K": 0}, "K"),
    ({"q_I": (40.0, 0.0)}, "q_I"), ({"c13_mode": "x"}, "c13_mode"),
    ({"beta0_mode": "y"}, "beta0_mode"), ({"R1": 40.0}, "R1"), ({"v_max": float("nan")}, "v_max"),
])
def test_bad_parameters_raise(change, word):
    with pytest.raises(ValueError, match=word):
        P.replace(**change)


def test_unknown_parameter_name():
    with pytest.raises(ValueError, match="unknown parameter"):
        P.replace(speed=3)
    with pytest.raises(ValueError, match="unknown parameter"):
        P.with_strings({"speed": "3"})


def test_with_strings_reads_values():
    p = P.with_strings({"T": "7", "q_I": "20,5", "K": "3", "c13_mode": "physical"})
    assert p.N == 70 and p.q_I == (20.0, 5.0) and p.K == 3 and p.dv_max == pytest.approx(0.5)
    with pytest.raises(ValueError, match="K"):
        P.with_strings({"K": "2.5"})


def test_network_power_split():
    p = P.with_network_power(2.0)
    assert (p.pk_ave, p.pb_ave, p.pu_ave) == pytest.approx((0.2, 1.0, 0.8))
    assert (p.pk_max, p.pb_max, p.pu_max) == pytest.approx((0.8, 4.0, 3.2))


# ------------------------------------------------------------------- drops
def test_paper_drop_matches_companion_code():
    ue = tl.paper_drop(P)
    U = np.random.RandomState(5489).random_sample(5)
    r = np.sqrt(20 ** 2 + (30 ** 2 - 20 ** 2) * U)
    assert np.allclose(np.linalg.norm(ue, axis=1), r)
    ang = 2 * np.pi * np.arange(1, 6) / 5
    unit = np.column_stack([np.cos(ang), np.sin(ang)])
    assert np.allclose(ue / np.linalg.norm(ue, axis=1)[:, None], unit, atol=1e-12)
    # UE 5 sits next to q_I = (25, 0)
    d = np.linalg.norm(ue - np.array(P.q_I), axis=1)
    assert int(np.argmin(d)) == 4


def test_seeded_drops_are_deterministic_and_in_annulus():
    a, b = tl.random_drop(P, 7), tl.random_drop(P, 7)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, tl.random_drop(P, 8))
    for s in range(20):
        r = np.linalg.norm(tl.random_drop(P, s), axis=1)
        assert np.all((r >= 20) & (r <= 30))


def test_seeded_drop_known_value():
    # numpy's PCG64 stream is fixed across machines; this pins the first user of seed 0
    U = np.random.default_rng(0).random(5)
    r0 = math.sqrt(400 + 500 * U[0])
    assert np.linalg.norm(tl.random_drop(P, 0)[0]) == pytest.approx(r0, rel=1e-14)


def test_explicit_users_are_checked():
    good = [[25, 0], [0, 25], [-25, 0], [0, -25], [21, 0]]
    assert tl.user_positions(P, coords=good).shape == (5, 2)
    with pytest.warns(UserWarning, match="outside the drop ring"):  # accepted (issue 14)
        tl.user_positions(P, coords=[[5, 0]] + good[1:])
    with pytest.raises(ValueError, match="underflows"):
        tl.user_positions(P, coords=[[1e6, 0]] + good[1:])
    with pytest.raises(ValueError, match="K = 5"):
        tl.user_positions(P, coords=good[:3])
    with pytest.raises(ValueError, match="shape"):
        tl.user_positions(P, coords=[1, 2, 3])


# ---------------------------------------------------------------- channel
def test_channel_gain_hand_value():
    # d = sqrt(25^2 + 10^2); h = 10^-7.1 exp(-0.005 d) / d^2
    q = np.array([[25.0, 0.0]])
    d = math.sqrt(725.0)
    assert tl.distance_uav_bs(q, (0, 0), 10.0)[0] == pytest.approx(d)
    assert tl.gain_bs(q, P)[0] == pytest.approx(10 ** -7.1 * math.exp(-0.005 * d) / 725.0, rel=1e-12)
    assert tl.normalised_gain_bs(q, P)[0] == pytest.approx(tl.gain_bs(q, P)[0] / P.N0)


def test_shapes():
    d = tl.initial_design(P)
    ue = tl.paper_drop(P)
    assert tl.normalised_gain_users(d.q, ue, P).shape == (100, 5)
    assert tl.normalised_gain_bs(d.q, P).shape == (100,)
    assert tl.asr(d, P, ue).shape == (5,)


# ------------------------------------------------------------------- rates
def test_rates_hand_value():
    g_ku = np.array([[3000.0]])
    g_bu = np.array([380.0])
    pk, pu, pb = np.array([[0.1]]), np.array([0.4]), np.array([0.5])
    snr_b = 300 * 0.4 * 380 / (0.9 * 380 + 300 + 1)
    snr_u = 300 / (0.5 * 380 + 1)
    assert tl.snr_bs(pk, pu, pb, g_ku, g_bu)[0, 0] == pytest.approx(snr_b)
    assert tl.snr_relay(pk, pb, g_ku, g_bu)[0, 0] == pytest.approx(snr_u)
    sec = 0.5 * (math.log2(1 + snr_b) - math.log2(1 + snr_u))
    assert tl.secrecy_rate(np.ones((1, 1)), pk, pu, pb, g_ku, g_bu)[0, 0] == pytest.approx(sec)


pos = st.floats(1e-3, 1e3)


@settings(max_examples=200, deadline=None)
@given(pk=pos, pu=pos, pb=pos, gk=st.floats(1e-2, 1e5), gb=st.floats(1e-2, 1e5),
       f=st.floats(1.01, 10.0))
def test_snr_monotone_in_sender_power(pk, pu, pb, gk, gb, f):
    a = lambda x: np.array([[x]])
    b = lambda x: np.array([x])
    s0 = tl.snr_bs(a(pk), b(pu), b(pb), a(gk), b(gb))[0, 0]
    assert tl.snr_bs(a(pk * f), b(pu), b(pb), a(gk), b(gb))[0, 0] >= s0 * (1 - 1e-12)
    assert tl.snr_bs(a(pk), b(pu * f), b(pb), a(gk), b(gb))[0, 0] >= s0 * (1 - 1e-12)
    # jamming lowers both SNRs
    assert tl.snr_bs(a(pk), b(pu), b(pb * f), a(gk), b(gb))[0, 0] <= s0 * (1 + 1e-12)
    u0 = tl.snr_relay(a(pk), b(pb), a(gk), b(gb))[0, 0]
    assert tl.snr_relay(a(pk * f), b(pb), a(gk), b(gb))[0, 0] >= u0 * (1 - 1e-12)
    assert tl.snr_relay(a(pk), b(pb * f), a(gk), b(gb))[0, 0] <= u0 * (1 + 1e-12)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_secrecy_rate_never_negative(seed):
    rng = np.random.default_rng(seed)
    N, K = 7, 3
    zeta = (rng.random((N, K)) < 0.5).astype(float)
    args = (zeta, rng.random((N, K)) * 2, rng.random(N) * 2, rng.random(N) * 5,
            10 ** rng.uniform(-2, 5, (N, K)), 10 ** rng.uniform(-2, 5, N))
    assert np.all(tl.secrecy_rate(*args) >= 0)


# ------------------------------------------------------------ flight power
def test_flight_power_terms_hand_values():
    V = 10.0
    t = tl.flight_power_terms(np.array([V]), P)
    assert t["blade_profile"][0] == pytest.approx(79.85628 * (1 + 3 * 100 / 120 ** 2))
    assert t["parasite"][0] == pytest.approx(0.5 * 0.6 * 1.225 * 0.05 * 0.503 * 1000)
    x = V ** 2 / (2 * P.nu0 ** 2)
    assert t["induced"][0] == pytest.approx(P.Pi * math.sqrt(math.sqrt(1 + x ** 2) - x), rel=1e-9)
    assert tl.flight_power(np.array([[6.0, 8.0]]), P)[0] == pytest.approx(sum(v[0] for v in t.values()))


def test_speed_of_least_power():
    v = tl.speed_of_least_power(P)
    assert 5 < v < 15
    assert tl.flight_power(np.array(v), P) < tl.flight_power(np.array(v - 0.5), P)
    assert tl.flight_power(np.array(v), P) < tl.flight_power(np.array(v + 0.5), P)


# ----------------------------------------------------- metrics, initial design
def test_initial_design_paper_drop():
    d = tl.initial_design(P)
    ue = tl.paper_drop(P)
    m = tl.evaluate(d, P, ue)
    rep = tl.check_constraints(d, P)
    assert rep.feasible, str(rep)
    assert d.meta["path"] == "circle"
    assert 10 < m.msee < 100  # "tens of Mbit/J"
    # MSEE = B * min ASR / AFPC / 1e6
    assert m.msee == pytest.approx(P.B_hz * m.asr.min() / m.afpc / 1e6)
    assert m.masr == pytest.approx(m.asr.min())
    assert m.afpc == pytest.approx(np.mean(tl.flight_power(d.v, P)))


def test_initial_schedule_round_robin_blocks():
    z = tl.initial_schedule(P.replace(K=3))
    assert z.shape == (100, 3)
    assert list(z.sum(axis=0)) == [33, 33, 33] and z.sum(axis=1).max() == 1
    assert np.all(z[:33, 0] == 1) and np.all(z[33:66, 1] == 1)


def test_piriform_for_short_mission_and_error_for_too_short():
    p7 = P.replace(T=7.0)
    d = tl.initial_design(p7)
    assert d.meta["path"] == "piriform"
    assert tl.check_constraints(d, p7).feasible
    with pytest.raises(tl.NoCyclicPathError, match="no cyclic path"):
        tl.initial_design(P.replace(T=2.0))


def test_c13_readings_differ_on_the_circle():
    d = tl.initial_design(P)
    assert tl.check_constraints(d, P, c13_mode="per-slot")["C13"].holds
    phys = tl.check_constraints(d, P, c13_mode="physical")["C13"]
    assert not phys.holds and phys.violation > 0.3


def _broken(design, name):
    """A copy of ``design`` in which only constraint ``name`` is broken."""
    z, pk, pu, pb, q, v = (np.array(getattr(design, a)) for a in ("zeta", "pk", "pu", "pb", "q", "v"))
    if name == "C1":
        z[0, 0] = 0.5
        pk[0, 0] = 0.1  # keep C3 (0.5 * 0.1 below the budget)
    elif name == "C2":
        z[0, 1] = 1.0  # two users in slot 0; C3 needs the spare budget of an idle slot
        pk[0, 1] = 0.0
    elif name == "C3":
        # per-user budget (default): user 1 takes 10 of user 2's slots at peak power
        z[20:30, 1], z[20:30, 0] = 0.0, 1.0
        pk[20:30, 1] = 0.0
        pk[:30, 0] = 0.4
    elif name == "C4":
        pk[0, 0] = 0.45
        pk[1:21, 0] = 0.0
    elif name == "C5":
        pu[:] = 0.41
    elif name == "C6":
        pu[0] = 1.7
        pu[1:] = (0.4 * 100 - 1.7) / 99
    elif name == "C7":
        pb[:] = 0.51
    elif name == "C8":
        pb[0] = -0.1
    elif name == "C11":
        v[3] += 1.0
        v[4] -= 1.0
    return tl.Design(zeta=z, pk=pk, pu=pu, pb=pb, q=q, v=v)


@pytest.mark.parametrize("name", ["C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C11"])
def test_checker_flags_each_constraint_alone(name):
    d = tl.initial_design(P)
    rep = tl.check_constraints(_broken(d, name), P)
    assert rep.failed() == [name], str(rep)


def test_c3_readings():
    d = tl.initial_design(P)
    z, pk = np.array(d.zeta), np.array(d.pk)
    pk[z == 1] = 0.12  # every user at 0.12 W in its 20 slots: 0.024 W each, 0.12 W in all
    d2 = d.with_(pk=pk)
    assert tl.check_constraints(d2, P).feasible  # per-user budget 0.1 W each
    shared = tl.check_constraints(d2, P.replace(c3_mode="sum"))
    assert shared.failed() == ["C3"] and shared["C3"].violation == pytest.approx(0.02)
    assert P.c3_mode == "per-user"


def test_checker_flags_motion_constraints_alone():
    base = tl.Params()
    d = tl.initial_design(base)
    # C9: a power budget below the circle's AFPC
    rep = tl.check_constraints(d, base.replace(P_lim=140.0))
    assert rep.failed() == ["C9"]
    # C10: path shifted (C11 still holds because v is unchanged)
    shifted = d.with_(q=np.asarray(d.q) + 0.5)
    assert tl.check_constraints(shifted, base).failed() == ["C10"]
    # C12: v_max below the circle's speed (~15.9 m/s); C13 still holds
    assert tl.check_constraints(d, base.replace(v_max=15.0)).failed() == ["C12"]
    # C13: one kink in the velocity that keeps q consistent is impossible without
    # touching C11, so lower the bound instead
    assert tl.check_constraints(d, base.replace(a_max=0.5)).failed() == ["C13"]
    # C14: a region radius just inside the circle's (q_I moved onto it, so C10 fails too)
    rep14 = tl.check_constraints(d, base.replace(R2=24.99, R1=10.0, q_I=(24.99, 0.0)))
    assert "C14" in rep14.failed() and rep14["C14"].violation == pytest.approx(0.01, rel=1e-6)


# -------------------------------------------------------------------- CLI
def run_cli(args, capsys):
    rc = tl.cli.main(args)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_params_json(capsys):
    rc, out, _ = run_cli(["params", "--json"], capsys)
    d = json.loads(out)
    assert rc == 0
    assert round(d["P0"], 3) == 79.856 and round(d["Pi"], 2) == 88.63
    assert round(d["nu0"], 2) == 4.03 and d["N"] == 100


def test_cli_run_initial_json(tmp_path, capsys):
    out = tmp_path / "out.json"
    rc, text, _ = run_cli(["run", "--scheme", "initial", "--seed", "0", "--json", str(out)], capsys)
    assert rc == 0 and "MSEE" in text
    d = json.loads(out.read_text())
    for key in ("scheme", "msee_mbit_per_joule", "asr_bps_per_hz", "masr_bps_per_hz", "afpc_w",
                "feasible", "violations", "msee_history", "wall_s", "params", "design"):
        assert key in d
    assert d["feasible"] is True and len(d["msee_history"]) == 1
    assert 10 < d["msee_mbit_per_joule"] < 100
    assert set(d["violations"]) == {f"C{i}" for i in range(1, 15)}
    assert np.asarray(d["design"]["q"]).shape == (100, 2)


def test_cli_ue_file(tmp_path, capsys):
    f = tmp_path / "ue.json"
    f.write_text(json.dumps({"ue": [[25, 0], [0, 25], [-25, 0], [0, -25], [21, 0]]}))
    rc, _, _ = run_cli(["run", "--scheme", "initial", "--ue-file", str(f), "--no-progress"], capsys)
    assert rc == 0


@pytest.mark.parametrize("args, word", [
    (["run", "--scheme", "nope"], "unknown scheme"),
    (["run", "--scheme", "initial", "--set", "T=2"], "no cyclic path"),
    (["run", "--scheme", "initial", "--set", "bogus=1"], "unknown parameter"),
    (["run", "--scheme", "initial", "--set", "T"], "name=value"),
    (["run", "--scheme", "initial", "--drop", "other"], "unknown drop"),
    (["run", "--scheme", "initial", "--ue-file", "/nonexistent.json"], "no such file"),
    (["params", "--set", "pk_ave=-1"], "pk_ave"),
])
def test_cli_bad_input_exits_2(args, word, capsys):
    rc, _, err = run_cli(args, capsys)
    assert rc == 2
    assert word in err and err.count("\n") == 1


def test_cli_malformed_ue_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    rc, _, err = run_cli(["run", "--scheme", "initial", "--ue-file", str(bad)], capsys)
    assert rc == 2 and "not valid JSON" in err
    out = tmp_path / "out.json"
    out.write_text(json.dumps({"ue": [[1, 1], [0, 25], [-25, 0], [0, -25], [21, 0]]}))
    rc, _, err = run_cli(["run", "--scheme", "initial", "--ue-file", str(out), "--no-progress"],
                         capsys)
    assert rc == 0 and "warning:" in err and "outside the drop ring" in err  # accepted (issue 14)


def test_cli_argparse_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        tl.cli.main(["run"])
    assert exc.value.code == 2
