"""Bounds that follow the path: reachability, a dynamic programme, the flight energy.

On the cells of a :class:`~thzuur_lib.optimality.cells.CellGrid`, every
feasible path ``q[0..N-1]`` (``q[0] = q[N-1] = q_I`` by C10, steps at most
``v_max dt`` by C11 and C12, in the disc by C14) visits a sequence of cells
``c_0 .. c_{N-1}`` with ``c_0 = c_{N-1}`` the cell of q_I, in which
consecutive squares are at most ``v_max dt`` apart.  With ``V(c)`` an upper
bound on the best priced slot value in cell ``c``:

* :func:`reach_bound`: slot ``n`` lies within ``v_max dt min(n, N-1-n)`` of
  q_I, so its value is at most the largest ``V`` of the cells there;
* :func:`path_bound`: the largest sum of ``V`` over admissible cell sequences
  (a dynamic programme over slots, :func:`best_cell_path`), each slot also
  within its reach of q_I;
* the same with the flight energy: every move between two cells costs at least
  the least flight power over the speeds the two squares allow, and the bound
  on ``min_k ASR_k - lambda mean P_f`` gives, for any ``lambda``, a bound on the
  MSEE (:func:`path_bound` with ``flight=True``).

C13 (the acceleration) is not used: dropping a constraint keeps the bound valid.
"""
from __future__ import annotations

import numpy as np

from ..metrics import mbit_per_joule
from ..params import Params
from .cells import CellGrid, CellValues, estimate_cell_values
from .flight import certified_least_power
from .prices import Cut, Prices, search_prices
from .result import Bound
from .slot import estimate_slot_value
from .static import gain_at

__all__ = ["best_cell_path", "reach_bound", "path_bound", "search_path_prices"]


def _shift(a: np.ndarray, di: int, dj: int, fill: float) -> np.ndarray:
    """``out[i, j] = a[i - di, j - dj]`` (``fill`` where that is off the grid)."""
    out = np.full_like(a, fill)
    nx, ny = a.shape
    out[max(di, 0):nx + min(di, 0), max(dj, 0):ny + min(dj, 0)] = \
        a[max(-di, 0):nx + min(-di, 0), max(-dj, 0):ny + min(-dj, 0)]
    return out


def _step(D: np.ndarray, offs, cost, lam: float, sign: int) -> np.ndarray:
    """``max_o D[c - sign * o] - lam cost_o`` for every cell (one slot of the programme)."""
    best = np.full(D.shape, -np.inf)
    nx, ny = D.shape
    for (di, dj), c in zip(offs, cost):
        di, dj = sign * di, sign * dj
        dst = best[max(di, 0):nx + min(di, 0), max(dj, 0):ny + min(dj, 0)]
        src = D[max(-di, 0):nx + min(-di, 0), max(-dj, 0):ny + min(-dj, 0)]
        np.maximum(dst, src - lam * c, out=dst)
    return best


def _slot_values(V: np.ndarray, grid: CellGrid, N: int) -> list:
    """``V`` with the cells out of slot ``n``'s reach set to ``-inf``, for every slot."""
    d = grid.start_distance()
    return [np.where(d <= grid.slot_radius(n, N), V, -np.inf) for n in range(N)]


def best_cell_path(V: np.ndarray, grid: CellGrid, N: int, lam: float = 0.0,
                   moves=None, through: bool = False):
    """The largest ``sum_n V(c_n) - lam sum_n cost(c_n, c_{n+1})`` over admissible sequences.

    Parameters
    ----------
    V : (nx, ny) array
        Cell values (``-inf`` outside the region).
    grid : CellGrid
    N : int
        Slots; the sequence starts and ends at ``grid.start``, and slot ``n``
        stays within ``grid.slot_radius(n, N)`` of q_I.
    lam : float
        Price of the flight power (bps/Hz per W); 0 ignores the moves' cost.
    moves : (offsets, costs), optional
        :meth:`CellGrid.moves` (computed when not given).
    through : bool
        Also return, for every cell, the best value of a sequence through it.

    Returns
    -------
    value : float
    path : (N, 2) int array
        The cells of a best sequence.
    through : (nx, ny) array, only with ``through=True``
    """
    offs, cost = grid.moves() if moves is None else moves
    Vn = _slot_values(V, grid, N)
    F = [None] * N
    F[0] = np.full(V.shape, -np.inf)
    F[0][grid.start] = V[grid.start]
    for n in range(1, N):
        F[n] = _step(F[n - 1], offs, cost, lam, +1) + Vn[n]
    value = float(F[N - 1][grid.start])
    path = np.empty((N, 2), dtype=int)
    cur = np.array(grid.start)
    path[N - 1] = cur
    for n in range(N - 1, 0, -1):   # a predecessor that reaches F[n] at cur
        target = F[n][tuple(cur)] - Vn[n][tuple(cur)]
        for (di, dj), c in zip(offs, cost):
            prev = cur - (di, dj)
            if 0 <= prev[0] < V.shape[0] and 0 <= prev[1] < V.shape[1] and \
                    F[n - 1][tuple(prev)] - lam * c >= target - 1e-12 * (1 + abs(target)):
                cur = prev
                break
        path[n - 1] = cur
    if not through:
        return value, path
    Bk = np.full(V.shape, -np.inf)
    Bk[grid.start] = V[grid.start]
    def through_slot(n):
        ok = np.isfinite(Vn[n]) & np.isfinite(F[n]) & np.isfinite(Bk)
        with np.errstate(invalid="ignore"):
            return np.where(ok, F[n] + Bk - Vn[n], -np.inf)
    best = through_slot(N - 1)
    for n in range(N - 2, -1, -1):
        Bk = _step(Bk, offs, cost, lam, -1) + Vn[n]
        best = np.maximum(best, through_slot(n))
    return value, path, best


def _mbit(x: float, params: Params) -> float:
    return float(mbit_per_joule(x, 1.0, params))


def reach_bound(params: Params, values: CellValues, max_rounds: int = 50) -> Bound:
    """Each slot at its best reachable cell: ``(1/N) sum_n max_{c in reach(n)} V(c) + budgets``.

    Cells are refined (in batches) until, for every reach radius, the best
    cell carries its own bound and no coarser cell could beat it.
    """
    g = values.grid
    d = g.start_distance()
    radii = np.array([g.slot_radius(n) for n in range(params.N)])
    for _ in range(max_rounds):
        V = values.value()
        exact = values.level == 0
        todo = np.zeros(V.shape, dtype=bool)
        for r in np.unique(radii):
            inside = d <= r
            e = np.max(np.where(inside & exact, V, -np.inf))
            if np.isfinite(e):
                todo |= inside & ~exact & (V > e)
            else:  # nothing refined here yet: start with the best-looking cell
                todo[np.unravel_index(np.argmax(np.where(inside, V, -np.inf)), V.shape)] = True
        if not todo.any():
            break
        values.refine(np.argwhere(todo))
    V = values.value()
    top = {r: float(np.max(np.where(d <= r, V, -np.inf))) for r in np.unique(radii)}
    rate = float(np.mean([top[r] for r in radii])) + values.prices.budget_value(params)
    p_min = certified_least_power(params)
    return Bound("reach", "each slot within its reach of q_I", _mbit(rate / p_min, params), rate,
                 p_min, values.prices, {"h": g.h, "evaluations": values.evaluations})


def path_bound(params: Params, values: CellValues, flight: bool = False, max_rounds: int = 200,
               lam_rounds: int = 4, margin: float = 0.005) -> Bound:
    """The dynamic programme over cell sequences (and, with ``flight``, their flight power).

    Without ``flight``: ``min_k ASR_k <= DP / N + budgets`` and
    ``MSEE <= B rate / P_min``.  With ``flight``, for a price ``lam`` of the
    flight power, ``Phi = (DP_lam - lam P_min) / N + budgets`` bounds
    ``min_k ASR_k - lam mean P_f`` (the last slot's velocity is free: ``P_min``),
    so ``MSEE <= B (lam + Phi / P_min)`` when ``Phi >= 0`` and
    ``<= B (lam + Phi / P_lim)`` when ``Phi < 0`` (C9); ``lam`` is iterated
    towards the root of ``Phi``.

    Cells on the best sequence are refined until all of them carry their own
    bound, so the value equals the programme with every cell refined.
    """
    g = values.grid
    moves = g.moves()
    p_min = certified_least_power(params)
    budget = values.prices.budget_value(params)
    N = params.N

    def solve(lam):
        for _ in range(max_rounds):
            val, path, thru = best_cell_path(values.value(), g, N, lam, moves, through=True)
            if values.exact(path).all():
                return val, path
            # refine every coarse cell that a sequence within margin of the best passes
            todo = (values.level > 0) & (thru >= val - margin * abs(val))
            todo[tuple(path[~values.exact(path)].T)] = True
            values.refine(np.argwhere(todo))
        raise RuntimeError("path_bound: refinement did not settle; raise max_rounds")

    val, path = solve(0.0)
    rate = val / N + budget
    best = {"msee": _mbit(rate / p_min, params), "lam": 0.0, "path": path}
    if flight:
        lam = rate / p_min
        for _ in range(lam_rounds):
            v, pth = solve(lam)
            phi = (v - lam * p_min) / N + budget
            bound = lam + (phi / p_min if phi >= 0 else phi / params.P_lim)
            if _mbit(bound, params) < best["msee"]:
                best = {"msee": _mbit(bound, params), "lam": lam, "path": pth}
            if abs(bound - lam) <= 1e-6 * lam:
                break
            lam = bound
    name, title = (("path+flight", "cell paths, flight energy per move") if flight
                   else ("path", "cell paths (dynamic programme)"))
    return Bound(name, title, best["msee"], None if flight else rate, p_min, values.prices,
                 {"h": g.h, "lam_mbit_per_joule": _mbit(best["lam"], params),
                  "evaluations": values.evaluations,
                  "path_m": np.stack([g.xs[best["path"][:, 0]], g.ys[best["path"][:, 1]]],
                                     axis=1).tolist()})


def _path_cut(params: Params, grid: CellGrid, ue, prices: Prices, path: np.ndarray) -> Cut:
    """The relaxed design of a cell path: each slot serves its best user at the cell's centre."""
    K = len(ue)
    pts = np.stack([grid.xs[path[:, 0]], grid.ys[path[:, 1]]], axis=1)
    G = gain_at(np.linalg.norm(pts - np.asarray(params.q_b), axis=1), params)
    vals, pows = [], []
    for k in range(K):
        gk = gain_at(np.linalg.norm(pts - ue[k], axis=1), params)
        v, pw = estimate_slot_value(gk, G, prices.w[k], prices.slot(k), params)
        vals.append(v)
        pows.append(pw)
    vals, pows = np.array(vals), np.array(pows)
    k_n = np.argmax(vals, axis=0)
    n = np.arange(len(path))
    served = vals[k_n, n] > 0
    pw = np.where(served[:, None], pows[k_n, n], 0.0)
    rate_n = np.where(served, (vals[k_n, n] + (np.array([prices.slot(k) for k in k_n]) * pw).sum(1))
                      / np.maximum(prices.w[k_n], 1e-300), 0.0)
    N = len(path)
    rates = np.bincount(k_n[served], weights=rate_n[served], minlength=K) / N
    pk = np.bincount(k_n[served], weights=pw[served, 0], minlength=K) / N
    return Cut(rates, pk, float(pw[:, 1].mean()), float(pw[:, 2].mean()))


def search_path_prices(params: Params, ue, h: float = 1.0, start: Prices | None = None,
                       iterations: int = 30) -> tuple[Prices, float]:
    """Prices that make the path programme small, searched on estimated cell values.

    Returns the prices and the estimated rate bound there (bps/Hz; not certified).
    """
    grid = CellGrid(params, h)
    moves = grid.moves()
    ue = np.asarray(ue, dtype=float)

    def evaluate(pr: Prices):
        est = estimate_cell_values(grid, ue, pr)
        V = np.where(grid.inside, np.maximum(est.max(axis=0), 0.0), -np.inf)
        val, path = best_cell_path(V, grid, params.N, 0.0, moves)
        return val / params.N + pr.budget_value(params), [_path_cut(params, grid, ue, pr, path)]

    prices, value, _ = search_prices(evaluate, params, start=start, iterations=iterations)
    return prices, value
