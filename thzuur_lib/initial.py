"""The initial feasible design of Section IV.

Path: a circle around the BS through q_I (radius R_u = ||q_I - q_b||) when
``T >= 2 pi R_u / v_max`` and the discretised circle passes C10 to C14;
otherwise the piriform (pear-shaped) loop
``x = x_b + R_u (sin t + 1) / 2``, ``y = y_b + A_y (1 - sin t) cos t``,
``t`` over N points from pi/2 to 5 pi/2, with the largest ``A_y`` in
``[0, R_u]`` that passes C10 to C14 (a 1-D search); otherwise
:class:`NoCyclicPathError`.  Velocities: ``v[n] = (q[n+1] - q[n]) / dt`` and
``v[N] = v[N-1]``.

Resources: users served in equal contiguous blocks of ``floor(N / K)`` slots in
the order 1..K (the remaining ``N mod K`` slots idle), ``p_k = p_k^ave`` in a
user's own slots and 0 elsewhere, ``p_u = p_u^ave`` and ``p_b = p_b^ave``.
"""
from __future__ import annotations

import math

import numpy as np

from .constraints import check_constraints
from .design import Design
from .params import Params

__all__ = ["NoCyclicPathError", "circle_path", "piriform_path", "initial_trajectory",
           "initial_schedule", "initial_design", "velocities_from_path", "path_design",
           "path_ok", "widest_piriform", "PATH_CONSTRAINTS"]

#: The constraints a path alone decides (C10 to C14).
PATH_CONSTRAINTS = ("C10", "C11", "C12", "C13", "C14")


class NoCyclicPathError(ValueError):
    """No circle or piriform loop satisfies C10 to C14 for this mission time."""


def velocities_from_path(q: np.ndarray, dt: float) -> np.ndarray:
    """v[n] = (q[n+1] - q[n]) / dt for n < N, v[N] = v[N-1]; ``(N, 2)`` m/s."""
    v = np.empty_like(q)
    v[:-1] = (q[1:] - q[:-1]) / dt
    v[-1] = v[-2]
    return v


def circle_path(params: Params) -> np.ndarray:
    """N points on the circle of radius R_u around q_b, from q_I back to q_I."""
    qb = np.asarray(params.q_b)
    qI = np.asarray(params.q_I)
    phi0 = math.atan2(qI[1] - qb[1], qI[0] - qb[0])
    t = phi0 + np.linspace(0.0, 2.0 * np.pi, params.N)
    q = qb + params.R_u * np.column_stack([np.cos(t), np.sin(t)])
    q[0] = q[-1] = qI
    return q


def piriform_path(params: Params, A_y: float) -> np.ndarray:
    """The paper's piriform loop with half-width parameter ``A_y`` (m).

    Written for q_I on the BS's x-axis and rotated to the actual direction of
    q_I, so that it starts and ends at q_I and passes over the BS.
    """
    qb = np.asarray(params.q_b)
    qI = np.asarray(params.q_I)
    t = np.linspace(np.pi / 2, 5 * np.pi / 2, params.N)
    x = params.R_u * (np.sin(t) + 1.0) / 2.0
    y = A_y * (1.0 - np.sin(t)) * np.cos(t)
    phi = math.atan2(qI[1] - qb[1], qI[0] - qb[0])
    c, s = math.cos(phi), math.sin(phi)
    q = qb + np.column_stack([c * x - s * y, s * x + c * y])
    q[0] = q[-1] = qI
    return q


def initial_schedule(params: Params) -> np.ndarray:
    """Equal contiguous blocks of floor(N / K) slots, users 1..K; ``(N, K)``."""
    N, K = params.N, params.K
    block = N // K
    if block < 1:
        raise ValueError(f"N = {N} slots cannot give each of K = {K} users a slot; need N >= K")
    zeta = np.zeros((N, K))
    for k in range(K):
        zeta[k * block:(k + 1) * block, k] = 1.0
    return zeta


def path_design(params: Params, q: np.ndarray, zeta: np.ndarray) -> Design:
    """The initial design's powers (Section IV) on the schedule ``zeta`` and the path ``q`` (m)."""
    N, K = zeta.shape
    return Design(zeta=zeta, pk=zeta * params.pk_ave, pu=np.full(N, params.pu_ave),
                  pb=np.full(N, params.pb_ave), q=q, v=velocities_from_path(q, params.dt))


def path_ok(design: Design, params: Params) -> bool:
    """Whether ``design`` passes the path constraints C10 to C14."""
    rep = check_constraints(design, params)
    return all(rep[c].holds for c in PATH_CONSTRAINTS)


def widest_piriform(params: Params, zeta: np.ndarray | None = None,
                    n_search: int = 201) -> float | None:
    """The largest ``A_y`` in ``[0, R_u]`` (m, ``n_search`` points) whose piriform loop
    passes C10 to C14, or ``None``; ``zeta`` defaults to :func:`initial_schedule`."""
    zeta = initial_schedule(params) if zeta is None else zeta
    for A_y in np.linspace(params.R_u, 0.0, n_search):
        if path_ok(path_design(params, piriform_path(params, float(A_y)), zeta), params):
            return float(A_y)
    return None


def initial_trajectory(params: Params, n_search: int = 201) -> tuple[np.ndarray, dict]:
    """The initial path ``(N, 2)`` and a note saying which shape was used.

    Raises
    ------
    NoCyclicPathError
        When neither the circle nor any piriform loop passes C10 to C14.
    """
    zeta = initial_schedule(params)
    R = params.R_u
    T_cir = 2 * math.pi * R / params.v_max
    T_cyc = 2 * R / params.v_max
    if params.T >= T_cir:
        q = circle_path(params)
        if path_ok(path_design(params, q, zeta), params):
            return q, {"path": "circle", "radius_m": R, "T_min_circle_s": T_cir}
    if params.T >= T_cyc:
        A_y = widest_piriform(params, zeta, n_search)
        if A_y is not None:
            return piriform_path(params, A_y), {"path": "piriform", "A_y_m": A_y,
                                                "T_min_circle_s": T_cir, "T_min_cyclic_s": T_cyc}
    raise NoCyclicPathError(
        f"no cyclic path fits T = {params.T} s: the circle needs T >= 2 pi R_u / v_max = "
        f"{T_cir:.2f} s and a piriform loop needs at least T >= 2 R_u / v_max = {T_cyc:.2f} s "
        f"and must pass C10-C14 (v_max = {params.v_max} m/s, a_max = {params.a_max} "
        f"read {params.c13_mode}, R_u = {R:.2f} m)"
    )


def initial_design(params: Params) -> Design:
    """The paper's initial feasible point (Section IV); passes C1 to C14."""
    q, note = initial_trajectory(params)
    d = path_design(params, q, initial_schedule(params))
    return d.with_(meta={**note, "c13_mode": params.c13_mode})
