"""The numbers behind the results chapter's explanations, computed from the runs.

The verdicts of :mod:`~thzuur_lib.reproduce.claims` say *whether* a claim of
Section IV holds; the chapter also says *why* a curve looks as it does, and
every such sentence quotes a number from here, so that it changes with the
data:

* :func:`turning_points`: where a curve turns, beyond the noise (Figs. 4 and 8);
* :func:`velocity_changes`: how hard a design accelerates against C13 (Fig. 3);
* :func:`path_loops`: how far a path flies and how often it turns (Fig. 3, T = 20 s);
* :func:`serving_distance`: how far the relay is from each user while it serves
  it (why the initial design scores lower on random drops than on the paper's);
* :func:`budget_steps`: whether a design of a smaller budget is also feasible for
  the next larger one, and what it scores there (Fig. 9).

Units: m, s, m/s, W, Mbit/J.
"""
from __future__ import annotations

import numpy as np

from ..constraints import check_constraints
from ..metrics import evaluate
from . import results as rs
from .verdicts import NOISE

__all__ = ["turning_points", "velocity_changes", "path_loops", "serving_distance",
           "budget_steps"]


def turning_points(ys, noise: float = NOISE) -> list:
    """The turns of a curve: ``[(index, value), ...]``, its first point, every point where
    it changes direction by more than ``noise`` (relative), and its last point.

    A step smaller than ``noise`` of the current value does not count as a move.
    """
    ys = [float(y) for y in ys]
    if not ys:
        return []
    out, ref, direction = [(0, ys[0])], 0, 0  # ref: the last extreme
    for i in range(1, len(ys)):
        d = ys[i] - ys[ref]
        beyond = abs(d) > noise * max(abs(ys[ref]), 1e-12)
        if direction == 0:
            if beyond:
                direction, ref = (1 if d > 0 else -1), i
        elif d * direction > 0:
            ref = i                          # further the same way: a new extreme
        elif beyond:
            out.append((ref, ys[ref]))       # back by more than the noise: a turn
            direction, ref = -direction, i
    if out[-1][0] != len(ys) - 1:
        out.append((len(ys) - 1, ys[-1]))
    return out


def velocity_changes(r) -> dict:
    """How a run's design uses C13: ``max_dv`` (m/s, the largest ||v[n+1] - v[n]||),
    ``mean_acc`` (m/s^2, their mean over dt), ``per_slot_bound`` (a_max, m/s per slot as
    C13 is printed), ``physical_bound`` (a_max dt, m/s) and ``share_above_physical`` (the
    share of slot changes above the physical bound)."""
    v = rs.design_array(r, "v")
    dv = np.linalg.norm(np.diff(v, axis=0), axis=1)
    dt, a_max = float(rs.param(r, "dt")), float(rs.param(r, "a_max"))
    return {"max_dv": float(dv.max()), "mean_acc": float(dv.mean() / dt),
            "per_slot_bound": a_max, "physical_bound": a_max * dt,
            "share_above_physical": float((dv > a_max * dt * (1 + 1e-6)).mean())}


def path_loops(r) -> dict:
    """The shape of a run's path: ``length`` (m), ``mean_speed`` (m/s), ``mean_radius`` (m,
    the mean distance to the BS), ``circle`` (m, one turn around the BS at that radius) and
    ``turns`` (the sum of the absolute heading changes from slot to slot, in full turns)."""
    q, v = rs.design_array(r, "q"), rs.design_array(r, "v")
    qb = np.asarray(rs.param(r, "q_b"), dtype=float)
    speed = np.linalg.norm(v, axis=1)
    length = float(speed.sum() * float(rs.param(r, "dt")))
    moving = v[speed > 1e-9]
    heading = np.unwrap(np.arctan2(moving[:, 1], moving[:, 0]))
    radius = float(np.linalg.norm(q - qb, axis=1).mean())
    return {"length": length, "mean_speed": length / float(rs.param(r, "T")),
            "mean_radius": radius, "circle": 2 * np.pi * radius,
            "turns": float(np.abs(np.diff(heading)).sum() / (2 * np.pi))}


def serving_distance(design, ue) -> np.ndarray:
    """Mean distance (m) from the relay to each user over the slots that serve it, shape
    ``(K,)`` (NaN for a user never served)."""
    q, zeta = np.asarray(design.q, dtype=float), np.asarray(design.zeta, dtype=float)
    ue = np.asarray(ue, dtype=float)
    out = np.full(len(ue), np.nan)
    for k in range(len(ue)):
        on = zeta[:, k] > 0.5
        if on.any():
            out[k] = float(np.linalg.norm(q[on] - ue[k], axis=1).mean())
    return out


def budget_steps(runs) -> list:
    """For consecutive points of a budget sweep, ``runs = [(budget, run), ...]`` in
    ascending order: whether the design of the smaller budget is feasible for the larger
    one, and its exact MSEE there against the run's own.

    Returns ``[{"from": b0, "to": b1, "feasible": bool, "kept": MSEE of the smaller
    budget's design under the larger one's parameters, "reached": MSEE of the larger
    budget's run}, ...]`` (Mbit/J).
    """
    out = []
    for (b0, r0), (b1, r1) in zip(runs, runs[1:]):
        design, p1 = rs.design(r0), rs.params(r1)
        ok = bool(check_constraints(design, p1).feasible)
        kept = float(evaluate(design, p1, rs.users(r1)).msee) if ok else float("nan")
        out.append({"from": float(b0), "to": float(b1), "feasible": ok, "kept": kept,
                    "reached": rs.msee(r1)})
    return out
