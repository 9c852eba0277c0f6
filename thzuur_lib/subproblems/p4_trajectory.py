"""Block (P4): trajectory and velocity by Dinkelbach's method (Algorithm 1).

With the schedule ``zeta``, the powers ``pk, pu, pb`` fixed, (P4) maximises
``min_k ASR_k(q) / mean P_f(v)`` over ``(q, v)`` subject to C9-C14.  Algorithm 1
of Mamaghani and Hong (2022) fixes ``lambda^(m)`` (the exact ratio at the
current point, numerator in bps/Hz and denominator ``P_f / P_lim`` as in the
paper's normalisation Remark) and solves the convex restriction (P4.5)

    maximise  psi - lambda^(m) omega
    s.t.      C10-C14,  omega >= mean(P_f^ub(v, mu)) / P_lim,  omega <= 1 (C9),
              mu >= 0,  (42),  (48c) for every k,  (48d),  u^2 <= dist_sq_lin,
              (43e), (43f),  ||q[n] - q^(m)[n]|| <= Delta (trust region),

then updates ``lambda`` and repeats until ``|F| <= eps2`` with
``F = minASR(new) - lambda^(m) mean P_f(new) / P_lim`` (exact values).

Bounds used (one source of truth: :mod:`thzuur_lib.bounds`):

* ``flight_power_ub_cvx`` (coefficient 3, errata item 3) with the slack
  ``mu`` and the tangent ``induced_lin_lhs`` of (40e);
* ``f41_lb`` (Lemma 3) for ``ln(1 + SNR_b)``, ``f42_cvx`` (exact, DCP) and
  ``f44_lb`` for ``ln(1 + SNR_u) = f42(s, w) - f44(w)``;
* ``f43_lb`` for (48d) and ``dist_sq_lin`` for the last constraint of (P4.5).

Three departures from the printed model; each keeps (P4.5) a *restriction*
(every feasible point of the model is feasible for (P4) with an exact
objective at least the model's):

1. The term ``epsilon = r w / (p_k p_u)`` of ``1/SNR_b`` is kept, not dropped.
   The product is bounded by the AM-GM inequality
   ``r w <= (theta r^2 + w^2 / theta) / 2`` with ``theta = w0 / r0`` (tight,
   with equal gradient, at the expansion point), and the convex upper bound
   is passed as the ``y`` argument of ``f41_lb`` (which decreases in ``y``).
2. The constraints ``c0 d^2 exp(a_f d) <= r`` (``c0 = N0 / beta0``,
   ``d = ||[q - q_k, H]||``) are written exactly in DCP with the exponential
   cone: ``x >= d`` (SOC), ``t >= (a_f/2) x^2``, ``rel_entr(x, S) + t <= 0``
   (i.e. ``x exp((a_f/2) x) <= S``) and ``S^2 <= r / c0``.  (The Remark after
   (P4.5) gives an equivalent route through ``t1 >= d^2``,
   ``t2 >= a_f t1^{3/2}``, ``t2 + rel_entr(t1, r/c0) <= 0``; it is exact too,
   but it prints the constraint as ``... >= y``, the non-convex direction.)
3. The ``(.)^+`` of the secrecy rate (Eq. (19)) is kept.  (The paper drops
   it before Section III, since the optimum's rates are positive.)  A
   scheduled pair whose secrecy rate is not positive at the expansion point
   enters (48c) with weight 0 (its exact contribution is ``[x]^+ >= 0``),
   the others with weight 1 (``x <= [x]^+``).  Summing ``x`` over every
   scheduled pair, as printed, is a restriction too, but it is not tight at
   the point when some pair is negative.

Every bound is global and tight at the expansion point, so the exact Dinkelbach
objective cannot fall in exact arithmetic.  The trust region ``||q[n] - q^(m)[n]||
<= Delta`` (default 5 m, halved and the step rejected whenever the exact MSEE of a
round falls or the projected round is infeasible) is for the inexact world: far from
the point the tangent bounds are loose and a long step is spent on a pessimistic model.

Only the scheduled pairs (``zeta_k[n] > 0``, ``p_k[n] > 0``, ``p_u[n] > 0``) enter the
rate, so ``r, s, u`` have one entry per pair.  Everything that changes between rounds
or visits is a ``cp.Parameter`` (DPP): a round only sets them, and a visit with one
pair per slot takes the process's compiled model for its setup (``dpp=False`` rebuilds
the model with constants at every round).  The affine bounds' coefficients are read
off the :mod:`~thzuur_lib.bounds` functions (:func:`~.common.affine_coefficients`).

Solver.  The block passes its own chain :data:`P4_ATTEMPTS` (Clarabel at a gap
of 1e-6, or ``gap_tol``, then robust Clarabel; no SCS) and scales the objective by
:data:`OBJECTIVE_SCALE`; the comments there give the measurements.  A round
that both attempts fail is handled like a rejected one (trust radius halved,
at most two failures in a row).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from .. import bounds as _b
from .. import solver as _solver
from ..blocks import BlockProposal
from ..channel import (distance_uav_bs, distance_uav_users, inverse_path_loss,
                       normalised_gain_bs, normalised_gain_users)
from ..design import Design
from ..metrics import evaluate
from ..params import Params
from ..rates import rate_bs, rate_relay
from .common import (ModelCache, affine_coefficients, check_objective, new_info,
                     project_trajectory, record_solve, report_value, scheduled_pairs)

__all__ = ["solve_p4", "build_p45_model", "P45Model", "exact_ratio", "P4_ATTEMPTS",
           "OBJECTIVE_SCALE"]

#: Fallback chain of this block: Clarabel at a duality-gap tolerance of 1e-6 (100 times
#: below eps2; every point is re-evaluated exactly), then robust Clarabel.  Near a
#: Dinkelbach fixed point ``psi - lambda omega`` tends to 0 and the default gap test
#: (1e-8) was rarely met (``AlmostSolved`` at about 5e-7; the chain then spent 30 to 50 s
#: a round in robust Clarabel and SCS).  No SCS: on seed 3, MSEE-MI, it took about 7 s
#: for a round that the acceptance rule rejected.  Far from a fixed point 1e-5 is
#: enough (the drivers' loose phase, :data:`~thzuur_lib.bcd.LOOSE_OPTIONS`).
P4_ATTEMPTS = _solver.gap_attempts(1e-6)

#: Factor on the objective ``psi - lambda omega`` handed to the solver (same optimum).
#: Near a Dinkelbach fixed point the objective is about 1e-3, the constraints carry 1
#: to 1e3, and Clarabel stopped below the optimum: MSEE-FPow's final design on seed 4,
#: 1 mm trust radius, unscaled: 131 iterations, ``optimal_inaccurate``, -1.5e-3 (the
#: point itself has 0); scaled by 10 to 1000: 37 to 42 iterations, ``optimal``, +1.4e-5.
#: The joint schemes use it in their tight phase only (see :data:`~thzuur_lib.bcd.LOOSE_OPTIONS`);
#: (P1.2), (P2), (P3.1) stay unscaled (scaled, MSEE-Seq fell on all five drops tried).
OBJECTIVE_SCALE = 100.0

_PB_FLOOR = 1e-12  # W; k3 = p_b must be > 0 inside f42/f44 (log of k3)
_KAPPA = 1e3       # m^2; r, s, w are carried in units of kappa * N0 / beta0 (values 0.1 to 5)


# ---------------------------------------------------------------- helpers
def exact_ratio(design: Design, params: Params, ue: np.ndarray,
                metrics=None) -> tuple[float, float, float]:
    """Exact (min_k ASR_k, mean P_f / P_lim, ratio) in the paper's normalisation.

    ``metrics``, the design's :class:`~thzuur_lib.metrics.Metrics` if already
    evaluated, saves a second evaluation.

    Returns
    -------
    masr : float, bps/Hz
    pf_norm : float, mean flight power divided by P_lim (dimensionless)
    ratio : float, ``masr / pf_norm`` (bps/Hz); ``B ratio / P_lim / 1e6`` is the MSEE in Mbit/J.
    """
    m = evaluate(design, params, ue) if metrics is None else metrics
    pf = m.afpc / params.P_lim
    return m.masr, pf, m.masr / pf


@dataclass
class P45Model:
    """The compiled-once (P4.5) model and the data it was built for.

    Attributes
    ----------
    problem : cvxpy.Problem
    variables : dict of cvxpy.Variable (``psi, omega, mu, q, v, s, r, w, u`` and the
        exponential-cone slacks ``xr, tr, Sr, xw, tw, Sw``) and the expressions
        ``pair_rate`` (the bound of each pair's secrecy rate, one entry per
        pair) and ``rate`` (the left side of (48c), one entry per user, bps/Hz); the DPP
        model has the slack ``x <= pair_rate`` and ``rate = A_on @ x``
    par : dict of cvxpy.Parameter (expansion-point coefficients, ``lam``, ``q0``, ``delta``,
        the visit's ``qk``, ``r_max``, ``log_k2``, ``log_k3``), or of arrays when the model
        is rebuilt with constants; ``A_on`` (K, M) holds each pair's weight
        ``zeta / (2 N ln 2)`` if its secrecy rate at the point is positive, 0 otherwise
    pairs : (M, 2) int array of scheduled ``(n, k)``
    objective : ``"msee"`` or ``"masr"``
    """

    problem: cp.Problem | None
    variables: dict
    par: dict
    pairs: np.ndarray
    objective: str
    consts: dict = field(default_factory=dict)
    dpp: bool = False
    assemble: object = None
    key: tuple | None = None
    cached: bool = False

    def _set(self, **values) -> None:
        for name, value in values.items():
            if self.dpp:
                self.par[name].value = value
            else:
                self.par[name] = np.asarray(value, dtype=float) if np.ndim(value) else float(value)

    def set_point(self, q0: np.ndarray, v0: np.ndarray, lam: float, delta: float,
                  params: Params, ue: np.ndarray) -> dict:
        """Set the expansion point ``(q0, v0)``, ``lambda`` and the trust radius ``delta`` (m).

        Returns the exact slack values at the point (used as a warm start and in tests).
        """
        c = self.consts
        nn, kk = self.pairs[:, 0], self.pairs[:, 1]
        # departure 3: weight 0 for the pairs with no positive secrecy rate at the point
        on = (c["secrecy"](q0) > 0).astype(float)
        c0, a_f, H, ka = c["c0"], params.a_f, params.H, _KAPPA
        d_ku = distance_uav_users(q0, ue, H)[nn, kk]            # (M,) m
        d_bu = distance_uav_bs(q0, params.q_b, H)                # (N,) m
        r0 = inverse_path_loss(d_ku, a_f) / ka                  # r = 1 / (kappa c0 g_ku)
        w0 = inverse_path_loss(d_bu, a_f) / ka
        u0 = d_ku
        mu0 = _b.induced_mu(np.linalg.norm(v0, axis=1), params.nu0)
        w0p = w0[nn]
        # (48c), first term: f41 with y = w + (kappa c0/pk) r w, r w bounded by AM-GM
        k0s, k1s, pk = c["k0s"], c["k1s"], c["pk"]
        y0 = w0p + ka * c0 * r0 * w0p / pk
        cst, (sx, sy) = affine_coefficients(lambda x, y: _b.f41_lb(x, y, r0, y0, k0s, k1s), 2)
        theta = w0p / r0
        self._set(f41_c=cst, f41_r=sx, f41_w=sy)
        # square roots of the nonnegative coefficients of r^2 and w^2: the model uses
        # square(sqrt(coef) r), which keeps the SOC well scaled (coef ~ 1e-10, r^2 ~ 1e7)
        self._set(f41_rr=np.sqrt(np.maximum(-sy * ka * c0 / (2.0 * pk) * theta, 0.0)),
                  f41_ww=np.sqrt(np.maximum(-sy * ka * c0 / (2.0 * pk) / theta, 0.0)))
        # (48c), third term: f44_lb(w; w0, k3)
        cst, (sw,) = affine_coefficients(lambda x: _b.f44_lb(x, w0p, c["k3s"]), 1)
        self._set(f44_c=cst, f44_w=sw)
        # (48d): s <= f43_lb(u; u0, a_f) / kappa (s in units of kappa c0)
        cst, (su,) = affine_coefficients(lambda x: _b.f43_lb(x, u0, a_f), 1)
        self._set(f43_c=cst / ka, f43_u=su / ka)
        # last constraint of (P4.5): u^2 <= dist_sq_lin(q; q0, q_k, H)
        ex, ey = np.zeros_like(q0), np.zeros_like(q0)
        ex[:, 0] = ey[:, 1] = 1.0
        D0 = _b.dist_sq_lin(np.zeros_like(q0), q0, ue, H)[nn, kk]
        Dx = _b.dist_sq_lin(ex, q0, ue, H)[nn, kk] - D0
        Dy = _b.dist_sq_lin(ey, q0, ue, H)[nn, kk] - D0
        self._set(dl_c=D0, dl_g=np.column_stack([Dx, Dy]))
        # (42): induced_lin_lhs(mu, v; mu0, v0, nu0) >= mu^-2
        N = q0.shape[0]
        L0 = _b.induced_lin_lhs(np.zeros(N), np.zeros((N, 2)), mu0, v0, params.nu0)
        Lm = _b.induced_lin_lhs(np.ones(N), np.zeros((N, 2)), mu0, v0, params.nu0) - L0
        Lx = _b.induced_lin_lhs(np.zeros(N), ex, mu0, v0, params.nu0) - L0
        Ly = _b.induced_lin_lhs(np.zeros(N), ey, mu0, v0, params.nu0) - L0
        self._set(ind_c=L0, ind_mu=Lm, ind_v=np.column_stack([Lx, Ly]),
                  lam=max(float(lam), 0.0), q0=np.asarray(q0, dtype=float), delta=float(delta))
        if "A_on" in self.par or not self.dpp:
            self._set(A_on=c["A"] * on[None, :])
        if not self.dpp:
            self.problem = self.assemble(self.par)   # rebuild with constants
        return {"r": r0, "w": w0, "u": u0, "mu": mu0, "s": r0.copy()}


def build_p45_model(design: Design, params: Params, ue: np.ndarray,
                    objective: str = "msee", dpp: bool = False,
                    objective_scale: float | None = None, reuse: bool = True) -> P45Model:
    """Build the (P4.5) model for the fixed schedule and powers of ``design``.

    Parameters
    ----------
    design : Design
        Supplies ``zeta, pk, pu, pb`` (fixed) and the first expansion point ``(q, v)``.
    params : Params
    ue : (K, 2) array, m
    objective : {"msee", "masr"}
        ``"masr"`` drops C9 (``omega <= 1``); ``lambda`` is then set to 0 by the caller.
    dpp : bool
        ``True`` (what :func:`solve_p4` uses): the expansion-point data, ``lambda``,
        ``Delta``, the pair weights and the visit's data are ``cp.Parameter`` objects
        (``is_dpp()`` holds); with one pair per slot, in slot order, the model comes
        from the process's cache (:data:`_P45_MODELS`), compiled once per setup,
        objective and shape (``reuse=False``: always a new one).  ``False`` (default
        here: the data are plain arrays to inspect): :meth:`P45Model.set_point`
        rebuilds the problem with constants.

    Returns
    -------
    P45Model
        Already set at ``(design.q, design.v)`` with the exact ``lambda`` and a
        trust radius ``2 R2`` (inactive).  ``model.problem.is_dcp()`` holds.  Slack units:
        ``r, s, w`` are in units of ``kappa c0`` with ``c0 = N0 / beta0`` and
        ``kappa = 1e3`` m^2 (so ``r = d^2 exp(a_f d) / kappa`` at equality),
        ``u`` and ``xr, xw`` in m, ``omega`` is ``mean P_f^ub / P_lim``.
    """
    check_objective(objective)
    p = params
    N = design.N
    ue = np.asarray(ue, dtype=float)
    sched = scheduled_pairs(design, relay=True)
    M = sched.M
    nn, kk = sched.n, sched.k
    pairs = np.column_stack([nn, kk])
    c0 = p.N0 / p.beta0
    pk = design.pk[nn, kk]
    pu = design.pu[nn]
    pb = np.maximum(design.pb[nn], _PB_FLOOR)
    # constants of (43c) in the scaled slacks r/(kappa c0), w/(kappa c0), s/(kappa c0)
    ka = _KAPPA
    k0s = (pu + design.pb[nn]) / (pk * pu) * c0 * ka
    k1s = c0 * ka / pu
    k2s = pk / (c0 * ka)
    k3s = pb / (c0 * ka)
    qb = np.asarray(p.q_b)
    # Boxes on the slacks r, w (units of kappa c0): the largest value d^2 exp(a_f d) can
    # take anywhere in the flying region C14.  They cut nothing from (P4) (r = g(q)
    # always fits) but remove the unbounded directions that made the interior
    # point iterates drift when a user's rate constraint is slack.
    dmax_k = np.sqrt((np.linalg.norm(ue - qb[None, :], axis=1) + p.R2) ** 2 + p.H ** 2)
    r_max = 1.01 * inverse_path_loss(dmax_k[kk], p.a_f) / ka if M else np.zeros(0)
    w_max = 1.01 * float(inverse_path_loss(math.sqrt(p.R2 ** 2 + p.H ** 2), p.a_f)) / ka
    zeta_nk, pk_nk, pb_n, pu_n = design.zeta, design.pk, design.pb, design.pu

    def secrecy(q0):
        """Per-pair ``rate_bs - rate_relay`` (bps/Hz, before (.)^+) at the trajectory ``q0``."""
        g_ku, g_bu = normalised_gain_users(q0, ue, p), normalised_gain_bs(q0, p)
        x = (rate_bs(zeta_nk, pk_nk, pu_n, pb_n, g_ku, g_bu)
             - rate_relay(zeta_nk, pk_nk, pb_n, g_ku, g_bu))
        return x[nn, kk]

    A = sched.A.toarray()                  # (K, M): zeta_k[n] / (2 N ln 2) per pair
    consts = {"c0": c0, "pk": pk, "pu": pu, "k0s": k0s, "k1s": k1s, "k3s": k3s, "secrecy": secrecy,
              "A": A}
    visit = {"qk": ue[kk], "r_max": r_max, "log_k2": np.log(k2s), "log_k3": np.log(k3s)}
    scale = OBJECTIVE_SCALE if objective_scale is None else float(objective_scale)
    # one pair per slot, in slot order: the compiled model serves every such visit
    key = ((p, objective, scale, N, ue.shape[0])
           if dpp and M == N and np.array_equal(nn, np.arange(N)) else None)
    core = _P45_MODELS.take(key) if key is not None and reuse else None
    cached = core is not None
    if core is None:
        core = _p45_core(p, N, ue.shape[0], M, objective, scale, dpp,
                         None if key is not None else nn, w_max)
    problem, var, par, assemble = core
    model = P45Model(problem, var, par, pairs, objective, consts, dpp=dpp, assemble=assemble,
                     key=key, cached=cached)
    if M:
        model._set(**visit)
    lam = exact_ratio(design, p, ue)[2] if objective == "msee" else 0.0
    model.set_point(design.q, design.v, lam, 2.0 * p.R2, p, ue)
    return model


#: Compiled (P4.5) models of this process, one per setup, objective and shape, for the
#: visits with one scheduled pair per slot.  :func:`build_p45_model` takes a model out
#: and :func:`solve_p4` gives it back at the end of the visit.
_P45_MODELS = ModelCache(8)


def _p45_core(p: Params, N: int, K: int, M: int, objective: str, scale: float, dpp: bool,
              nn, w_max: float):
    """Variables, parameters and problem of (P4.5) with ``M`` pairs.

    ``nn`` is the slot of each pair, or ``None`` for pair ``n`` in slot ``n``.  With
    ``dpp`` every datum that changes between visits or rounds is a parameter, and the
    rate of (48c) is ``A_on @ x`` with ``x <= term41 - term42 + term44`` per pair
    (``A_on`` holds the pair weights times the ``(.)^+`` weights of departure 3).
    """
    ka = _KAPPA
    qI = np.asarray(p.q_I)
    qb = np.asarray(p.q_b)
    sq = math.sqrt(ka)
    var = {name: cp.Variable(shape, name=name, **kw) for name, shape, kw in (
        ("q", (N, 2), {}), ("v", (N, 2), {}), ("mu", N, {"pos": True}), ("omega", (), {}),
        ("psi", (), {}), ("w", N, {"pos": True}), ("xw", N, {}), ("tw", N, {}), ("Sw", N, {}))}
    if M:
        var.update({name: cp.Variable(M, name=name, **kw) for name, kw in (
            ("r", {"pos": True}), ("s", {"pos": True}), ("u", {"nonneg": True}), ("xr", {}),
            ("tr", {}), ("Sr", {})) + ((("x", {}),) if dpp else ())})
    q, v, mu, omega, psi, w, xw, tw, Sw = (var[k] for k in
                                           ("q", "v", "mu", "omega", "psi", "w", "xw", "tw", "Sw"))
    par: dict = {}
    if dpp:
        # A_on: pair weights zeta / (2 N ln 2) times the (.)^+ weights of Eq. (19)
        shapes = {"lam": (), "q0": (N, 2), "delta": (), "ind_c": N, "ind_mu": N,
                  "ind_v": (N, 2)}
        if M:
            shapes.update({name: M for name in ("f41_c", "f41_r", "f41_w", "f44_c", "f44_w",
                                                "f43_c", "f43_u", "dl_c", "log_k2", "log_k3",
                                                "f41_rr", "f41_ww", "r_max")},
                          dl_g=(M, 2), qk=(M, 2), A_on=(K, M))
        nonneg = {"lam", "delta", "f41_rr", "f41_ww", "r_max", "A_on"}
        par = {name: cp.Parameter(shape, name=name, nonneg=name in nonneg)
               for name, shape in shapes.items()}
    b = 0.5 * p.a_f
    if nn is not None:
        Sel = np.zeros((M, N))
        Sel[np.arange(M), nn] = 1.0

    def assemble(par: dict) -> cp.Problem:
        """(P4.5) with the expansion-point data ``par`` (Parameters or arrays)."""
        cons = [
            q[0] == qI, q[N - 1] == qI,                                    # C10
            q[1:] == q[:-1] + v[:-1] * p.dt,                                # C11
            cp.norm(v, 2, axis=1) <= p.v_max,                              # C12
            cp.norm(v[1:] - v[:-1], 2, axis=1) <= p.dv_max,                # C13
            cp.norm(q - qb[None, :], 2, axis=1) <= p.R2,                   # C14
            cp.norm(q - par["q0"], 2, axis=1) <= par["delta"],             # trust region
            # (43f) exactly: d_bu^2 exp(a_f d_bu) <= kappa w
            xw >= cp.norm(cp.hstack([q - qb[None, :], np.full((N, 1), p.H)]), 2, axis=1),
            b * cp.square(xw) <= tw,
            cp.rel_entr(xw, sq * Sw) + tw <= 0,
            cp.square(Sw) <= w,
            w <= w_max,                                                    # valid box
        ]
        if objective == "msee":
            cons += [
                omega >= cp.sum(_b.flight_power_ub_cvx(v, mu, p)) / (N * p.P_lim),  # (P4.2)
                par["ind_c"] + cp.multiply(par["ind_mu"], mu)
                + cp.sum(cp.multiply(par["ind_v"], v), axis=1) >= cp.power(mu, -2),  # (42)
                omega <= 1.0,                                              # C9
            ]
        else:  # MASR: C9 dropped and lambda = 0, so mu and omega play no role
            cons.append(omega == 0.0)
        if M:
            r, s, u = var["r"], var["s"], var["u"]
            xr, tr, Sr = var["xr"], var["tr"], var["Sr"]
            qp = q if nn is None else Sel @ q
            wp = w if nn is None else Sel @ w
            term41 = (par["f41_c"] + cp.multiply(par["f41_r"], r) + cp.multiply(par["f41_w"], wp)
                      - cp.square(cp.multiply(par["f41_rr"], r))
                      - cp.square(cp.multiply(par["f41_ww"], wp)))
            term42 = _b.f42_cvx_log(s, wp, par["log_k2"], par["log_k3"])
            term44 = par["f44_c"] + cp.multiply(par["f44_w"], wp)
            var["pair_rate"] = term41 - term42 + term44                    # (M,) bps/Hz
            if dpp:
                # a parameter times a parameter-affine term is not DPP: the weights act
                # on the hypograph x of each pair's rate (A_on >= 0, so x is tight)
                rate = par["A_on"] @ var["x"]                               # (K,) bps/Hz
                cons.append(var["x"] <= var["pair_rate"])
            else:
                A_on = par["A_on"]
                rate = A_on @ var["pair_rate"]                              # (K,) bps/Hz
                if np.any(A_on.sum(axis=1) == 0):  # a user with no (positive) slot: ASR 0
                    cons.append(psi <= 0)
            var["rate"] = rate
            cons += [
                rate >= psi,                                                # (48c)
                s <= par["f43_c"] + cp.multiply(par["f43_u"], u),           # (48d)
                cp.square(u) <= par["dl_c"] + cp.sum(cp.multiply(par["dl_g"], qp), axis=1),
                # (43e) exactly: d_ku^2 exp(a_f d_ku) <= kappa r
                xr >= cp.norm(cp.hstack([qp - par["qk"], np.full((M, 1), p.H)]), 2, axis=1),
                b * cp.square(xr) <= tr,
                cp.rel_entr(xr, sq * Sr) + tr <= 0,
                cp.square(Sr) <= r,
                r <= par["r_max"],                                          # valid box
            ]
        else:
            cons.append(psi <= 0)
        return cp.Problem(cp.Maximize(scale * (psi - par["lam"] * omega)), cons)

    return (assemble(par) if dpp else None), var, par, assemble


def solve_p4(design: Design, params: Params, ue: np.ndarray, objective: str = "msee",
             max_rounds: int = 15, eps2: float | None = None, delta0: float = 5.0,
             delta_min: float = 0.05, tol: float = 1e-4, stall_tol: float | None = 2e-3,
             resume: bool = True, objective_scale: float | None = None,
             dpp: bool = True, gap_tol: float | None = None) -> BlockProposal:
    """Block (P4): Dinkelbach's method (Algorithm 1) on (P4.5), with a trust region.

    Parameters
    ----------
    design : Design
        Current feasible design; only ``q`` and ``v`` change.
    params : Params
    ue : (K, 2) array, m
    objective : {"msee", "masr"}
        ``"msee"``: maximise ``min_k ASR_k / mean P_f`` under C9-C14.
        ``"masr"``: maximise ``min_k ASR_k`` under C10-C14 (``lambda = 0``, C9 dropped).
    max_rounds : int
        Maximum number of Dinkelbach rounds (convex solves).
    eps2 : float, optional
        Dinkelbach tolerance on ``|F|`` (bps/Hz, normalised); default ``params.eps2``.
    delta0 : float
        Initial trust radius, m; halved on every rejected round.
    delta_min : float
        Stop when the trust radius falls below this, m.
    tol : float
        For ``"masr"``: stop when the fractional increase of min ASR is below ``tol``.
    stall_tol : float or None
        Inexact block step (``"msee"``): stop after an accepted round whose exact
        ratio rose by less than this fraction, even if ``|F| > eps2`` (later rounds add
        hundredths of a per cent, and the loop returns to (P4) while its pass gain
        exceeds ``eps1``).  ``None``: Dinkelbach to ``|F| <= eps2``.
    resume : bool
        Trust-radius memory: a visit stores its last radius in ``meta["p4_delta_end"]``
        (m) and the next starts at ``min(delta0, 2 p4_delta_end)``; an accepted round
        whose step reached the radius doubles it (at most ``delta0``).  ``False``:
        every visit starts at ``delta0`` and the radius only shrinks.
    objective_scale : float, optional
        Factor on the model's objective for the solver; default
        :data:`OBJECTIVE_SCALE` (accurate near a Dinkelbach fixed point).
    dpp : bool
        ``True`` (default): (P4.5) compiled once per process and setup (see
        :func:`build_p45_model`), each round sets its parameters; ``False``: rebuilt
        with constants at every round.  The same problem, to the solver's tolerance.
    gap_tol : float, optional
        Clarabel's duality-gap tolerance, absolute and relative, of the first attempt;
        default that of :data:`P4_ATTEMPTS` (1e-6).

    Returns
    -------
    BlockProposal
        ``model_value``: for ``"msee"`` the model's ``B psi / (omega P_lim) / 1e6``
        (Mbit/J) of the last accepted round, for ``"masr"`` its ``psi`` (bps/Hz);
        ``info`` holds per-round ``lambda``, ``F``, exact MSEE, trust radius,
        acceptance, solver status and times, and the compile time.
    """
    t_start = time.perf_counter()
    attempts = P4_ATTEMPTS if gap_tol is None else _solver.gap_attempts(float(gap_tol))
    eps2 = params.eps2 if eps2 is None else float(eps2)
    p = params
    masr0, pf0, lam0 = exact_ratio(design, p, ue)
    msee0 = evaluate(design, p, ue).msee
    info = new_info(msee0 if objective == "msee" else masr0,
                    **{"lambda": [], "F": [], "msee": [msee0], "masr": [masr0], "delta": [],
                       "accepted": [], "round_solver_s": [], "round_wall_s": [],
                       "model_psi": [], "model_omega": [], "pairs": 0, "converged": False})
    best, best_val = design, (lam0 if objective == "msee" else masr0)
    lam = lam0 if objective == "msee" else 0.0
    status, solver_s, model_value = "not solved", 0.0, None
    try:
        tb = time.perf_counter()
        model = build_p45_model(design, p, ue, objective, objective_scale=objective_scale,
                                dpp=dpp)
        info["build_s"] = time.perf_counter() - tb
        info["pairs"] = int(len(model.pairs))
    except Exception as exc:  # never crash a run
        return BlockProposal(design, f"model error: {type(exc).__name__}: {exc}",
                             time.perf_counter() - t_start, 0.0, None, info)
    delta = float(delta0)
    resumed = design.meta.get("p4_delta_end") if resume else None
    if resumed is not None and resumed > 0:
        delta = min(float(delta0), 2.0 * float(resumed))
    info["delta_start"] = delta
    cur = design
    failures = 0
    for m in range(max_rounds):
        tr = time.perf_counter()
        model.set_point(cur.q, cur.v, lam, delta, p, ue)
        try:
            sol = _solver.solve_problem(model.problem, attempts=attempts)
        except Exception as exc:  # cvxpy errors: stop, keep the best so far
            status = f"error: {type(exc).__name__}: {str(exc)[:120]}"
            info["statuses"].append(status)
            info["stop"] = "solver exception"
            break
        status = sol.status
        solver_s += sol.solver_s
        record_solve(info, sol)
        info["round_solver_s"].append(sol.solver_s)
        info["lambda"].append(lam)
        info["delta"].append(delta)
        if not sol.ok:
            # a failed round is treated like a rejected one: shrink the trust region
            # (a shorter step is better conditioned) and try again, twice at most
            info["accepted"].append(False)
            info["F"].append(None)
            info["exact_trace"].append(None)
            info["round_wall_s"].append(time.perf_counter() - tr)
            failures += 1
            delta *= 0.5
            if failures >= 2 or delta < delta_min:
                info["stop"] = f"solver status {sol.status}"
                break
            continue
        failures = 0
        psi = float(model.variables["psi"].value)
        om = float(model.variables["omega"].value)
        info["model_psi"].append(psi)
        info["model_omega"].append(om)
        cand = project_trajectory(cur, model.variables["q"].value, model.variables["v"].value, p,
                        objective)
        if cand is None:
            F, ok = None, False
            info["exact_trace"].append(None)
        else:
            m_c = evaluate(cand, p, ue)
            masr_n, pf_n, ratio_n = exact_ratio(cand, p, ue, m_c)
            info["exact_trace"].append(m_c.msee if objective == "msee" else masr_n)
            F = masr_n - lam * pf_n if objective == "msee" else masr_n - info["masr"][-1]
            val_n = ratio_n if objective == "msee" else masr_n
            ok = val_n >= best_val
        info["F"].append(F)
        info["accepted"].append(bool(ok))
        info["round_wall_s"].append(time.perf_counter() - tr)
        if ok:
            prev = best_val
            step = float(np.max(np.linalg.norm(cand.q - cur.q, axis=1)))
            cur, best, best_val = cand, cand, val_n
            if resume and step >= 0.9 * delta:      # the radius was binding: widen it again
                delta = min(float(delta0), 2.0 * delta)
            info["best_iter"] = info["iterations"]
            info["msee"].append(m_c.msee)
            info["masr"].append(masr_n)
            if objective == "msee":
                lam = ratio_n
                model_value = report_value(psi, om * p.P_lim, p, objective) if om > 0 else None
                if abs(F) <= eps2:
                    info["converged"], info["stop"] = True, f"|F| <= eps2 = {eps2:g}"
                    break
                if stall_tol is not None and ratio_n - prev <= stall_tol * abs(prev):
                    info["stop"] = f"stalled: ratio rose by less than {stall_tol:g}"
                    break
            else:
                model_value = psi
                if val_n - prev <= tol * max(abs(prev), 1e-12):
                    info["converged"], info["stop"] = True, f"fractional increase < tol = {tol:g}"
                    break
        else:
            delta *= 0.5
            if delta < delta_min:
                info["stop"] = f"trust radius below {delta_min} m"
                break
    else:
        info["stop"] = info["stop"] or f"max_rounds = {max_rounds}"
    if model.key is not None:
        _P45_MODELS.give(model.key, (model.problem, model.variables, model.par,
                                     model.assemble))
    info["model_cached"] = model.cached
    if best is design:
        status = f"{status}; no improvement, input design returned"
    elif resume:
        best = best.with_(meta={**best.meta, "p4_delta_end": float(delta)})
    return BlockProposal(best, status, time.perf_counter() - t_start, solver_s, model_value, info)
