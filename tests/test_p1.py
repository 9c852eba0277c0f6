"""Tests of block (P1): scheduling and user power (penalty SCA, round, repair)."""
from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra import numpy as hnp

import thzuur_lib as tl
import thzuur_lib.solver
from thzuur_lib import bounds
from thzuur_lib.blocks import apply_block
from thzuur_lib.subproblems import p1_schedule_power as p1

warnings.filterwarnings("ignore", message="Solution may be inaccurate")

C1_C4 = ("C1", "C2", "C3", "C4")


@pytest.fixture(scope="module")
def small():
    params = tl.Params().replace(K=2, T=6.0, dt=0.3)   # N = 20, piriform start
    ue = tl.paper_drop(params)
    design = tl.initial_design(params)
    assert tl.check_constraints(design, params).feasible
    return params, ue, design


@pytest.fixture(scope="module")
def small_run(small):
    params, ue, design = small
    return p1.solve_p1(design, params, ue)


# ------------------------------------------------------------------ the model
def test_model_is_dcp_and_dpp(small):
    params, ue, design = small
    model = p1.build_p1_model(design, params, ue, mu=0.01)
    prob, var = model.problem, model.variables
    assert prob.is_dcp()
    assert prob.is_dpp()
    assert var["zt"].shape == (params.N, params.K) and var["pt"].shape == (params.N, params.K)


def test_one_model_serves_every_budget(small):
    """The process's model is reused across C3/C4 budgets and solves as a fresh one."""
    params, ue, design = small
    low = params.replace(pk_ave=0.5 * params.pk_ave)
    assert low.pk_ave < params.pk_ave
    coef = p1.p1_coefficients(design, low, ue)
    shared = p1.p1_model_for(p1.p1_coefficients(design, params, ue), params)
    again = p1.p1_model_for(coef, low)
    assert again is shared and again.pk_ave.value == low.pk_ave
    fresh = p1.P1Model(coef, low)
    values = []
    for model in (again, fresh):
        model.set_point(design.zeta, design.pk * design.zeta, 0.01)
        model.problem.solve(solver=cp.CLARABEL, **thzuur_lib.solver.CLARABEL_BASE)
        values.append(model.problem.value)
        # C3 under the lower budget holds in the relaxed solution
        assert np.all(model.variables["pt"].value.sum(axis=0) / params.N <= low.pk_ave + 1e-6)
    assert values[0] == pytest.approx(values[1], rel=1e-9)


def test_f1_ub_coefficients_match_bounds(small):
    params, ue, design = small
    rng = np.random.default_rng(0)
    B = p1.p1_coefficients(design, params, ue)["B"]
    x0 = rng.uniform(0.0, 1.0, B.shape)
    x0[0, 0] = 0.0                                  # floored inside
    y0 = rng.uniform(0.0, params.pk_max, B.shape) * x0
    a0, gx, gy = p1._f1_ub_affine(x0, y0, B)
    x, y = rng.uniform(0, 1, B.shape), rng.uniform(0, params.pk_max, B.shape)
    ref = bounds.f1_ub(x, y, np.maximum(x0, p1.ZT_FLOOR), y0, B)
    np.testing.assert_allclose(a0 + gx * x + gy * y, ref, rtol=1e-9, atol=1e-9)
    # an upper bound of Term II on the whole box (Lemma 1)
    assert np.all(bounds.z2(np.maximum(x, 1e-12), y, B) <= ref + 1e-9)


def test_terms_vanish_at_zero_share():
    x = cp.Variable(3, nonneg=True)
    y = cp.Variable(3, nonneg=True)
    a, b, c = np.full(3, 400.0), np.full(3, 1.0), np.full(3, 2.0)
    prob = cp.Problem(cp.Maximize(cp.sum(bounds.z1_cvx(x, y, a, b) + bounds.z2_cvx(x, y, c))),
                      [x == 0, y == 0])
    prob.solve(solver=cp.CLARABEL)
    assert abs(prob.value) < 1e-7


# ------------------------------------------------------------------ the block
def test_block_feasible_and_not_worse(small, small_run):
    params, ue, design = small
    prop = small_run
    rep = tl.check_constraints(prop.design, params)
    assert rep.feasible, rep.failed()
    before = tl.evaluate(design, params, ue).msee
    after = tl.evaluate(prop.design, params, ue).msee
    assert after >= before
    assert set(np.unique(prop.design.zeta)) <= {0.0, 1.0}
    # other blocks untouched
    for name in ("pu", "pb", "q", "v"):
        np.testing.assert_array_equal(getattr(prop.design, name), getattr(design, name))
    info = prop.info
    assert info["relaxed_msee"] is not None and np.isfinite(info["relaxed_msee"])
    assert len(info["exact_trace"]) == info["iterations"] + 1 == len(info["mu_trace"]) + 1
    assert info["exact_trace"][0] == info["start_value"]
    assert np.all(np.diff(info["mu_trace"]) >= 0)            # the penalty only grows
    assert prop.solver_s > 0 and prop.solve_s >= prop.solver_s * 0.5
    assert prop.model_value is not None and prop.model_value > 0


def test_model_is_conservative(small):
    """The model's t never exceeds the exact min-ASR of its relaxed iterate."""
    params, ue, design = small
    prop = p1.solve_p1(design, params, ue, objective="masr", max_iter=6)
    t = np.array(prop.info["t_trace"])
    exact = np.array(prop.info["relaxed_exact_trace"])
    assert np.all(t <= exact * (1 + 1e-6) + 1e-8)


def test_apply_block_accepts(small, small_run):
    params, ue, design = small
    new, rec = apply_block("p1", p1.solve_p1, design, params, ue, max_iter=6)
    assert rec["status"] and rec["after"] >= rec["before"]
    assert tl.check_constraints(new, params).feasible


def test_injected_exception_leaves_design(small, monkeypatch):
    params, ue, design = small

    def boom(prob, *a, **k):
        raise cp.error.SolverError("injected failure")

    monkeypatch.setattr(thzuur_lib.solver, "solve_problem", boom)
    new, rec = apply_block("p1", p1.solve_p1, design, params, ue)
    for name in ("zeta", "pk", "pu", "pb", "q", "v"):
        np.testing.assert_array_equal(getattr(new, name), getattr(design, name))
    assert "injected failure" in rec["status"]
    assert rec["info"]["stop"] == "solver_failure"


def test_injected_failed_status_leaves_design(small, monkeypatch):
    params, ue, design = small
    monkeypatch.setattr(thzuur_lib.solver, "solve_problem",
                        lambda prob, *a, **k: thzuur_lib.solver.SolveInfo(status="failed"))
    prop = p1.solve_p1(design, params, ue)
    assert prop.design is design
    assert prop.status.startswith("failed")
    assert prop.info["stop"] == "solver_failure" and not prop.info["improved"]


# ------------------------------------------------------------ round and repair
def test_round_to_nearest():
    zt = np.array([[0.0, 0.4999, 0.5, 0.51, 1.0, 1.2, -0.1]])
    np.testing.assert_array_equal(p1.round_schedule(zt), [[0, 0, 1, 1, 1, 1, 0]])


def _c1_c4(zeta, pk, params, base):
    d = base.with_(zeta=zeta, pk=pk)
    rep = tl.check_constraints(d, params)
    return [c for c in C1_C4 if not rep[c].holds]


@pytest.mark.parametrize("c3_mode", ["per-user", "sum"])
def test_repair_tie_and_c3_excess(small, c3_mode):
    params, _, design = small
    params = params.replace(c3_mode=c3_mode)
    N, K = design.zeta.shape
    zt = np.zeros((N, K))
    zt[:, 0] = 0.5
    zt[:, 1] = 0.5                      # every slot a tie
    zt[3] = [0.49, 0.51]                # one slot with a clear winner
    pk = np.full((N, K), params.pk_max)  # average pk_max >> pk_ave: C3 excess
    zeta, pk2, info = p1.repair_schedule(p1.round_schedule(zt), zt, pk, params)
    assert _c1_c4(zeta, pk2, params, design) == []
    assert info["c2_slots"] == N - 1
    assert np.all(zeta.sum(axis=1) == 1) and zeta[3, 1] == 1 and zeta[0, 0] == 1
    assert info["c3_scale"] < 1.0
    # the binding budget (the shared one, or the worst user's) ends exactly at pk_ave
    np.testing.assert_allclose(np.max(tl.constraints.c3_average(zeta, pk2, params)),
                               params.pk_ave, rtol=1e-9)


_SMALL = tl.Params().replace(K=2, T=6.0, dt=0.3)
_BASE = tl.initial_design(_SMALL)
_shares = st.one_of(st.sampled_from([0.0, 0.5, 1.0, 0.4999999, 0.5000001]),
                    st.floats(0.0, 1.0))
_powers = st.one_of(st.sampled_from([0.0, _SMALL.pk_max, 10.0]),
                    st.floats(-0.5, 1.0))


@settings(max_examples=150, deadline=None)
@given(zt=hnp.arrays(float, (_SMALL.N, _SMALL.K), elements=_shares),
       pk=hnp.arrays(float, (_SMALL.N, _SMALL.K), elements=_powers),
       c3_mode=st.sampled_from(["per-user", "sum"]))
def test_round_repair_keeps_c1_to_c4(zt, pk, c3_mode):
    params = _SMALL.replace(c3_mode=c3_mode)
    zeta, pk2, info = p1.repair_schedule(p1.round_schedule(zt), zt, pk, params)
    assert _c1_c4(zeta, pk2, params, _BASE) == []
    assert np.all(pk2[zeta == 0] == 0)
    assert 0 < info["c3_scale"] <= 1.0
    assert 0 <= info["slots_changed"] <= _SMALL.N


@settings(max_examples=60, deadline=None)
@given(zt=hnp.arrays(float, (_SMALL.N, _SMALL.K), elements=_shares))
def test_recovered_relaxed_point_repairs(zt):
    """A point of (P1)'s relaxed feasible set (pt <= zt pk_max, sum <= 1) repairs to C1-C4."""
    zt = zt / np.maximum(zt.sum(axis=1, keepdims=True), 1.0)
    pt = zt * _SMALL.pk_max
    zeta, pk2, _ = p1.repair_schedule(p1.round_schedule(zt), zt, p1.recover_power(zt, pt), _SMALL)
    assert _c1_c4(zeta, pk2, _SMALL, _BASE) == []
