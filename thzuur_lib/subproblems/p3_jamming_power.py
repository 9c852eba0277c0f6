"""Block (P3) -> (P3.1): the BS's jamming power p_b, by SCA.

With everything but ``p_b`` fixed, the per-slot secrecy rate of user ``k``
(nats, before ``1 / (2 N ln 2)``) is

``ln(1 + H_kn / (p_b[n] + I_kn)) - ln(1 + J_kn / (p_b[n] + K_n))``,

``H_kn = g_ku p_k p_u``, ``I_kn = (p_u g_bu + p_k g_ku + 1) / g_bu`` (W),
``J_kn = p_k g_ku / g_bu`` (W), ``K_n = 1 / g_bu`` (W).  (The paper writes
``I_n`` in (P3) but defines ``I_{k,n}``; it depends on ``k`` through
``p_k g_ku``, see the errata.)  Both terms are convex and decreasing in
``p_b``: (P3) is convex-minus-convex.  (P3.1) replaces the first term by its
tangent :func:`~thzuur_lib.bounds.f3` at the current point ``p_b^(l)``, a
global lower bound, and keeps the second exactly (``-f44``, concave, via
:func:`~thzuur_lib.bounds.f44_cvx`):

``max t  s.t.  (1/(2 N ln 2)) sum_n zeta_k[n] [f3(p_b[n]; p_b^(l), H, I) - f44(p_b[n] + K_n; J)] >= t,
mean(p_b) <= p_b^ave,  0 <= p_b <= p_b^max``.

Each (P3.1) is a restriction of (P3) that is tight at ``p_b^(l)``, so the
model value does not fall from round to round.  The variable is the scaled
power ``y = p_b / p_b^max``.  The expansion point enters through two
``cp.Parameter`` vectors (intercept and slope of the tangent), so the
problem is compiled once (DPP) and only re-solved in later rounds.  The
block follows the protocol of :mod:`~thzuur_lib.subproblems.common`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from .. import bounds
from .. import solver as _solver
from ..blocks import BlockProposal
from ..design import Design
from ..metrics import evaluate
from ..params import Params
from .common import (ScheduledPairs, check_objective, exact_value, new_info, power_block_doc,
                     pair_channel, power_from_solution, record_solve, report_value)

__all__ = ["solve_p3", "build_p3_model", "P3Model", "p3_constants", "p3_model_value_at",
           "p3_exact_value_at"]


def p3_constants(design: Design, params: Params, ue: np.ndarray):
    """Constants of (P3) on the active pairs ``(n, k)`` (``zeta > 0``, ``p_k > 0``).

    Returns
    -------
    pairs : ScheduledPairs
    H : (M,) array, W
        ``H_kn = g_ku p_k p_u``.
    I : (M,) array, W
        ``I_kn = (p_u g_bu + p_k g_ku + 1) / g_bu``.
    J : (M,) array, W
        ``J_kn = p_k g_ku / g_bu``.
    Kc : (M,) array, W
        ``K_n = 1 / g_bu`` (per pair).
    """
    pairs, sk, gb = pair_channel(design, params, ue)
    pu = design.pu[pairs.n]
    H = sk * pu
    I = (pu * gb + sk + 1.0) / gb
    J = sk / gb
    Kc = 1.0 / gb
    return pairs, H, I, J, Kc


def _tangent_coeffs(pb0_pairs, H, I):
    """Intercept and slope of f3 at ``pb0`` (per pair), both from :func:`bounds.f3`.

    ``f3(x) = c0 + s x`` with ``s = f3(x0 + 1) - f3(x0)`` (f3 is affine) and
    ``c0 = f3(x0) - s x0``.
    """
    at0 = bounds.f3(pb0_pairs, pb0_pairs, H, I)
    slope = bounds.f3(pb0_pairs + 1.0, pb0_pairs, H, I) - at0
    return at0 - slope * pb0_pairs, slope


def p3_model_value_at(pb: np.ndarray, pb0: np.ndarray, design: Design, params: Params,
                      ue: np.ndarray) -> np.ndarray:
    """LHS of (P3.1)'s rate constraint at ``p_b`` (W) for the expansion point ``pb0``, per user, bps/Hz."""
    pairs, H, I, J, Kc = p3_constants(design, params, ue)
    pb = np.asarray(pb, dtype=float)[pairs.n]
    pb0 = np.asarray(pb0, dtype=float)[pairs.n]
    r = bounds.f3(pb, pb0, H, I) - bounds.f44(pb + Kc, J)
    return np.asarray(pairs.A @ r).ravel()


def p3_exact_value_at(pb: np.ndarray, design: Design, params: Params, ue: np.ndarray) -> np.ndarray:
    """LHS of (P3)'s (exact, non-convex) rate constraint at ``p_b`` (W), per user, bps/Hz.

    Equals the exact ASR when no active slot has ``R_b < R_u``.
    """
    pairs, H, I, J, Kc = p3_constants(design, params, ue)
    pb = np.asarray(pb, dtype=float)[pairs.n]
    r = bounds.jam(pb, H, I) - bounds.f44(pb + Kc, J)
    return np.asarray(pairs.A @ r).ravel()


@dataclass
class P3Model:
    """The convex model (P3.1) at an expansion point ``p_b^(l)``.

    Attributes
    ----------
    problem : cvxpy.Problem
        ``maximize t``; DCP, and DPP when ``parametrized``.
    variables : dict
        ``"y"`` (N,) scaled power ``p_b / p_b^max``, ``"pb"`` the expression in
        W, ``"t"`` (bps/Hz), ``"rate"`` (K,); with ``parametrized`` also the
        tangent's parameters ``"c0"`` (intercept) and ``"slope"``.
    pairs : ScheduledPairs
    parametrized : bool
    """

    problem: cp.Problem
    variables: dict
    pairs: ScheduledPairs
    parametrized: bool
    consts: tuple = field(repr=False, default=())

    def set_point(self, pb0: np.ndarray) -> None:
        """Move the tangent f3 to the expansion point ``pb0`` (W, shape (N,))."""
        if not self.parametrized:
            raise RuntimeError("model built with parametrized=False: rebuild it")
        if self.pairs.M:
            H, I = self.consts
            c0, s = _tangent_coeffs(np.asarray(pb0, dtype=float)[self.pairs.n], H, I)
            self.variables["c0"].value = c0
            self.variables["slope"].value = s


def build_p3_model(design: Design, params: Params, ue: np.ndarray, pb0: np.ndarray | None = None,
                   parametrized: bool = True) -> P3Model:
    """The convex model (P3.1) at the expansion point ``pb0`` (default ``design.pb``).

    Parameters
    ----------
    design : Design
        Current design (all blocks but ``p_b`` fixed).
    params : Params
    ue : (K, 2) array, m
    pb0 : (N,) array, W, optional
        Expansion point of the tangent f3.
    parametrized : bool
        If True the tangent's intercept and slope are ``cp.Parameter``s
        (DPP: compile once, then :meth:`P3Model.set_point` moves the point);
        if False they are numpy constants (rebuild per round).
    """
    N = design.N
    pb0 = design.pb if pb0 is None else np.asarray(pb0, dtype=float)
    pairs, H, I, J, Kc = p3_constants(design, params, ue)
    y = cp.Variable(N, name="pb_scaled")
    t = cp.Variable(name="t")
    pb = params.pb_max * y
    cons = [y >= 0, y <= 1, cp.sum(y) / N <= params.pb_ave / params.pb_max]
    c0, s = _tangent_coeffs(pb0[pairs.n], H, I)
    variables: dict = {"y": y, "pb": pb, "t": t}
    if pairs.M:
        pbp = pb[pairs.n]
        if parametrized:
            c0_p = cp.Parameter(pairs.M, name="f3_intercept", value=c0)
            s_p = cp.Parameter(pairs.M, name="f3_slope", value=s)
            lin = c0_p + cp.multiply(s_p, pbp)
            variables.update(c0=c0_p, slope=s_p)
        else:
            lin = bounds.f3(pbp, pb0[pairs.n], H, I)
        r = lin - bounds.f44_cvx(pbp + Kc, J)          # (M,) concave, nats
        rate = pairs.A @ r                              # (K,) bps/Hz
    else:
        rate = cp.Constant(np.zeros(pairs.K))
    variables["rate"] = rate
    cons.append(rate >= t)
    prob = cp.Problem(cp.Maximize(t), cons)
    return P3Model(prob, variables, pairs, bool(parametrized), (H, I))


@power_block_doc("p_b")
def solve_p3(design: Design, params: Params, ue: np.ndarray, objective: str = "msee",
             tol: float = 1e-4, max_iter: int = 30, parametrized: bool = True,
             idle_power: str = "zero") -> BlockProposal:
    """Block (P3.1): optimise the jamming power ``p_b`` by SCA.

    Parameters
    ----------
    {parameters}
    tol : float
        Stop when the model value's fractional increase is below ``tol``.
    max_iter : int
        At most this many SCA rounds.
    parametrized : bool
        Use ``cp.Parameter`` for the expansion point (compile once) or
        rebuild the problem each round.

    Returns
    -------
    BlockProposal
        The best exact-feasible iterate (never worse than ``design``).
        ``info``: the keys of :data:`~thzuur_lib.subproblems.common.INFO_KEYS`,
        and ``model_per_iter`` (bps/Hz), ``model_report_per_iter`` (objective
        unit), ``model_at_start``, ``wall_per_iter`` and ``first_solve_wall_s``
        (includes cvxpy's compilation).
    """
    check_objective(objective)
    t0 = time.perf_counter()
    start_val, _ = exact_value(design, params, ue, objective)
    afpc = evaluate(design, params, ue).afpc
    info = new_info(start_val, model_per_iter=[], model_report_per_iter=[], wall_per_iter=[],
                    parametrized=bool(parametrized))
    best, best_val, best_t, best_iter = design, start_val, None, 0
    solver_s = 0.0
    status = "not run"
    pb0 = np.asarray(design.pb, dtype=float)
    try:
        t_prev = float(np.min(p3_model_value_at(pb0, pb0, design, params, ue)))
        info["model_at_start"] = t_prev
        tb = time.perf_counter()
        model = build_p3_model(design, params, ue, pb0, parametrized=parametrized)
        info["build_s"] = time.perf_counter() - tb
        info["is_dpp"] = bool(model.problem.is_dpp())
        empty = model.pairs.users_without_pairs()
        if empty:
            info["stop"] = f"skipped: users {empty} have no active slot"
            return BlockProposal(design, status=info["stop"],
                                 solve_s=time.perf_counter() - t0, info=info)
        info["stop"] = "max_iter"
        for it in range(1, max_iter + 1):
            if it > 1:
                if parametrized:
                    model.set_point(pb0)
                else:
                    model = build_p3_model(design, params, ue, pb0, parametrized=False)
            sinfo = _solver.solve_problem(model.problem)
            record_solve(info, sinfo)
            solver_s += sinfo.solver_s
            status = sinfo.status
            info["wall_per_iter"].append(sinfo.wall_s)
            y = model.variables["y"]
            if not sinfo.ok or y.value is None:
                info["stop"] = f"solver: {sinfo.status} ({'; '.join(sinfo.log)})"
                info["exact_trace"].append(None)
                break
            t_val = float(model.variables["t"].value)
            pb_new = power_from_solution(y.value, params.pb_max, params.pb_ave, model.pairs,
                                         idle_power)
            cand = design.with_(pb=pb_new)
            val, feasible = exact_value(cand, params, ue, objective)
            info["model_per_iter"].append(t_val)
            info["model_report_per_iter"].append(report_value(t_val, afpc, params, objective))
            info["exact_trace"].append(val)
            if feasible and np.isfinite(val) and val > best_val:
                best, best_val, best_t, best_iter = cand, val, t_val, it
            pb0 = pb_new
            if t_val - t_prev <= tol * max(abs(t_prev), 1e-12):
                info["stop"] = f"converged (fractional increase < {tol:g})"
                break
            t_prev = t_val
    except (cp.error.SolverError, cp.error.DCPError, ArithmeticError, ValueError) as exc:
        info["error"] = f"{type(exc).__name__}: {str(exc)[:200]}"
        info["stop"] = "exception"
        status = f"error: {type(exc).__name__}"
    info["best_iter"] = best_iter
    if info["wall_per_iter"]:
        info["first_solve_wall_s"] = info["wall_per_iter"][0]
    if best_iter == 0 and status in ("optimal", "optimal_inaccurate"):
        status = f"{status} (no improving iterate; input kept)"
    model_t = best_t if best_t is not None else (info["model_per_iter"][-1]
                                                  if info["model_per_iter"] else None)
    return BlockProposal(best, status=status, solve_s=time.perf_counter() - t0,
                         solver_s=solver_s, model_value=report_value(model_t, afpc, params, objective),
                         info=info)
