"""The block protocol: what the four blocks of Section III share.

Every block ``pX`` follows the same three steps, and differs from the others
only in its mathematics:

1. **build** a convex model from the blocks of the design it holds fixed.
   The model is an object with a ``problem`` (a ``cvxpy.Problem``), its
   ``variables`` (a dict) and a ``set_point`` method (P1: :class:`P1Model`,
   P2: :class:`P2Model`, P3: :class:`P3Model`, P4: :class:`P45Model`);
2. **set the point**: load the expansion point of the next SCA or Dinkelbach
   round into the model (P2 has none: one convex solve);
3. **solve** it through the block's solver chain
   (:func:`thzuur_lib.solver.solve_problem`, looked up at call time so a test can
   monkeypatch it), turn
   the answer into a candidate design (projection, rounding), evaluate the
   candidate exactly (:func:`exact_value`) and keep the best.

The entry point is ``solve_pX(design, params, ue, objective="msee", **options)
-> BlockProposal``; :func:`~thzuur_lib.blocks.apply_block` then applies the
acceptance rule.  Every block's ``info`` dict carries the keys of
:data:`INFO_KEYS` with the same meaning; block-specific details come on top.

:data:`BLOCK_SPECS` says, for each block, which design variables it changes,
which of C1 to C14 it can therefore change, and which options it takes.

The helpers below are written once here: the scheduled pairs and their
weights :func:`rate_weight` ``= 1/(2 N ln 2)`` (nats summed over slots ->
average bps/Hz), the power projection onto C4-C8 boxes and averages, and the
model value in the reporting unit (:func:`report_value`, through
:func:`thzuur_lib.metrics.mbit_per_joule`).
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .. import solver as _solver
from ..blocks import OBJECTIVES, failed_constraints, objective_value
from ..design import Design
from ..metrics import mbit_per_joule
from ..params import Params

__all__ = ["BlockSpec", "BLOCK_SPECS", "INFO_KEYS", "ScheduledPairs", "scheduled_pairs",
           "rate_weight", "project_power", "project_trajectory", "report_value", "exact_value",
           "check_objective", "new_info", "record_solve", "block_options", "affine_coefficients",
           "power_from_solution", "power_block_doc", "pair_channel", "ModelCache"]

#: Keys every block's ``info`` holds, with one meaning across blocks.
INFO_KEYS = {
    "iterations": "convex solves made (int)",
    "stop": "why the block stopped (str)",
    "best_iter": "solve whose candidate was returned; 0 when the input design is kept (int)",
    "exact_trace": "exact objective of the start, then of each solve's candidate "
                   "(Mbit/J for msee, bps/Hz for masr; None when a solve gave no candidate)",
    "statuses": "solver status of each solve (list of str)",
    "attempts": "attempt of the solver chain that answered each solve (list of str)",
    "build_s": "time to build the model, s",
}


@dataclass(frozen=True)
class BlockSpec:
    """What a block may change.

    Attributes
    ----------
    name : str
        ``"p1"`` to ``"p4"``.
    paper : str
        The problems of Section III it solves.
    changes : tuple of str
        The :class:`~thzuur_lib.design.Design` fields it optimises.
    constraints : tuple of str
        The constraints of (P) that involve only those fields and fixed data,
        so the block can change whether they hold.
    """

    name: str
    paper: str
    changes: tuple
    constraints: tuple


BLOCK_SPECS = {
    "p1": BlockSpec("p1", "(P1) -> (P1.1) -> (P1.2), penalty SCA", ("zeta", "pk"),
                    ("C1", "C2", "C3", "C4")),
    "p2": BlockSpec("p2", "(P2), convex by Lemma 2", ("pu",), ("C5", "C6")),
    "p3": BlockSpec("p3", "(P3) -> (P3.1), SCA with the tangent f3", ("pb",), ("C7", "C8")),
    "p4": BlockSpec("p4", "(P4) -> (P4.5), Dinkelbach (Algorithm 1)", ("q", "v"),
                    ("C9", "C10", "C11", "C12", "C13", "C14")),
}


def block_options(solve_fn) -> tuple | None:
    """The keyword options a ``solve_pX`` takes (beyond design, params, ue, objective).

    ``None`` for a function with ``**kwargs`` (it takes any option).
    """
    sig = inspect.signature(solve_fn)
    if any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
        return None
    return tuple(n for n, p in sig.parameters.items()
                 if n not in ("design", "params", "ue", "objective")
                 and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD))


# ------------------------------------------------------------------ pairs
def rate_weight(N: int) -> float:
    """``1 / (2 N ln 2)``: a sum over N slots of nats -> the average secrecy rate in bps/Hz.

    The 1/2 is the two phases of a slot (Eq. (19)), ``ln 2`` turns nats into bits.
    """
    return 1.0 / (2.0 * N * np.log(2.0))


@dataclass(frozen=True)
class ScheduledPairs:
    """The slot-user pairs that carry a secrecy rate.

    Attributes
    ----------
    n, k : (M,) int arrays
        Slot and user index of each pair.
    w : (M,) array
        Weight ``zeta_k[n] rate_weight(N)`` (bps/Hz per nat).
    A : scipy.sparse (K, M)
        Weighted summation matrix: ``(A @ r)[k]`` is the weighted sum of ``r``
        over the pairs of user ``k``.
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


def scheduled_pairs(design: Design, relay: bool = False) -> ScheduledPairs:
    """Pairs with ``zeta_k[n] > 0`` and ``p_k[n] > 0`` (and ``p_u[n] > 0`` if ``relay``).

    The other pairs carry no secrecy rate whatever the block does: (P2) and
    (P3) use every pair the users transmit in, (P4) also needs the relay
    (``relay=True``), since ``ln(1 + SNR_b)`` is 0 where ``p_u = 0``.
    """
    N, K = design.zeta.shape
    mask = (design.zeta > 0) & (design.pk > 0)
    if relay:
        mask &= design.pu[:, None] > 0
    n_idx, k_idx = np.nonzero(mask)
    w = design.zeta[n_idx, k_idx] * rate_weight(N)
    A = sp.csr_matrix((w, (k_idx, np.arange(n_idx.size))), shape=(K, n_idx.size))
    return ScheduledPairs(n=n_idx, k=k_idx, w=w, A=A, K=K)


def pair_channel(design: Design, params: Params, ue) -> tuple:
    """The scheduled pairs with the two channel numbers the power blocks need.

    Returns
    -------
    pairs : ScheduledPairs
    sk : (M,) array
        ``p_k[n] g_ku[n]``, the user's SNR scale at the relay (dimensionless).
    gb : (M,) array, 1/W
        ``g_bu[n]`` of each pair's slot (normalised relay-BS gain).
    """
    from ..channel import normalised_gain_bs, normalised_gain_users
    g_ku = normalised_gain_users(design.q, ue, params)
    g_bu = normalised_gain_bs(design.q, params)
    pairs = scheduled_pairs(design)
    return pairs, design.pk[pairs.n, pairs.k] * g_ku[pairs.n, pairs.k], g_bu[pairs.n]


# ----------------------------------------------------------------- powers
def project_power(x: np.ndarray, p_max: float, p_ave: float) -> np.ndarray:
    """Clip to ``[0, p_max]`` and scale down so that ``mean <= p_ave`` (W).

    Removes the solver's ~1e-8 relative slack; never raises a power.
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, p_max)
    m = float(np.mean(x))
    if m > p_ave:
        x = x * (p_ave / m)
    return x


def project_trajectory(design: Design, q: np.ndarray, v: np.ndarray, params: Params,
                       objective: str) -> Design | None:
    """Clean a (P4) solver answer ``(q, v)`` into a design that passes C1 to C14 (or None).

    Pins C10 exactly, rebuilds ``v[:-1]`` from C11, and if C12-C14 fail by a
    hair shrinks the loop towards q_I (``q_I + alpha (q - q_I)``, alpha slightly
    below 1), which scales every velocity and velocity change by alpha and
    keeps C14 (a convex combination with q_I).
    """
    qI = np.asarray(params.q_I)
    q = np.array(q, dtype=float)
    q[0] = q[-1] = qI
    v = np.array(v, dtype=float)
    for alpha in (1.0, 1 - 1e-8, 1 - 1e-7, 1 - 1e-6, 1 - 1e-5, 1 - 1e-4):
        qa = qI + alpha * (q - qI)
        va = v * alpha
        va[:-1] = (qa[1:] - qa[:-1]) / params.dt
        cand = design.with_(q=qa, v=va)
        rep, failed = failed_constraints(cand, params, objective)
        if not failed:
            return cand
    return None


def power_from_solution(scaled: np.ndarray, p_max: float, p_ave: float, pairs: ScheduledPairs,
                        idle_power: str = "zero") -> np.ndarray:
    """A power block's answer as a design's power vector (W).

    ``scaled`` is the solver's ``p / p_max`` (shape (N,)).  Slots that no
    scheduled pair uses are left arbitrary by the model: ``idle_power="zero"``
    switches them off, ``"keep"`` keeps the solver's value.  Then
    :func:`project_power` removes the solver's slack on the boxes and the average.
    """
    if idle_power not in ("zero", "keep"):
        raise ValueError(f"idle_power must be 'zero' or 'keep', got {idle_power!r}")
    p = p_max * np.asarray(scaled, dtype=float)
    if idle_power == "zero":
        used = np.zeros(p.shape[0], dtype=bool)
        used[pairs.n] = True
        p = np.where(used, p, 0.0)
    return project_power(p, p_max, p_ave)


#: The parameters every power block documents the same way (``{changes}``: its variable).
POWER_BLOCK_PARAMETERS = """design : Design
        Current feasible design; only ``{changes}`` changes.
    params : Params
    ue : (K, 2) array, m
    objective : {{"msee", "masr"}}
        Both give the same block problem (max min_k ASR_k, flight power fixed);
        only the unit of ``model_value`` differs (Mbit/J or bps/Hz).
    idle_power : {{"zero", "keep"}}
        ``{changes}`` in slots no scheduled pair uses (the model leaves them
        arbitrary): 0 W (default) or the solver's value."""


def power_block_doc(changes: str):
    """Decorator: fill ``{parameters}`` in a power block's docstring."""
    def deco(fn):
        fn.__doc__ = fn.__doc__.replace("{parameters}",
                                        POWER_BLOCK_PARAMETERS.format(changes=changes))
        return fn
    return deco


# -------------------------------------------------------------- objective
def check_objective(objective: str) -> None:
    """``ValueError`` unless ``objective`` is ``"msee"`` or ``"masr"``."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be 'msee' or 'masr', got {objective!r}")


def report_value(t: float | None, power: float, params: Params, objective: str) -> float | None:
    """A model's min-ASR ``t`` (bps/Hz) in the reporting unit of ``objective``.

    ``"masr"``: ``t`` itself (bps/Hz); ``"msee"``: the SEE in Mbit/J against
    the flight power ``power`` (W).  ``None`` when ``t`` is missing or not finite.
    """
    if t is None or not np.isfinite(t):
        return None
    return float(t) if objective == "masr" else float(mbit_per_joule(t, power, params))


def exact_value(design: Design, params: Params, ue, objective: str) -> tuple[float, bool]:
    """Exact objective (Mbit/J or bps/Hz) and feasibility (C1-C14, C9 aside for masr)."""
    return (objective_value(design, params, ue, objective),
            not failed_constraints(design, params, objective)[1])


# ----------------------------------------------------------------- tangents
def affine_coefficients(fn, nvar: int):
    """Coefficients of an elementwise affine function ``fn(x1, .., xn)`` (numpy).

    Returns ``(const, [slope_1, .., slope_n])`` from evaluations at the origin
    and at the unit points.  The blocks read the coefficients of the library's
    tangent bounds (:mod:`thzuur_lib.bounds`) this way, to load them into a
    model without writing the formulas a second time.
    """
    zero = [0.0] * nvar
    const = np.asarray(fn(*zero), dtype=float)
    slopes = []
    for i in range(nvar):
        e = list(zero)
        e[i] = 1.0
        slopes.append(np.asarray(fn(*e), dtype=float) - const)
    return const, slopes


# ------------------------------------------------------------------ solve
def new_info(start_value: float, **extra) -> dict:
    """An ``info`` dict with the keys of :data:`INFO_KEYS` (no solve yet)."""
    info = {"iterations": 0, "stop": "", "best_iter": 0, "exact_trace": [start_value],
            "statuses": [], "attempts": [], "build_s": 0.0}
    info.update(extra)
    return info


def record_solve(info: dict, sinfo: _solver.SolveInfo) -> None:
    """Count one solve in ``info`` (status, attempt)."""
    info["iterations"] += 1
    info["statuses"].append(sinfo.status)
    info["attempts"].append(sinfo.attempt)


class ModelCache:
    """Compiled models of one block in this process, least recently used dropped first.

    :meth:`take` removes the model for ``key`` (``None`` if there is none) and
    :meth:`give` puts one back.  A block that gives its model back only at the end of
    a visit ((P4)) never shares it with a second caller; (P1), which gives it back at
    once, relies on one (P1) at a time per process (MSEE-MI's threads run different
    blocks).
    """

    def __init__(self, size: int = 8):
        self.size = int(size)
        self._models: dict = {}

    def take(self, key):
        return self._models.pop(key, None)

    def give(self, key, model) -> None:
        self._models.pop(key, None)
        if len(self._models) >= self.size:
            self._models.pop(next(iter(self._models)))
        self._models[key] = model            # most recently used last

    def __len__(self) -> int:
        return len(self._models)

