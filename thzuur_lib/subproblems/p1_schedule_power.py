"""Block (P1): joint user scheduling and user transmit power (Section III-A).

The block keeps the relay power ``p_u``, the jamming power ``p_b`` and the
trajectory fixed and improves the schedule ``zeta`` and the user powers
``p_k``.  Because the flight power is fixed, both objectives ("msee" and
"masr") reduce to ``max min_k ASR_k``.

Steps (the paper's (P1) -> (P1.1) -> (P1.2)):

1. **Relaxation.**  ``zeta_k[n] in {0, 1}`` becomes a time share
   ``zt_k[n] in [0, 1]`` and ``pt_k[n] = p_k[n] zt_k[n]`` (W) replaces the
   power.  Term I of (P1) becomes :func:`~thzuur_lib.bounds.z1`
   ``Z1(zt, pt; C_n, D_kn)`` and Term II :func:`~thzuur_lib.bounds.z2`
   ``Z2(zt, pt; B_kn)``, both jointly concave (Lemma 1), with

   ``B_kn = g_ku / (p_b g_bu + 1)``, ``C_n = g_bu p_u``,
   ``D_kn = (g_bu (p_u + p_b) + 1) / g_ku``.

   In bps/Hz, ``ASR_k = (1 / (2 N ln 2)) sum_n [Z1 - Z2]`` (the ``(.)^+``
   dropped, which only makes the model conservative).
2. **SCA on the concave-minus-concave constraint (P1.1).**  Term II is
   replaced by its tangent plane :func:`~thzuur_lib.bounds.f1_ub` at
   ``(zt0, pt0)`` (Lemma 1 with the corrected constant), a global upper bound,
   so the convex constraint is a restriction of the true one.  Term I is
   kept exactly in its DCP form :func:`~thzuur_lib.bounds.z1_cvx`.
3. **Penalty SCA (P1.2).**  The binary constraint
   ``sum (zt - zt^2) <= 0`` is linearised at ``zt0`` (an upper bound, since
   ``zt^2`` is convex): ``eta >= sum[(1 - 2 zt0) zt + zt0^2]``, and the
   objective becomes ``t - mu eta / N``.  The ``1 / N`` makes ``mu`` a
   per-slot price commensurate with ``t`` (an average over ``N`` slots, in
   bps/Hz); ``mu`` grows by ``mu_factor`` each outer round until
   ``max min(zt, 1 - zt) < bin_tol``.
4. **Recovery.**  ``p_k = pt / zt`` (0 where ``zt`` is ~0) and the binary
   schedule by rounding to the nearest integer, ``zeta = floor(zt + 0.5)``
   (:func:`round_schedule`; the paper's Notation calls its bracket a
   ceiling, errata item 7: we round to nearest), then
   :func:`repair_schedule` makes the binary design satisfy C1 to C4.

Every iterate is rounded, repaired and evaluated exactly
(:func:`~thzuur_lib.metrics.evaluate`, :func:`~thzuur_lib.constraints.check_constraints`);
the best exact-feasible binary design is returned, so the proposal is never
worse than the start.

Every number that changes between solves is a ``cp.Parameter``: the
constants of Term I (in the slack form
:func:`~thzuur_lib.bounds.z1_cvx_epigraph`), the tangent plane of Term II,
the linearised penalty and ``mu``.  The model is DPP, and
:func:`p1_model_for` keeps one per process and shape, so cvxpy compiles it
once per process, not once per visit.

Inexact steps (see :func:`solve_p1`): a visit stops early once its rounded
iterates stop improving (``patience``) or, once its penalty continuation runs,
as soon as they have caught up with the relaxation (``lead_tol``); and the
next visit resumes the penalty continuation near the price where this one
ended (``resume``).
"""
from __future__ import annotations

import time

import cvxpy as cp
import numpy as np

from .. import bounds
from .. import solver as _solver
from ..blocks import BlockProposal
from ..channel import normalised_gain_bs, normalised_gain_users
from ..design import Design
from ..metrics import evaluate
from ..params import Params
from ..power import flight_power
from .common import (ModelCache, affine_coefficients, check_objective, exact_value,
                     rate_weight, report_value)
from .p1_rounding import (ZT_FLOOR, binary_candidates, recover_power, repair_schedule,
                          round_schedule, round_schedule_argmax)

__all__ = ["solve_p1", "build_p1_model", "p1_model_for", "P1_ATTEMPTS", "p1_coefficients", "round_schedule",
           "repair_schedule", "recover_power", "round_schedule_argmax", "P1Model", "ZT_FLOOR", "MU_RESTART"]

#: Penalty price used after the first outer round when ``mu0 = 0``.
MU_RESTART = 1e-3


#: Fallback chain of this block: Clarabel with a duality-gap tolerance of 1e-6 (the
#: answer is rounded and evaluated exactly, so the default 1e-8 buys nothing; measured
#: on the paper drop after three MSEE-Seq passes: 53 interior-point iterations and
#: status optimal, against 76 and optimal_inaccurate at 1e-8), then the library's
#: robust Clarabel.  No SCS: on random drops it was reached at the first solve of
#: some visits and took about 3 s each (seed 9, MSEE-Seq: 4 of 14 visits); a failed
#: solve now raises the penalty once instead (see solve_p1).
#:
#: ``min_switch_step_length=0`` keeps Clarabel's primal-dual scaling to the end.  By
#: default a short step makes it switch to dual scaling for the exponential cones, and
#: on (P1.2) it then crept on with steps of 1e-2 for up to 100 more iterations at a gap
#: it had already reached, to stop ``AlmostSolved``.  Measured by solving every (P1.2)
#: of one MSEE-Seq run on the paper drop both ways (``benchmarks/bench_p1_solver.py``).
P1_ATTEMPTS = _solver.gap_attempts(1e-6, min_switch_step_length=0.0)


# ---------------------------------------------------------------- coefficients
def p1_coefficients(design: Design, params: Params, ue: np.ndarray) -> dict:
    """The constants of (P1): ``B_kn``, ``C_n``, ``D_kn`` (all ``(N, K)``).

    Parameters
    ----------
    design : Design
        Supplies ``p_u``, ``p_b`` (W) and ``q`` (m), fixed in this block.
    params : Params
    ue : (K, 2) array, m

    Returns
    -------
    dict
        ``B`` (1/W) ``= g_ku / (p_b g_bu + 1)``; ``C`` (dimensionless,
        broadcast to ``(N, K)``) ``= g_bu p_u``; ``D`` (W)
        ``= (g_bu (p_u + p_b) + 1) / g_ku``; ``scale = 1 / (2 N ln 2)``
        (nats summed over slots -> average bps/Hz); ``pf_mean`` (W), the
        fixed average flight power.
    """
    g_ku = normalised_gain_users(design.q, ue, params)          # (N, K) 1/W
    g_bu = normalised_gain_bs(design.q, params)[:, None]        # (N, 1) 1/W
    pu = design.pu[:, None]
    pb = design.pb[:, None]
    N, K = g_ku.shape
    B = g_ku / (pb * g_bu + 1.0)
    C = np.broadcast_to(g_bu * pu, (N, K)).copy()
    D = (g_bu * (pu + pb) + 1.0) / g_ku
    return {"B": B, "C": C, "D": D, "scale": rate_weight(N),
            "pf_mean": float(np.mean(flight_power(design.v, params)))}


def _f1_ub_affine(zt0: np.ndarray, pt0: np.ndarray, c: np.ndarray):
    """Affine coefficients of :func:`bounds.f1_ub` at ``(zt0, pt0)``.

    ``f1_ub(x, y) = a0 + gx x + gy y``; since f1_ub is affine, the three
    coefficients are read off the library function itself (at the origin
    and the two unit points), so there is one source of truth.  ``zt0`` is
    floored at :data:`ZT_FLOOR` (the tangent at any interior point is still
    a global upper bound of Z2, by concavity).
    """
    x0 = np.maximum(np.asarray(zt0, dtype=float), ZT_FLOOR)
    y0 = np.maximum(np.asarray(pt0, dtype=float), 0.0)
    a0, (gx, gy) = affine_coefficients(lambda x, y: bounds.f1_ub(x, y, x0, y0, c), 2)
    return a0, gx, gy


# ----------------------------------------------------------------------- model
class P1Model:
    """The DPP model of (P1.2), compiled once and re-solved at new points.

    Every number that changes between visits of the block is a
    ``cp.Parameter``: the constants ``C_n``, ``D_kn`` of Term I (through
    :func:`~thzuur_lib.bounds.z1_cvx_epigraph`), the tangent plane of Term II
    and the penalty.  One instance therefore serves every visit of the block
    with the same ``(N, K)`` and reading of C3 (the budgets are parameters too);
    :func:`p1_model_for` keeps one per
    process, so cvxpy compiles (P1.2) once per process and shape instead of
    once per visit.

    Attributes
    ----------
    problem : cvxpy.Problem
    zt, pt : cvxpy.Variable, shape (N, K)
        Relaxed schedule and ``p_k zt`` (W).
    t : cvxpy.Variable
        min_k ASR_k of the model, bps/Hz.
    eta : cvxpy.Variable
        Slack of the linearised binary constraint (nonnegative).
    mu : cvxpy.Parameter
        Penalty price (per slot, bps/Hz).
    """

    def __init__(self, coef: dict, params: Params):
        N, K = coef["B"].shape
        self.N, self.K = N, K
        scale = rate_weight(N)
        zt = cp.Variable((N, K), nonneg=True, name="zt")
        pt = cp.Variable((N, K), nonneg=True, name="pt")
        t = cp.Variable(name="t")
        eta = cp.Variable(nonneg=True, name="eta")
        # Term I constants (Lemma 1 with a = C_n, b = D_kn)
        self.one_plus_a = cp.Parameter((N, K), nonneg=True, name="z1_1pa")
        self.b = cp.Parameter((N, K), nonneg=True, name="z1_b")
        self.k1 = cp.Parameter((N, K), nonneg=True, name="z1_k1")
        self.k2 = cp.Parameter((N, K), nonneg=True, name="z1_k2")
        # Term II tangent plane (f1_ub) and penalty
        self.a0 = cp.Parameter((N, K), name="f1_a0")
        self.gx = cp.Parameter((N, K), name="f1_gx")
        self.gy = cp.Parameter((N, K), nonneg=True, name="f1_gy")
        self.w = cp.Parameter((N, K), name="pen_w")          # 1 - 2 zt0
        self.c0 = cp.Parameter(nonneg=True, name="pen_c0")   # sum zt0^2
        self.mu = cp.Parameter(nonneg=True, name="mu")
        # C3 and C4 budgets (W): parameters too, so one model serves every p_ave
        self.pk_ave = cp.Parameter(nonneg=True, name="pk_ave")
        self.pk_max = cp.Parameter(nonneg=True, name="pk_max")
        term1, z1_cons, _ = bounds.z1_cvx_epigraph(zt, pt, self.one_plus_a, self.b,
                                                   self.k1, self.k2)   # Term I (Lemma 1)
        term2_ub = self.a0 + cp.multiply(self.gx, zt) + cp.multiply(self.gy, pt)  # f1_ub
        asr = scale * cp.sum(term1 - term2_ub, axis=0)        # (K,) bps/Hz
        cons = z1_cons + [
            asr >= t,                                           # (24a), all k
            (cp.sum(pt, axis=0) / N <= self.pk_ave if params.c3_mode == "per-user"
             else cp.sum(pt) / N <= self.pk_ave),               # (22b): C3
            pt <= self.pk_max * zt,                             # C4 with pt = p_k zt
            cp.sum(zt, axis=1) <= 1.0,                          # C2
            zt <= 1.0,                                          # (22e)
            cp.sum(cp.multiply(self.w, zt)) + self.c0 <= eta,   # (25b)
        ]
        self.problem = cp.Problem(cp.Maximize(t - self.mu * eta / N), cons)
        self.zt, self.pt, self.t, self.eta = zt, pt, t, eta
        self.asr = asr
        self.set_budgets(params)
        self.set_coefficients(coef)

    def set_budgets(self, params: Params) -> None:
        """Load the C3 and C4 budgets ``pk_ave``, ``pk_max`` (W) of ``params``."""
        self.pk_ave.value = float(params.pk_ave)
        self.pk_max.value = float(params.pk_max)

    def set_coefficients(self, coef: dict) -> None:
        """Load the constants ``B``, ``C``, ``D`` of :func:`p1_coefficients`.

        Slots with ``C_n = 0`` (relay silent, possible after (P2)) carry no
        Term I: its coefficients are set to 0 there, which avoids the
        division by ``a b = 0`` of the unparametrised form.
        """
        if coef["B"].shape != (self.N, self.K):
            raise ValueError(f"coefficients of shape {coef['B'].shape} for a model of "
                             f"shape {(self.N, self.K)}")
        self.coef = coef
        C, D = np.asarray(coef["C"], dtype=float), np.asarray(coef["D"], dtype=float)
        live = C > 0
        ab = np.where(live, C * D, 1.0)
        self.one_plus_a.value = 1.0 + np.where(live, C, 0.0)
        self.b.value = D
        self.k1.value = np.where(live, (1.0 + C) / ab, 0.0)
        self.k2.value = np.where(live, 1.0 / ab, 0.0)

    def set_point(self, zt0: np.ndarray, pt0: np.ndarray, mu: float) -> None:
        """Set the expansion point ``(zt0, pt0)`` and the penalty ``mu``."""
        a0, gx, gy = _f1_ub_affine(zt0, pt0, self.coef["B"])
        self.a0.value, self.gx.value, self.gy.value = a0, gx, np.maximum(gy, 0.0)
        z = np.clip(np.asarray(zt0, dtype=float), 0.0, 1.0)
        self.w.value = 1.0 - 2.0 * z
        self.c0.value = float(np.sum(z ** 2))
        self.mu.value = float(mu)

    @property
    def variables(self) -> dict:
        return {"zt": self.zt, "pt": self.pt, "t": self.t, "eta": self.eta}


#: One compiled (P1.2) per process, shape and reading of C3 (see :class:`P1Model`),
#: at most 8, the least recently used dropped first.  The budgets are parameters,
#: so the results chapter's full sweeps need 7 models, not 11, and its two workers
#: compile about 13 times instead of 27 (a simulation of ``run_many``'s job order,
#: jobs dealt alternately, with ``pk_ave`` and ``pk_max`` in the key and without).
#: A compile takes about 0.03 s at N = 100, K = 5 through
#: :data:`thzuur_lib.solver.CLARABEL` (0.3 to 1.0 s through cvxpy's own interface).
_MODELS = ModelCache(8)


def p1_model_for(coef: dict, params: Params) -> P1Model:
    """The process's (P1.2) model for this shape and reading of C3, loaded with ``coef``."""
    N, K = coef["B"].shape
    key = (N, K, params.c3_mode)
    model = _MODELS.take(key)
    if model is None:
        model = P1Model(coef, params)
    else:
        model.set_budgets(params)
        model.set_coefficients(coef)
    _MODELS.give(key, model)
    return model


def build_p1_model(design: Design, params: Params, ue: np.ndarray, mu: float = 0.0,
                   zt0: np.ndarray | None = None, pt0: np.ndarray | None = None) -> P1Model:
    """A fresh (P1.2) model, set at an expansion point.

    Parameters
    ----------
    design : Design
        Current design; ``p_u``, ``p_b``, ``q`` fix the constants and, unless
        given, ``zt0 = zeta`` and ``pt0 = p_k zeta`` (W) are the expansion point.
    params : Params
    ue : (K, 2) array, m
    mu : float
        Penalty price (bps/Hz per slot).
    zt0, pt0 : (N, K) arrays, optional

    Returns
    -------
    P1Model
        ``problem`` is DCP and DPP; ``variables`` holds ``zt``, ``pt`` (N, K),
        ``t`` and ``eta``; :meth:`P1Model.set_point` moves the point.
    """
    model = P1Model(p1_coefficients(design, params, ue), params)
    z0 = design.zeta if zt0 is None else zt0
    p0 = design.pk * design.zeta if pt0 is None else pt0
    model.set_point(z0, p0, mu)
    return model


def _value(m, objective: str) -> float:
    return m.msee if objective == "msee" else m.masr


# ----------------------------------------------------------------------- solve
def solve_p1(design: Design, params: Params, ue: np.ndarray, objective: str = "msee",
             *, tol: float = 1e-4, max_inner: int = 8, max_outer: int = 8,
             max_iter: int = 30, mu0: float = 3e-3, mu_factor: float = 3.0,
             bin_tol: float = 1e-3, patience: int | None = 3, stall_tol: float = 1e-5,
             resume: bool = True, resume_steps: int = 2, mu_resume: float = 0.03,
             lead_tol: float | None = 1e-3,
             ) -> BlockProposal:
    """Block (P1): penalty SCA over (zt, pt), then round and repair.

    Parameters
    ----------
    design : Design
        Current feasible design; the SCA starts at ``zt0 = zeta``,
        ``pt0 = p_k zeta``.
    params : Params
    ue : (K, 2) array, m
    objective : {"msee", "masr"}
        Both give ``max min_k ASR_k`` here (flight power fixed); only the
        reporting unit of ``model_value`` differs (Mbit/J or bps/Hz).
    tol : float
        Inner SCA stop: fractional increase of ``t - mu eta / N`` below ``tol``.
    max_inner, max_outer, max_iter : int
        Inner SCA rounds per penalty value, penalty rounds, and total solves.
    mu0, mu_factor : float
        First penalty price (bps/Hz per slot) and its growth per outer round
        (with ``mu0 = 0`` the second round starts at :data:`MU_RESTART`).
        The default 3e-3 was picked on the default setup from
        {0, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1}: a large ``mu0`` pins the schedule
        to the start vertex (at 0.1 only 5 slots move), a tiny one lets the
        relaxation spread out first.
    bin_tol : float
        The relaxed schedule counts as binary when ``max min(zt, 1 - zt) < bin_tol``.
    patience : int or None
        Inexact block step: while no rounding has caught up with the
        relaxation (see ``lead_tol``), stop once the best exact objective of
        the rounded iterates has not risen by more than ``stall_tol``
        (relative) for ``patience`` solves in a row.  ``None`` runs the full
        penalty continuation down to ``bin_tol`` (or ``max_iter``).
    lead_tol : float or None
        When the relaxation leads: the exact objective of the relaxed iterate
        (fractional ``zeta``, time sharing) above the best rounding found by
        more than ``lead_tol`` (relative).  The rounded values alone do not
        say whether the block has more to give: from a good point the first
        roundings of a spread relaxation fall below the start, and only the
        penalty continuation, driving the relaxation to a binary schedule,
        closes the gap.  So a solve that does not improve the best rounding
        while the relaxation leads raises the price at once, and from then on
        the visit takes one solve per price and stops as soon as the
        relaxation no longer leads (the roundings have caught up: going on
        could only push the relaxation down to them).  ``None`` is the rule
        without the lead: stop after ``patience`` solves without a rise,
        whatever the relaxation offers.  With it, MSEE-MI chose (P1) on drops
        where it never did (the paper drop at p_ave = 4 W: 60.66 against
        53.46 Mbit/J, 60.70 for the full continuation; random drop 12:
        46.77 against 38.01) for about as many (P1) solves per run as before
        (35 against 32, 29 against 28).
    stall_tol : float
        Relative rise of the best exact value that counts as progress.
    resume : bool
        Penalty continuation across visits: an improved design carries
        ``meta["p1_mu_end"]``, the price at which this visit stopped, and the
        next visit starts at ``max(mu0, p1_mu_end / mu_factor**resume_steps)``
        instead of ``mu0``.  After the first visit the relaxation at a small
        price spreads to time shares near 0.5 whose roundings are poor, so a
        restart from ``mu0`` spends most of its solves climbing back to a
        binary schedule.
    resume_steps : int
        How many growth steps below the previous end price to restart.
    mu_resume : float
        Lowest starting price of a resumed visit (bps/Hz per slot).

    Returns
    -------
    BlockProposal
        ``design`` is the best exact-feasible binary design seen (the input
        when no iterate improves); ``info`` holds ``relaxed_msee`` (exact
        MSEE of the last relaxed iterate with fractional ``zeta``), the
        per-iteration traces (``mu``, ``eta``, ``t``, ``max_frac``,
        ``exact`` values of the rounded designs), the repair counts of the
        returned design, timings and the solver attempts.
    """
    check_objective(objective)
    t_start = time.perf_counter()
    m0 = evaluate(design, params, ue)
    start_value = _value(m0, objective)
    best = {"design": design, "value": start_value, "iter": 0, "model_t": None,
            "repair": None}
    t_build = time.perf_counter()
    coef = p1_coefficients(design, params, ue)
    model = p1_model_for(coef, params)
    build_s = time.perf_counter() - t_build

    zt0 = np.array(design.zeta, dtype=float)
    pt0 = np.array(design.pk * design.zeta, dtype=float)
    mu = float(mu0)
    resumed_from = design.meta.get("p1_mu_end") if resume else None
    if resumed_from is not None and mu0 > 0:
        # penalty continuation across visits: start ``resume_steps`` growth steps
        # below the price at which the previous visit ended
        mu = max(mu, mu_resume, float(resumed_from) / mu_factor ** resume_steps)
    mu_start = mu
    trace = {"mu": [], "eta": [], "t": [], "max_frac": [], "exact": [start_value],
             "relaxed_exact": [], "statuses": [],
             "attempts": [], "solver_s": [], "wall_s": [], "outer": []}
    solver_s = 0.0
    status = "not run"
    last = None
    it = 0
    stop = "max_outer"
    binary_reached = False
    stalled = 0
    raised = 0
    failures = 0
    for outer in range(max_outer):
        prev_obj = None
        for inner in range(max_inner):
            if it >= max_iter:
                break
            model.set_point(zt0, pt0, mu)
            try:
                sinfo = _solver.solve_problem(model.problem, attempts=P1_ATTEMPTS)
            except Exception as exc:  # cvxpy errors must not crash the block
                status = f"exception: {type(exc).__name__}: {str(exc)[:120]}"
                stop = "solver_failure"
                break
            it += 1
            solver_s += sinfo.solver_s
            status = sinfo.status
            trace["attempts"].append(sinfo.attempt)
            trace["statuses"].append(sinfo.status)
            trace["solver_s"].append(sinfo.solver_s)
            trace["wall_s"].append(sinfo.wall_s)
            if not sinfo.ok or model.zt.value is None:
                trace["exact"].append(None)
                # one failed solve raises the price once (a larger penalty pulls the
                # relaxation towards the binary start, which is better conditioned);
                # a second failure ends the visit
                failures += 1
                if failures >= 2:
                    stop = "solver_failure"
                    break
                mu = mu * mu_factor if mu > 0 else MU_RESTART
                continue
            zt = np.clip(model.zt.value, 0.0, 1.0)
            pt = np.clip(model.pt.value, 0.0, None)
            t_val = float(model.t.value)
            eta = float(model.eta.value)
            obj = t_val - mu * eta / model.N
            max_frac = float(np.max(np.minimum(zt, 1.0 - zt)))
            relaxed = design.with_(zeta=zt, pk=recover_power(zt, pt))
            relaxed_val = _value(evaluate(relaxed, params, ue), objective)
            # the best feasible rounding (each candidate evaluated and checked once);
            # the nearest rounding stands in the trace when none is feasible
            scored = [(*exact_value(c, params, ue, objective), c, r)
                      for c, r in binary_candidates(design, zt, pt, params)]
            ok = [x for x in scored if np.isfinite(x[0]) and x[1]]
            val, _, cand, rep = max(ok, key=lambda x: x[0]) if ok else scored[0]
            trace["mu"].append(mu)
            trace["eta"].append(eta)
            trace["t"].append(t_val)
            trace["max_frac"].append(max_frac)
            trace["exact"].append(val)
            trace["relaxed_exact"].append(relaxed_val)
            trace["outer"].append(outer)
            last = {"zt": zt, "pt": pt, "t": t_val, "relaxed": relaxed_val, "repair": rep}
            gained = False
            if ok and val > best["value"]:
                gained = val > best["value"] * (1.0 + stall_tol)
                best.update(design=cand, value=val, iter=it, model_t=t_val, repair=rep)
            zt0, pt0 = zt, pt
            if patience is not None:
                leads = lead_tol is not None and relaxed_val > best["value"] * (1.0 + lead_tol)
                if leads and (raised or not gained):
                    # the relaxation still leads every rounding found: the continuation has
                    # a gap to close, so the price rises now (one solve per price from here)
                    raised += 1
                    break
                if raised:
                    stop = "stalled: the roundings caught up with the relaxation"
                    break
                stalled = 0 if gained else stalled + 1
                if stalled >= patience:
                    stop = "stalled"
                    break
            if prev_obj is not None and abs(obj - prev_obj) <= tol * max(abs(prev_obj), 1e-12):
                break
            prev_obj = obj
        if stop.startswith("stalled"):
            break
        if stop == "solver_failure" or it >= max_iter:
            if stop != "solver_failure":
                stop = "max_iter"
            break
        if last is not None and np.max(np.minimum(last["zt"], 1 - last["zt"])) < bin_tol:
            binary_reached = True
            stop = "binary"
            break
        mu = mu * mu_factor if mu > 0 else MU_RESTART

    wall = time.perf_counter() - t_start
    model_t = best["model_t"] if best["model_t"] is not None else (last["t"] if last else None)
    improved = best["design"] is not design
    # the price this visit ended at travels with an improved design (penalty continuation)
    out_design = (best["design"].with_(meta={**best["design"].meta, "p1_mu_end": float(mu)})
                  if improved else design)
    info = {
        "start_value": start_value, "best_value": best["value"], "improved": bool(improved),
        "best_iter": best["iter"], "iterations": it, "stop": stop, "lead_raises": raised,
        "binary_reached": binary_reached,
        "relaxed_msee" if objective == "msee" else "relaxed_masr":
            (last["relaxed"] if last else None),
        "relaxed_value": (last["relaxed"] if last else None),
        "relaxed_best_value": (max(trace["relaxed_exact"]) if trace["relaxed_exact"] else None),
        "model_t_final": (last["t"] if last else None),
        "model_t_best": best["model_t"],
        "mu_trace": trace["mu"], "eta_trace": trace["eta"], "t_trace": trace["t"],
        "max_frac_trace": trace["max_frac"], "exact_trace": trace["exact"],
        "relaxed_exact_trace": trace["relaxed_exact"], "outer_trace": trace["outer"],
        "attempts": trace["attempts"], "statuses": trace["statuses"],
        "solver_s_trace": trace["solver_s"],
        "solve_wall_trace": trace["wall_s"], "build_s": build_s,
        "is_dpp": bool(model.problem.is_dpp()),
        "repair": (best["repair"] if improved else (last["repair"] if last else None)),
    }
    rep = info["repair"] or {}
    info.update({f"repair_{k}": v for k, v in rep.items()})
    if not improved:
        status = f"{status} (no improvement, input design returned)"
    info.update(mu_start=mu_start, mu_end=float(mu))
    return BlockProposal(design=out_design, status=status, solve_s=wall, solver_s=solver_s,
                         model_value=report_value(model_t, coef["pf_mean"], params, objective),
                         info=info)
