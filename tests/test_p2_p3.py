"""Blocks (P2) relay power and (P3.1) jamming power: models, SCA, acceptance."""
from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

import thzuur_lib.solver as solver_mod
from thzuur_lib import (Params, check_constraints, evaluate, initial_design, paper_drop,
                        normalised_gain_bs, normalised_gain_users, rate_bs, rate_relay)
from thzuur_lib.blocks import apply_block
from thzuur_lib.solver import SolveInfo
from thzuur_lib.subproblems.p2_relay_power import build_p2_model, p2_model_value_at, solve_p2
from thzuur_lib.subproblems.p3_jamming_power import (build_p3_model, p3_exact_value_at,
                                                     p3_model_value_at, solve_p3)

SMALL = Params().replace(K=2, T=6.0, dt=0.3)      # N = 20, piriform start
IDLE = Params().replace(K=3, T=5.0, dt=0.2)       # N = 25, one idle slot


@pytest.fixture(scope="module")
def small():
    ue = paper_drop(SMALL)
    return SMALL, ue, initial_design(SMALL)


def _no_plus_asr(design, params, ue):
    """(1/N) sum_n 1/2 (R_b - R_u) without (.)^+, bps/Hz, from the rates module."""
    g = normalised_gain_users(design.q, ue, params)
    gb = normalised_gain_bs(design.q, params)
    diff = (rate_bs(design.zeta, design.pk, design.pu, design.pb, g, gb)
            - rate_relay(design.zeta, design.pk, design.pb, g, gb))
    return 0.5 * diff.mean(axis=0)


# ------------------------------------------------------------------ models
def test_models_are_dcp_and_p3_is_dpp(small):
    params, ue, d = small
    prob2 = build_p2_model(d, params, ue).problem
    assert prob2.is_dcp()
    prob3 = build_p3_model(d, params, ue).problem
    assert prob3.is_dcp() and prob3.is_dpp()
    prob3b = build_p3_model(d, params, ue, parametrized=False).problem
    assert prob3b.is_dcp()


def test_model_at_start_equals_exact_asr(small):
    params, ue, d = small
    exact = evaluate(d, params, ue).asr
    assert np.allclose(p2_model_value_at(d.pu, d, params, ue), exact, rtol=1e-10)
    assert np.allclose(p3_model_value_at(d.pb, d.pb, d, params, ue), exact, rtol=1e-10)


@settings(max_examples=25, deadline=None)
@given(u=arrays(float, 20, elements=st.floats(0.0, 1.0)),
       b=arrays(float, 20, elements=st.floats(0.0, 1.0)),
       b0=arrays(float, 20, elements=st.floats(0.0, 1.0)))
def test_model_terms_match_rates_module(u, b, b0):
    params = SMALL
    ue = paper_drop(params)
    d = initial_design(params)
    pu, pb, pb0 = params.pu_max * u, params.pb_max * b, params.pb_max * b0
    # (P2): exact in p_u (no (.)^+)
    dp = d.with_(pu=pu)
    assert np.allclose(p2_model_value_at(pu, dp, params, ue), _no_plus_asr(dp, params, ue),
                       rtol=1e-9, atol=1e-12)
    # (P3): the exact form matches, and (P3.1)'s tangent model is a lower bound, tight at pb0
    db = d.with_(pb=pb)
    exact3 = p3_exact_value_at(pb, d, params, ue)
    assert np.allclose(exact3, _no_plus_asr(db, params, ue), rtol=1e-9, atol=1e-12)
    assert np.all(p3_model_value_at(pb, pb0, d, params, ue) <= exact3 + 1e-12)
    assert np.allclose(p3_model_value_at(pb0, pb0, d, params, ue),
                       p3_exact_value_at(pb0, d, params, ue), rtol=1e-12)


# ------------------------------------------------------------------ blocks
@pytest.mark.parametrize("solve", [solve_p2, solve_p3])
def test_block_feasible_and_not_worse(small, solve):
    params, ue, d = small
    before = evaluate(d, params, ue).msee
    prop = solve(d, params, ue)
    assert prop.status.startswith("optimal")
    assert check_constraints(prop.design, params).feasible
    after = evaluate(prop.design, params, ue).msee
    assert after >= before
    assert after > before * (1 + 1e-4)          # both blocks do improve this start
    # only the block's own variable moved
    other = "pb" if solve is solve_p2 else "pu"
    for name in ("zeta", "pk", "q", "v", other):
        assert np.array_equal(getattr(prop.design, name), getattr(d, name))
    assert prop.solver_s > 0 and prop.solve_s >= prop.solver_s
    # model value (Mbit/J) is a conservative estimate of the exact MSEE
    assert prop.model_value <= after * (1 + 1e-6)


def test_p3_sca_model_nondecreasing(small):
    params, ue, d = small
    prop = solve_p3(d, params, ue, tol=1e-7, max_iter=8)
    m = np.array(prop.info["model_per_iter"])
    assert m.size >= 2
    assert np.all(np.diff(m) >= -1e-7 * np.abs(m[:-1]))
    assert m[0] >= prop.info["model_at_start"] - 1e-9
    assert len(prop.info["exact_trace"]) == m.size + 1


def test_parametrized_and_rebuilt_agree(small):
    params, ue, d = small
    a = solve_p3(d, params, ue, parametrized=True, max_iter=3)
    b = solve_p3(d, params, ue, parametrized=False, max_iter=3)
    assert np.allclose(a.info["model_per_iter"], b.info["model_per_iter"], rtol=1e-5)


def test_masr_objective_reports_bps_per_hz(small):
    params, ue, d = small
    prop = solve_p2(d, params, ue, objective="masr")
    assert prop.model_value == pytest.approx(prop.info["t"])
    with pytest.raises(ValueError):
        solve_p2(d, params, ue, objective="see")


def test_idle_slots_get_zero_power():
    params = IDLE
    ue = paper_drop(params)
    d = initial_design(params)
    idle = d.zeta.sum(axis=1) == 0
    assert idle.any()
    for solve, name in ((solve_p2, "pu"), (solve_p3, "pb")):
        prop = solve(d, params, ue)
        assert check_constraints(prop.design, params).feasible
        assert np.all(getattr(prop.design, name)[idle] == 0.0)


# ----------------------------------------------------------- failure paths
def _failed(prob, attempts=None):
    return SolveInfo(status="solver_error", attempt="", solver_s=0.0, log=["injected"])


def _raises(prob, attempts=None):
    raise cp.error.SolverError("injected failure")


@pytest.mark.parametrize("fake", [_failed, _raises])
@pytest.mark.parametrize("name, solve", [("p2", solve_p2), ("p3", solve_p3)])
def test_injected_failure_keeps_design(small, monkeypatch, fake, name, solve):
    params, ue, d = small
    monkeypatch.setattr(solver_mod, "solve_problem", fake)
    new, rec = apply_block(name, solve, d, params, ue)
    for field in ("zeta", "pk", "pu", "pb", "q", "v"):
        assert np.array_equal(getattr(new, field), getattr(d, field))
    assert rec["after"] == rec["before"]
    assert ("solver_error" in rec["status"]) or ("error" in rec["status"])
