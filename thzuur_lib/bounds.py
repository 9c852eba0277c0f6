"""Every bound and convex reformulation the algorithm relies on (Sec. III, Apps. A-B).

Each function implements one formula of Mamaghani and Hong (2022) and names
it in its docstring.  Three families:

* the non-convex functions themselves (``z1``, ``z2``, ``f2``, ``jam``,
  ``f41`` ... ``f44``), numpy in, numpy out, broadcasting;
* their DCP-compliant cvxpy twins (``*_cvx``): they take cvxpy expressions
  (constants such as ``a, b, c`` are numpy arrays broadcastable to ``x``) and
  return elementwise cvxpy expressions of the right curvature;
* the first-order (tangent) bounds used by SCA (``f1_ub``, ``f2_tangent``,
  ``f3``, ``f41_lb`` ... ``f44_lb``, ``induced_lin_lhs``, ``dist_sq_lin``):
  affine in the variables, so they accept numpy arrays *or* cvxpy
  expressions for ``x, y, q, mu, v`` while the expansion point and the
  constants are numpy arrays.

Three printed forms are wrong and are corrected here (see the errata page):

1. Lemma 1, f1^ub: the constant is ``x0 ln(1 + c y0/x0)``, not
   ``x0 (1 + c y0/x0)`` (the latter is kept as :func:`f1_ub_printed`).
2. Lemma 2: ``f2`` is concave, so its tangent :func:`f2_tangent` is a global
   *upper* bound, not a lower bound.
3. (P4.2), P_f^ub: the coefficient of ``||v||^2 / U_tip^2`` must be 3 as in
   Eq. (11); with the printed 2 the "upper bound" lies below P_f.

Domains: every variable and constant is strictly positive unless stated.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

try:  # cvxpy is a hard dependency of the solvers, but keep numpy use light
    import cvxpy as cp
except ImportError:  # pragma: no cover
    cp = None

from .channel import inverse_path_loss
from .params import Params

__all__ = [
    "z1", "z1_cvx", "z1_cvx_epigraph", "z1_hessian", "z2", "z2_cvx", "z2_grad", "z2_hessian", "f1_ub", "f1_ub_printed",
    "f2", "f2_cvx", "f2_tangent", "f2_grad", "f3", "jam",
    "f41", "f41_lb", "f42", "f42_cvx", "f42_cvx_log", "f42_lb", "f43", "f43_lb", "f43_grad",
    "f44", "f44_cvx", "f44_lb",
    "induced_mu", "induced_lin_lhs", "flight_power_ub", "flight_power_ub_cvx",
    "dist_sq_lin", "numeric_gradient", "numeric_hessian",
]


# --------------------------------------------------------------------- helpers
def _is_expr(*args) -> bool:
    return cp is not None and any(isinstance(a, cp.Expression) for a in args)


def _mul(a, b):
    """Elementwise product that works for numpy and cvxpy operands."""
    if _is_expr(a, b):
        return cp.multiply(a, b)
    return np.multiply(a, b)


def _arr(a):
    return np.asarray(a, dtype=float)


# ------------------------------------------------------------------- Lemma 1
def z1(x, y, a, b):
    """Lemma 1, Z1(x, y; a, b) = x ln(1 + a y / (y + b x)), jointly concave.

    This is Term I of (P1) with ``x = zeta_k[n]`` (time share),
    ``y = p_tilde_k[n]`` (W), ``a = C_n``, ``b = D_{k,n}``.

    Parameters
    ----------
    x, y : array_like
        Positive variables.
    a, b : array_like
        Positive constants, broadcastable to ``x``.

    Returns
    -------
    numpy.ndarray
        Z1 in nats (times the time share).

    Examples
    --------
    >>> round(float(z1(1.0, 1.0, 1.0, 1.0)), 12) == round(float(np.log(1.5)), 12)
    True
    """
    x, y, a, b = map(_arr, (x, y, a, b))
    return x * np.log1p(a * y / (y + b * x))


def z1_cvx(x, y, a, b):
    """Remark after (P1.2): Z1 as a DCP-concave sum of relative entropies.

    With ``u = y + b x`` and ``w = (1 + a) y + b x``,

    ``Z1 = -((1 + a)/(a b)) E_rel(u, w) - (1/(a b)) E_rel(w, u)``,

    where ``E_rel(s, t) = s ln(s/t)`` (``cp.rel_entr``).  The printed identity
    was checked numerically and is correct.

    Parameters
    ----------
    x, y : cvxpy.Expression
        Variables (elementwise, any shape).
    a, b : numpy.ndarray
        Positive constants broadcastable to ``x``.

    Returns
    -------
    cvxpy.Expression
        Concave expression of ``x``'s shape.
    """
    a, b = _arr(a), _arr(b)
    u = y + _mul(b, x)
    w = _mul(1.0 + a, y) + _mul(b, x)
    return (_mul(-(1.0 + a) / (a * b), cp.rel_entr(u, w))
            + _mul(-1.0 / (a * b), cp.rel_entr(w, u)))


def z1_cvx_epigraph(x, y, one_plus_a, b, k1, k2):
    """The identity of :func:`z1_cvx` in epigraph form, for parametrised (DPP) models.

    ``Z1 = -k1 E_rel(u, w) - k2 E_rel(w, u)`` with ``u = y + b x``,
    ``w = (1 + a) y + b x``, ``k1 = (1 + a)/(a b)``, ``k2 = 1/(a b)``.  The two
    relative entropies become slack variables ``s1 >= E_rel(u, w)`` and
    ``s2 >= E_rel(w, u)``, so the constants may be ``cp.Parameter`` objects:
    a coefficient times a slack, and parameters times variables inside
    ``rel_entr``, are both DPP, whereas ``k1 * rel_entr(u, w)`` with ``b`` a
    parameter is not.  Maximising anything increasing in the returned
    expression drives the slacks down to the entropies, so the form is exact.
    Where ``a = 0`` (no relay power in the slot, Term I is 0) pass
    ``one_plus_a = 1`` and ``k1 = k2 = 0``: the expression is then 0 and no
    division by ``a b`` occurs.

    Parameters
    ----------
    x, y : cvxpy.Expression
        Variables (elementwise, shape ``S``).
    one_plus_a, b, k1, k2 : array_like or cvxpy.Parameter
        ``1 + a``, ``b`` (positive), ``k1, k2`` (nonnegative), broadcastable to ``S``.

    Returns
    -------
    expr : cvxpy.Expression
        Affine in the slacks, equal to Z1 at the optimum (concave hypograph).
    constraints : list of cvxpy.Constraint
    slacks : tuple of two cvxpy.Variable
    """
    s1 = cp.Variable(x.shape, name="z1_s1")
    s2 = cp.Variable(x.shape, name="z1_s2")
    u = y + cp.multiply(b, x)
    w = cp.multiply(one_plus_a, y) + cp.multiply(b, x)
    cons = [cp.rel_entr(u, w) <= s1, cp.rel_entr(w, u) <= s2]
    return -cp.multiply(k1, s1) - cp.multiply(k2, s2), cons, (s1, s2)


def z2(x, y, c):
    """Lemma 1, Z2(x, y; c) = x ln(1 + c y / x), jointly concave (perspective).

    Term II of (P1) with ``x = zeta_k[n]``, ``y = p_tilde_k[n]`` (W),
    ``c = B_{k,n}`` (1/W).
    """
    x, y, c = map(_arr, (x, y, c))
    return x * np.log1p(c * y / x)


def z2_cvx(x, y, c):
    """Eq. (27) of the Remark after (P1.2): Z2 = -E_rel(x, x + c y).

    Parameters
    ----------
    x, y : cvxpy.Expression
        Variables (elementwise).
    c : numpy.ndarray
        Positive constant broadcastable to ``x``.

    Returns
    -------
    cvxpy.Expression
        Concave expression.
    """
    return -cp.rel_entr(x, x + _mul(_arr(c), y))


def z2_grad(x, y, c):
    """Gradient of Z2 (Lemma 1): ``(ln(1 + c y/x) - c y/(x + c y), c x/(x + c y))``."""
    x, y, c = map(_arr, (x, y, c))
    return np.log1p(c * y / x) - c * y / (x + c * y), c * x / (x + c * y)


def z1_hessian(x, y, a, b) -> np.ndarray:
    """Appendix A, Hessian of Z1 (printed as H2 and labelled there as the Hessian of Z2).

    ``[[-a b y^2 s3/s2, s1], [s1, -a b x^2 s3/s2]]`` with
    ``s1 = a b x y s3/s2``, ``s2 = (y + b x)^2 ((a + 1) y + b x)^2``,
    ``s3 = 2 (1 + a) y + (a + 2) b x``.  Scalars in, (2, 2) array out.
    """
    s2 = (y + b * x) ** 2 * ((a + 1) * y + b * x) ** 2
    s3 = 2 * (1 + a) * y + (a + 2) * b * x
    s1 = a * b * x * y * s3 / s2
    return np.array([[-a * b * y ** 2 * s3 / s2, s1], [s1, -a * b * x ** 2 * s3 / s2]])


def z2_hessian(x, y, c) -> np.ndarray:
    """Appendix A, Hessian of Z2 (printed as H1 and labelled there as the Hessian of Z1).

    ``c^2/(x + c y)^2 [[-y^2/x, y], [y, -x]]``; singular (Z2 is a perspective).
    Scalars in, (2, 2) array out.
    """
    return c ** 2 / (x + c * y) ** 2 * np.array([[-y ** 2 / x, y], [y, -x]])


def f1_ub(x, y, x0, y0, c):
    """Lemma 1, f1^ub: tangent-plane upper bound of Z2 at ``(x0, y0)`` (corrected).

    ``f1^ub = x0 ln(1 + c y0/x0) + (ln(1 + c y0/x0) - c y0/(x0 + c y0)) (x - x0)
    + (c x0/(x0 + c y0)) (y - y0)``.

    The paper prints the constant as ``x0 (1 + c y0/x0)``; that is still an
    upper bound but not tight at ``(x0, y0)`` (errata item 1).  Affine in
    ``(x, y)``: accepts cvxpy expressions.
    """
    x0, y0, c = map(_arr, (x0, y0, c))
    gx, gy = z2_grad(x0, y0, c)
    return x0 * np.log1p(c * y0 / x0) + _mul(gx, x - x0) + _mul(gy, y - y0)


def f1_ub_printed(x, y, x0, y0, c):
    """Lemma 1, Eq. (23) exactly as printed (constant ``x0 (1 + c y0/x0)``).

    Kept only to show that it is not tight (errata item 1); do not use.
    """
    x0, y0, c = map(_arr, (x0, y0, c))
    gx, gy = z2_grad(x0, y0, c)
    return x0 * (1.0 + c * y0 / x0) + _mul(gx, x - x0) + _mul(gy, y - y0)


# ------------------------------------------------------------------- Lemma 2
def f2(x, a, b, c, d):
    """Lemma 2, f2(x; a, b, c, d) = ln(1 + (a x + b)/(c x + d)); concave if a d >= b c.

    In (P2): ``x = p_u[n]`` (W), ``a = E_{k,n}``, ``b = 0``, ``c = 1``,
    ``d = F_{k,n}``.
    """
    x, a, b, c, d = map(_arr, (x, a, b, c, d))
    return np.log1p((a * x + b) / (c * x + d))


def f2_cvx(x, a, b, c, d):
    """Lemma 2, Eq. (30): ``ln(1 + a/c - (a d - b c)/(c^2 x + c d))``.

    DCP-concave when ``a d - b c >= 0`` (``cp.log`` of an affine minus a
    nonnegative multiple of ``cp.inv_pos``).
    """
    a, b, c, d = map(_arr, (a, b, c, d))
    return cp.log(1.0 + a / c - _mul(a * d - b * c, cp.inv_pos(_mul(c ** 2, x) + c * d)))


def f2_grad(x, a, b, c, d):
    """Derivative of f2: ``(a d - b c) / ((c x + d)(b + d + (a + c) x))``."""
    x, a, b, c, d = map(_arr, (x, a, b, c, d))
    return (a * d - b * c) / ((c * x + d) * (b + d + (a + c) * x))


def f2_tangent(x, x0, a, b, c, d):
    """Lemma 2, f2^lb as printed: the tangent of f2 at ``x0`` (affine).

    f2 is concave for ``a d >= b c``, so this tangent is a global **upper**
    bound (``f2 <= f2_tangent``), not the lower bound claimed by Lemma 2
    (errata item 2).
    """
    x0, a, b, c, d = map(_arr, (x0, a, b, c, d))
    return f2(x0, a, b, c, d) + _mul(f2_grad(x0, a, b, c, d), x - x0)


# ------------------------------------------------------------------ (P3.1)
def jam(x, H, I):
    """ln(1 + H/(x + I)), the first term of (P3); convex and decreasing in x.

    ``x = p_b[n]`` (W), ``H = H_{k,n}``, ``I = I_{k,n}`` (W).
    """
    x, H, I = map(_arr, (x, H, I))
    return np.log1p(H / (x + I))


def f3(x, x0, H, I):
    """(P3.1), f3(p_b; p_b^(l), H, I): tangent of :func:`jam` at ``x0``, a global lower bound.

    ``f3 = ln(1 + H/(x0 + I)) - H/((x0 + I)(x0 + H + I)) (x - x0)``.  Affine.
    """
    x0, H, I = map(_arr, (x0, H, I))
    slope = -H / ((x0 + I) * (x0 + H + I))
    return jam(x0, H, I) + _mul(slope, x - x0)


# ------------------------------------------------------------------- Lemma 3
def f41(x, y, a, b):
    """Lemma 3, f41(x, y; a, b) = ln(1 + 1/(a x + b y)), jointly convex.

    In (P4.4): ``x = r_k[n]``, ``y = w[n]``, ``a = k0``, ``b = k1``.
    """
    x, y, a, b = map(_arr, (x, y, a, b))
    return np.log1p(1.0 / (a * x + b * y))


def f41_lb(x, y, x0, y0, a, b):
    """Lemma 3, f41^lb (printed as f^lb_1): tangent lower bound of f41 at ``(x0, y0)``. Affine."""
    x0, y0, a, b = map(_arr, (x0, y0, a, b))
    s0 = a * x0 + b * y0
    den = s0 * (s0 + 1.0)
    return f41(x0, y0, a, b) - _mul(a / den, x - x0) - _mul(b / den, y - y0)


def f42(x, y, c, d):
    """Lemma 3, f42(x, y; c, d) = ln(1 + c/x + d/y), jointly convex.

    In (P4.4): ``x = s_k[n]``, ``y = w[n]``, ``c = k2``, ``d = k3``.
    """
    x, y, c, d = map(_arr, (x, y, c, d))
    return np.log(1.0 + c / x + d / y)


def _lse_rows(terms):
    """Elementwise log(sum(exp(t))) of same-shape cvxpy expressions (list)."""
    shape = terms[0].shape
    flat = [cp.reshape(t, (int(np.prod(shape)) if shape else 1,), order="C") for t in terms]
    stacked = cp.vstack(flat)  # (m, M)
    out = cp.log_sum_exp(stacked, axis=0)
    return cp.reshape(out, shape, order="C") if shape else out[0]


def _bcast(expr, shape):
    """Broadcast a numpy constant or a cvxpy expression to ``shape``."""
    if _is_expr(expr):
        if expr.shape == tuple(shape):
            return expr
        return expr + np.zeros(shape)
    return np.broadcast_to(_arr(expr), shape)


def f42_cvx(x, y, c, d):
    """Remark after (P4.5): f42 = LSE(0, ln c - ln x, ln d - ln y), DCP-convex.

    Vectorised: the three terms are stacked and ``cp.log_sum_exp(.., axis=0)``
    is taken elementwise.  :func:`f42_cvx_log` is the same with ``ln c`` and
    ``ln d`` given (for instance as ``cp.Parameter`` objects, which keeps a model DPP).
    """
    return f42_cvx_log(x, y, np.log(_arr(c)), np.log(_arr(d)))


def f42_cvx_log(x, y, log_c, log_d):
    """:func:`f42_cvx` with ``log_c = ln c`` and ``log_d = ln d`` (arrays or parameters)."""
    shape = np.broadcast_shapes(x.shape, y.shape, np.shape(log_c), np.shape(log_d))
    t1 = _bcast(log_c - cp.log(x), shape)
    t2 = _bcast(log_d - cp.log(y), shape)
    zero = cp.Constant(np.zeros(shape))
    return _lse_rows([zero, t1, t2])


def f42_lb(x, y, x0, y0, c, d):
    """Lemma 3, f42^lb: tangent lower bound of f42 at ``(x0, y0)``. Affine.

    Slopes ``-c y0 / (x0 (c y0 + d x0 + x0 y0))`` and
    ``-d x0 / (y0 (c y0 + d x0 + x0 y0))``.
    """
    x0, y0, c, d = map(_arr, (x0, y0, c, d))
    den = c * y0 + d * x0 + x0 * y0
    return (f42(x0, y0, c, d) - _mul(c * y0 / (x0 * den), x - x0)
            - _mul(d * x0 / (y0 * den), y - y0))


def f43(x, p):
    """Lemma 3, f43(x; p) = x^2 exp(p x), convex for x >= 0.

    In (P4.4): ``x = u_k[n]`` (m), ``p = a_f`` (1/m).
    """
    return inverse_path_loss(_arr(x), _arr(p))


def f43_grad(x, p):
    """Appendix B: d f43 / dx = x exp(p x) (p x + 2)."""
    x, p = _arr(x), _arr(p)
    return x * np.exp(p * x) * (p * x + 2.0)


def f43_lb(x, x0, p):
    """Lemma 3, f43^lb: tangent lower bound of f43 at ``x0``. Affine."""
    x0, p = _arr(x0), _arr(p)
    return f43(x0, p) + _mul(f43_grad(x0, p), x - x0)


def f44(x, r):
    """Lemma 3, f44(x; r) = ln(1 + r/x), convex and decreasing in x > 0.

    In (P4.4): ``x = w[n]``, ``r = k3``.
    """
    x, r = _arr(x), _arr(r)
    return np.log1p(r / x)


def f44_cvx(x, r):
    """f44 = LSE(0, ln r - ln x), DCP-convex (elementwise)."""
    r = _arr(r)
    shape = np.broadcast_shapes(x.shape, r.shape)
    t1 = _bcast(np.log(r) - cp.log(x), shape)
    return _lse_rows([cp.Constant(np.zeros(shape)), t1])


def f44_lb(x, x0, r):
    """Lemma 3, f44^lb = f44(x0) - r (x - x0)/(x0 (x0 + r)). Affine."""
    x0, r = _arr(x0), _arr(r)
    return f44(x0, r) - _mul(r / (x0 * (x0 + r)), x - x0)


# -------------------------------------------------- (P4.2) flight power bound
def induced_mu(speed, nu0):
    """Slack mu[n] of (P4.2) at equality: (sqrt(1 + V^4/(4 nu0^4)) - V^2/(2 nu0^2))^(1/2).

    Parameters
    ----------
    speed : array_like
        Speed V = ||v[n]||, m/s.
    nu0 : float
        Mean rotor induced velocity in hover, m/s.

    Returns
    -------
    numpy.ndarray
        mu (dimensionless); the induced power is ``Pi * mu``.  Evaluated in the
        cancellation-free form ``1 / sqrt(sqrt(1 + t^2) + t)``, ``t = V^2/(2 nu0^2)``.
    """
    V = _arr(speed)
    t = V ** 2 / (2.0 * nu0 ** 2)
    return 1.0 / np.sqrt(np.sqrt(1.0 + t ** 2) + t)


def induced_lin_lhs(mu, v, mu0, v0, nu0):
    """Eq. (42): tangent of ``mu^2 + ||v||^2/nu0^2`` at ``(mu0, v0)``.

    ``-mu0^2 + 2 mu0 mu + (-||v0||^2 + 2 <v0, v>) / nu0^2`` (the paper writes
    ``v_0`` for ``nu_0``).  A global lower bound of the convex LHS of
    (40e), so ``induced_lin_lhs >= 1/mu^2`` implies (40e).

    Parameters
    ----------
    mu : (N,) array or cvxpy expression
    v : (N, 2) array or cvxpy expression, m/s
    mu0 : (N,) array
    v0 : (N, 2) array, m/s
    nu0 : float, m/s

    Returns
    -------
    (N,) array or affine cvxpy expression
    """
    mu0, v0 = _arr(mu0), _arr(v0)
    if _is_expr(v):
        inner = cp.sum(cp.multiply(v0, v), axis=1)
    else:
        inner = np.sum(v0 * _arr(v), axis=-1)
    return (-mu0 ** 2 + _mul(2.0 * mu0, mu)
            + (-np.sum(v0 ** 2, axis=-1) + 2.0 * inner) / nu0 ** 2)


def flight_power_ub(v, mu, params: Params, coef: float = 3.0):
    """(P4.2), P_f^ub[n] = P0 (1 + coef V^2/U_tip^2) + d0 rho s A V^3 / 2 + Pi mu, W.

    With the corrected ``coef = 3`` (as in Eq. (11)) this equals P_f at
    ``mu = induced_mu(V)`` and exceeds it for any larger mu, i.e. for every mu
    feasible for (40e).  The paper prints ``coef = 2`` (errata item 3).

    Parameters
    ----------
    v : (N, 2) array_like
        Velocities, m/s (or speeds of shape (N,)).
    mu : (N,) array_like
        Slack of (P4.2), dimensionless.
    params : Params
    coef : float
        Coefficient of ``||v||^2 / U_tip^2`` in the blade-profile term.

    Returns
    -------
    numpy.ndarray
        W, shape (N,).
    """
    v = _arr(v)
    V = np.linalg.norm(v, axis=-1) if (v.ndim >= 2 and v.shape[-1] == 2) else np.abs(v)
    p = params
    return (p.P0 * (1.0 + coef * V ** 2 / p.U_tip ** 2)
            + 0.5 * p.d0 * p.rho * p.s * p.A * V ** 3 + p.Pi * _arr(mu))


def flight_power_ub_cvx(v, mu, params: Params, coef: float = 3.0):
    """cvxpy twin of :func:`flight_power_ub`: convex in ``(v, mu)``, shape (N,), W."""
    p = params
    V = cp.norm(v, 2, axis=1)
    return (p.P0 * (1.0 + coef * cp.power(V, 2) / p.U_tip ** 2)
            + 0.5 * p.d0 * p.rho * p.s * p.A * cp.power(V, 3) + p.Pi * mu)


# ------------------------------------------------------------ (P4.5) u_k[n]
def dist_sq_lin(q, q0, qk, H):
    """(P4.5): tangent lower bound of ``||q[n] - q_k||^2 + H^2`` at ``q0[n]``.

    ``-||q0[n]||^2 + 2 (q0[n] - q_k)^T q[n] + ||q_k||^2 + H^2``; the constraint
    of (P4.5) is ``dist_sq_lin >= u_k[n]^2``.

    Parameters
    ----------
    q : (N, 2) array or cvxpy expression, m
    q0 : (N, 2) array, m (expansion point)
    qk : (K, 2) array, m (users)
    H : float, m (altitude)

    Returns
    -------
    (N, K) array or affine cvxpy expression, m^2
    """
    q0, qk = _arr(q0), _arr(qk)
    const_n = -np.sum(q0 ** 2, axis=1)                       # (N,)
    const_k = np.sum(qk ** 2, axis=1) + H ** 2               # (K,)
    if _is_expr(q):
        N, K = q0.shape[0], qk.shape[0]
        own = cp.sum(cp.multiply(q0, q), axis=1)             # (N,)
        own_col = cp.reshape(own, (N, 1), order="C") @ np.ones((1, K))
        return (own_col * 2.0 - 2.0 * (q @ qk.T)
                + (const_n[:, None] + const_k[None, :]))
    q = _arr(q)
    return (2.0 * np.sum(q0 * q, axis=1)[:, None] - 2.0 * q @ qk.T
            + const_n[:, None] + const_k[None, :])


# ------------------------------------------------------- generic numerics
def numeric_gradient(f: Callable, x, h: float = 1e-6) -> np.ndarray:
    """Central finite-difference gradient of a scalar function ``f`` at ``x`` (generic).

    Relative step ``h * |x_i|`` per coordinate (``h`` where ``x_i = 0``).
    """
    x = _arr(x).ravel()
    g = np.empty_like(x)
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h * (abs(x[i]) if x[i] != 0 else 1.0)
        g[i] = (f(x + e) - f(x - e)) / (2.0 * e[i])
    return g


def numeric_hessian(f: Callable, x, h: float = 1e-4) -> np.ndarray:
    """Central finite-difference Hessian of a scalar function ``f`` at ``x`` (generic).

    Relative step ``h * |x_i|`` per coordinate (``h`` where ``x_i = 0``); symmetrised.
    """
    x = _arr(x).ravel()
    n = x.size
    steps = h * np.where(x != 0, np.abs(x), 1.0)
    Hm = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            ei = np.zeros(n)
            ej = np.zeros(n)
            ei[i] = steps[i]
            ej[j] = steps[j]
            Hm[i, j] = (f(x + ei + ej) - f(x + ei - ej) - f(x - ei + ej)
                        + f(x - ei - ej)) / (4.0 * steps[i] * steps[j])
    return 0.5 * (Hm + Hm.T)
