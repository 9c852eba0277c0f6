"""Prices: the weights of the max-min and the multipliers of the power budgets.

For weights ``w`` on the simplex and prices ``nu >= 0`` of the average-power
budgets C3, C5 and C7, every feasible design satisfies

    min_k ASR_k <= sum_k w_k ASR_k + nu_u (p_u^ave - mean p_u) + nu_b (p_b^ave - mean p_b)
                   + [C3 terms],

because each added term is ``>= 0`` on a feasible design.  The right side is
linear in the prices for a fixed design; its maximum over designs (a relaxed
problem, in which the slots decouple) is the *dual function*, convex in the
prices.  Any prices give a valid bound; :func:`search_prices` looks for good
ones by a cutting-plane method (Kelley's, with a trust region), each cut
being a relaxed design's per-user rates and mean powers (a :class:`Cut`).

The C3 terms: one price per user, ``sum_k nu_k (p_k^ave - mean_n zeta_k p_k)``,
under ``c3_mode="per-user"``; one shared price ``nu_s (p_k^ave - mean_n sum_k
zeta_k p_k)`` under ``c3_mode="sum"`` (stored as ``nu_k = (nu_s, ..., nu_s)``).
Rates are in bps/Hz, prices in bps/Hz per W.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import linprog

from ..params import Params

__all__ = ["Prices", "Cut", "search_prices"]


@dataclass(frozen=True)
class Prices:
    """Weights of the users and prices of the budgets.

    Attributes
    ----------
    w : (K,) array
        Weights on the simplex (``>= 0``, summing to 1).
    nu_k : (K,) array, bps/Hz per W
        Price of each user's transmit power (all equal under ``c3_mode="sum"``).
    nu_u, nu_b : float, bps/Hz per W
        Prices of the relay's and the BS's power (C5, C7).
    """

    w: np.ndarray
    nu_k: np.ndarray
    nu_u: float
    nu_b: float

    def __post_init__(self):
        object.__setattr__(self, "w", np.asarray(self.w, dtype=float))
        object.__setattr__(self, "nu_k", np.asarray(self.nu_k, dtype=float))
        if np.any(self.w < 0) or abs(self.w.sum() - 1.0) > 1e-9:
            raise ValueError(f"weights must be >= 0 and sum to 1, got {self.w}")
        if np.any(self.nu_k < 0) or self.nu_u < 0 or self.nu_b < 0:
            raise ValueError("prices must be >= 0")

    @classmethod
    def uniform(cls, K: int) -> "Prices":
        """Equal weights ``1/K`` and zero prices (the budgets ignored)."""
        return cls(np.full(K, 1.0 / K), np.zeros(K), 0.0, 0.0)

    def slot(self, k: int) -> np.ndarray:
        """``(nu_k, nu_u, nu_b)`` charged in a slot that serves user ``k``."""
        return np.array([self.nu_k[k], self.nu_u, self.nu_b])

    def budget_value(self, params: Params) -> float:
        """The prices times the budgets (bps/Hz): the constant of the dual function."""
        if params.c3_mode == "sum":
            if np.ptp(self.nu_k) > 1e-12:
                raise ValueError("c3_mode='sum' has one shared price: nu_k must be equal")
            ck = float(self.nu_k[0]) * params.pk_ave
        else:
            ck = float(self.nu_k.sum()) * params.pk_ave
        return ck + self.nu_u * params.pu_ave + self.nu_b * params.pb_ave

    def to_dict(self) -> dict:
        return {"w": self.w.tolist(), "nu_k": self.nu_k.tolist(), "nu_u": self.nu_u,
                "nu_b": self.nu_b}


@dataclass(frozen=True)
class Cut:
    """A relaxed design summarised by what the dual function needs.

    Attributes
    ----------
    rates : (K,) array, bps/Hz
        Each user's average secrecy rate.
    pk : (K,) array, W
        Each user's mean transmit power over all slots (``mean_n zeta_k p_k``).
    pu, pb : float, W
        Mean relay and jamming power.
    """

    rates: np.ndarray
    pk: np.ndarray
    pu: float
    pb: float


def _vector(pr: Prices, shared: bool) -> np.ndarray:
    nk = pr.nu_k[:1] if shared else pr.nu_k
    return np.concatenate([pr.w, nk, [pr.nu_u, pr.nu_b]])


def _prices(y: np.ndarray, K: int, shared: bool) -> Prices:
    w = np.maximum(y[:K], 0.0)
    w = w / w.sum() if w.sum() > 0 else np.full(K, 1.0 / K)
    m = 1 if shared else K
    nk = np.maximum(y[K:K + m], 0.0)
    nk = np.full(K, nk[0]) if shared else nk
    return Prices(w, nk, float(max(y[K + m], 0.0)), float(max(y[K + m + 1], 0.0)))


def _cut_row(cut: Cut, params: Params, shared: bool) -> tuple[np.ndarray, float]:
    """Coefficients of the cut's Lagrangian, linear in the price vector (no constant)."""
    if shared:
        ck = [params.pk_ave - float(np.sum(cut.pk))]
    else:
        ck = list(params.pk_ave - np.asarray(cut.pk))
    return np.concatenate([cut.rates, ck, [params.pu_ave - cut.pu, params.pb_ave - cut.pb]]), 0.0


def search_prices(evaluate: Callable[[Prices], tuple[float, list]], params: Params,
                  start: Prices | None = None, iterations: int = 40, tol: float = 1e-4,
                  price_cap: float = 50.0) -> tuple[Prices, float, list]:
    """Minimise a dual function over the prices by Kelley's cutting planes.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(prices) -> (value, cuts)``: the (estimated) dual function at
        ``prices`` (bps/Hz) and one or more :class:`Cut` of the relaxed designs
        that reach it.
    params : Params
        For ``K``, the budgets and ``c3_mode``.
    start : Prices, optional
        Default :meth:`Prices.uniform`.
    iterations : int
        Evaluations at most.
    tol : float
        Stop when the model's lower estimate is within ``tol`` (relative) of
        the best value.
    price_cap : float
        Upper limit of each price (bps/Hz per W) in the search.

    Returns
    -------
    prices : Prices
        The best prices found.
    value : float
        ``evaluate``'s value there.
    history : list of float
        The value of each evaluation.
    """
    K = params.K
    shared = params.c3_mode == "sum"
    pr = Prices.uniform(K) if start is None else start
    y_best = _vector(pr, shared)
    best, cuts = evaluate(pr)
    rows = [_cut_row(c, params, shared)[0] for c in cuts]
    history = [best]
    d = y_best.size
    radius = 0.5
    lo_box = np.zeros(d)
    hi_box = np.concatenate([np.ones(K), np.full(d - K, price_cap)])
    for _ in range(iterations - 1):
        # LP over (y, z): min z  s.t.  z >= row . y,  sum w = 1,  trust region
        A_ub = np.hstack([np.array(rows), -np.ones((len(rows), 1))])
        b_ub = np.zeros(len(rows))
        A_eq = np.concatenate([np.ones(K), np.zeros(d - K), [0.0]])[None, :]
        scale = np.concatenate([np.ones(K), np.full(d - K, max(1.0, float(y_best[K:].max())))])
        lo = np.maximum(lo_box, y_best - radius * scale)
        hi = np.minimum(hi_box, y_best + radius * scale)
        res = linprog(np.concatenate([np.zeros(d), [1.0]]), A_ub=A_ub, b_ub=b_ub, A_eq=A_eq,
                      b_eq=[1.0], bounds=list(zip(lo, hi)) + [(None, None)], method="highs")
        if not res.success:
            break
        y, model = res.x[:d], res.x[d]
        if best - model <= tol * abs(best):
            break
        pr_new = _prices(y, K, shared)
        val, new_cuts = evaluate(pr_new)
        history.append(val)
        rows += [_cut_row(c, params, shared)[0] for c in new_cuts]
        if val < best - 0.1 * (best - model):
            best, y_best, pr = val, _vector(pr_new, shared), pr_new
            radius = min(2 * radius, 4.0)
        else:
            radius *= 0.5
            if radius < 1e-4:
                break
    return pr, best, history
