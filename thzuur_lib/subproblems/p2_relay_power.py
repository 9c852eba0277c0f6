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

Shared helpers for (P3) live here too (``_active_pairs``, ``_to_report``,
``_project_power``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from .. import bounds
from .. import solver as _solver
from ..blocks import BlockProposal, failed_constraints, objective_value
from ..channel import normalised_gain_bs, normalised_gain_users
from ..design import Design
from ..metrics import evaluate
from ..params import Params

__all__ = ["solve_p2", "build_p2_model", "p2_constants", "p2_model_value_at"]

LN2 = float(np.log(2.0))


# ----------------------------------------------------------------- helpers
@dataclass(frozen=True)
class ActivePairs:
    """The slot-user pairs that carry a secrecy rate.

    Attributes
    ----------
    n, k : (M,) int arrays
        Slot and user index of each active pair (``zeta > 0`` and ``p_k > 0``).
    w : (M,) array
        Weight ``zeta_k[n] / (2 N ln 2)`` (bps/Hz per nat).
    A : scipy.sparse (K, M)
        Summation matrix: ``(A @ r)[k] = sum over the pairs of user k of r``.
    K : int
    """

    n: np.ndarray
    k: np.ndarray
    w: np.ndarray
    A: sp.csr_matrix
    K: int

    @property
    def M(self) -> int:
        return int(self.n.size)

    def users_without_pairs(self) -> list:
        counts = np.bincount(self.k, minlength=self.K)
        return [int(i) for i in np.flatnonzero(counts == 0)]


def _active_pairs(design: Design) -> ActivePairs:
    """Active pairs of a design (``zeta > 0`` and ``p_k > 0``), with weights."""
    N, K = design.zeta.shape
    mask = (design.zeta > 0) & (design.pk > 0)
    n_idx, k_idx = np.nonzero(mask)
    w = design.zeta[n_idx, k_idx] / (2.0 * N * LN2)
    A = sp.csr_matrix((w, (k_idx, np.arange(n_idx.size))), shape=(K, n_idx.size))
    return ActivePairs(n=n_idx, k=k_idx, w=w, A=A, K=K)


def _to_report(t: float | None, afpc: float, params: Params, objective: str) -> float | None:
    """Model min-ASR ``t`` (bps/Hz) in the reporting unit: Mbit/J (msee) or bps/Hz (masr)."""
    if t is None or not np.isfinite(t):
        return None
    return float(t) if objective == "masr" else float(params.B_hz * t / afpc / 1e6)


def _project_power(x: np.ndarray, p_max: float, p_ave: float) -> np.ndarray:
    """Clip to ``[0, p_max]`` and scale down so that ``mean <= p_ave`` (W).

    Removes the solver's ~1e-8 relative slack; never raises a power.
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, p_max)
    m = float(np.mean(x))
    if m > p_ave:
        x = x * (p_ave / m)
    return x


def _exact(design: Design, params: Params, ue, objective: str) -> tuple[float, bool]:
    """Exact objective (Mbit/J or bps/Hz) and feasibility of a design."""
    return (objective_value(design, params, ue, objective),
            not failed_constraints(design, params, objective)[1])


def _check_objective(objective: str) -> None:
    if objective not in ("msee", "masr"):
        raise ValueError(f"objective must be 'msee' or 'masr', got {objective!r}")


# ------------------------------------------------------------------ model
def p2_constants(design: Design, params: Params, ue: np.ndarray):
    """Constants of (P2) on the active pairs.

    Returns
    -------
    pairs : ActivePairs
    E : (M,) array
        ``E_kn = p_k g_ku`` (dimensionless SNR scale, W * 1/W).
    F : (M,) array, W
        ``F_kn = (p_k g_ku + p_b g_bu + 1) / g_bu``.
    G : (K,) array, bps/Hz
        Relay leakage ``(1/(2 N ln 2)) sum_n zeta ln(1 + p_k g_ku / (p_b g_bu + 1))``.
    """
    g_ku = normalised_gain_users(design.q, ue, params)
    g_bu = normalised_gain_bs(design.q, params)
    pairs = _active_pairs(design)
    n, k = pairs.n, pairs.k
    sk = design.pk[n, k] * g_ku[n, k]
    gb = g_bu[n]
    pb = design.pb[n]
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


def build_p2_model(design: Design, params: Params, ue: np.ndarray):
    """The convex model (P2) as a cvxpy problem.

    Parameters
    ----------
    design : Design
        Current design (all blocks but ``p_u`` are held fixed).
    params : Params
    ue : (K, 2) array, m

    Returns
    -------
    problem : cvxpy.Problem
        ``maximize t``; DCP (``problem.is_dcp()``).
    variables : dict
        ``"x"`` (N,) scaled power ``p_u / p_u^max``, ``"pu"`` (N,) the
        expression ``p_u^max x`` in W, ``"t"`` the min-ASR in bps/Hz,
        ``"pairs"`` the active pairs, ``"rate"`` the (K,) concave rate
        expressions.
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
    return prob, {"x": x, "pu": pu, "t": t, "pairs": pairs, "rate": rate}


# ------------------------------------------------------------------ block
def solve_p2(design: Design, params: Params, ue: np.ndarray, objective: str = "msee",
             idle_power: str = "zero", **options) -> BlockProposal:
    """Block (P2): optimise the relay power ``p_u`` (one convex solve).

    Parameters
    ----------
    design : Design
        Current feasible design.
    params : Params
    ue : (K, 2) array, m
    objective : {"msee", "masr"}
        Both give the same block problem (max min_k ASR_k, flight power fixed);
        only the unit of ``model_value`` differs (Mbit/J or bps/Hz).
    idle_power : {"zero", "keep"}
        What to do with ``p_u`` in slots no active pair uses (the model
        leaves them arbitrary): set to 0 W (default) or keep the solver's value.
    **options
        Ignored (accepted for a uniform block interface).

    Returns
    -------
    BlockProposal
        ``info`` holds ``model_at_start`` (the model's min over users at the
        current ``p_u``, bps/Hz), ``exact_masr_start``, ``t`` (model optimum,
        bps/Hz), ``attempt`` and ``solver_log``.
    """
    _check_objective(objective)
    t0 = time.perf_counter()
    start_val, _ = _exact(design, params, ue, objective)
    afpc = evaluate(design, params, ue).afpc
    info: dict = {"exact_start": start_val, "iterations": 1}
    try:
        model_start = p2_model_value_at(design.pu, design, params, ue)
        info["model_at_start"] = float(np.min(model_start))
        info["exact_masr_start"] = evaluate(design, params, ue).masr
        prob, var = build_p2_model(design, params, ue)
        empty = var["pairs"].users_without_pairs()
        if empty:
            return BlockProposal(design, status=f"skipped: users {empty} have no active slot",
                                 solve_s=time.perf_counter() - t0, info=info)
        sinfo = _solver.solve_problem(prob)
    except (cp.error.SolverError, cp.error.DCPError, ArithmeticError, ValueError) as exc:
        info["error"] = f"{type(exc).__name__}: {str(exc)[:200]}"
        return BlockProposal(design, status=f"error: {type(exc).__name__}",
                             solve_s=time.perf_counter() - t0, info=info)
    info.update(attempt=sinfo.attempt, solver_log=list(sinfo.log), wall_solve_s=sinfo.wall_s)
    if not sinfo.ok or var["x"].value is None:
        return BlockProposal(design, status=sinfo.status, solve_s=time.perf_counter() - t0,
                             solver_s=sinfo.solver_s, info=info)
    pu_new = params.pu_max * np.asarray(var["x"].value, dtype=float)
    if idle_power == "zero":
        used = np.zeros(design.N, dtype=bool)
        used[var["pairs"].n] = True
        pu_new = np.where(used, pu_new, 0.0)
    pu_new = _project_power(pu_new, params.pu_max, params.pu_ave)
    t_val = float(var["t"].value)
    info["t"] = t_val
    prop = design.with_(pu=pu_new)
    new_val, feasible = _exact(prop, params, ue, objective)
    info["exact_per_iter"] = [start_val, new_val]
    info["feasible"] = feasible
    if not feasible or not np.isfinite(new_val) or new_val < start_val:
        info["kept_input"] = True
        prop = design
        status = sinfo.status + ("" if feasible else " (projection infeasible)")
    else:
        status = sinfo.status
    return BlockProposal(prop, status=status, solve_s=time.perf_counter() - t0,
                         solver_s=sinfo.solver_s,
                         model_value=_to_report(t_val, afpc, params, objective),
                         info=info)
