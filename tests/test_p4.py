"""Tests of block (P4): the (P4.5) model and the Dinkelbach loop (Algorithm 1)."""
from __future__ import annotations

import math

import cvxpy as cp
import numpy as np
import pytest

import thzuur_lib.solver as solver_mod
from thzuur_lib import Params, check_constraints, evaluate, initial_design, paper_drop
from thzuur_lib.blocks import apply_block
from thzuur_lib.channel import distance_uav_bs, distance_uav_users
from thzuur_lib.rates import rate_bs, rate_relay
from thzuur_lib.channel import normalised_gain_bs, normalised_gain_users
from thzuur_lib.solver import SolveInfo
from thzuur_lib.subproblems.p4_trajectory import _KAPPA, build_p45_model, exact_ratio, solve_p4

# N = 20 slots, K = 2 users: the smallest case for which initial_design finds a loop
SMALL = Params().replace(K=2, T=8.0, dt=0.4)


@pytest.fixture(scope="module")
def small():
    p = SMALL
    ue = paper_drop(p)
    return p, ue, initial_design(p)


@pytest.fixture(scope="module")
def small_result(small):
    p, ue, d = small
    return solve_p4(d, p, ue, max_rounds=4)


def _exact_slacks(model, q, v, p, ue):
    """Exact r, w, u, s (model units) at (q, v), as set_point computes them."""
    return model.set_point(q, v, 0.0, 1e3, p, ue)


def test_model_is_dcp_and_dpp(small):
    p, ue, d = small
    for objective in ("msee", "masr"):
        model = build_p45_model(d, p, ue, objective)
        assert model.problem.is_dcp()
        dpp = build_p45_model(d, p, ue, objective, dpp=True)
        assert dpp.problem.is_dcp() and dpp.problem.is_dpp()
        assert len(model.pairs) == int((d.zeta * d.pk > 0).sum())


def test_model_rate_is_tight_at_expansion_point(small):
    """At the expansion point the left side of (48c) equals the exact ASR without (.)^+."""
    p, ue, d = small
    model = build_p45_model(d, p, ue)
    sl = _exact_slacks(model, d.q, d.v, p, ue)
    model.problem = model.assemble(model.par)
    var = model.variables
    var["q"].value, var["r"].value, var["s"].value = d.q, sl["r"], sl["s"]
    var["w"].value, var["u"].value = sl["w"], sl["u"]
    g_ku, g_bu = normalised_gain_users(d.q, ue, p), normalised_gain_bs(d.q, p)
    diff = 0.5 * (rate_bs(d.zeta, d.pk, d.pu, d.pb, g_ku, g_bu)
                  - rate_relay(d.zeta, d.pk, d.pb, g_ku, g_bu)).mean(axis=0)
    np.testing.assert_allclose(var["rate"].value, diff, rtol=1e-9, atol=1e-12)


def test_model_rate_is_a_lower_bound_nearby(small):
    """(48c) is a restriction: at perturbed positions the model rate <= the exact rate.

    The slacks are set to the best values the model allows at ``q``: r, w exact,
    u = sqrt(dist_sq_lin), s = f43_lb(u) / kappa (the tightest (48d)).
    """
    p, ue, d = small
    model = build_p45_model(d, p, ue)                 # expansion point d.q (constants)
    rng = np.random.default_rng(0)
    nn, kk = model.pairs.T
    for _ in range(5):
        q = d.q + rng.normal(scale=2.0, size=d.q.shape)
        dk = distance_uav_users(q, ue, p.H)[nn, kk]
        db = distance_uav_bs(q, p.q_b, p.H)
        var, par = model.variables, model.par
        var["q"].value = q
        var["r"].value = dk ** 2 * np.exp(p.a_f * dk) / _KAPPA
        var["w"].value = db ** 2 * np.exp(p.a_f * db) / _KAPPA
        lin = par["dl_c"] + np.sum(par["dl_g"] * q[nn], axis=1)
        u = np.sqrt(np.maximum(lin, 0.0))
        var["u"].value = u
        var["s"].value = par["f43_c"] + par["f43_u"] * u
        assert np.all(var["s"].value > 0)
        g_ku, g_bu = normalised_gain_users(q, ue, p), normalised_gain_bs(q, p)
        diff = 0.5 * (rate_bs(d.zeta, d.pk, d.pu, d.pb, g_ku, g_bu)
                      - rate_relay(d.zeta, d.pk, d.pb, g_ku, g_bu)).mean(axis=0)
        assert np.all(var["rate"].value <= diff + 1e-12)


@pytest.mark.parametrize("dist", [10.0, 25.0, 60.8])
def test_pathloss_epigraph_is_exact(small, dist):
    """Minimising r at a fixed position returns d^2 exp(a_f d) / kappa (rk_ub exact)."""
    p, ue, d = small
    model = build_p45_model(d, p, ue)
    _exact_slacks(model, d.q, d.v, p, ue)
    var = model.variables
    prob = cp.Problem(cp.Minimize(cp.sum(var["r"]) + cp.sum(var["w"])),
                      model.problem.constraints + [var["q"] == d.q, var["v"] == d.v])
    prob.solve(solver=cp.CLARABEL)
    nn, kk = model.pairs.T
    dk = distance_uav_users(d.q, ue, p.H)[nn, kk]
    np.testing.assert_allclose(var["r"].value, dk ** 2 * np.exp(p.a_f * dk) / _KAPPA, rtol=1e-5)
    # the paper's Remark route: t1 >= D^2, t2 >= a t1^{3/2}, t2 + rel_entr(t1, y) <= 0
    t1, t2, y = cp.Variable(), cp.Variable(), cp.Variable()
    rem = cp.Problem(cp.Minimize(y), [t1 >= dist ** 2, t2 >= p.a_f * cp.power(t1, 1.5),
                                      t2 + cp.rel_entr(t1, y) <= 0])
    rem.solve(solver=cp.CLARABEL)
    assert rem.is_dcp()
    assert math.isclose(y.value, dist ** 2 * math.exp(p.a_f * dist), rel_tol=1e-5)


def test_block_feasible_and_not_worse(small, small_result):
    p, ue, d = small
    prop = small_result
    assert check_constraints(prop.design, p).feasible
    before, after = evaluate(d, p, ue).msee, evaluate(prop.design, p, ue).msee
    assert after >= before
    assert after > 1.05 * before          # the first rounds do improve on this case
    np.testing.assert_array_equal(prop.design.pu, d.pu)
    np.testing.assert_array_equal(prop.design.zeta, d.zeta)
    info = prop.info
    assert info["iterations"] >= 1 and len(info["lambda"]) == info["iterations"]
    assert len(info["exact_trace"]) == info["iterations"] + 1
    # lambda is the exact ratio; B lambda / P_lim / 1e6 is the exact MSEE of the point
    lam0 = info["lambda"][0]
    assert math.isclose(p.B_hz * lam0 / p.P_lim / 1e6, before, rel_tol=1e-12)
    # accepted rounds never lower the exact MSEE
    assert all(b >= a for a, b in zip(info["msee"], info["msee"][1:]))
    assert prop.model_value is not None and prop.model_value > 0


def test_block_masr_objective(small):
    p, ue, d = small
    prop = solve_p4(d, p, ue, objective="masr", max_rounds=3)
    rep = check_constraints(prop.design, p)
    assert [c for c in rep.failed() if c != "C9"] == []
    assert evaluate(prop.design, p, ue).masr >= evaluate(d, p, ue).masr


def test_apply_block_accepts_improvement(small):
    p, ue, d = small
    new, rec = apply_block("p4", solve_p4, d, p, ue, max_rounds=2)
    assert rec["after"] >= rec["before"]
    assert check_constraints(new, p).feasible


def test_injected_solver_exception_keeps_design(small, monkeypatch):
    p, ue, d = small

    def boom(prob, *a, **k):
        raise cp.error.SolverError("injected")

    monkeypatch.setattr(solver_mod, "solve_problem", boom)
    new, rec = apply_block("p4", solve_p4, d, p, ue)
    assert new is d
    assert "injected" in rec["status"]


def test_injected_failed_status_keeps_design(small, monkeypatch):
    p, ue, d = small
    monkeypatch.setattr(solver_mod, "solve_problem",
                        lambda prob, *a, **k: SolveInfo(status="infeasible", log=["injected"]))
    new, rec = apply_block("p4", solve_p4, d, p, ue)
    assert new is d
    assert "infeasible" in rec["status"]
    assert rec["info"]["stop"].startswith("solver status")


def test_exact_ratio_units(small):
    p, ue, d = small
    masr, pf, ratio = exact_ratio(d, p, ue)
    m = evaluate(d, p, ue)
    assert math.isclose(p.B_hz * ratio / p.P_lim / 1e6, m.msee, rel_tol=1e-12)
    assert math.isclose(pf * p.P_lim, m.afpc, rel_tol=1e-12)


@pytest.mark.parametrize("dpp", [False, True], ids=["rebuilt", "dpp"])
def test_pairs_with_no_secrecy_rate_get_weight_zero(small, dpp):
    """(.)^+ kept: with a slot whose secrecy rate is negative, the model rate at the
    expansion point equals the exact ASR (with (.)^+), not the plain sum; in the DPP
    model the weights are a parameter."""
    p, ue, d = small
    n_bad = int(np.argmax(d.zeta.sum(axis=1) > 0))       # a scheduled slot
    pb = d.pb.copy()
    pb[n_bad] = 0.0                                       # no jamming: the relay overhears
    pk = d.pk.copy()
    pk[n_bad] = p.pk_max * d.zeta[n_bad]                  # loud user, weak relay
    pu = d.pu.copy()
    pu[n_bad] = 1e-3
    dd = d.with_(pb=pb, pk=pk, pu=pu)
    g_ku, g_bu = normalised_gain_users(dd.q, ue, p), normalised_gain_bs(dd.q, p)
    x = rate_bs(dd.zeta, dd.pk, dd.pu, dd.pb, g_ku, g_bu) - rate_relay(dd.zeta, dd.pk, dd.pb,
                                                                      g_ku, g_bu)
    assert x[n_bad].min() < 0                              # the case is what it claims
    model = build_p45_model(dd, p, ue, dpp=dpp)
    sl = _exact_slacks(model, dd.q, dd.v, p, ue)
    A_on = model.par["A_on"]
    assert np.count_nonzero((A_on.value if dpp else A_on).sum(axis=0)) == len(model.pairs) - 1
    var = model.variables
    var["q"].value, var["r"].value, var["s"].value = dd.q, sl["r"], sl["s"]
    var["w"].value, var["u"].value = sl["w"], sl["u"]
    if dpp:
        var["x"].value = var["pair_rate"].value        # the hypograph slack, tight
    np.testing.assert_allclose(var["rate"].value, evaluate(dd, p, ue).asr, rtol=1e-9,
                               atol=1e-12)
    assert np.max(var["rate"].value - 0.5 * x.mean(axis=0)) > 1e-6   # the plain sum is lower


def test_dpp_block_takes_the_steps_of_the_rebuilt_one(small):
    """The DPP (P4.5), compiled once per visit, and the model rebuilt with constants
    at every round are the same problem: the block takes the same steps and returns
    the same design, within the solver's accuracy (its gap tolerance is 1e-6)."""
    p, ue, d = small
    a = solve_p4(d, p, ue, max_rounds=4, dpp=False)
    b = solve_p4(d, p, ue, max_rounds=4, dpp=True)
    assert a.info["accepted"] == b.info["accepted"]
    np.testing.assert_allclose(b.design.q, a.design.q, rtol=0, atol=1e-3)   # m
    assert evaluate(b.design, p, ue).msee == pytest.approx(evaluate(a.design, p, ue).msee,
                                                           rel=1e-6)


def test_visits_share_one_compiled_model_with_their_own_data(small):
    """With one pair per slot, a visit takes the model an earlier visit compiled; every
    datum of the visit (schedule, powers, user positions of the pairs) is a parameter, so
    at another design the shared model solves the same problem as a new one."""
    p, ue, d = small
    first = solve_p4(d, p, ue, max_rounds=2)
    second = solve_p4(d, p, ue, max_rounds=2)
    assert second.info["model_cached"]
    assert second.info["accepted"] == first.info["accepted"]
    np.testing.assert_array_equal(second.design.q, first.design.q)   # the same data
    # another schedule (users swapped in every slot) and other powers
    other = d.with_(zeta=d.zeta[:, ::-1].copy(), pk=0.7 * d.pk[:, ::-1], pu=0.8 * d.pu,
                    pb=1.3 * d.pb)
    shared = build_p45_model(other, p, ue, dpp=True)
    assert shared.cached
    fresh = build_p45_model(other, p, ue, dpp=True, reuse=False)
    assert not fresh.cached and fresh.problem is not shared.problem
    values = []
    for model in (shared, fresh):
        model.set_point(other.q, other.v, 0.9 * exact_ratio(other, p, ue)[2], 5.0, p, ue)
        sol = solver_mod.solve_problem(model.problem)
        assert sol.status == cp.OPTIMAL
        values.append((model.problem.value, model.variables["q"].value.copy()))
    assert values[0][0] == pytest.approx(values[1][0], rel=1e-6)
    np.testing.assert_allclose(values[0][1], values[1][1], rtol=0, atol=1e-3)   # m


def test_model_optimum_is_not_below_a_converged_point():
    """The expansion point is feasible for (P4.5) with value 0, so the solver's optimum is
    >= 0.  At MSEE-FPow's final design (N = 50, K = 3) with a 1 mm trust radius, Clarabel
    returned -2.3e-4 (optimal_inaccurate) before the objective was scaled
    (``p4_trajectory.OBJECTIVE_SCALE``)."""
    from thzuur_lib import run_scheme
    from thzuur_lib.subproblems.p4_trajectory import P4_ATTEMPTS
    p = Params().replace(K=3, dt=0.2)
    ue = paper_drop(p)
    d = run_scheme("msee-fpow", p, ue).design
    model = build_p45_model(d, p, ue)
    lam = exact_ratio(d, p, ue)[2]
    model.set_point(d.q, d.v, lam, 1e-3, p, ue)
    sol = solver_mod.solve_problem(model.problem, attempts=P4_ATTEMPTS)
    assert sol.status == cp.OPTIMAL
    assert float(model.variables["psi"].value) - lam * float(model.variables["omega"].value) > -1e-6


def test_gap_tol_reaches_clarabel_and_stops_it_earlier(small, monkeypatch):
    """``gap_tol`` sets the first attempt's gap tolerances (the drivers' loose phase uses
    1e-5); on one model the looser test stops on the same path, no later, at an optimum
    within about the tolerance; values outside (0, 1) are refused."""
    p, ue, d = small
    loose, tight = solver_mod.gap_attempts(1e-5), solver_mod.gap_attempts(1e-6)
    assert loose[0][0] == "clarabel-gap1e-5" and tight[0][0] == "clarabel-gap1e-6"
    assert loose[0][2]["tol_gap_abs"] == loose[0][2]["tol_gap_rel"] == 1e-5
    assert solver_mod.gap_attempts(1e-5) is loose            # one chain per value
    seen = []
    real = solver_mod.solve_problem

    def spy(prob, attempts=solver_mod.ATTEMPTS, accept=None):
        seen.append(attempts)
        return real(prob, attempts, accept)

    monkeypatch.setattr(solver_mod, "solve_problem", spy)
    prop = solve_p4(d, p, ue, max_rounds=2, gap_tol=1e-5, objective_scale=1.0)
    assert seen and all(a is loose for a in seen)
    assert prop.info["attempts"][0] == "clarabel-gap1e-5"
    monkeypatch.setattr(solver_mod, "solve_problem", real)
    model = build_p45_model(d, p, ue, objective_scale=1.0)
    out = []
    for chain in (tight, loose):
        sol = solver_mod.solve_problem(model.problem, attempts=chain)
        assert sol.status == cp.OPTIMAL
        out.append((model.problem.solver_stats.num_iters, model.problem.value))
    assert out[1][0] <= out[0][0]
    assert out[1][1] == pytest.approx(out[0][1], abs=1e-4)
    for bad in (0.0, -1e-5, 1.0):
        with pytest.raises(ValueError, match="gap_tol"):
            solve_p4(d, p, ue, gap_tol=bad)


def test_the_drivers_loose_phase_passes_the_looser_gap(small, monkeypatch):
    """Inside the drivers, a (P4) visit before the tight phase gets ``gap_tol=1e-5`` and the
    unscaled objective; a tight visit gets the block's defaults for both."""
    from thzuur_lib import bcd
    from thzuur_lib.blocks import BlockProposal
    p, ue, d = small
    seen = []

    def fake_p4(design, params, ue, objective="msee", **kw):
        seen.append(kw)
        return BlockProposal(design=design, status="optimal")

    blocks = {**bcd._blocks(), "p4": fake_p4}
    monkeypatch.setattr(bcd, "_blocks", lambda: blocks)
    bcd.run_sequential(d, p, ue, ["p4"])      # a pass with no gain: loose, then tight, stop
    assert [(k.get("gap_tol"), k.get("objective_scale")) for k in seen] == [(1e-5, 1.0),
                                                                            (None, None)]
