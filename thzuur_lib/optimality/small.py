"""The global optimum of small instances: branch and bound over the UAV's positions.

For a fixed schedule ``sigma`` (which user each slot serves) and a product of
boxes ``X_1 x ... x X_{N-2}`` for the free positions (slots 0 and N-1 sit at
q_I by C10), every design in the node has

    min_k ASR_k <= (1/N) sum_n max(0, F_{sigma_n}(X_n)) + nu . budgets      (rate)
    mean P_f    >= (1/N) (sum_n P_floor(move n) + P_floor(last velocity))   (power)

with ``F`` the certified box value of the priced slot
(:func:`~thzuur_lib.optimality.cells.box_slot_values`) at any weights and
prices, and the floors of :func:`~thzuur_lib.optimality.flight.flight_power_floor`
over the speeds the boxes allow.  Their ratio bounds the node's MSEE.  Nodes
that violate C12, C13 or C14 for every point of their boxes are dropped.
The bound is valid at any prices (weak duality); nothing guarantees that
splitting closes the gap, since ``ln R`` is not concave in the powers and the
priced problem of a few slots may keep a duality gap.  On the instances of
``benchmarks/bench_small_instances.py`` it closed to 1 % or less.

Every incumbent is a :class:`~thzuur_lib.design.Design` that passes the
library's C1-C14 checker, evaluated with the exact formulas; the first ones
are BCD's results (passed in) and the hovering design.
"""
from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from ..constraints import check_constraints
from ..design import Design
from ..metrics import evaluate, mbit_per_joule
from ..params import Params
from .cells import box_slot_values
from .flight import flight_power_floor, least_power_bracket
from .prices import Cut, Prices, search_prices
from .slot import LN2, estimate_slot_value, log_ratio, log_ratio_grad
from .static import gain_at

__all__ = ["SmallResult", "global_optimum", "hover_design", "solve_powers", "schedules",
           "small_instance", "solve_small_instance"]


@dataclass
class SmallResult:
    """Outcome of :func:`global_optimum`.

    Attributes
    ----------
    design : Design
        The best design found (passes C1 to C14).
    lower : float, Mbit/J
        Its exact MSEE.
    upper : float, Mbit/J
        Certified upper bound on the optimal MSEE.
    nodes : int
        Nodes bounded.
    wall_s : float
        Wall time, s.
    closed : bool
        Whether ``upper <= lower (1 + gap)`` was reached.
    source : str
        Where the best design came from (``"bcd:<scheme>"``, ``"hover"``, ``"search"``).
    """

    design: Design
    lower: float
    upper: float
    nodes: int
    wall_s: float
    closed: bool
    source: str
    history: list = field(default_factory=list)

    @property
    def gap(self) -> float:
        """Relative gap ``upper / lower - 1``."""
        return self.upper / self.lower - 1.0


def schedules(K: int, N: int):
    """Schedules (one user index per slot) that serve every user; slots 0 and N-1 sit
    at the same point, so only ``sigma[0] <= sigma[N-1]`` is kept."""
    for s in itertools.product(range(K), repeat=N):
        if len(set(s)) == K and s[0] <= s[-1]:
            yield np.array(s)


def hover_design(params: Params, schedule=None) -> Design:
    """Hover at q_I with the average powers (C1 to C14 hold when ``P_lim >= P(0)``)."""
    N, K = params.N, params.K
    s = np.arange(N) % K if schedule is None else np.asarray(schedule)
    z = np.zeros((N, K))
    z[np.arange(N), s] = 1.0
    return Design(zeta=z, pk=z * params.pk_ave, pu=np.full(N, params.pu_ave),
                  pb=np.full(N, params.pb_ave), q=np.tile(params.q_I, (N, 1)),
                  v=np.zeros((N, 2)), meta={"path": "hover"})


def _last_velocity(v_prev: np.ndarray, params: Params) -> np.ndarray:
    """The free last velocity of least flight power: along ``v[N-2]`` (C13 allows it)."""
    s = float(np.linalg.norm(v_prev))
    v_lo, v_hi = least_power_bracket(params)
    star = 0.5 * (v_lo + v_hi)
    target = min(max(star, s - params.dv_max), s + params.dv_max, params.v_max)
    if s == 0.0:
        return np.array([target, 0.0])
    return v_prev * (target / s)


def path_velocities(q: np.ndarray, params: Params) -> np.ndarray:
    """C11's velocities of a path and the least-power last velocity, ``(N, 2)`` m/s."""
    v = np.empty_like(q)
    v[:-1] = (q[1:] - q[:-1]) / params.dt
    v[-1] = _last_velocity(v[-2], params)
    return v


def solve_powers(params: Params, ue, q: np.ndarray, schedule, p0=None) -> Design | None:
    """Best powers (a local NLP, SLSQP) for a path and a schedule; ``None`` if infeasible.

    Maximises ``min_k ASR_k`` under C3 (either reading), C4 to C8; the
    returned design's budgets are met exactly (powers scaled down if the
    solver overshoots) and it is checked against C1 to C14.
    """
    N, K = params.N, params.K
    sched = np.asarray(schedule)
    g = gain_at(np.linalg.norm(q[:, None, :] - np.asarray(ue)[None], axis=2), params)
    gs = g[np.arange(N), sched]
    G = gain_at(np.linalg.norm(q - np.asarray(params.q_b), axis=1), params)
    pmax = np.array([params.pk_max, params.pu_max, params.pb_max])
    ave = np.array([params.pk_ave, params.pu_ave, params.pb_ave])

    onehot = (sched[None, :] == np.arange(K)[:, None]).astype(float) / N   # (K, N)

    def rates(x):
        P = x[:-1].reshape(N, 3)
        s = 0.5 / LN2 * log_ratio(P[:, 0] * gs, P[:, 1] * G, P[:, 2] * G)
        return onehot @ s

    def rates_jac(x):
        P = x[:-1].reshape(N, 3)
        d = 0.5 / LN2 * log_ratio_grad(P[:, 0] * gs, P[:, 1] * G, P[:, 2] * G)
        d = d * np.stack([gs, G, G], axis=1)                                 # (N, 3)
        J = (onehot[:, :, None] * d[None]).reshape(K, 3 * N)
        return np.hstack([J, -np.ones((K, 1))])

    # linear budgets  A_b x <= b_b  (C5, C7 and C3 in either reading)
    rows = []
    for j in (1, 2):
        r = np.zeros((N, 3))
        r[:, j] = 1.0
        rows.append(r.ravel())
    if params.c3_mode == "sum":
        r = np.zeros((N, 3))
        r[:, 0] = 1.0
        rows.append(r.ravel())
    else:
        for k in range(K):
            r = np.zeros((N, 3))
            r[sched == k, 0] = 1.0
            rows.append(r.ravel())
    A_b = np.hstack([np.array(rows), np.zeros((len(rows), 1))])
    b_b = N * np.array([ave[1], ave[2]] + [ave[0]] * (len(rows) - 2))
    cons = [{"type": "ineq", "fun": lambda x: rates(x) - x[-1], "jac": rates_jac},
            {"type": "ineq", "fun": lambda x: b_b - A_b @ x, "jac": lambda x: -A_b}]
    p0 = np.tile(ave, (N, 1)) if p0 is None else np.clip(p0, 0, pmax)
    x0 = np.concatenate([p0.ravel(), [max(0.0, rates(np.concatenate([p0.ravel(), [0]])).min())]])
    obj_jac = np.zeros(3 * N + 1)
    obj_jac[-1] = -1.0
    res = minimize(lambda x: -x[-1], x0, jac=lambda x: obj_jac, method="SLSQP", constraints=cons,
                   bounds=[(0, m) for m in np.tile(pmax, N)] + [(0, None)],
                   options={"maxiter": 300, "ftol": 1e-12})
    P = np.clip(res.x[:-1].reshape(N, 3), 0, pmax)
    z = np.zeros((N, K))
    z[np.arange(N), sched] = 1.0
    pk = z * P[:, :1]
    scale = lambda used, cap: min(1.0, cap / used) * (1 - 1e-12) if used > 0 else 1.0  # noqa: E731
    if params.c3_mode == "sum":
        pk = pk * scale(pk.sum() / N, ave[0])
    else:
        pk = pk * np.array([scale(pk[:, k].sum() / N, ave[0]) for k in range(K)])
    pu = P[:, 1] * scale(P[:, 1].mean(), ave[1])
    pb = P[:, 2] * scale(P[:, 2].mean(), ave[2])
    d = Design(zeta=z, pk=pk, pu=pu, pb=pb, q=q, v=path_velocities(q, params),
               meta={"path": "search"})
    return d if check_constraints(d, params).feasible else None


# --------------------------------------------------------------------- nodes
def _box_dist(lo1, hi1, lo2, hi2):
    """Least and largest distance (m) between points of two axis boxes (per row)."""
    gap = np.maximum(np.maximum(lo2 - hi1, lo1 - hi2), 0.0)
    span = np.maximum(hi2 - lo1, hi1 - lo2)
    return np.hypot(gap[..., 0], gap[..., 1]), np.hypot(span[..., 0], span[..., 1])


def _min_norm(lo, hi):
    """Least Euclidean norm over boxes ``[lo, hi]`` (rows of 2-vectors)."""
    return np.hypot(np.maximum(np.maximum(lo, -hi), 0.0)[..., 0],
                    np.maximum(np.maximum(lo, -hi), 0.0)[..., 1])


def _feasible(lo, hi, params: Params) -> bool:
    """False when no point of the boxes can meet C12, C13 or C14."""
    tol = 1e-9
    qb = np.asarray(params.q_b)
    if np.any(_min_norm(lo - qb, hi - qb) > params.R2 * (1 + tol)):
        return False
    dt = params.dt
    vlo, vhi = (lo[1:] - hi[:-1]) / dt, (hi[1:] - lo[:-1]) / dt
    if np.any(_min_norm(vlo, vhi) > params.v_max * (1 + tol)):
        return False
    if len(vlo) > 1 and np.any(_min_norm(vlo[1:] - vhi[:-1], vhi[1:] - vlo[:-1])
                               > params.dv_max * (1 + tol)):
        return False
    return True


def _propagate(lo, hi, params: Params, sweeps: int = 3):
    """Shrink the position boxes to points that can meet C12, C13 and C14 (per coordinate).

    Uses the per-coordinate relaxations ``|q[n+1] - q[n]|_i <= v_max dt`` (C11, C12),
    ``|q[n+1] - 2 q[n] + q[n-1]|_i <= dv_max dt`` (C11, C13) and
    ``|q[n] - q_b|_i <= R2`` (C14), each implied by its Euclidean constraint.
    Returns the boxes, or ``None`` when one becomes empty.
    """
    lo, hi = lo.copy(), hi.copy()
    qb = np.asarray(params.q_b)
    lo = np.maximum(lo, qb - params.R2)
    hi = np.minimum(hi, qb + params.R2)
    step, acc = params.v_max * params.dt, params.dv_max * params.dt
    N = len(lo)
    for _ in range(sweeps):
        for n in range(1, N - 1):
            lo[n] = np.maximum(lo[n], np.maximum(lo[n - 1], lo[n + 1]) - step)
            hi[n] = np.minimum(hi[n], np.minimum(hi[n - 1], hi[n + 1]) + step)
            lo[n] = np.maximum(lo[n], 0.5 * (lo[n - 1] + lo[n + 1] - acc))
            hi[n] = np.minimum(hi[n], 0.5 * (hi[n - 1] + hi[n + 1] + acc))
            # q[n] also appears as a neighbour: q[n] = 2 q[n+1] - q[n+2] +- acc
            if n + 2 < N:
                lo[n] = np.maximum(lo[n], 2 * lo[n + 1] - hi[n + 2] - acc)
                hi[n] = np.minimum(hi[n], 2 * hi[n + 1] - lo[n + 2] + acc)
            if n - 2 >= 0:
                lo[n] = np.maximum(lo[n], 2 * lo[n - 1] - hi[n - 2] - acc)
                hi[n] = np.minimum(hi[n], 2 * hi[n - 1] - lo[n - 2] + acc)
            if np.any(lo[n] > hi[n] + 1e-12):
                return None
            hi[n] = np.maximum(hi[n], lo[n])
    return lo, hi


def _power_floor(lo, hi, params: Params) -> float:
    """Lower bound (W) on the mean flight power of every path in the boxes."""
    dt = params.dt
    dmin, dmax = _box_dist(lo[:-1], hi[:-1], lo[1:], hi[1:])
    smin, smax = dmin / dt, np.minimum(dmax / dt, params.v_max)
    moves = flight_power_floor(smin, smax, params)
    last = flight_power_floor(max(0.0, smin[-1] - params.dv_max),
                              min(params.v_max, smax[-1] + params.dv_max), params)
    return float((moves.sum() + last) / params.N)


class _Bounder:
    """Certified node bounds for one instance (rate part by priced slots)."""

    def __init__(self, params: Params, ue):
        self.p, self.ue = params, np.asarray(ue, dtype=float)

    def slot_values(self, lo, hi, sched, pr: Prices, rigorous: bool):
        p, N = self.p, self.p.N
        u = self.ue[sched]
        w = pr.w[sched]
        nu = np.array([pr.slot(k) for k in sched])
        if rigorous:
            return box_slot_values(lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1], u, w, nu, p,
                                   pieces=2, tol=3e-4), None
        # estimate at the box's best-looking point: nearest to the user and the BS
        ctr = 0.5 * (lo + hi)
        G = gain_at(np.linalg.norm(ctr - np.asarray(p.q_b), axis=1), p)
        g = gain_at(np.linalg.norm(ctr - u, axis=1), p)
        return estimate_slot_value(g, G, w, nu, p, points=5, rounds=4)

    def rate(self, lo, hi, sched, pr: Prices) -> float:
        v, _ = self.slot_values(lo, hi, sched, pr, True)
        return float(np.maximum(v, 0.0).mean() + pr.budget_value(self.p))

    def search(self, lo, hi, sched, start: Prices, iterations: int) -> Prices:
        p, N, K = self.p, self.p.N, self.p.K

        def evaluate(pr):
            val, pw = self.slot_values(lo, hi, sched, pr, False)
            served = val > 0
            w = pr.w[sched]
            nu = np.array([pr.slot(k) for k in sched])
            r = np.where(served, (val + (nu * pw).sum(1)) / np.maximum(w, 1e-300), 0.0)
            cut = Cut(np.bincount(sched[served], r[served], K) / N,
                      np.bincount(sched[served], pw[served, 0], K) / N,
                      float(pw[:, 1].mean()), float(pw[:, 2].mean()))
            return float(val.mean() + pr.budget_value(p)), [cut]
        pr, _, _ = search_prices(evaluate, p, start=start, iterations=iterations)
        return pr


def _root_boxes(params: Params):
    qI, qb = np.asarray(params.q_I), np.asarray(params.q_b)
    N = params.N
    r = params.v_max * params.dt * np.minimum(np.arange(N), N - 1 - np.arange(N))
    lo = np.maximum(qI - r[:, None], qb - params.R2)
    hi = np.minimum(qI + r[:, None], qb + params.R2)
    return lo, hi


def global_optimum(params: Params, ue, incumbents=(), gap: float = 0.005,
                   max_nodes: int = 20000, time_limit: float = 600.0,
                   search_iterations: int = 8, search_every: int = 4,
                   batch_size: int = 32, slot_tol: float = 2e-3) -> SmallResult:
    """Branch and bound to a certified relative gap ``gap`` on a small instance.

    Parameters
    ----------
    params : Params
        A small setting (N of a few slots, K of 1 or 2).
    ue : (K, 2) array, m
    incumbents : iterable of (label, Design)
        Feasible designs to start from (e.g. BCD's results); infeasible ones
        are ignored.
    gap : float
        Stop when ``upper <= lower (1 + gap)``.
    max_nodes, time_limit
        Limits (nodes bounded, seconds); the bound returned is valid whenever
        the search stops.
    """
    t0 = time.perf_counter()
    ue = np.asarray(ue, dtype=float)
    B = _Bounder(params, ue)
    best_d, best, source = hover_design(params), -np.inf, "hover"
    cands = [("hover", hover_design(params))] + list(incumbents)
    for label, d in cands:
        if d is not None and check_constraints(d, params).feasible:
            m = evaluate(d, params, ue).msee
            if m > best:
                best, best_d, source = m, d, label
    heap, history = [], []
    nodes = 0
    pruned = -np.inf    # the largest bound of a node set aside (its bound stays in the answer)
    tick = itertools.count()
    budget = lambda pr: pr.budget_value(params)  # noqa: E731

    def rates(items):
        """Certified rate bounds of nodes ``(lo, hi, sched, prices)``, in one batch."""
        lo = np.concatenate([it[0] for it in items])
        hi = np.concatenate([it[1] for it in items])
        sch = np.concatenate([it[2] for it in items])
        w = np.concatenate([it[3].w[it[2]] for it in items])
        nu = np.concatenate([[it[3].slot(k) for k in it[2]] for it in items])
        v = box_slot_values(lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1], ue[sch], w, nu, params,
                            pieces=2, tol=slot_tol).reshape(len(items), params.N)
        return np.maximum(v, 0.0).mean(axis=1) + np.array([budget(it[3]) for it in items])

    def bound_all(children):
        """Bound nodes ``(lo, hi, sched, prices, depth)``: ``(UB, node)`` for those that survive."""
        nonlocal nodes
        nodes += len(children)
        live = []
        for lo, hi, sched, pr, depth in children:
            boxes = _propagate(lo, hi, params)
            if boxes is not None and _feasible(*boxes, params):
                live.append([boxes[0], boxes[1], sched, pr, depth, _power_floor(*boxes, params)])
        if not live:
            return []
        ub = mbit_per_joule(rates(live), np.array([it[5] for it in live]), params)
        redo = [i for i, it in enumerate(live)
                if ub[i] > best * (1 + gap) and it[4] % search_every == 0]
        if redo:
            for i in redo:
                live[i][3] = B.search(live[i][0], live[i][1], live[i][2], live[i][3],
                                      search_iterations)
            ub2 = mbit_per_joule(rates([live[i] for i in redo]),
                                 np.array([live[i][5] for i in redo]), params)
            ub[redo] = np.minimum(ub[redo], ub2)
        return [(float(u), it[:5]) for u, it in zip(ub, live)]

    def primal(lo, hi, sched, pr):
        nonlocal best, best_d, source
        q = 0.5 * (lo + hi)
        _, pw = B.slot_values(lo, hi, sched, pr, False)
        d = solve_powers(params, ue, q, sched, pw)
        if d is not None:
            m = evaluate(d, params, ue).msee
            if m > best:
                best, best_d, source = m, d, "search"

    lo0, hi0 = _root_boxes(params)
    start = Prices(np.full(params.K, 1.0 / params.K), np.full(params.K, 0.5), 0.5, 0.05)
    for u, it in bound_all([(lo0, hi0, sch, start, 0) for sch in schedules(params.K, params.N)]):
        heapq.heappush(heap, (-u, next(tick), *it))
    if not heap:
        raise ValueError("no schedule and path can meet C12 to C14 in this setting")
    while heap:
        upper = -heap[0][0]
        if upper <= best * (1 + gap) or nodes >= max_nodes or \
                time.perf_counter() - t0 > time_limit:
            break
        batch = [heapq.heappop(heap) for _ in range(min(batch_size, len(heap)))]
        children = []
        for i, (neg, _, lo, hi, sched, pr, depth) in enumerate(batch):
            if -neg <= best * (1 + gap):
                pruned = max(pruned, -neg)
                continue
            if i == 0 or depth % search_every == 0:
                primal(lo, hi, sched, pr)
            n = int(np.argmax((hi - lo).max(axis=1)))
            c = int(np.argmax(hi[n] - lo[n]))
            mid = 0.5 * (lo[n, c] + hi[n, c])
            for side in (0, 1):
                lo2, hi2 = lo.copy(), hi.copy()
                (hi2 if side == 0 else lo2)[n, c] = mid
                children.append((lo2, hi2, sched, pr, depth + 1))
        for u, it in bound_all(children):
            if u > best * (1 + gap):
                heapq.heappush(heap, (-u, next(tick), *it))
            else:
                pruned = max(pruned, u)
        history.append((nodes, best, upper))
    upper = max(best, pruned, -heap[0][0] if heap else -np.inf)
    return SmallResult(best_d, best, upper, nodes, time.perf_counter() - t0,
                       upper <= best * (1 + gap), source, history)


def small_instance(K: int, N: int, drop="paper", c3_mode: str = "per-user",
                   dt: float = 1.0) -> tuple[Params, np.ndarray]:
    """A small setting: Table 1 with ``K`` users, ``N`` slots of ``dt`` s, and its users.

    ``drop="paper"`` takes the paper's UE1 (``K = 1``) or UE1 and UE5
    (``K = 2``) of the five-user drop; an integer is the seed of
    :func:`thzuur_lib.geometry.random_drop`.
    """
    from ..geometry import paper_drop, random_drop
    if K not in (1, 2):
        raise ValueError(f"small instances have K = 1 or 2 users, got {K}")
    p = Params().replace(K=K, T=float(N) * dt, dt=dt, c3_mode=c3_mode)
    if drop == "paper":
        ue = paper_drop(Params())[[0] if K == 1 else [0, 4]]
    else:
        ue = random_drop(p, int(drop))
    return p, ue


def solve_small_instance(params: Params, ue, gap: float = 0.01, time_limit: float = 600.0,
                         schemes=("msee-seq", "msee-mi")) -> dict:
    """BCD from the hovering start, then :func:`global_optimum` with BCD's designs as incumbents.

    Returns a JSON-ready row: each scheme's exact MSEE, the optimum's lower and
    upper value (Mbit/J), the gap, whether it closed, nodes and wall time (s).
    """
    import warnings

    from ..schemes import run_scheme
    runs = {}
    t0 = time.perf_counter()
    for s in schemes:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = run_scheme(s, params, ue, start=hover_design(params))
        if not r.report.feasible:
            raise RuntimeError(f"{s} returned an infeasible design: {r.report.failed()}")
        runs[s] = r
    t_bcd = time.perf_counter() - t0
    res = global_optimum(params, ue, [(f"bcd:{s}", r.design) for s, r in runs.items()],
                         gap=gap, time_limit=time_limit)
    return {"K": params.K, "N": params.N, "dt": params.dt, "c3_mode": params.c3_mode,
            "bcd": {s: r.metrics.msee for s, r in runs.items()}, "lower": res.lower,
            "upper": res.upper, "gap": res.gap, "closed": res.closed, "source": res.source,
            "nodes": res.nodes, "bcd_s": t_bcd, "search_s": res.wall_s,
            "design": res.design.to_dict()}
