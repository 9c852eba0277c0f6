"""Certified bounds and small global optima (thzuur_lib.optimality).

What a user relies on: no design that passes C1 to C14 beats any bound (random
feasible designs drawn by hypothesis, built from the initial design and the
schemes' results by perturbations that the checker accepts, and the schemes'
results themselves); a bound with one term dropped is caught by the same
property; the building blocks (slot values, flight floors, box distances) bound
what they claim on their whole domain; on a small instance the global
optimum's design is feasible, at least every BCD result, and below its bound.

Setting: ``TEST`` has N = 20 slots and K = 2 users (a piriform start), both
readings of C3.  Path bounds use coarse cells (2 m) to stay fast.
"""
from __future__ import annotations

import ast
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, find, given, settings, strategies as st

import thzuur_lib as tl
from thzuur_lib.optimality import (budget_bound, certified_bounds, certified_least_power,
                                   fixed_path_bound, flight_power_floor, global_optimum,
                                   hover_design, slot_value)
from thzuur_lib.optimality.cells import box_min_distance_sum, box_slot_values
from thzuur_lib.optimality.slot import log_ratio
from thzuur_lib.optimality.static import gain_at
from thzuur_lib.power import lowest_flight_power

from setups import ROOT

TEST = tl.Params().replace(K=2, T=6.0, dt=0.3)
LN2 = np.log(2.0)
PROPERTY = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


def _quiet_run(scheme, p, ue, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tl.run_scheme(scheme, p, ue, **kw)


@pytest.fixture(scope="module", params=["per-user", "sum"])
def setting(request):
    """The test setting under one reading of C3: params, users, scheme runs, bounds."""
    p = TEST.replace(c3_mode=request.param)
    ue = tl.paper_drop(p)
    runs = {s: _quiet_run(s, p, ue) for s in ("msee-seq", "msee-mi")}
    report = certified_bounds(p, ue, h=2.0, levels=2, iterations=30)
    return p, ue, runs, report


# ------------------------------------------------------------- feasible designs
def _fit_budgets(p: tl.Params, zeta, pk, pu, pb):
    """Scale powers down until C3 (either reading), C5 and C7 hold."""
    zp = zeta * pk
    if p.c3_mode == "sum":
        use = zp.sum(axis=1).mean()
        pk = pk * min(1.0, p.pk_ave / use if use > 0 else 1.0)
    else:
        use = zp.mean(axis=0)
        pk = pk * np.minimum(1.0, np.where(use > 0, p.pk_ave / np.maximum(use, 1e-300), 1.0))
    pu = pu * min(1.0, p.pu_ave / max(pu.mean(), 1e-300))
    pb = pb * min(1.0, p.pb_ave / max(pb.mean(), 1e-300))
    return pk * (1 - 1e-9), pu * (1 - 1e-9), pb * (1 - 1e-9)


@st.composite
def feasible_designs(draw, p: tl.Params, anchors):
    """A design that passes C1 to C14: an anchor with its schedule, powers and path perturbed."""
    base = draw(st.sampled_from(anchors))
    N, K = p.N, p.K
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    zeta = base.zeta.copy()
    if draw(st.booleans()):                       # re-draw the schedule of some slots
        flip = rng.random(N) < draw(st.floats(0.0, 1.0))
        users = rng.integers(-1, K, N)
        zeta[flip] = 0.0
        zeta[flip & (users >= 0), users[flip & (users >= 0)]] = 1.0
    spread = draw(st.floats(0.0, 1.0))              # multiplicative noise on the powers
    pk = np.clip(base.pk.max(axis=1, keepdims=True) * np.exp(spread * rng.normal(size=(N, 1))),
                 0, p.pk_max) * np.ones((1, K))
    pu = np.clip(base.pu * np.exp(spread * rng.normal(size=N)), 0, p.pu_max)
    pb = np.clip(base.pb * np.exp(spread * rng.normal(size=N)), 0, p.pb_max)
    pk, pu, pb = _fit_budgets(p, zeta, pk, pu, pb)
    q, v = base.q, base.v
    amp = draw(st.floats(0.0, 3.0))                 # a smooth bump of the path, ends fixed
    if amp > 0:
        ang = rng.uniform(0, 2 * np.pi)
        bump = np.sin(np.pi * np.arange(N) / (N - 1)) ** 2
        q2 = base.q + amp * np.outer(bump, [np.cos(ang), np.sin(ang)])
        v2 = tl.velocities_from_path(q2, p.dt)
        trial = tl.Design(zeta=zeta, pk=pk, pu=pu, pb=pb, q=q2, v=v2)
        if tl.check_constraints(trial, p).feasible:
            q, v = q2, v2
    d = tl.Design(zeta=zeta, pk=pk, pu=pu, pb=pb, q=q, v=v)
    assert tl.check_constraints(d, p).feasible, tl.check_constraints(d, p)
    return d


def _anchors(p, runs):
    return [tl.initial_design(p)] + [r.design for r in runs.values()]


# ------------------------------------------------------------------ the bounds
def test_every_bound_holds_for_the_schemes_results(setting):
    p, ue, runs, report = setting
    for name, r in runs.items():
        assert r.report.feasible, name
        for b in report.bounds:
            assert r.metrics.msee <= b.msee * (1 + 1e-9), (name, b.name, r.metrics.msee, b.msee)
    assert report.best.msee <= report.bounds[0].msee


def test_every_bound_holds_for_random_feasible_designs(setting):
    p, ue, runs, report = setting
    lowest = min(b.msee for b in report.bounds)

    @PROPERTY
    @given(feasible_designs(p, _anchors(p, runs)))
    def check(d):
        assert tl.msee(d, p, ue) <= lowest * (1 + 1e-9)
    check()


def test_a_bound_with_its_budget_term_dropped_is_caught(setting):
    p, ue, runs, report = setting
    b = budget_bound(p, ue, prices=report.bounds[2].prices)
    broken = float(tl.mbit_per_joule(b.rate - b.prices.budget_value(p), b.power, p))
    found = find(feasible_designs(p, _anchors(p, runs)), lambda d: tl.msee(d, p, ue) > broken,
                 settings=settings(max_examples=200, deadline=None, database=None))
    assert tl.msee(found, p, ue) > broken
    assert tl.msee(found, p, ue) <= b.msee * (1 + 1e-9)   # the whole bound still holds


def test_the_fixed_path_bound_holds_for_the_schemes_own_trajectory(setting):
    p, ue, runs, report = setting
    for r in runs.values():
        fb = fixed_path_bound(p, ue, r.design, iterations=30)
        assert r.metrics.msee <= fb.msee * (1 + 1e-9)
        assert fb.msee <= report.bounds[0].msee * (1 + 1e-9)


# -------------------------------------------------------------- building blocks
@settings(max_examples=80, deadline=None)
@given(lg=st.floats(np.log(10.0), np.log(5e3)), lG=st.floats(np.log(50.0), np.log(5e3)),
       w=st.floats(0.05, 1.0), nu=st.tuples(*[st.floats(0.0, 3.0)] * 3),
       x=st.tuples(*[st.floats(0.0, 1.0)] * 3))
def test_slot_value_bounds_every_power_triple(lg, lG, w, nu, x):
    g, G, nu = np.exp(lg), np.exp(lG), np.array(nu)
    r = slot_value(np.array([g]), np.array([G]), w, nu, TEST, tol=1e-3)
    pw = np.array(x) * [TEST.pk_max, TEST.pu_max, TEST.pb_max]
    val = w * 0.5 / LN2 * max(float(log_ratio(pw[0] * g, pw[1] * G, pw[2] * G)), 0.0) - nu @ pw
    assert val <= r.upper[0] + 1e-9 * (1 + abs(val))
    assert r.lower[0] <= r.upper[0] + 1e-12
    p0 = r.powers[0]
    reached = w * 0.5 / LN2 * max(float(log_ratio(p0[0] * g, p0[1] * G, p0[2] * G)), 0.0) - nu @ p0
    assert reached >= r.lower[0] - 1e-9


@settings(max_examples=150, deadline=None)
@given(lo=st.floats(0.0, 25.0), width=st.floats(0.0, 25.0))
def test_flight_floor_is_below_the_power_on_the_interval(lo, width):
    hi = lo + width
    floor = float(flight_power_floor(lo, hi, TEST))
    speeds = np.linspace(lo, min(hi, TEST.v_max), 2001)
    if lo <= TEST.v_max:
        assert floor <= float(tl.flight_power(speeds, TEST).min()) + 1e-9
    assert certified_least_power(TEST) <= lowest_flight_power(TEST)
    assert lowest_flight_power(TEST) - certified_least_power(TEST) < 1e-4


@settings(max_examples=100, deadline=None)
@given(x0=st.floats(-30, 30), y0=st.floats(-30, 30), w=st.floats(0.0, 8.0), h=st.floats(0.0, 8.0),
       p1=st.tuples(st.floats(-30, 30), st.floats(-30, 30)),
       p2=st.tuples(st.floats(-30, 30), st.floats(-30, 30)))
def test_least_distance_sum_over_a_box(x0, y0, w, h, p1, p2):
    m = box_min_distance_sum(np.array([x0]), np.array([x0 + w]), np.array([y0]),
                             np.array([y0 + h]), p1, p2)[0]
    X, Y = np.meshgrid(np.linspace(x0, x0 + w, 81), np.linspace(y0, y0 + h, 81))
    sampled = (np.hypot(X - p1[0], Y - p1[1]) + np.hypot(X - p2[0], Y - p2[1])).min()
    assert m <= sampled + 1e-9
    assert m >= np.hypot(p1[0] - p2[0], p1[1] - p2[1]) - 1e-9


@settings(max_examples=40, deadline=None)
@given(x0=st.floats(-28, 26), y0=st.floats(-28, 26), w=st.floats(0.1, 4.0),
       pts=st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=8),
       wk=st.floats(0.1, 1.0), nu=st.tuples(*[st.floats(0.0, 2.0)] * 3))
def test_box_value_bounds_every_point_of_the_box(x0, y0, w, pts, wk, nu):
    u = tl.paper_drop(TEST)[0]
    nu = np.array(nu)
    up = box_slot_values(np.array([x0]), np.array([x0 + w]), np.array([y0]), np.array([y0 + w]),
                         u, wk, nu, TEST, pieces=2, tol=1e-3)[0]
    q = np.array([[x0 + a * w, y0 + b * w] for a, b in pts])
    g = gain_at(np.linalg.norm(q - u, axis=1), TEST)
    G = gain_at(np.linalg.norm(q - np.asarray(TEST.q_b), axis=1), TEST)
    at_points = slot_value(g, G, wk, nu, TEST, tol=1e-3).lower
    assert np.all(at_points <= up + 1e-9)


# -------------------------------------------------------------- small instances
def test_the_global_optimum_of_a_small_instance_beats_bcd_and_is_certified():
    p = tl.Params().replace(K=1, T=3.0, dt=1.0)
    ue = tl.paper_drop(tl.Params())[:1]
    bcd = {s: _quiet_run(s, p, ue, start=hover_design(p)) for s in ("msee-seq", "msee-mi")}
    res = global_optimum(p, ue, [(f"bcd:{s}", r.design) for s, r in bcd.items()], gap=0.01,
                         time_limit=120)
    assert res.closed and res.upper <= res.lower * 1.01 + 1e-9
    assert tl.check_constraints(res.design, p).feasible
    assert abs(res.lower - tl.msee(res.design, p, ue)) <= 1e-12 * res.lower
    for r in bcd.values():
        assert r.metrics.msee <= res.upper * (1 + 1e-9)
        assert r.metrics.msee <= res.lower * (1 + 1e-12)
    assert res.upper >= res.lower


# ------------------------------------------------------------- command, layers
def test_bound_command_prints_the_bounds_and_the_gap(tmp_path, capsys):
    from thzuur_lib.cli import main
    code = main(["bound", "--seed", "3", "--set", "K=2", "--set", "T=6", "--set", "dt=0.3",
                 "--no-path", "--schemes", "msee-seq", "--cache", str(tmp_path / "cache"),
                 "--json", str(tmp_path / "b.json")])
    out = capsys.readouterr().out
    assert code == 0
    assert "budgets" in out and "msee-seq" in out and "%" in out
    assert (tmp_path / "b.json").exists()
    for cell in ("0", "nan", "1e-4", "1e3"):  # a tiny cell would allocate terabytes
        assert main(["bound", "--cell", cell, "--no-path", "--schemes", ""]) == 2
    assert "--cell must be" in capsys.readouterr().err


def test_optimality_sits_outside_the_core_and_uses_only_the_core():
    code = "import thzuur_lib, sys; print(any('optimality' in m for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    above = ("thzuur_lib.cli", "thzuur_lib.reproduce", "thzuur_lib.presentation")
    for path in (ROOT / "thzuur_lib" / "optimality").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 2 and node.module:
                assert not ("thzuur_lib." + node.module).startswith(above), (path, node.module)
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith(above) for a in node.names), path
