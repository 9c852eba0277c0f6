"""Bounds that ignore the path: the best slot anywhere in the permitted region.

The priced slot value of user ``k`` at a point ``q`` depends on ``q`` only
through the distances to the BS and to the user, and decreases in both
(:func:`thzuur_lib.optimality.slot.slot_value`: more gain means a larger box
of SNRs and cheaper powers).  For any point ``q`` of the disc, the point of
the segment from the BS towards the user at the same distance from the BS is
no farther from the user (triangle inequality), so the best point is on that
segment.  On a piece ``[a, b]`` of distances from the BS, the value is at most
the slot value with the BS gain at distance ``a`` and the user gain at
distance ``r_k - b``: a one-dimensional search with certified pieces
(:func:`segment_best`).

Bounds built on it (MSEE in Mbit/J): :func:`crude_bound` (peak powers, a
share ``floor(N/K)/N`` of the slots, least flight power), :func:`share_bound`
(each user's own best rate and integer slot shares), :func:`budget_bound`
(the average-power budgets priced in, the max-min weighted).
"""
from __future__ import annotations

import math

import numpy as np

from ..channel import thz_gain
from ..metrics import mbit_per_joule
from ..params import Params
from .flight import certified_least_power
from .prices import Cut, Prices, search_prices
from .result import Bound
from .slot import estimate_slot_value, slot_value

__all__ = ["segment_best", "crude_bound", "share_bound", "budget_bound", "gain_at"]


def gain_at(distance, params: Params):
    """Normalised THz gain (1/W) at horizontal distance ``distance`` (m), Eq. (1) / N0."""
    d = np.sqrt(np.asarray(distance, dtype=float) ** 2 + params.H ** 2)
    return thz_gain(d, params.beta0, params.a_f) / params.N0


def _reach(params: Params, ue: np.ndarray, k: int) -> tuple[float, float]:
    r_k = float(np.linalg.norm(np.asarray(ue[k]) - np.asarray(params.q_b)))
    return r_k, min(r_k, params.R2)


def segment_best(params: Params, ue: np.ndarray, w, nu, tol: float = 1e-3, pieces: int = 32,
                 rounds: int = 8) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Certified ``max_q F_k(q)`` over the permitted disc for every user, by pieces of the
    BS-user segments.

    Parameters
    ----------
    params, ue
        The setting; ``ue`` is ``(K, 2)``, m.
    w : (K,) array
        Weight of each user's slot value.
    nu : (K, 3) array
        Prices ``(nu_k, nu_u, nu_b)`` of each user's slot.
    tol : float
        Pieces whose bound exceeds the best value found for their user by
        more than ``tol`` are split (4 ways), up to ``rounds`` times.

    Returns
    -------
    upper : (K,) array
        Certified upper bounds on the slot value anywhere in the disc.
    lower : (K,) array
        Values reached (at the returned distances).
    rho : (K,) array, m
        Distance from the BS of the best point found for each user.
    """
    ue = np.asarray(ue, dtype=float)
    K = len(ue)
    w = np.broadcast_to(np.asarray(w, dtype=float), (K,))
    nu = np.broadcast_to(np.asarray(nu, dtype=float), (K, 3))
    reach = [_reach(params, ue, k) for k in range(K)]
    r_k = np.array([r[0] for r in reach])
    edges = [np.linspace(0.0, r[1], pieces + 1) for r in reach]
    a = np.concatenate([e[:-1] for e in edges])
    b = np.concatenate([e[1:] for e in edges])
    who = np.repeat(np.arange(K), pieces)
    best, best_rho, settled = np.zeros(K), np.zeros(K), np.zeros(K)
    for rnd in range(rounds + 1):
        up = slot_value(gain_at(r_k[who] - b, params), gain_at(a, params), w[who], nu[who],
                        params, tol=tol / 2).upper
        pts = np.concatenate([a, b])
        pw = np.concatenate([who, who])
        # values reached at points of the segments (feasible powers): lower bounds
        low = estimate_slot_value(gain_at(r_k[pw] - pts, params), gain_at(pts, params), w[pw],
                                  nu[pw], params)[0]
        for k in range(K):
            sel = pw == k
            i = int(np.argmax(np.where(sel, low, -np.inf)))
            if sel.any() and low[i] > best[k]:
                best[k], best_rho[k] = low[i], pts[i]
        open_ = up > best[who] + tol
        closed = ~open_ if rnd < rounds else np.ones_like(open_)
        np.maximum.at(settled, who[closed], up[closed])
        if rnd == rounds or not open_.any():
            break
        a, b, who = a[open_], b[open_], who[open_]
        cuts = np.linspace(0.0, 1.0, 5)
        a, b = ((a[:, None] + (b - a)[:, None] * cuts[:-1]).ravel(),
                (a[:, None] + (b - a)[:, None] * cuts[1:]).ravel())
        who = np.repeat(who, 4)
    return np.maximum(settled, best), best, best_rho


def _mbit(rate: float, power: float, params: Params) -> float:
    return float(mbit_per_joule(rate, power, params))


def crude_bound(params: Params, ue: np.ndarray) -> Bound:
    """The crude bound: best slot rate anywhere at peak powers, ``floor(N/K)`` slots, least power.

    ``MSEE <= B S* floor(N/K) / (N P_min)`` with ``S*`` the certified best
    per-slot secrecy rate of any user anywhere in the disc at any powers
    within the peaks, and ``P_min`` the certified least flight power.
    """
    user_best = segment_best(params, ue, np.ones(params.K), np.zeros((params.K, 3)))[0]
    s_star = float(user_best.max())
    share = math.floor(params.N / params.K) / params.N
    p_min = certified_least_power(params)
    rate = s_star * share
    return Bound("crude", "best slot x 1/K, least flight power", _mbit(rate, p_min, params),
                 rate, p_min, None, {"slot_rate": s_star, "share": share,
                                     "user_best": user_best.tolist()})


def best_shares(values, N: int) -> float:
    """``max over integers n_k >= 0, sum n_k <= N, of min_k n_k values_k``."""
    v = np.asarray(values, dtype=float)
    cand = np.unique((np.arange(1, N + 1)[:, None] * v[None, :]).ravel())
    ok = [t for t in cand if np.sum(np.ceil(t / v - 1e-12)) <= N]
    return float(max(ok)) if ok else 0.0


def share_bound(params: Params, ue: np.ndarray, crude: Bound | None = None) -> Bound:
    """Each user's own best slot rate ``S_k*`` and the best integer shares of the slots.

    ``min_k ASR_k <= max_{sum n_k <= N} min_k n_k S_k* / N``.
    """
    crude = crude_bound(params, ue) if crude is None else crude
    s = crude.details["user_best"]
    rate = best_shares(s, params.N) / params.N
    p_min = crude.power
    return Bound("shares", "each user's best slot, integer shares", _mbit(rate, p_min, params),
                 rate, p_min, None, {"user_best": s})


def _static_estimate(params: Params, ue: np.ndarray, points: int = 61):
    """``evaluate(prices)`` for :func:`search_prices`: the static dual function, estimated."""
    K = params.K
    geo = []
    for k in range(K):
        r_k, rho_max = _reach(params, ue, k)
        rho = np.linspace(0.0, rho_max, points)
        geo.append((gain_at(r_k - rho, params), gain_at(rho, params)))

    def evaluate(pr: Prices):
        cuts = [Cut(np.zeros(K), np.zeros(K), 0.0, 0.0)]
        top = 0.0
        for k, (g, G) in enumerate(geo):
            val, pw = estimate_slot_value(g, G, pr.w[k], pr.slot(k), params)
            i = int(np.argmax(val))
            top = max(top, float(val[i]))
            if val[i] > 0 and pr.w[k] > 0:
                rate = (val[i] + pr.slot(k) @ pw[i]) / pr.w[k]
                e = np.zeros(K)
                e[k] = 1.0
                cuts.append(Cut(rate * e, pw[i, 0] * e, float(pw[i, 1]), float(pw[i, 2])))
        return top + pr.budget_value(params), cuts
    return evaluate


def budget_bound(params: Params, ue: np.ndarray, prices: Prices | None = None,
                 iterations: int = 40) -> Bound:
    """Weighted max-min and priced budgets, every slot at its best point.

    For weights ``w`` and prices ``nu`` (found by :func:`search_prices` unless
    given), ``min_k ASR_k <= max_k max_q F_k(q) + nu . budgets``; then
    ``MSEE <= B rate / P_min``.
    """
    if prices is None:
        prices, _, _ = search_prices(_static_estimate(params, ue), params,
                                     iterations=iterations)
    tops = segment_best(params, ue, prices.w, np.array([prices.slot(k) for k in range(params.K)]))[0]
    rate = max(0.0, float(tops.max())) + prices.budget_value(params)
    p_min = certified_least_power(params)
    return Bound("budgets", "budgets priced, max-min weighted", _mbit(rate, p_min, params),
                 rate, p_min, prices, {"user_top": tops.tolist()})
