"""Every scheme, end to end, on small instances drawn from the parameter space.

Properties a user relies on: the returned design passes C1 to C14 (C9 aside
for MASR-Seq, which ignores it by definition), the scheme's own objective
never falls along its history, and a solver failure in any block leaves a
run that completes with the failure on record.
"""
import cvxpy as cp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import thzuur_lib as tl
from thzuur_lib import solver

OPTIMISERS = ["msee-fpow", "msee-ftrj", "msee-seq", "msee-mi", "masr-seq"]
SMALL = dict(T=10.0, dt=0.4)  # N = 25 slots: a circle start that passes C13


def _own_history(res):
    if res.scheme == "masr-seq":
        return [tl.masr(tl.initial_design(res.params), res.params, res.ue)] + [r["masr"] for r in res.records]
    return res.msee_history


def _check(res):
    rep = res.report
    failed = [c for c in rep.failed() if not (res.scheme == "masr-seq" and c == "C9")]
    assert failed == [], str(rep)
    own = np.asarray(_own_history(res))
    assert np.all(np.diff(own) >= -1e-9 * np.abs(own[:-1]).max()), own
    assert res.metrics.msee == pytest.approx(tl.msee(res.design, res.params, res.ue))
    assert set(np.unique(res.design.zeta)) <= {0.0, 1.0}


@pytest.mark.parametrize("scheme", OPTIMISERS)
@settings(max_examples=2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(K=st.integers(1, 3), a_f=st.floats(0.005, 0.025), p_ave=st.floats(0.5, 4.0),
       P_lim=st.floats(150.0, 230.0), seed=st.integers(0, 10_000))
def test_every_scheme_feasible_and_monotone(scheme, K, a_f, p_ave, P_lim, seed):
    params = tl.Params(K=K, a_f=a_f, P_lim=P_lim, **SMALL).with_network_power(p_ave)
    ue = tl.random_drop(params, seed)
    res = tl.run_scheme(scheme, params, ue, eps1=1e-2)
    _check(res)


@pytest.mark.parametrize("scheme", OPTIMISERS)
def test_forced_solver_failure_everywhere(scheme, monkeypatch):
    """Every convex solve fails: the run completes, unchanged, with the failures recorded."""
    def failed(prob, *a, **k):
        raise cp.error.SolverError("injected failure")

    monkeypatch.setattr(solver, "solve_problem", failed)
    params = tl.Params(K=2, **SMALL)
    ue = tl.paper_drop(params)
    # n_jobs=1: the patch lives in this process only, not in MSEE-MI's worker processes
    res = tl.run_scheme(scheme, params, ue, n_jobs=1)
    _check(res)
    assert res.metrics.msee == pytest.approx(tl.msee(tl.initial_design(params), params, ue))
    steps = [s for r in res.records for s in r["steps"]]
    assert steps and not any(s["accepted"] and s["after"] > s["before"] for s in steps)


@pytest.mark.parametrize("block", ["p1", "p2", "p3", "p4"])
def test_one_block_failing_leaves_the_others_working(block, monkeypatch):
    import thzuur_lib.subproblems as sp

    def boom(*a, **k):
        raise cp.error.SolverError(f"injected failure in {block}")

    monkeypatch.setitem(sp.BLOCKS, block, boom)
    params = tl.Params(K=2, **SMALL)
    ue = tl.paper_drop(params)
    res = tl.run_scheme("msee-seq", params, ue, eps1=1e-2)
    _check(res)
    mine = [s for r in res.records for s in r["steps"] if s["block"] == block]
    assert mine and all(s["status"] == "exception" and "injected" in s["reason"] for s in mine)
    others = [s for r in res.records for s in r["steps"] if s["block"] != block]
    assert any(s["accepted"] for s in others)
    assert res.metrics.msee > tl.msee(tl.initial_design(params), params, ue)


def test_fixed_trajectory_with_an_infeasible_start_ends_with_a_clear_error():
    """MSEE-FTrj cannot change C9; found by `stress --draws 200 --seed 1` (draws 45, 172)."""
    base = tl.Params(K=2, **SMALL)
    afpc0 = tl.evaluate(tl.initial_design(base), base, tl.paper_drop(base)).afpc
    params = base.replace(P_lim=afpc0 - 1.0)          # the initial loop now fails C9
    ue = tl.paper_drop(params)
    assert tl.check_constraints(tl.initial_design(params), params).failed() == ["C9"]
    with pytest.raises(tl.schemes.InfeasibleStartError, match="C9"):
        tl.run_scheme("msee-ftrj", params, ue)
    res = tl.run_scheme("msee-fpow", params, ue)       # (P4) can move the trajectory
    assert res.report.feasible
