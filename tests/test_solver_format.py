"""The library's Clarabel interface hands Clarabel the same data as cvxpy's own.

:class:`thzuur_lib.solver.Clarabel` replaces cvxpy's reordering of a
parametrised model's rows (a sparse product) by the equivalent signed row
permutation.  These tests compile every block's model both ways and compare
the problem data entry for entry, and check that the fast path is the one
taken for every block's model, parametrised or not.
"""
from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest
from cvxpy.reductions.solvers.conic_solvers.conic_solver import ConicSolver
from hypothesis import given, settings
from hypothesis import strategies as st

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


@pytest.fixture
def stock_format_calls(monkeypatch):
    """The tensor widths of every call of cvxpy's own ``format_constraints``."""
    calls = []
    base = ConicSolver.format_constraints.__func__

    def spy(cls, problem, order):
        calls.append(problem.A.shape[1])
        return base(cls, problem, order)
    monkeypatch.setattr(ConicSolver, "format_constraints", classmethod(spy))
    return calls


@pytest.mark.parametrize("name", list(MODELS))
def test_every_block_model_takes_the_fast_path(setup, stock_format_calls, name):
    """cvxpy's own reordering is called neither for a DPP model nor for a plain one."""
    params, ue, design = setup
    MODELS[name](design, params, ue).get_problem_data(solver.CLARABEL)
    assert stock_format_calls == []


def test_other_cones_fall_back_to_cvxpys_code(stock_format_calls):
    """A power cone is not one the fast path knows, so cvxpy's own code formats it."""
    calls = stock_format_calls
    x = cp.Variable(3, pos=True)
    prob = cp.Problem(cp.Maximize(cp.sum(x)),
                      [cp.PowCone3D(x[0], x[1], x[2], 0.3), cp.sum(x) <= 1])
    stock, _, _ = prob.get_problem_data(cp.CLARABEL)
    calls.clear()
    fast, _, _ = prob.get_problem_data(solver.CLARABEL)
    assert calls == [1]
    np.testing.assert_array_equal(_dense(stock["A"]), _dense(fast["A"]))


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")
def test_solves_agree_with_cvxpys_clarabel(setup):
    params, ue, design = setup
    values = []
    for slv in (cp.CLARABEL, solver.CLARABEL):
        prob = MODELS["P1.2 (DPP)"](design, params, ue)
        prob.solve(solver=slv, **solver.CLARABEL_BASE)
        values.append((prob.status, prob.value, prob.solver_stats.num_iters))
    assert values[0] == values[1]


@settings(max_examples=60, deadline=None)
@given(spacing=st.integers(0, 4), streak=st.integers(1, 4), num_blocks=st.integers(0, 6),
       offset=st.integers(0, 4))
def test_spacing_rows_are_cvxpys_spacing_matrix(spacing, streak, num_blocks, offset):
    """The rows the fast path computes are those of cvxpy's spacing matrix, column by column."""
    rows = num_blocks * (streak + spacing) + offset
    mat = ConicSolver.get_spacing_matrix((rows, num_blocks * streak), spacing, streak,
                                         num_blocks, offset)
    coo = mat.tocoo()
    expected = np.empty(num_blocks * streak, dtype=np.int64)
    expected[coo.col] = coo.row
    np.testing.assert_array_equal(solver._spacing_rows(spacing, streak, num_blocks, offset),
                                  expected)
