"""Block (P1), step 4: from a relaxed schedule back to a binary design.

The penalty SCA of :mod:`~thzuur_lib.subproblems.p1_schedule_power` returns
time shares ``zt`` and energies ``pt = p_k zt``; these functions turn them
into binary schedules and powers that satisfy C1 to C4 (rounding to the
nearest integer, errata item 7, and by the largest share; then a repair).
"""
from __future__ import annotations

import numpy as np

from ..constraints import c3_average
from ..design import Design
from ..params import Params

__all__ = ["ZT_FLOOR", "round_schedule", "recover_power", "repair_schedule",
           "round_schedule_argmax", "binary_candidates"]

#: Floor on time shares: ``p_k = pt / zt`` only where ``zt`` exceeds it; the
#: expansion point ``zt0`` of f1_ub is floored at it too (its gradient is 0/0 at 0).
ZT_FLOOR = 1e-6


def round_schedule(zt: np.ndarray) -> np.ndarray:
    """Round a relaxed schedule to the nearest integer, ``floor(zt + 0.5)``.

    ``zt`` is clipped to ``[0, 1]`` first.  Ties at 0.5 round up, so a slot
    with two users at 0.5 gets two ones; :func:`repair_schedule` fixes that.
    (The paper writes the bracket of its Notation as a ceiling, errata
    item 7; with ``+ 0.5`` only the floor means "round to nearest".)

    Parameters
    ----------
    zt : (N, K) array

    Returns
    -------
    (N, K) array of 0.0 / 1.0
    """
    z = np.clip(np.asarray(zt, dtype=float), 0.0, 1.0)
    return np.floor(z + 0.5)


def recover_power(zt: np.ndarray, pt: np.ndarray, eps: float = ZT_FLOOR) -> np.ndarray:
    """``p_k = pt / zt`` (W), 0 where ``zt <= eps``."""
    zt = np.asarray(zt, dtype=float)
    pt = np.asarray(pt, dtype=float)
    out = np.zeros_like(pt)
    m = zt > eps
    out[m] = pt[m] / zt[m]
    return out


def repair_schedule(zeta: np.ndarray, zt: np.ndarray, pk: np.ndarray,
                    params: Params) -> tuple[np.ndarray, np.ndarray, dict]:
    """Make a rounded schedule and its powers satisfy C1 to C4.

    Steps, in order:

    1. **C1.** ``zeta`` is forced to {0, 1} (values >= 0.5 become 1).
    2. **C2.** In a slot with more than one 1 (possible only through ties at
       0.5), keep the user with the largest relaxed ``zt`` (the first such
       user on exact ties) and set the others to 0.
    3. **Power off where unscheduled.** ``p_k = 0`` where ``zeta = 0``.
    4. **C4.** Clip ``p_k`` to ``[0, p_k^max]``.
    5. **C3.** If ``(1/N) sum_n sum_k zeta p_k > p_k^ave`` (rounding a share
       of 0.6 up to 1 raises the energy the user spends), scale all
       ``p_k`` down by ``p_k^ave / average`` (a hair below, so the checker's
       tolerance is not needed).

    Parameters
    ----------
    zeta : (N, K) array
        Rounded schedule (from :func:`round_schedule`).
    zt : (N, K) array
        Relaxed schedule, used to break C2 ties.
    pk : (N, K) array, W
        Recovered powers ``pt / zt``.
    params : Params

    Returns
    -------
    zeta : (N, K) array
    pk : (N, K) array, W
    info : dict
        ``c2_slots`` (slots where users were dropped), ``powered_off``
        (entries with ``p_k > 0`` set to 0), ``clipped`` (entries clipped to
        ``[0, p_k^max]``), ``c3_scale`` (factor applied to all powers, 1.0
        when C3 held), ``slots_changed`` (slots whose schedule or powers the
        repair changed).
    """
    z = (np.asarray(zeta, dtype=float) >= 0.5).astype(float)
    zt = np.asarray(zt, dtype=float)
    p = np.array(pk, dtype=float, copy=True)
    p0 = p.copy()
    z_in = z.copy()
    N = z.shape[0]
    # C2: at most one user per slot
    many = np.where(z.sum(axis=1) > 1)[0]
    for n in many:  # only tie slots, typically none
        cand = np.where(z[n] > 0)[0]
        keep = cand[np.argmax(zt[n, cand])]
        z[n] = 0.0
        z[n, keep] = 1.0
    # powers off where unscheduled
    tiny = 1e-6 * params.pk_max        # below this a power change is numerical noise
    off = (z == 0) & (np.abs(p) > tiny)
    p[z == 0] = 0.0
    # C4
    clipped = (p < 0) | (p > params.pk_max)
    p = np.clip(p, 0.0, params.pk_max)
    # C3
    ave = np.max(c3_average(z, p, params))  # shared budget, or the worst user's
    scale = 1.0
    if ave > params.pk_ave:
        scale = params.pk_ave / ave * (1.0 - 1e-12)
        p = p * scale
    changed = np.any((z != z_in) | (np.abs(p - p0) > tiny), axis=1)
    info = {"c2_slots": int(len(many)), "powered_off": int(off.sum()),
            "clipped": int(clipped.sum()), "c3_scale": float(scale),
            "slots_changed": int(changed.sum()), "slots": int(N)}
    return z, p, info


def round_schedule_argmax(zt: np.ndarray, floor: float = 0.05) -> np.ndarray:
    """Give each slot to the user with the largest relaxed share (if at least ``floor``).

    A second rounding of a relaxed schedule, used beside :func:`round_schedule`:
    where the relaxation time-shares a slot between two users at about 0.5
    each, rounding to the nearest integer gives the slot to both (and the
    repair to one) or, below 0.5, to nobody, which wastes the slot; the
    argmax keeps every slot that the relaxation uses.

    Parameters
    ----------
    zt : (N, K) array
    floor : float
        Slots whose largest share is below this stay empty.

    Returns
    -------
    (N, K) array of 0.0 / 1.0, at most one 1 per row (C1, C2).
    """
    z = np.clip(np.asarray(zt, dtype=float), 0.0, 1.0)
    out = np.zeros_like(z)
    rows = np.where(z.max(axis=1) >= floor)[0]
    out[rows, np.argmax(z[rows], axis=1)] = 1.0
    return out


def binary_candidates(design: Design, zt: np.ndarray, pt: np.ndarray, params: Params):
    """The binary designs made from a relaxed iterate, each with its repair info.

    1. nearest rounding (:func:`round_schedule`) with ``p_k = pt / zt``;
    2. argmax rounding (:func:`round_schedule_argmax`) with ``p_k = pt``: the
       energy the relaxation gave the user in the slot, spread over the whole
       slot (so C3 holds as in the relaxation, and by the concavity of the
       rate in the power the slot carries at least as many bits).
    Both go through :func:`repair_schedule`.
    """
    out = []
    pk = recover_power(zt, pt)
    zeta = round_schedule(zt)
    rounded = int(np.sum(np.abs(zeta - np.clip(zt, 0, 1)) > 1e-6))
    z1, p1_, rep = repair_schedule(zeta, zt, pk, params)
    rep.update(rounded_entries=rounded, rounding="nearest")
    out.append((design.with_(zeta=z1, pk=p1_), rep))
    zeta = round_schedule_argmax(zt)
    if not np.array_equal(zeta, z1):
        z2, p2_, rep = repair_schedule(zeta, zt, np.where(zeta > 0, pt, 0.0), params)
        rep.update(rounded_entries=int(np.sum(np.abs(zeta - np.clip(zt, 0, 1)) > 1e-6)),
                   rounding="argmax")
        out.append((design.with_(zeta=z2, pk=p2_), rep))
    return out
