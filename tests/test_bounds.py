"""Property tests for every bound in thzuur_lib.bounds (Lemmas 1-3, (P3.1), (P4.2), (P4.5)).

Domains (documented, chosen to stay clear of overflow):

* variables and constants of Lemmas 1-3: floats in [1e-3, 1e3];
* f43: x in [1e-3, 1e3] m, p in [1e-4, 0.05] 1/m (a_f = 0.005 in Table 1),
  so p x <= 50;
* speeds in [0, 40] m/s (twice v_max), mu in [0.05, 2];
* positions in [-60, 60] m, altitude in [1, 100] m.

Tolerances are tied to floating point: an inequality ``lo <= hi`` is checked
as ``lo - hi <= 1e-9 * scale`` where ``scale`` is 1 plus the magnitudes of the
terms that are added (the function, the constant and the linear term of the
tangent), so a cancellation of large terms is allowed its rounding error and
nothing more.  Finite-difference gradients use a relative step 1e-5 on
[1e-2, 1e2] and a tolerance of 1e-6 times the natural scale.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.special import rel_entr

cp = pytest.importorskip("cvxpy")

from thzuur_lib import bounds as B  # noqa: E402
from thzuur_lib.params import Params  # noqa: E402
from thzuur_lib.power import flight_power, induced_power  # noqa: E402

SET = settings(max_examples=200, deadline=None)
SET_CVX = settings(max_examples=40, deadline=None)

pos = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)
pos_fd = st.floats(1e-2, 1e2, allow_nan=False, allow_infinity=False)
pexp = st.floats(1e-4, 0.05)
speed = st.floats(0.0, 40.0)
coord = st.floats(-60.0, 60.0)
P = Params()

EPS_INEQ = 1e-9
EPS_TIGHT = 1e-12


def leq(lo, hi, *terms):
    """lo <= hi up to rounding of the terms involved."""
    scale = 1.0 + abs(lo) + abs(hi) + sum(abs(t) for t in terms)
    return lo - hi <= EPS_INEQ * scale


def close(a, b, eps, *terms):
    scale = 1.0 + abs(a) + abs(b) + sum(abs(t) for t in terms)
    return abs(a - b) <= eps * scale


def fd1(f, x0, h=1e-5):
    e = h * x0
    return (f(x0 + e) - f(x0 - e)) / (2 * e)


# ---------------------------------------------------------------- Lemma 1
@SET
@given(pos, pos, pos, pos)
def test_z1_remark_identity(x, y, a, b):
    """Remark after (P1.2): Z1 = -(1+a)/(ab) E(u, w) - 1/(ab) E(w, u)."""
    u, w = y + b * x, (1 + a) * y + b * x
    t1 = -(1 + a) / (a * b) * rel_entr(u, w)
    t2 = -1.0 / (a * b) * rel_entr(w, u)
    assert close(float(B.z1(x, y, a, b)), t1 + t2, EPS_TIGHT, t1, t2)


@SET
@given(pos, pos)
def test_xlnyx_xlnxy_identities(x, y):
    """Eqs. (27), (28) of the Remark after (P1.2)."""
    lhs1 = x * np.log1p(y / x)
    rhs1 = -rel_entr(x, x + y)
    assert close(lhs1, rhs1, EPS_TIGHT)
    lhs2 = x * np.log1p(x / y)
    t1, t2 = rel_entr(x + y, y), rel_entr(y, x + y)
    assert close(lhs2, t1 + t2, EPS_TIGHT, t1, t2)


@SET
@given(pos, pos, pos, pos, pos)
def test_f1_ub_bounds_z2(x, y, x0, y0, c):
    """Lemma 1 (corrected): Z2 <= f1^ub everywhere, equality at (x0, y0)."""
    z = float(B.z2(x, y, c))
    ub = float(B.f1_ub(x, y, x0, y0, c))
    gx, gy = B.z2_grad(x0, y0, c)
    z0 = float(B.z2(x0, y0, c))
    assert leq(z, ub, z0, gx * (x - x0), gy * (y - y0))
    assert close(float(B.f1_ub(x0, y0, x0, y0, c)), z0, EPS_TIGHT)


@SET
@given(pos_fd, pos_fd, pos_fd)
def test_z2_grad_fd(x0, y0, c):
    gx, gy = B.z2_grad(x0, y0, c)
    f0 = abs(float(B.z2(x0, y0, c)))
    assert close(fd1(lambda t: B.z2(t, y0, c), x0), gx, 1e-6, f0 / x0)
    assert close(fd1(lambda t: B.z2(x0, t, c), y0), gy, 1e-6, f0 / y0)


def test_f1_ub_printed_is_not_tight():
    """Errata item 1: the printed constant x0 (1 + c y0/x0) misses Z2(x0, y0)."""
    x0, y0, c = 1.0, 1.0, 1.0
    gap = float(B.f1_ub_printed(x0, y0, x0, y0, c) - B.z2(x0, y0, c))
    assert gap == pytest.approx(2.0 - np.log(2.0), rel=1e-12)
    assert gap > 1.0


@SET
@given(pos, pos, pos, pos, pos)
def test_f1_ub_printed_above_corrected(x, y, x0, y0, c):
    """The printed form is a valid but loose bound: printed - corrected = x0 (1 + t - ln(1+t)) > x0."""
    diff = float(B.f1_ub_printed(x, y, x0, y0, c) - B.f1_ub(x, y, x0, y0, c))
    t = c * y0 / x0
    assert close(diff, x0 * (1 + t - np.log1p(t)), 1e-9, x0 * t, float(B.f1_ub(x, y, x0, y0, c)))
    assert diff > 0.0


@SET
@given(pos_fd, pos_fd, pos, pos)
def test_z1_z2_concave_hessian(x, y, a, b):
    """Lemma 1 / App. A: the finite-difference Hessians of Z1 and Z2 are NSD."""
    for f in (lambda p: B.z1(p[0], p[1], a, b), lambda p: B.z2(p[0], p[1], a)):
        Hm = B.numeric_hessian(f, [x, y], h=1e-4)
        ev = np.linalg.eigvalsh(Hm)
        tol = 1e-5 * (1.0 + np.max(np.abs(ev)) + abs(float(f([x, y]))) / min(x, y) ** 2)
        assert ev.max() <= tol


@SET
@given(pos_fd, pos_fd, pos, pos)
def test_appendix_a_hessians_swapped_labels(x, y, a, b):
    """App. A: the printed H1 (with c) is the Hessian of Z2, H2 (with a, b) that of Z1."""
    for Hp, f in ((B.z1_hessian(x, y, a, b), lambda p: B.z1(p[0], p[1], a, b)),
                  (B.z2_hessian(x, y, a), lambda p: B.z2(p[0], p[1], a))):
        Hn = B.numeric_hessian(f, [x, y], h=1e-4)
        scale = 1.0 + np.max(np.abs(Hp)) + abs(float(f([x, y]))) / min(x, y) ** 2
        assert np.all(np.abs(Hn - Hp) <= 1e-5 * scale)


# ---------------------------------------------------------------- Lemma 2
def f2_consts(a, c, d, t):
    """Constants with a d >= b c: b = t a d / c, t in [0, 1]."""
    return a, t * a * d / c, c, d


@SET
@given(pos, pos, pos, pos, st.floats(0.0, 1.0), pos)
def test_f2_tangent_is_upper_bound(x, a, c, d, t, x0):
    """Lemma 2 corrected: f2 concave, so f2 <= tangent (not >=)."""
    a, b, c, d = f2_consts(a, c, d, t)
    f = float(B.f2(x, a, b, c, d))
    tg = float(B.f2_tangent(x, x0, a, b, c, d))
    f0 = float(B.f2(x0, a, b, c, d))
    assert leq(f, tg, f0, tg - f0)
    assert close(float(B.f2_tangent(x0, x0, a, b, c, d)), f0, EPS_TIGHT)


@SET
@given(pos_fd, pos_fd, pos_fd, pos_fd, st.floats(0.0, 1.0))
def test_f2_grad_fd(x0, a, c, d, t):
    a, b, c, d = f2_consts(a, c, d, t)
    g = float(B.f2_grad(x0, a, b, c, d))
    f0 = float(B.f2(x0, a, b, c, d))
    assert close(fd1(lambda s: B.f2(s, a, b, c, d), x0), g, 1e-6, f0 / x0)


def test_f2_printed_lower_bound_fails():
    """Errata item 2: the 'global lower bound' f2^lb lies above f2 away from x0."""
    a, b, c, d, x0, x = 2.0, 0.0, 1.0, 1.0, 1.0, 4.0
    assert B.f2(x, a, b, c, d) < B.f2_tangent(x, x0, a, b, c, d) - 0.1
    assert B.f2(0.0, a, b, c, d) < B.f2_tangent(0.0, x0, a, b, c, d) - 0.1


# ----------------------------------------------------------------- (P3.1)
@SET
@given(pos, pos, pos, pos)
def test_f3_lower_bounds_jam(x, x0, H, I):
    """(P3.1): ln(1 + H/(x + I)) >= f3(x; x0, H, I), equality at x0."""
    j = float(B.jam(x, H, I))
    lb = float(B.f3(x, x0, H, I))
    j0 = float(B.jam(x0, H, I))
    assert leq(lb, j, j0, lb - j0)
    assert close(float(B.f3(x0, x0, H, I)), j0, EPS_TIGHT)


@SET
@given(pos_fd, pos_fd, pos_fd)
def test_f3_slope_fd(x0, H, I):
    slope = float(B.f3(x0 + 1.0, x0, H, I) - B.f3(x0, x0, H, I))
    j0 = float(B.jam(x0, H, I))
    assert close(fd1(lambda s: B.jam(s, H, I), x0), slope, 1e-6, j0 / x0)


# ----------------------------------------------------------------- Lemma 3
@SET
@given(pos, pos, pos, pos, pos, pos)
def test_f41_lb(x, y, x0, y0, a, b):
    f = float(B.f41(x, y, a, b))
    lb = float(B.f41_lb(x, y, x0, y0, a, b))
    f0 = float(B.f41(x0, y0, a, b))
    s0 = a * x0 + b * y0
    lin = (a * abs(x - x0) + b * abs(y - y0)) / (s0 * (s0 + 1))
    assert leq(lb, f, f0, lin)
    assert close(float(B.f41_lb(x0, y0, x0, y0, a, b)), f0, EPS_TIGHT)


@SET
@given(pos, pos, pos, pos, pos, pos)
def test_f42_lb(x, y, x0, y0, c, d):
    f = float(B.f42(x, y, c, d))
    lb = float(B.f42_lb(x, y, x0, y0, c, d))
    f0 = float(B.f42(x0, y0, c, d))
    den = c * y0 + d * x0 + x0 * y0
    lin = c * y0 * abs(x - x0) / (x0 * den) + d * x0 * abs(y - y0) / (y0 * den)
    assert leq(lb, f, f0, lin)
    assert close(float(B.f42_lb(x0, y0, x0, y0, c, d)), f0, EPS_TIGHT)


@SET
@given(pos, pos, pexp)
def test_f43_lb(x, x0, p):
    f = float(B.f43(x, p))
    lb = float(B.f43_lb(x, x0, p))
    f0 = float(B.f43(x0, p))
    assert leq(lb, f, f0, lb - f0)
    assert close(float(B.f43_lb(x0, x0, p)), f0, EPS_TIGHT)


@SET
@given(pos, pos, pos)
def test_f44_lb(x, x0, r):
    f = float(B.f44(x, r))
    lb = float(B.f44_lb(x, x0, r))
    f0 = float(B.f44(x0, r))
    assert leq(lb, f, f0, lb - f0)
    assert close(float(B.f44_lb(x0, x0, r)), f0, EPS_TIGHT)


@SET
@given(pos_fd, pos_fd, pos_fd, pos_fd)
def test_lemma3_slopes_fd(x0, y0, a, b):
    """The tangent slopes of Lemma 3 equal finite differences of f41, f42, f43, f44."""
    f0 = float(B.f41(x0, y0, a, b))
    sx = float(B.f41_lb(x0 + 1, y0, x0, y0, a, b)) - f0
    sy = float(B.f41_lb(x0, y0 + 1, x0, y0, a, b)) - f0
    assert close(fd1(lambda t: B.f41(t, y0, a, b), x0), sx, 1e-6, f0 / x0)
    assert close(fd1(lambda t: B.f41(x0, t, a, b), y0), sy, 1e-6, f0 / y0)
    g0 = float(B.f42(x0, y0, a, b))
    sx = float(B.f42_lb(x0 + 1, y0, x0, y0, a, b)) - g0
    sy = float(B.f42_lb(x0, y0 + 1, x0, y0, a, b)) - g0
    assert close(fd1(lambda t: B.f42(t, y0, a, b), x0), sx, 1e-6, g0 / x0)
    assert close(fd1(lambda t: B.f42(x0, t, a, b), y0), sy, 1e-6, g0 / y0)
    p = 0.005
    h0 = float(B.f43(x0, p))
    assert close(fd1(lambda t: B.f43(t, p), x0), float(B.f43_grad(x0, p)), 1e-6, h0 / x0)
    k0 = float(B.f44(x0, a))
    s = float(B.f44_lb(x0 + 1, x0, a)) - k0
    assert close(fd1(lambda t: B.f44(t, a), x0), s, 1e-6, k0 / x0)


@SET
@given(pos_fd, pos_fd, pos, pos)
def test_lemma3_convex_hessian(x, y, a, b):
    """App. B: f41, f42 jointly convex (FD Hessian PSD); f43, f44 convex."""
    for f in (lambda p: B.f41(p[0], p[1], a, b), lambda p: B.f42(p[0], p[1], a, b)):
        Hm = B.numeric_hessian(f, [x, y], h=1e-4)
        ev = np.linalg.eigvalsh(Hm)
        tol = 1e-5 * (1.0 + np.max(np.abs(ev)) + abs(float(f([x, y]))) / min(x, y) ** 2)
        assert ev.min() >= -tol
    for f in (lambda p: B.f43(p[0], 0.005), lambda p: B.f44(p[0], a)):
        h2 = B.numeric_hessian(f, [x], h=1e-4)[0, 0]
        assert h2 >= -1e-5 * (1.0 + abs(h2) + abs(float(f([x]))) / x ** 2)


# ---------------------------------------------------- (P4.2) flight power
@SET
@given(speed)
def test_induced_mu_is_equality_of_prop_ncvx(V):
    mu = float(B.induced_mu(V, P.nu0))
    assert close(mu ** 2 + V ** 2 / P.nu0 ** 2, 1.0 / mu ** 2, EPS_TIGHT, V ** 2 / P.nu0 ** 2)
    assert close(P.Pi * mu, float(induced_power(V, P)), EPS_TIGHT)


@SET
@given(speed, st.floats(0.0, 2 * np.pi), st.floats(0.0, 1.0))
def test_flight_power_ub_coef3(V, ang, extra):
    """(P4.2) corrected: P_f^ub(v, mu) >= P_f(v) for every mu >= induced_mu, tight at equality."""
    v = np.array([[V * np.cos(ang), V * np.sin(ang)]])
    mu_star = B.induced_mu(np.array([V]), P.nu0)
    pf = float(flight_power(v, P)[0])
    ub = float(B.flight_power_ub(v, mu_star + extra, P)[0])
    assert leq(pf, ub)
    assert close(float(B.flight_power_ub(v, mu_star, P)[0]), pf, EPS_TIGHT)


def test_flight_power_ub_printed_coef2_fails():
    """Errata item 3: with the printed coefficient 2, P_f^ub < P_f at V = 10 m/s."""
    v = np.array([[10.0, 0.0]])
    mu = B.induced_mu(np.array([10.0]), P.nu0)
    deficit = float(flight_power(v, P)[0] - B.flight_power_ub(v, mu, P, coef=2.0)[0])
    assert deficit == pytest.approx(P.P0 * 100.0 / P.U_tip ** 2, rel=1e-9)
    assert deficit > 0.5


@SET
@given(st.floats(0.05, 2.0), speed, st.floats(0, 2 * np.pi),
       st.floats(0.05, 2.0), speed, st.floats(0, 2 * np.pi))
def test_induced_lin_lhs_lower_bound(mu, V, a1, mu0, V0, a2):
    """(42): the tangent is <= mu^2 + ||v||^2/nu0^2, equal at (mu0, v0)."""
    v = np.array([[V * np.cos(a1), V * np.sin(a1)]])
    v0 = np.array([[V0 * np.cos(a2), V0 * np.sin(a2)]])
    lhs = mu ** 2 + V ** 2 / P.nu0 ** 2
    lin = float(B.induced_lin_lhs(np.array([mu]), v, np.array([mu0]), v0, P.nu0)[0])
    assert leq(lin, lhs, mu0 ** 2, V0 ** 2 / P.nu0 ** 2, 2 * V * V0 / P.nu0 ** 2)
    at0 = float(B.induced_lin_lhs(np.array([mu0]), v0, np.array([mu0]), v0, P.nu0)[0])
    assert close(at0, mu0 ** 2 + V0 ** 2 / P.nu0 ** 2, EPS_TIGHT, V0 ** 2 / P.nu0 ** 2)


# --------------------------------------------------------- (P4.5) u_k[n]
@SET
@given(st.lists(coord, min_size=4, max_size=4), st.lists(coord, min_size=4, max_size=4),
       st.lists(coord, min_size=6, max_size=6), st.floats(1.0, 100.0))
def test_dist_sq_lin(qv, q0v, qkv, H):
    q = np.array(qv).reshape(2, 2)
    q0 = np.array(q0v).reshape(2, 2)
    qk = np.array(qkv).reshape(3, 2)
    exact = ((q[:, None, :] - qk[None]) ** 2).sum(-1) + H ** 2
    lin = B.dist_sq_lin(q, q0, qk, H)
    scale = 1.0 + np.abs(exact) + 4 * 60.0 ** 2
    assert lin.shape == (2, 3)
    assert np.all(lin - exact <= EPS_INEQ * scale)
    exact0 = ((q0[:, None, :] - qk[None]) ** 2).sum(-1) + H ** 2
    assert np.allclose(B.dist_sq_lin(q0, q0, qk, H), exact0, rtol=EPS_TIGHT, atol=1e-9)


# ------------------------------------------- cvxpy twins and DCP curvature
arr = st.lists(pos, min_size=5, max_size=5).map(np.array)


def _var(val):
    X = cp.Variable(val.shape)
    X.value = val
    return X


@SET_CVX
@given(arr, arr, arr, arr)
def test_cvx_twins_match_numpy(x, y, a, b):
    X, Y = _var(x), _var(y)
    pairs = [
        (B.z2_cvx(X, Y, a), B.z2(x, y, a), "concave"),
        (B.f42_cvx(X, Y, a, b), B.f42(x, y, a, b), "convex"),
        (B.f44_cvx(X, a), B.f44(x, a), "convex"),
        (B.f2_cvx(X, a, 0.5 * a * b, np.ones(5), b), B.f2(x, a, 0.5 * a * b, 1.0, b), "concave"),
    ]
    for expr, ref, curv in pairs:
        assert expr.is_dcp() and getattr(expr, f"is_{curv}")()
        assert np.allclose(expr.value, ref, rtol=1e-9, atol=1e-12)
    # Z1: the relative-entropy form cancels terms of size (1+a)(y+bx)/(ab) * L
    e = B.z1_cvx(X, Y, a, b)
    assert e.is_dcp() and e.is_concave()
    L = np.log1p(a * y / (y + b * x))
    scale = 1.0 + (2 + a) * ((1 + a) * y + b * x) / (a * b) * L
    assert np.all(np.abs(e.value - B.z1(x, y, a, b)) <= 1e-9 * scale)


def test_cvx_affine_and_convex_shapes():
    rng = np.random.default_rng(1)
    N, K = 7, 4
    v0 = rng.normal(0, 8, (N, 2))
    mu0 = rng.uniform(0.2, 1.0, N)
    q0 = rng.normal(0, 15, (N, 2))
    qk = rng.normal(0, 20, (K, 2))
    V, M, Q = cp.Variable((N, 2)), cp.Variable(N), cp.Variable((N, 2))
    V.value, M.value, Q.value = v0 + 1, mu0 + 0.1, q0 - 2
    lin = B.induced_lin_lhs(M, V, mu0, v0, P.nu0)
    assert lin.shape == (N,) and lin.is_affine()
    assert np.allclose(lin.value, B.induced_lin_lhs(M.value, V.value, mu0, v0, P.nu0))
    assert (lin >= cp.power(M, -2)).is_dcp()
    pf = B.flight_power_ub_cvx(V, M, P)
    assert pf.shape == (N,) and pf.is_convex()
    assert np.allclose(pf.value, B.flight_power_ub(V.value, M.value, P), rtol=1e-12)
    d = B.dist_sq_lin(Q, q0, qk, P.H)
    assert d.shape == (N, K) and d.is_affine()
    assert np.allclose(d.value, B.dist_sq_lin(Q.value, q0, qk, P.H), rtol=1e-12)
    X, Y = cp.Variable((N, K)), cp.Variable((N, K))
    x0, y0 = rng.uniform(0.5, 2, (N, K)), rng.uniform(0.5, 2, (N, K))
    c = rng.uniform(0.5, 2, (N, K))
    for e in (B.f1_ub(X, Y, x0, y0, c), B.f2_tangent(X, x0, c, 0.0, 1.0, c),
              B.f3(X, x0, c, c), B.f41_lb(X, Y, x0, y0, c, c), B.f42_lb(X, Y, x0, y0, c, c),
              B.f43_lb(X, x0, 0.005), B.f44_lb(X, x0, c)):
        assert e.shape == (N, K) and e.is_affine()


def test_cvx_solves():
    """A tiny (P1.1)-like model with the DCP forms is accepted and solved."""
    n = 4
    x, y = cp.Variable(n), cp.Variable(n)
    a, b, c = np.full(n, 3.0), np.full(n, 0.7), np.full(n, 2.0)
    x0, y0 = np.full(n, 0.5), np.full(n, 0.3)
    obj = cp.sum(B.z1_cvx(x, y, a, b) - B.f1_ub(x, y, x0, y0, c))
    prob = cp.Problem(cp.Maximize(obj), [x >= 0.1, x <= 1, y >= 0.01, y <= 1])
    prob.solve()
    assert prob.status == "optimal"
    exact = np.sum(B.z1(x.value, y.value, a, b) - B.z2(x.value, y.value, c))
    assert exact >= prob.value - 1e-6  # the model under-estimates Term I - Term II
