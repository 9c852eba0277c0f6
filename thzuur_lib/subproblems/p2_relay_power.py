"""Block (P2): the relay's forwarding power p_u, one convex solve (Lemma 2).

With the schedule, the users' powers, the jamming power and the trajectory
fixed, the per-slot secrecy rate of user ``k`` (in nats, before the factor
``1 / (2 N ln 2)``) is

``ln(1 + E_kn p_u[n] / (p_u[n] + F_kn)) - ln(1 + p_k g_ku / (p_b g_bu + 1))``,

with ``E_kn = p_k[n] g_ku[n]`` and
``F_kn = (p_k[n] g_ku[n] + p_b[n] g_bu[n] + 1) / g_bu[n]`` (W).  The second
term does not depend on ``p_u``; summed over the slots it is the constant
``G_k`` of (P2).  The first term is ``f2(p_u; E, 0, 1, F)`` of Lemma 2,
concave because ``a d - b c = E F >= 0``, so (P2) is convex as it stands:

``max t  s.t.  (1/(2 N ln 2)) sum_n zeta_k[n] f2(p_u[n]; E_kn, 0, 1, F_kn) - G_k >= t  (all k),
mean(p_u) <= p_u^ave,  0 <= p_u <= p_u^max``.

The paper divides both sides by the (fixed) flight energy (its
``lambda_{k,n}``); maximising ``t`` in bps/Hz is the same problem, and the
model value is converted to Mbit/J afterwards.  The ``(.)^+`` of the secrecy
rate is dropped, which can only under-estimate the exact ASR (a slot where
``R_b < R_u`` counts negatively in the model and as 0 in the exact metric).

Only the pairs ``(n, k)`` with ``zeta_k[n] > 0`` and ``p_k[n] > 0`` enter the
model (the others contribute 0 to both terms).  The variable is the scaled
power ``x = p_u / p_u^max`` in ``[0, 1]``.

The block follows the protocol of :mod:`~thzuur_lib.subproblems.common`
(build, no expansion point, one solve).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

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

__all__ = ["solve_p2", "build_p2_model", "P2Model", "p2_constants", "p2_model_value_at"]


# ------------------------------------------------------------------ model
def p2_constants(design: Design, params: Params, ue: np.ndarray):
    """Constants of (P2) on the active pairs.

    Returns
    -------
    pairs : ScheduledPairs
    E : (M,) array
        ``E_kn = p_k g_ku`` (dimensionless SNR scale, W * 1/W).
    F : (M,) array, W
        ``F_kn = (p_k g_ku + p_b g_bu + 1) / g_bu``.
    G : (K,) array, bps/Hz
        Relay leakage ``(1/(2 N ln 2)) sum_n zeta ln(1 + p_k g_ku / (p_b g_bu + 1))``.
    """
    pairs, sk, gb = pair_channel(design, params, ue)
    pb = design.pb[pairs.n]
    E = sk
    F = (sk + pb * gb + 1.0) / gb
    G = pairs.A @ np.log1p(sk / (pb * gb + 1.0))
    return pairs, E, F, np.asarray(G).ravel()


def p2_model_value_at(pu: np.ndarray, design: Design, params: Params, ue: np.ndarray) -> np.ndarray:
    """Left-hand side of (P2)'s rate constraint at a given ``p_u`` (W), per user, bps/Hz.

    Uses :func:`~thzuur_lib.bounds.f2`; equals the exact ASR of each user
    whenever every active slot has ``R_b >= R_u`` (no ``(.)^+`` clipping).
    """
    pairs, E, F, G = p2_constants(design, params, ue)
    r = bounds.f2(np.asarray(pu, dtype=float)[pairs.n], E, 0.0, 1.0, F)
    return np.asarray(pairs.A @ r).ravel() - G


@dataclass
class P2Model:
    """The convex model (P2): ``maximize t`` (DCP; no expansion point).

    Attributes
    ----------
    problem : cvxpy.Problem
    variables : dict
        ``"x"`` (N,) scaled power ``p_u / p_u^max``, ``"pu"`` (N,) the
        expression ``p_u^max x`` in W, ``"t"`` the min-ASR in bps/Hz,
        ``"rate"`` the (K,) concave rate expressions.
    pairs : ScheduledPairs
    """

    problem: cp.Problem
    variables: dict
    pairs: ScheduledPairs

    def set_point(self) -> None:
        """(P2) is convex as it stands: there is no expansion point to move."""


def build_p2_model(design: Design, params: Params, ue: np.ndarray) -> P2Model:
    """The convex model (P2) as a :class:`P2Model`.

    Parameters
    ----------
    design : Design
        Current design (all blocks but ``p_u`` are held fixed).
    params : Params
    ue : (K, 2) array, m
    """
    N = design.N
    pairs, E, F, G = p2_constants(design, params, ue)
    x = cp.Variable(N, name="pu_scaled")
    t = cp.Variable(name="t")
    pu = params.pu_max * x
    cons = [x >= 0, x <= 1, cp.sum(x) / N <= params.pu_ave / params.pu_max]
    if pairs.M:
        r = bounds.f2_cvx(pu[pairs.n], E, 0.0, 1.0, F)     # (M,) concave, nats
        rate = pairs.A @ r - G                              # (K,) bps/Hz
    else:
        rate = cp.Constant(np.zeros(pairs.K))
    cons.append(rate >= t)
    prob = cp.Problem(cp.Maximize(t), cons)
    return P2Model(prob, {"x": x, "pu": pu, "t": t, "rate": rate}, pairs)


# ------------------------------------------------------------------ block
@power_block_doc("p_u")
def solve_p2(design: Design, params: Params, ue: np.ndarray, objective: str = "msee",
             idle_power: str = "zero") -> BlockProposal:
    """Block (P2): optimise the relay power ``p_u`` (one convex solve).

    Parameters
    ----------
    {parameters}

    Returns
    -------
    BlockProposal
        ``info`` holds the keys of :data:`~thzuur_lib.subproblems.common.INFO_KEYS`
        and ``model_at_start`` (the model's min over users at the current
        ``p_u``, bps/Hz), ``exact_masr_start``, ``t`` (model optimum, bps/Hz),
        ``solver_log``, ``feasible`` and ``kept_input``.
    """
    check_objective(objective)
    t0 = time.perf_counter()
    start_val, _ = exact_value(design, params, ue, objective)
    m0 = evaluate(design, params, ue)
    info = new_info(start_val, stop="one solve")
    try:
        model_start = p2_model_value_at(design.pu, design, params, ue)
        info["model_at_start"] = float(np.min(model_start))
        info["exact_masr_start"] = m0.masr
        tb = time.perf_counter()
        model = build_p2_model(design, params, ue)
        info["build_s"] = time.perf_counter() - tb
        empty = model.pairs.users_without_pairs()
        if empty:
            info["stop"] = f"skipped: users {empty} have no active slot"
            return BlockProposal(design, status=info["stop"],
                                 solve_s=time.perf_counter() - t0, info=info)
        sinfo = _solver.solve_problem(model.problem)
    except (cp.error.SolverError, cp.error.DCPError, ArithmeticError, ValueError) as exc:
        info["error"] = f"{type(exc).__name__}: {str(exc)[:200]}"
        info["stop"] = "exception"
        return BlockProposal(design, status=f"error: {type(exc).__name__}",
                             solve_s=time.perf_counter() - t0, info=info)
    record_solve(info, sinfo)
    info.update(solver_log=list(sinfo.log), wall_solve_s=sinfo.wall_s)
    x = model.variables["x"]
    if not sinfo.ok or x.value is None:
        info["stop"] = f"solver: {sinfo.status}"
        info["exact_trace"].append(None)
        return BlockProposal(design, status=sinfo.status, solve_s=time.perf_counter() - t0,
                             solver_s=sinfo.solver_s, info=info)
    pu_new = power_from_solution(x.value, params.pu_max, params.pu_ave, model.pairs, idle_power)
    t_val = float(model.variables["t"].value)
    info["t"] = t_val
    prop = design.with_(pu=pu_new)
    new_val, feasible = exact_value(prop, params, ue, objective)
    info["exact_trace"].append(new_val)
    info["feasible"] = feasible
    if not feasible or not np.isfinite(new_val) or new_val < start_val:
        info["kept_input"] = True
        prop = design
        status = sinfo.status + ("" if feasible else " (projection infeasible)")
    else:
        info["best_iter"] = 1
        status = sinfo.status
    return BlockProposal(prop, status=status, solve_s=time.perf_counter() - t0,
                         solver_s=sinfo.solver_s,
                         model_value=report_value(t_val, m0.afpc, params, objective),
                         info=info)
