"""The acceptance rule and the block-coordinate drivers, on fake blocks.

The fake blocks change one block of the design in a known way, so these tests
check the drivers' logic (accept, reject, record, stop) without a solver.
"""
import cvxpy as cp
import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib import bcd, solver
from thzuur_lib.blocks import BlockProposal, apply_block

P = tl.Params().replace(K=2, T=10.0, dt=0.4)  # N = 25 slots
UE = tl.paper_drop(P)
D0 = tl.initial_design(P)


def raise_up_pu(design, params, ue, objective="msee", **kw):
    """Proposes p_u at its average everywhere scaled by 1.0 (feasible, same MSEE)."""
    return BlockProposal(design=design.with_(pu=np.full(design.N, params.pu_ave)), status="optimal")


def jam_less(design, params, ue, objective="msee", **kw):
    """Halves the jamming power: feasible, changes the MSEE."""
    return BlockProposal(design=design.with_(pb=np.asarray(design.pb) * 0.5), status="optimal")


def infeasible(design, params, ue, objective="msee", **kw):
    return BlockProposal(design=design.with_(pu=np.full(design.N, 10 * params.pu_max)), status="optimal")


def failing(design, params, ue, objective="msee", **kw):
    raise cp.error.SolverError("injected failure")


def test_accepts_feasible_non_worse_proposal():
    d, rec = apply_block("p2", raise_up_pu, D0, P, UE)
    assert rec["accepted"] and rec["reason"] == "accepted"
    assert rec["after"] >= rec["before"]


def test_rejects_infeasible_proposal_and_keeps_design():
    d, rec = apply_block("p2", infeasible, D0, P, UE)
    assert d is D0 and not rec["accepted"]
    assert "infeasible" in rec["reason"] and "C6" in rec["reason"]


def test_rejects_a_loss():
    before = tl.msee(D0, P, UE)
    after = tl.msee(D0.with_(pb=np.asarray(D0.pb) * 0.5), P, UE)
    d, rec = apply_block("p3", jam_less, D0, P, UE)
    if after < before:
        assert d is D0 and not rec["accepted"] and "fall" in rec["reason"]
    else:
        assert rec["accepted"]


def test_solver_exception_is_recorded_not_raised():
    d, rec = apply_block("p4", failing, D0, P, UE)
    assert d is D0 and rec["status"] == "exception" and "injected failure" in rec["reason"]


def test_masr_objective_ignores_c9():
    tight = P.replace(P_lim=float(tl.afpc(D0, P)) - 1.0)  # the start itself breaks C9
    prop = lambda d, p, u, objective="msee", **kw: BlockProposal(design=d, status="optimal")
    _, rec_masr = apply_block("p2", prop, D0, tight, UE, objective="masr")
    _, rec_msee = apply_block("p2", prop, D0, tight, UE, objective="msee")
    assert rec_masr["accepted"] and not rec_msee["accepted"]


@pytest.fixture
def fake_blocks(monkeypatch):
    import thzuur_lib.subproblems as sp
    fake = {"p1": raise_up_pu, "p2": jam_less, "p3": failing, "p4": infeasible}
    monkeypatch.setattr(sp, "BLOCKS", fake)
    return fake


@pytest.mark.parametrize("driver", ["seq", "mi"])
def test_drivers_never_lose_and_record_every_step(fake_blocks, driver):
    names = ["p1", "p2", "p3", "p4"]
    if driver == "seq":
        d, hist, recs = bcd.run_sequential(D0, P, UE, names)
        assert len(recs) == len(hist) - 1 and len(recs) % 4 == 0
    else:
        d, hist, recs = bcd.run_max_improvement(D0, P, UE, names)
        assert all(len(r["steps"]) == 4 for r in recs)
    assert np.all(np.diff(hist) >= 0)
    assert tl.check_constraints(d, P).feasible
    statuses = [s["status"] for r in recs for s in r["steps"]]
    assert "exception" in statuses  # the failing block is on record


def test_forced_solver_failure_in_solve_problem(monkeypatch):
    """solve_problem never raises; an injected SolverError comes back as failed."""
    x = cp.Variable()
    prob = cp.Problem(cp.Maximize(cp.log(x)), [x <= 2])

    def boom(*a, **k):
        raise cp.error.SolverError("boom")

    monkeypatch.setattr(cp.Problem, "solve", boom)
    info = solver.solve_problem(prob)
    assert info.status == "failed" and not info.ok and len(info.log) >= 2


def test_solve_problem_solves_and_times():
    x = cp.Variable(3)
    prob = cp.Problem(cp.Maximize(cp.sum(cp.log(x))), [cp.sum(x) <= 3])
    info = solver.solve_problem(prob)
    assert info.ok and info.attempt == "clarabel" and info.solver_s >= 0
    assert np.allclose(x.value, 1.0, atol=1e-6)


def test_threaded_round_matches_the_serial_one_and_keeps_the_warning_filters():
    """MSEE-MI's parallel round (threads) gives the serial round's design, bit for bit.

    The real blocks on a small setup (N = 25, K = 2); the process's warning
    filters are the same after the threaded run as before it.
    """
    import warnings
    before = list(warnings.filters)
    out = {}
    for n_jobs in (1, 2):
        d, hist, recs = bcd.run_max_improvement(D0, P, UE, ("p1", "p2", "p3", "p4"),
                                                n_jobs=n_jobs, max_iter=3)
        out[n_jobs] = (d, hist, [r["block"] for r in recs])
    assert warnings.filters == before
    (d1, h1, b1), (d2, h2, b2) = out[1], out[2]
    assert h1 == h2 and b1 == b2 and h1[-1] > h1[0]
    for name in ("q", "v", "zeta", "pk", "pu", "pb"):
        np.testing.assert_array_equal(getattr(d1, name), getattr(d2, name))
