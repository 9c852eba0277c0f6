"""thzuur_lib.reproduce.multistart and .starts: start designs, restarts, best design and spread.

Small setup throughout (K = 2 users, dt = 0.4 s, so N = 25 slots at T = 10 s),
and the cheap schemes with few passes, so that the file runs in seconds.
"""
from __future__ import annotations

import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib.reproduce import multistart as ms
from thzuur_lib.schemes import run_scheme


@pytest.fixture(scope="module")
def small():
    p = tl.Params(K=2, dt=0.4)
    return p, tl.paper_drop(p)


def _signed_area(q):
    x, y = q[:, 0], q[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


# ------------------------------------------------------------------ starts
def test_circle_start_geometry(small):
    p, _ = small
    qI = np.asarray(p.q_I)
    d = ms.circle_start(p, 15.0)
    assert d.q.shape == (p.N, 2)
    np.testing.assert_allclose(d.q[0], qI)
    np.testing.assert_allclose(d.q[-1], qI)
    centre = qI - 15.0 * (qI - np.asarray(p.q_b)) / np.linalg.norm(qI - np.asarray(p.q_b))
    np.testing.assert_allclose(np.linalg.norm(d.q - centre, axis=1), 15.0, atol=1e-9)
    assert tl.check_constraints(d, p).feasible
    # resources are the initial design's
    d0 = tl.initial_design(p)
    np.testing.assert_array_equal(d.zeta, d0.zeta)
    np.testing.assert_allclose(d.pk, d0.pk)
    np.testing.assert_allclose(d.pu, p.pu_ave)
    # the default radius is the paper's circle; clockwise flies it the other way round
    np.testing.assert_allclose(ms.circle_start(p).q, tl.circle_path(p), atol=1e-9)
    assert _signed_area(ms.circle_start(p).q) > 0 > _signed_area(ms.circle_start(p, clockwise=True).q)


def test_circle_that_leaves_the_region_is_refused(small):
    p, _ = small
    # centre at q_I - 28 u: the far side lies 31 m from the BS, beyond R2 = 30 m
    with pytest.raises(ValueError, match="C14"):
        ms.circle_start(p, 28.0)
    with pytest.raises(ValueError, match="radius"):
        ms.circle_start(p, 0.0)


def test_widest_piriform_matches_the_initial_search():
    p = tl.Params(K=2, dt=0.1, T=7.0)   # too short for the circle: the paper uses the loop
    d0 = tl.initial_design(p)
    assert d0.meta["path"] == "piriform"
    assert ms.widest_piriform(p) == pytest.approx(d0.meta["A_y_m"])
    np.testing.assert_allclose(ms.piriform_start(p).q, d0.q)
    assert tl.check_constraints(ms.piriform_start(p), p).feasible


def test_resample_path_keeps_the_ends_and_interpolates():
    q = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 4.0]])
    r = ms.resample_path(q, 5)
    assert r.shape == (5, 2)
    np.testing.assert_allclose(r, [[0, 0], [1, 0], [2, 0], [2, 2], [2, 4]])
    np.testing.assert_allclose(ms.resample_path(r, 3), q)
    with pytest.raises(ValueError, match="N must be"):
        ms.resample_path(q, 1)
    with pytest.raises(ValueError, match="shape"):
        ms.resample_path(np.zeros((3, 3)), 4)


def test_transfer_start_between_mission_times():
    p8, p10 = tl.Params(K=2, dt=0.4, T=8.0), tl.Params(K=2, dt=0.4, T=10.0)
    d8 = tl.initial_design(p8)
    d = ms.transfer_start(d8, p10)
    assert d.N == p10.N and tl.check_constraints(d, p10).feasible
    np.testing.assert_allclose(d.q[[0, -1]], [p10.q_I, p10.q_I])
    # the reverse is faster: the 10 s circle flown in 8 s breaks the per-slot C13
    with pytest.raises(ValueError, match="C1[23]"):
        ms.transfer_start(tl.initial_design(p10), p8)
    with pytest.raises(ValueError, match="same number of slots"):
        ms.transfer_start(d8, p10, keep="all")
    same = ms.transfer_start(tl.initial_design(p10), p10, keep="all")
    np.testing.assert_allclose(same.pk, tl.initial_design(p10).pk)


def test_standard_starts_leave_out_shapes_that_do_not_fit():
    p = tl.Params(K=2, dt=0.4)
    names = [s.name for s in ms.standard_starts(p, radii=(15.0, 28.0))]
    assert names == ["paper", "circle cw", "circle r=15", "piriform"]
    for s in ms.standard_starts(p, radii=(15.0,)):
        assert tl.check_constraints(s.design, p).feasible, s.name


# ------------------------------------------------------------------ runs
def test_multistart_reports_best_and_spread(small):
    p, ue = small
    starts = ms.standard_starts(p, radii=(15.0,), reverse=False)
    res = ms.multistart("msee-seq", p, ue, starts, max_passes=1)
    assert [o.start for o in res.outcomes] == [s.name for s in starts]
    for o, s in zip(res.outcomes, starts):
        assert o.ok, o.error
        assert o.iterations == o.block_solves == 4          # one pass of four blocks
        assert o.msee_start == pytest.approx(tl.evaluate(s.design, p, ue).msee)
        assert np.all(np.diff(o.history) >= -1e-12)
        assert o.msee == pytest.approx(o.history[-1])
        assert o.msee == pytest.approx(tl.evaluate(o.design, p, ue).msee)
        assert tl.check_constraints(o.design, p).feasible
        assert o.msee > o.msee_start
    vals = [o.msee for o in res.outcomes]
    sp = res.spread()
    assert res.best.msee == max(vals) and sp["best_start"] == res.best.start
    assert sp["min"] == min(vals) and sp["max"] == max(vals)
    assert sp["median"] == pytest.approx(float(np.median(vals)))
    assert sp["range"] == pytest.approx(max(vals) - min(vals))
    assert sp["n_valid"] == sp["n_starts"] == len(starts)
    # the circle inside the paper's and the paper's start end at different designs
    assert sp["range"] > 0


@pytest.mark.integration  # starts loky worker processes
def test_parallel_runs_keep_the_order_of_the_tasks(small):
    p, ue = small
    starts = ms.standard_starts(p, radii=(15.0,), reverse=False)
    tasks = [ms.Task("msee-ftrj", p, ue, s, {"max_iter": 1}) for s in starts]
    par = ms.run_tasks(tasks, n_jobs=2)
    ser = ms.run_tasks(tasks[:1], n_jobs=1)
    assert [o.start for o in par] == [s.name for s in starts]
    assert all(o.ok for o in par)
    assert [o.label for o in par] == [f"msee-ftrj from {s.name}" for s in starts]
    # MSEE-FTrj keeps the path: each run ends on its own start's path
    for o, s in zip(par, starts):
        np.testing.assert_allclose(o.design.q, s.design.q)
    assert par[0].msee == pytest.approx(ser[0].msee, rel=1e-3)


def test_an_infeasible_start_is_reported_not_run(small):
    p, ue = small
    good = ms.Start("paper", tl.initial_design(p))
    bad = ms.Start("too loud", tl.initial_design(p).with_(pb=np.full(p.N, 1.5 * p.pb_max)))
    res = ms.multistart("msee-ftrj", p, ue, [bad, good], max_iter=1)
    o_bad, o_good = res.outcomes
    assert not o_bad.ok and "C8" in o_bad.error and "C8" in o_bad.failed
    assert np.isnan(o_bad.msee) and o_bad.design is None
    assert o_good.ok and res.best is o_good and res.spread()["n_valid"] == 1
    with pytest.raises(ValueError, match="no start gave a feasible design"):
        ms.MultiStartResult("msee-ftrj", [o_bad]).best


def test_best_and_spread_skip_infeasible_designs():
    mk = lambda name, v, feas: ms.StartOutcome(label=name, scheme="x", start=name,
                                               msee_start=1.0, msee=v, feasible=feas)
    res = ms.MultiStartResult("x", [mk("a", 10.0, False), mk("b", 5.0, True), mk("c", 7.0, True)])
    assert res.best.start == "c"
    sp = res.spread()
    assert (sp["min"], sp["median"], sp["max"]) == (5.0, 6.0, 7.0)
    assert sp["range_pct"] == pytest.approx(100 * 2 / 7)
    assert sp["n_starts"] == 3 and sp["n_valid"] == 2 and sp["worst_start"] == "b"
    empty = ms.MultiStartResult("x", [mk("a", 10.0, False)]).spread()
    assert empty["n_valid"] == 0 and np.isnan(empty["max"])


def test_outcome_from_a_stored_run(small):
    p, ue = small
    res = run_scheme("msee-ftrj", p, ue, max_iter=1)
    o = ms.StartOutcome.from_run(res.to_json(), p)
    assert o.ok and o.msee == pytest.approx(res.metrics.msee)
    assert o.iterations == len(res.msee_history) - 1
    assert o.block_solves == 3 * o.iterations        # a round of MSEE-FTrj solves three blocks
    np.testing.assert_allclose(o.design.q, res.design.q)


def test_bad_arguments_say_what_is_wrong(small):
    p, ue = small
    s = ms.Start("paper", tl.initial_design(p))
    with pytest.raises(ValueError, match="distinct"):
        ms.multistart("msee-ftrj", p, ue, [s, s])
    with pytest.raises(ValueError, match="at least one start"):
        ms.multistart("msee-ftrj", p, ue, [])
    with pytest.raises(ValueError, match="n_jobs"):
        ms.run_tasks([ms.Task("msee-ftrj", p, ue, s)], n_jobs=0)
    with pytest.raises(ValueError, match="Task"):
        ms.run_tasks([s])
    with pytest.raises(ValueError, match="shape"):
        ms.path_start(p, np.zeros((p.N + 1, 2)))
    # an unknown scheme is a run error, reported in the outcome
    (o,) = ms.run_tasks([ms.Task("no-such-scheme", p, ue, s)])
    assert not o.ok and "unknown scheme" in o.error


def test_standard_starts_drop_a_repeated_path():
    p = tl.Params(K=2, dt=0.1, T=7.0)   # the paper's start is already the widest piriform
    names = [s.name for s in ms.standard_starts(p, radii=(15.0,))]
    assert names == ["paper", "circle r=15"]
