"""The chain of certified bounds for one setting, and the gap to designs.

:func:`certified_bounds` evaluates, in order of tightness, the crude bound,
the integer shares, the priced budgets (:mod:`~thzuur_lib.optimality.static`),
the reach, the cell paths and the cell paths with their flight energy
(:mod:`~thzuur_lib.optimality.path`).  Each is an upper bound on the MSEE of
every design that satisfies C1 to C14; the smallest is the certificate.
:func:`fixed_path_bound` bounds what any schedule and powers can reach on a
given trajectory, which splits a design's gap into its path and the rest.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..design import Design
from ..metrics import mbit_per_joule, afpc
from ..params import Params
from .cells import CellGrid, CellValues
from .path import path_bound, reach_bound
from .prices import Cut, search_prices
from .result import Bound
from .slot import estimate_slot_value, slot_value
from .static import budget_bound, crude_bound, gain_at, share_bound

__all__ = ["BoundReport", "certified_bounds", "fixed_path_bound"]


@dataclass
class BoundReport:
    """Certified bounds of one setting and the designs they are compared with.

    Attributes
    ----------
    bounds : list of Bound
        In the order computed (loosest first).
    designs : dict
        ``name -> MSEE`` (Mbit/J) of the designs compared (e.g. the schemes' results).
    wall_s : float
        Time to compute the bounds, s.
    """

    bounds: list
    designs: dict = field(default_factory=dict)
    wall_s: float = 0.0

    @property
    def best(self) -> Bound:
        """The tightest bound."""
        return min(self.bounds, key=lambda b: b.msee)

    def gap(self, name: str) -> float:
        """Certified relative gap ``best bound / MSEE - 1`` of a compared design."""
        return self.best.msee / self.designs[name] - 1.0

    def rows(self) -> list:
        """One row per bound: name, title, MSEE bound and the gap to each design."""
        return [{"bound": b.name, "uses": b.title, "msee_mbit_per_joule": b.msee,
                 **{f"gap_to_{k}": b.msee / v - 1.0 for k, v in self.designs.items()}}
                for b in self.bounds]

    def to_dict(self) -> dict:
        return {"bounds": [b.to_dict() for b in self.bounds], "designs": dict(self.designs),
                "best": self.best.name, "wall_s": self.wall_s}


def certified_bounds(params: Params, ue, h: float = 0.5, levels: int = 4, path: bool = True,
                     iterations: int = 40) -> BoundReport:
    """All bounds of the chain for one setting (MSEE in Mbit/J).

    Parameters
    ----------
    params : Params
    ue : (K, 2) array, m
    h : float, m
        Cell size of the path bounds.
    levels : int
        Coarsest boxes of the lazy cell values: ``2^levels`` cells a side.
    path : bool
        Compute the reach and path bounds (the costly ones).
    iterations : int
        Evaluations of the price search.
    """
    t0 = time.perf_counter()
    ue = np.asarray(ue, dtype=float)
    crude = crude_bound(params, ue)
    out = [crude, share_bound(params, ue, crude)]
    budgets = budget_bound(params, ue, iterations=iterations)
    out.append(budgets)
    if path:
        values = CellValues(CellGrid(params, h), ue, budgets.prices, levels=levels)
        out.append(reach_bound(params, values))
        out.append(path_bound(params, values, flight=False))
        out.append(path_bound(params, values, flight=True))
    return BoundReport(out, wall_s=time.perf_counter() - t0)


def fixed_path_bound(params: Params, ue, design: Design, iterations: int = 40) -> Bound:
    """Upper bound on the MSEE of any schedule and powers flown on ``design``'s trajectory.

    With the positions and velocities fixed, the flight power is known and
    the priced slots are bounded at the exact gains of each slot:
    ``MSEE <= B ((1/N) sum_n max(0, max_k F_k(q[n])) + nu . budgets) / mean P_f(v)``.
    """
    ue = np.asarray(ue, dtype=float)
    N, K = params.N, params.K
    G = gain_at(np.linalg.norm(design.q - np.asarray(params.q_b), axis=1), params)
    g = np.stack([gain_at(np.linalg.norm(design.q - u, axis=1), params) for u in ue])

    def evaluate(pr):
        est = [estimate_slot_value(g[k], G, pr.w[k], pr.slot(k), params) for k in range(K)]
        vals = np.array([e[0] for e in est])
        pows = np.array([e[1] for e in est])
        kn = vals.argmax(axis=0)
        n = np.arange(N)
        served = vals[kn, n] > 0
        pw = np.where(served[:, None], pows[kn, n], 0.0)
        nus = np.array([pr.slot(k) for k in kn])
        rate = np.where(served, (vals[kn, n] + (nus * pw).sum(1)) / np.maximum(pr.w[kn], 1e-300),
                        0.0)
        cut = Cut(np.bincount(kn[served], rate[served], K) / N,
                  np.bincount(kn[served], pw[served, 0], K) / N,
                  float(pw[:, 1].mean()), float(pw[:, 2].mean()))
        return float(np.maximum(vals.max(axis=0), 0.0).mean() + pr.budget_value(params)), [cut]

    prices, _, _ = search_prices(evaluate, params, iterations=iterations)
    up = np.max([slot_value(g[k], G, prices.w[k], prices.slot(k), params, tol=1e-3).upper
                 for k in range(K)], axis=0)
    rate = float(np.maximum(up, 0.0).mean() + prices.budget_value(params))
    power = afpc(design, params)
    return Bound("fixed-path", "this trajectory, any schedule and powers",
                 float(mbit_per_joule(rate, power, params)), rate, power, prices, {})
