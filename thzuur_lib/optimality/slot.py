"""The best a single slot can do: the per-slot power problem, bounded rigorously.

In one slot the UAV sits at a point with normalised gains ``g`` (to the served
user) and ``G`` (to the BS), both in 1/W.  With ``A = p_k g``, ``U = p_u G``
and ``J = p_b G`` the secrecy rate of Section II-C is

    s = 1/2 [log2 R]^+,   R = ((A+1)(U+1) + J)(J+1) / ((U+J+A+1)(A+J+1)),

so the slot's *priced* value, for a weight ``w >= 0`` of the served user and
prices ``nu = (nu_k, nu_u, nu_b) >= 0`` (W^-1, in the rate's unit) of the three
powers, is

    F(g, G) = max over 0 <= p <= p^max of  w s - nu_k p_k - nu_u p_u - nu_b p_b.

:func:`slot_value` computes an upper bound on ``F`` (and a feasible power
triple that reaches a lower bound) for many slots at once, by a batched
branch-and-bound over the power box.  Five bounds are computed on every box
(each valid on the whole box), and the smallest kept:

* the *monotone* bound: ``ln R`` is ``ln N1 + ln(J+1) - ln D1 - ln E1`` with
  ``N1 = (A+1)(U+1)+J``, ``D1 = U+J+A+1``, ``E1 = A+J+1``, each increasing in
  every power, so the box's upper corner bounds the positive terms and its lower
  corner the negative ones;
* two one-sided bounds: no eavesdropping, ``ln R <= ln(1 + A U / (A + U + 1))``,
  and little jamming, ``ln R <= ln((U+1)/(U+A+1)) + ln((J+1)(A+1)/(A+J+1))``
  (``d ln R / dJ <= 1/(J+1) - 1/(A+J+1)`` integrated from ``J = 0``);
* the *mean-value* bound ``phi(c) + sum_i max(G_i^hi (hi_i - c_i), G_i^lo (lo_i - c_i))``
  with interval bounds ``[G_i^lo, G_i^hi]`` of the gradient over the box, each
  gradient term being monotone in each power; ``c`` is the box's corner in the
  direction of every gradient component of known sign, its centre otherwise;
* the *second-order* bound (:func:`_taylor_bound`): the exact gradient at the
  box's centre and a Gershgorin bound on the largest eigenvalue of an interval
  Hessian over the box.

All are valid on the whole box, so the maximum over the surviving boxes (and
over the pruned ones, whose bounds are recorded) is a certified upper bound.
A relative margin of ``1e-9`` (:data:`SAFETY`) is added for floating-point
rounding, which is many orders of magnitude smaller; the arithmetic itself is
ordinary floating point, not outward-rounded interval arithmetic.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import Params

__all__ = ["SlotValues", "slot_value", "estimate_slot_value", "slot_objective", "log_ratio",
           "log_ratio_grad", "SAFETY"]

LN2 = float(np.log(2.0))
#: Relative (and absolute, in the rate's unit) margin added to every upper bound.
SAFETY = 1e-9


def log_ratio(A, U, J):
    """``ln R(A, U, J)``: 2 ln 2 times the per-slot secrecy rate before its ``(.)^+``.

    Parameters
    ----------
    A, U, J : arrays
        ``p_k g_ku``, ``p_u g_bu`` and ``p_b g_bu`` (dimensionless SNRs).
    """
    A = np.asarray(A, dtype=float)
    U = np.asarray(U, dtype=float)
    J = np.asarray(J, dtype=float)
    return (np.log((A + 1.0) * (U + 1.0) + J) + np.log1p(J)
            - np.log(U + J + A + 1.0) - np.log1p(A + J))


def log_ratio_grad(A, U, J) -> np.ndarray:
    """Gradient of :func:`log_ratio` with respect to ``(A, U, J)``, shape ``(..., 3)``.

    In forms without cancellation, with ``s = A + J + 1``, ``N1 = (A+1)(U+1) + J``,
    ``D1 = A + U + J + 1``: ``d/dA = (U J (U + s) - s (U (A+1) + s)) / (N1 D1 s)``,
    ``d/dU = A s / (N1 D1)``, ``d/dJ = A (s^2 + U (A+1)(s + U) - U s J) / ((J+1) s N1 D1)``.
    """
    A, U, J = (np.asarray(x, dtype=float) for x in (A, U, J))
    s = A + J + 1.0
    N1 = (A + 1.0) * (U + 1.0) + J
    D1 = A + U + J + 1.0
    dA = (U * J * (U + s) - s * (U * (A + 1.0) + s)) / (N1 * D1 * s)
    dU = A * s / (N1 * D1)
    dJ = A * (s * s + U * (A + 1.0) * (s + U) - U * s * J) / ((J + 1.0) * s * N1 * D1)
    return np.stack([dA, dU, dJ], axis=-1)


def slot_objective(p, g, G, w, nu):
    """The priced slot value ``w/2 log2 R - nu . p`` at powers ``p`` ((M, 3), W)."""
    p = np.asarray(p, dtype=float)
    A, U, J = p[:, 0] * g, p[:, 1] * G, p[:, 2] * G
    return (np.asarray(w, dtype=float) / (2 * LN2) * log_ratio(A, U, J)
            - (np.asarray(nu, dtype=float) * p).sum(axis=1))


@dataclass(frozen=True)
class SlotValues:
    """Bounds on the priced slot value ``F`` of many slots.

    Attributes
    ----------
    upper : (M,) array
        Certified upper bounds on ``F`` (the ``(.)^+`` included: ``upper >= 0``).
    lower : (M,) array
        ``F`` reached by ``powers`` (``>= 0``; 0 means "serve nobody").
    powers : (M, 3) array, W
        ``(p_k, p_u, p_b)`` that reach ``lower`` (zeros when ``lower`` is 0).
    boxes : int
        Boxes examined in total (a cost measure).
    """

    upper: np.ndarray
    lower: np.ndarray
    powers: np.ndarray
    boxes: int


def _ratio(num_lo, num_hi, den_lo, den_hi):
    """The interval of ``num / den`` for ``num`` in ``[num_lo, num_hi]``, ``den`` in ``[den_lo, den_hi] > 0``."""
    lo = np.where(num_lo >= 0, num_lo / den_hi, num_lo / den_lo)
    hi = np.where(num_hi >= 0, num_hi / den_lo, num_hi / den_hi)
    return lo, hi


def _box_bounds(lo, hi, g, G, c0, nu):
    """Upper bounds and evaluation points for boxes ``[lo, hi]`` (B, 3) of powers (W)."""
    Al, Ul, Jl = lo[:, 0] * g, lo[:, 1] * G, lo[:, 2] * G
    Ah, Uh, Jh = hi[:, 0] * g, hi[:, 1] * G, hi[:, 2] * G
    # monotone bound: positive terms at the upper corner, negative at the lower one
    ub_mono = c0 * (np.log((Ah + 1) * (Uh + 1) + Jh) + np.log1p(Jh)
                    - np.log(Ul + Jl + Al + 1) - np.log1p(Al + Jl))
    # no eavesdropping at all: ln R <= ln(1 + SNR_b) <= ln(1 + A U / (A + U + 1))
    ub_bs = c0 * np.log1p(Ah * Uh / (Ah + Uh + 1))
    # little jamming: d ln R / dJ <= 1/(J+1) - 1/(A+J+1), and ln R(J=0) = ln((U+1)/(U+A+1))
    ub_jam = c0 * (np.log((Uh + 1) / (Uh + Al + 1)) + np.log((Jh + 1) * (Ah + 1) / (Ah + Jh + 1)))
    ub_mono = np.minimum(np.minimum(ub_mono, ub_bs), ub_jam) - (nu * lo).sum(axis=1)
    # interval gradient of ln R, in forms with little cancellation (s = A + J + 1):
    #   d/dA = (Q+ - Q-) / (N1 D1 s),   Q+ = U J (U + s),  Q- = s (U (A+1) + s)
    #   d/dU = A s / (N1 D1)
    #   d/dJ = A (P+ - P-) / ((J+1) s N1 D1),  P+ = s^2 + U (A+1) (s + U),  P- = U s J
    # every named factor is increasing in each SNR
    sl, sh = Al + Jl + 1, Ah + Jh + 1
    N1l, N1h = (Al + 1) * (Ul + 1) + Jl, (Ah + 1) * (Uh + 1) + Jh
    D1l, D1h = Ul + Jl + Al + 1, Uh + Jh + Ah + 1
    qa = _ratio(Ul * Jl * (Ul + sl) - sh * (Uh * (Ah + 1) + sh),
                Uh * Jh * (Uh + sh) - sl * (Ul * (Al + 1) + sl), N1l * D1l * sl, N1h * D1h * sh)
    qu = (Al * sl / (N1h * D1h), Ah * sh / (N1l * D1l))
    qj = _ratio(Al * (sl * sl + Ul * (Al + 1) * (sl + Ul)) - Ah * Uh * sh * Jh,
                Ah * (sh * sh + Uh * (Ah + 1) * (sh + Uh)) - Al * Ul * sl * Jl,
                (Jl + 1) * sl * N1l * D1l, (Jh + 1) * sh * N1h * D1h)
    # the same derivatives as sums of monotone terms (bounded on large boxes)
    t1 = (1 / ((Ah + 1) + Jh / (Ul + 1)), 1 / ((Al + 1) + Jl / (Uh + 1)))   # (U+1)/N1
    t2 = (1 / D1h, 1 / D1l)
    t3 = (1 / sh, 1 / sl)
    t4 = (1 / ((Uh + 1) + Jh / (Al + 1)), 1 / ((Ul + 1) + Jl / (Ah + 1)))  # (A+1)/N1
    t5 = (1 / N1h, 1 / N1l)
    t6 = (1 / (Jh + 1), 1 / (Jl + 1))
    qa = (np.maximum(qa[0], t1[0] - t2[1] - t3[1]), np.minimum(qa[1], t1[1] - t2[0] - t3[0]))
    qu = (np.maximum(qu[0], t4[0] - t2[1]), np.minimum(qu[1], t4[1] - t2[0]))
    qj = (np.maximum(qj[0], t5[0] + t6[0] - t2[1] - t3[1]),
          np.minimum(qj[1], t5[1] + t6[1] - t2[0] - t3[0]))
    glo = c0[:, None] * np.stack([g * qa[0], G * qu[0], G * qj[0]], axis=1) - nu
    ghi = c0[:, None] * np.stack([g * qa[1], G * qu[1], G * qj[1]], axis=1) - nu
    # monotonicity: where a derivative has one sign on the box, its supremum is on that face
    lo = np.where(glo > 0, hi, lo)
    hi = np.where(ghi < 0, lo, hi)
    c = np.where(glo >= 0, hi, np.where(ghi <= 0, lo, 0.5 * (lo + hi)))
    val = c0 * log_ratio(c[:, 0] * g, c[:, 1] * G, c[:, 2] * G) - (nu * c).sum(axis=1)
    ub_mvf = val + np.maximum(ghi * (hi - c), glo * (lo - c)).sum(axis=1)
    ub_tay, mid, val_mid, rows = _taylor_bound(lo, hi, g, G, c0, nu, (t1, t2, t3, t4, t5, t6))
    width = (ghi - glo) * (hi - lo) + rows
    better = val_mid > val
    c = np.where(better[:, None], mid, c)
    val = np.where(better, val_mid, val)
    return np.minimum(np.minimum(ub_mono, ub_mvf), ub_tay), c, val, width, lo, hi


def _prod(a, b):
    """Interval product of two positive intervals ``a = (lo, hi)``, ``b = (lo, hi)``."""
    return a[0] * b[0], a[1] * b[1]


def _taylor_bound(lo, hi, g, G, c0, nu, t):
    """Second-order bound: exact gradient at the box centre, interval Hessian over the box.

    In box coordinates ``y = (p - c) / (hi - lo)`` in ``[-1/2, 1/2]^3``,
    ``phi(p) <= phi(c) + a . y + Lam |y|^2 / 2`` with ``a`` the gradient at
    ``c`` and ``Lam`` a Gershgorin bound on the largest eigenvalue of the
    Hessian over the box (its entries are sums of products of the monotone
    terms ``t1 .. t6``); the right side is maximised coordinate by coordinate.
    """
    t1, t2, t3, t4, t5, t6 = t
    sq = lambda x: _prod(x, x)  # noqa: E731
    # Hessian of ln R in (A, U, J): H_AA = -t1^2 + t2^2 + t3^2, H_UU = -t4^2 + t2^2,
    # H_JJ = -t5^2 - t6^2 + t2^2 + t3^2, H_AU = t5 - t1 t4 + t2^2,
    # H_AJ = -t1 t5 + t2^2 + t3^2, H_UJ = -t4 t5 + t2^2
    t22, t33 = sq(t2), sq(t3)
    pos = {"AA": (t22, t33), "UU": (t22,), "JJ": (t22, t33), "AU": (t5, t22), "AJ": (t22, t33),
           "UJ": (t22,)}
    neg = {"AA": (sq(t1),), "UU": (sq(t4),), "JJ": (sq(t5), sq(t6)), "AU": (_prod(t1, t4),),
           "AJ": (_prod(t1, t5),), "UJ": (_prod(t4, t5),)}

    def entry(k):
        lo_ = sum(x[0] for x in pos[k]) - sum(x[1] for x in neg[k])
        hi_ = sum(x[1] for x in pos[k]) - sum(x[0] for x in neg[k])
        return lo_, hi_
    H = {k: entry(k) for k in pos}
    sc = np.stack([g, G, G], axis=1) * (hi - lo)          # dp/dy times dSNR/dp
    names = [["AA", "AU", "AJ"], ["AU", "UU", "UJ"], ["AJ", "UJ", "JJ"]]
    rows = np.empty((len(lo), 3))
    for i in range(3):
        row = c0 * sc[:, i] * sc[:, i] * H[names[i][i]][1]
        for j in range(3):
            if j != i:
                e = H[names[i][j]]
                row = row + c0 * sc[:, i] * sc[:, j] * np.maximum(np.abs(e[0]), np.abs(e[1]))
        rows[:, i] = row
    lam = rows.max(axis=1)
    mid = 0.5 * (lo + hi)
    A, U, J = mid[:, 0] * g, mid[:, 1] * G, mid[:, 2] * G
    val = c0 * log_ratio(A, U, J) - (nu * mid).sum(axis=1)
    a = (c0[:, None] * log_ratio_grad(A, U, J) * np.stack([g, G, G], axis=1) - nu) * (hi - lo)
    lam_ = lam[:, None]
    convex = 0.5 * np.abs(a) + lam_ / 8.0
    d = np.clip(np.where(lam_ < 0, -a / np.where(lam_ < 0, lam_, -1.0), np.sign(a) * 0.5),
                -0.5, 0.5)
    concave = a * d + 0.5 * lam_ * d * d
    gain = np.where(lam_ > 0, convex, concave).sum(axis=1)
    return val + gain, mid, val, np.maximum(rows, 0.0)


def slot_value(g, G, w, nu, params: Params, tol: float = 1e-4, max_iter: int = 200,
               boxes_per_slot: int = 4000, init_split: int = 4,
               warm_start: bool = True, chunk: int = 2048) -> SlotValues:
    """Certified bounds on the priced slot value ``F`` for ``M`` slots at once.

    Parameters
    ----------
    g, G : (M,) arrays, 1/W
        Normalised gains to the served user (``g_ku``) and to the BS (``g_bu``).
    w : float or (M,) array
        Weight of the served user's secrecy rate (bps/Hz counted ``w`` times).
    nu : (3,) or (M, 3) array
        Prices ``(nu_k, nu_u, nu_b)`` of the user, relay and jamming power,
        in the rate's unit per W (``>= 0``).
    params : Params
        For the peak powers ``p_k^max``, ``p_u^max``, ``p_b^max`` (W).
    tol : float
        The branch-and-bound stops for a slot when its upper and lower bound
        differ by at most ``tol`` (absolute, in the rate's unit times ``w``).
    warm_start : bool
        Start from :func:`estimate_slot_value`'s powers as the incumbent
        (prunes more boxes early; the bound does not depend on it).
    boxes_per_slot, max_iter : int
        Work limits: when the live boxes exceed ``boxes_per_slot`` per slot or
        the iterations run out, the surviving boxes' bounds are returned (still
        valid, looser than ``tol``).
    chunk : int
        Slots solved together (memory).

    Returns
    -------
    SlotValues
        ``upper`` is valid whatever ``tol`` (a looser ``tol`` gives a looser bound).
    """
    g = np.atleast_1d(np.asarray(g, dtype=float))
    G = np.broadcast_to(np.asarray(G, dtype=float), g.shape).copy()
    M = g.size
    w = np.broadcast_to(np.asarray(w, dtype=float), (M,)).copy()
    nu = np.broadcast_to(np.asarray(nu, dtype=float), (M, 3)).copy()
    if np.any(nu < 0) or np.any(w < 0) or np.any(g <= 0) or np.any(G <= 0):
        raise ValueError("slot_value needs w >= 0, prices nu >= 0 and gains g, G > 0")
    if M > chunk:
        parts = [slot_value(g[i:i + chunk], G[i:i + chunk], w[i:i + chunk], nu[i:i + chunk],
                            params, tol, max_iter, boxes_per_slot, init_split, warm_start, chunk)
                 for i in range(0, M, chunk)]
        return SlotValues(np.concatenate([q.upper for q in parts]),
                          np.concatenate([q.lower for q in parts]),
                          np.concatenate([q.powers for q in parts]), sum(q.boxes for q in parts))
    max_boxes = boxes_per_slot * M
    pmax = np.array([params.pk_max, params.pu_max, params.pb_max], dtype=float)
    c0 = w / (2 * LN2)
    best = np.zeros(M)              # serving nobody (or p = 0) gives 0
    best_p = np.zeros((M, 3))
    if warm_start:
        best, best_p = estimate_slot_value(g, G, w, nu, params, points=5, rounds=3)
    pruned = np.zeros(M)            # largest bound of a box set aside (>= 0 by the (.)^+)
    # a first partition: geometric pieces near zero power, where the SNRs vary most
    edges = np.concatenate([[0.0], 2.0 ** np.arange(-init_split, 0), [1.0]])
    cells = np.stack(np.meshgrid(*(np.arange(len(edges) - 1),) * 3, indexing="ij"),
                     -1).reshape(-1, 3)
    owner = np.repeat(np.arange(M), len(cells))
    lo = np.tile(edges[cells] * pmax, (M, 1))
    hi = np.tile(edges[cells + 1] * pmax, (M, 1))
    examined = 0
    for _ in range(max_iter):
        if owner.size == 0:
            break
        ub, c, val, width, lo, hi = _box_bounds(lo, hi, g[owner], G[owner], c0[owner], nu[owner])
        ub = ub + SAFETY * (np.abs(ub) + c0[owner])
        examined += owner.size
        # best feasible point per slot
        order = np.argsort(val)
        np.maximum.at(best, owner, val)
        hit = val[order] >= best[owner[order]]
        best_p[owner[order][hit]] = c[order][hit]
        # prune the boxes that cannot beat the incumbent by more than tol
        keep = ub > best[owner] + tol
        np.maximum.at(pruned, owner[~keep], ub[~keep])
        owner, lo, hi, width = owner[keep], lo[keep], hi[keep], width[keep]
        if owner.size == 0:
            break
        if 2 * owner.size > max_boxes:  # stop refining; the surviving bounds stay valid
            np.maximum.at(pruned, owner, ub[keep])
            owner = owner[:0]
            break
        # split every surviving box in two along its most influential side
        d = np.argmax(width, axis=1)
        mid = 0.5 * (lo[np.arange(owner.size), d] + hi[np.arange(owner.size), d])
        hi1 = hi.copy()
        hi1[np.arange(owner.size), d] = mid
        lo2 = lo.copy()
        lo2[np.arange(owner.size), d] = mid
        owner = np.concatenate([owner, owner])
        lo = np.concatenate([lo, lo2])
        hi = np.concatenate([hi1, hi])
    if owner.size:  # iterations exhausted: the remaining boxes' bounds count
        ub, *_ = _box_bounds(lo, hi, g[owner], G[owner], c0[owner], nu[owner])
        np.maximum.at(pruned, owner, ub + SAFETY * (np.abs(ub) + c0[owner]))
    upper = np.maximum(np.maximum(pruned, best), 0.0)
    best_p[best <= 0] = 0.0
    return SlotValues(upper=upper, lower=np.maximum(best, 0.0), powers=best_p, boxes=examined)


def estimate_slot_value(g, G, w, nu, params: Params, points: int = 7,
                        rounds: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """A fast estimate (from below) of the priced slot value ``F``, by grid refinement.

    Not a bound: used to search for good prices, whose bound is then
    certified by :func:`slot_value`.  Parameters as :func:`slot_value`.

    Returns
    -------
    value : (M,) array
        ``F`` reached by ``powers`` (``>= 0``).
    powers : (M, 3) array, W
    """
    g = np.atleast_1d(np.asarray(g, dtype=float))
    M = g.size
    G = np.broadcast_to(np.asarray(G, dtype=float), (M,))
    w = np.broadcast_to(np.asarray(w, dtype=float), (M,))
    nu = np.broadcast_to(np.asarray(nu, dtype=float), (M, 3))
    pmax = np.array([params.pk_max, params.pu_max, params.pb_max], dtype=float)
    lo = np.zeros((M, 3))
    hi = np.tile(pmax, (M, 1))
    t = np.linspace(0.0, 1.0, points)
    c0 = (w / (2 * LN2))[:, None, None, None]
    best = np.zeros(M)
    arg = np.zeros((M, 3))
    for _ in range(rounds):
        axes = [lo[:, i, None] + (hi[:, i] - lo[:, i])[:, None] * t for i in range(3)]
        pk, pu, pb = axes[0][:, :, None, None], axes[1][:, None, :, None], axes[2][:, None, None, :]
        val = (c0 * log_ratio(pk * g[:, None, None, None], pu * G[:, None, None, None],
                              pb * G[:, None, None, None])
               - nu[:, 0, None, None, None] * pk - nu[:, 1, None, None, None] * pu
               - nu[:, 2, None, None, None] * pb).reshape(M, -1)
        i = np.argmax(val, axis=1)
        best = val[np.arange(M), i]
        idx = np.unravel_index(i, (points,) * 3)
        arg = np.stack([axes[d][np.arange(M), idx[d]] for d in range(3)], axis=1)
        step = (hi - lo) / (points - 1)
        lo = np.maximum(arg - step, 0.0)
        hi = np.minimum(arg + step, pmax)
    arg[best <= 0] = 0.0
    return np.maximum(best, 0.0), arg
