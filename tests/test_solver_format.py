"""The library's Clarabel interface hands Clarabel the same data as cvxpy's own.

:class:`thzuur_lib.solver.Clarabel` replaces cvxpy's reordering of a
parametrised model's rows (a sparse product) by the equivalent signed row
permutation.  These tests compile every block's model both ways and compare
the problem data entry for entry, and check that the fast path is the one
taken for the parametrised models.
"""
from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib import solver
from thzuur_lib.subproblems import p1_schedule_power as p1
from thzuur_lib.subproblems import p2_relay_power as p2
from thzuur_lib.subproblems import p3_jamming_power as p3
from thzuur_lib.subproblems import p4_trajectory as p4


@pytest.fixture(scope="module")
def setup():
    params = tl.Params().replace(K=3, T=8.0, dt=0.4)      # N = 20
    ue = tl.paper_drop(params)
    return params, ue, tl.initial_design(params)


MODELS = {
    "P1.2 (DPP)": lambda d, p, ue: p1.build_p1_model(d, p, ue, mu=0.01).problem,
    "P2": lambda d, p, ue: p2.build_p2_model(d, p, ue).problem,
    "P3.1": lambda d, p, ue: p3.build_p3_model(d, p, ue).problem,
    "P4.5": lambda d, p, ue: p4.build_p45_model(d, p, ue).problem,
    "P4.5 (DPP)": lambda d, p, ue: p4.build_p45_model(d, p, ue, dpp=True).problem,
}


def _dense(x):
    return x.toarray() if hasattr(x, "toarray") else np.asarray(x)


@pytest.mark.parametrize("name", list(MODELS))
def test_same_problem_data_as_cvxpy(setup, name):
    params, ue, design = setup
    stock, _, _ = MODELS[name](design, params, ue).get_problem_data(cp.CLARABEL)
    fast, _, _ = MODELS[name](design, params, ue).get_problem_data(solver.CLARABEL)
    assert str(stock["dims"]) == str(fast["dims"])
    for key in ("A", "b", "c"):
        a, b = _dense(stock[key]), _dense(fast[key])
        assert a.shape == b.shape
        np.testing.assert_array_equal(a, b)


def test_parametrised_models_take_the_fast_path(setup, monkeypatch):
    """cvxpy's own reordering is not called for a DPP model, and is for a plain one."""
    params, ue, design = setup
    calls = []
    base = solver.ConicSolver.format_constraints.__func__

    def spy(cls, problem, order):
        calls.append(problem.A.shape[1])
        return base(cls, problem, order)
    monkeypatch.setattr(solver.ConicSolver, "format_constraints", classmethod(spy))
    MODELS["P1.2 (DPP)"](design, params, ue).get_problem_data(solver.CLARABEL)
    assert calls == []
    MODELS["P4.5"](design, params, ue).get_problem_data(solver.CLARABEL)
    assert calls == [1]


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")
def test_solves_agree_with_cvxpys_clarabel(setup):
    params, ue, design = setup
    values = []
    for slv in (cp.CLARABEL, solver.CLARABEL):
        prob = MODELS["P1.2 (DPP)"](design, params, ue)
        prob.solve(solver=slv, **solver.CLARABEL_BASE)
        values.append((prob.status, prob.value, prob.solver_stats.num_iters))
    assert values[0] == values[1]
