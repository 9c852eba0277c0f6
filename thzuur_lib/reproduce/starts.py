"""Start designs for restarts: other paths with the initial design's resources.

Block-coordinate ascent ends at a block-stationary point that depends on
where it starts.  These start designs keep the initial design's schedule and
powers (Section IV) and change the path: :func:`circle_start` (a circle
through q_I of another radius, or flown the other way), :func:`piriform_start`
(the paper's piriform loop), :func:`transfer_start` (the path of another
design, e.g. a neighbouring sweep point's result, resampled to this setup's
``N`` slots); :func:`standard_starts` lists a set of them.  Every start is
checked against the path constraints C10 to C14.
:mod:`~thzuur_lib.reproduce.multistart` runs schemes from them.

Units: lengths in m, times in s, powers in W.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..constraints import check_constraints
from ..design import Design
from .. import initial as _initial
from ..initial import (PATH_CONSTRAINTS, NoCyclicPathError, initial_design, initial_schedule,
                       path_design, piriform_path)
from ..params import Params

__all__ = ["Start", "path_start", "circle_start", "piriform_start", "widest_piriform",
           "resample_path", "transfer_start", "standard_starts"]


# ------------------------------------------------------------------ starts
@dataclass(frozen=True)
class Start:
    """A named start design.

    Attributes
    ----------
    name : str
        Short label (for tables and plots).
    design : Design
        The design the scheme starts from (it should pass C1 to C14).
    note : str
        How the start was made.
    """

    name: str
    design: Design
    note: str = ""


def path_start(params: Params, q: np.ndarray) -> Design:
    """The initial design's resources on the path ``q``.

    Parameters
    ----------
    params : Params
    q : (N, 2) array, m
        Horizontal positions; ``q[0]`` and ``q[-1]`` should be q_I (C10).

    Returns
    -------
    Design
        Schedule and powers of :func:`~thzuur_lib.initial.initial_design`,
        path ``q`` and velocities ``v[n] = (q[n+1] - q[n]) / dt`` (m/s).
        Not checked: see :func:`check_constraints`.
    """
    q = np.asarray(q, dtype=float)
    if q.shape != (params.N, 2):
        raise ValueError(f"q must have shape ({params.N}, 2) for N = {params.N} slots, "
                         f"got {q.shape}")
    return path_design(params, q, initial_schedule(params)).with_(meta={"path": "given"})


def _circle_points(params: Params, radius: float, clockwise: bool) -> np.ndarray:
    qb = np.asarray(params.q_b, dtype=float)
    qI = np.asarray(params.q_I, dtype=float)
    u = (qI - qb) / np.linalg.norm(qI - qb)
    centre = qI - radius * u
    phi0 = np.arctan2(u[1], u[0])
    sign = -1.0 if clockwise else 1.0
    t = phi0 + sign * np.linspace(0.0, 2.0 * np.pi, params.N)
    q = centre + radius * np.column_stack([np.cos(t), np.sin(t)])
    q[0] = q[-1] = qI
    return q


def _require_path(design: Design, params: Params, what: str) -> Design:
    rep = check_constraints(design, params)
    bad = [c for c in PATH_CONSTRAINTS if not rep[c].holds]
    if bad:
        raise ValueError(f"{what} fails " + ", ".join(
            f"{c} by {rep[c].violation:.3g} {rep[c].unit}".strip() for c in bad)
            + f" (T = {params.T} s, v_max = {params.v_max} m/s, R2 = {params.R2} m)")
    return design


def circle_start(params: Params, radius: float | None = None, clockwise: bool = False) -> Design:
    """A circle through q_I of radius ``radius`` (m), centre on the segment q_I -> BS side.

    The centre is ``q_I - radius * u`` with ``u`` the unit vector from the BS
    to q_I, so ``radius = R_u`` (the default) is the paper's circle around
    the BS and a smaller radius gives a circle inside it, touching it at q_I.
    The paper's initial path is flown anticlockwise; ``clockwise=True`` flies
    the same circle the other way (the schedule still serves users 1..K in
    turn, so the relay meets them in another order).

    Raises
    ------
    ValueError
        When the circle fails one of C10 to C14 (too large for the region or
        too long for the mission time), or ``radius <= 0``.
    """
    r = params.R_u if radius is None else float(radius)
    if not r > 0:
        raise ValueError(f"radius must be > 0 m, got {radius!r}")
    d = path_start(params, _circle_points(params, r, clockwise))
    d = d.with_(meta={"path": "circle", "radius_m": r, "clockwise": bool(clockwise)})
    return _require_path(d, params, f"the circle of radius {r:g} m")


def widest_piriform(params: Params, n_search: int = 201) -> float:
    """The largest ``A_y`` in ``[0, R_u]`` (m) whose piriform loop passes C10 to C14.

    :func:`thzuur_lib.initial.widest_piriform`, the search of the initial
    trajectory, with an error when no loop passes.

    Raises
    ------
    ValueError
        When no loop of the search passes.
    """
    A_y = _initial.widest_piriform(params, n_search=n_search)
    if A_y is None:
        raise ValueError(f"no piriform loop passes C10-C14 for T = {params.T} s")
    return A_y


def piriform_start(params: Params, A_y: float | None = None) -> Design:
    """The paper's piriform loop with half-width ``A_y`` (m; default :func:`widest_piriform`).

    Raises
    ------
    ValueError
        When the loop fails one of C10 to C14.
    """
    a = widest_piriform(params) if A_y is None else float(A_y)
    d = path_start(params, piriform_path(params, a)).with_(meta={"path": "piriform", "A_y_m": a})
    return _require_path(d, params, f"the piriform loop with A_y = {a:g} m")


def resample_path(q: np.ndarray, N: int) -> np.ndarray:
    """Path ``q`` (M, 2) resampled to ``N`` points at the same fractions of the mission.

    Point ``j`` is the linear interpolation of ``q`` at mission fraction
    ``j / (N - 1)``, so the end points are kept (C10) and every point lies on
    a segment of ``q`` (so C14 still holds when it held for ``q``).

    Parameters
    ----------
    q : (M, 2) array, m
    N : int
        Number of points, at least 2.

    Returns
    -------
    (N, 2) array, m
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 2 or q.shape[0] < 2:
        raise ValueError(f"q must have shape (M, 2) with M >= 2, got {q.shape}")
    if int(N) != N or N < 2:
        raise ValueError(f"N must be an integer >= 2, got {N!r}")
    s_old = np.linspace(0.0, 1.0, q.shape[0])
    s_new = np.linspace(0.0, 1.0, int(N))
    return np.column_stack([np.interp(s_new, s_old, q[:, i]) for i in range(2)])


def transfer_start(design: Design, params: Params, keep: str = "path") -> Design:
    """A start made from another design (for example a neighbouring sweep point's result).

    Parameters
    ----------
    design : Design
        Any design; its ``N`` may differ from ``params.N`` (a sweep over T).
    params : Params
        The setup to start in.
    keep : {"path", "all"}
        ``"path"``: the path of ``design``, resampled with
        :func:`resample_path` to ``params.N`` points, with the initial
        design's resources.  ``"all"``: ``design`` itself (same ``N`` only),
        resources included.

    Raises
    ------
    ValueError
        For ``keep="all"`` with another ``N``, or when the transferred path
        fails one of C10 to C14 in the new setup (for instance a faster
        flight that breaks C12).
    """
    if keep == "all":
        if design.N != params.N:
            raise ValueError(f"keep='all' needs the same number of slots: design has "
                             f"N = {design.N}, params N = {params.N}")
        return design.with_(meta={**design.meta, "path": "transferred", "kept": "all"})
    if keep != "path":
        raise ValueError(f"keep must be 'path' or 'all', got {keep!r}")
    d = path_start(params, resample_path(design.q, params.N))
    d = d.with_(meta={"path": "transferred", "kept": "path", "from_N": design.N})
    return _require_path(d, params, f"the path transferred from N = {design.N} slots")


def standard_starts(params: Params, radii: Sequence[float] = (), reverse: bool = True,
                    piriform: bool = True, paper: bool = True) -> list:
    """A small set of start designs for ``params``.

    Parameters
    ----------
    radii : sequence of float, m
        Radii of extra circles through q_I (:func:`circle_start`).
    reverse : bool
        Add the paper's circle flown clockwise.
    piriform : bool
        Add the widest piriform loop (:func:`piriform_start`).
    paper : bool
        Add the paper's initial design first
        (:func:`~thzuur_lib.initial.initial_design`).

    Returns
    -------
    list of Start
        The starts that pass C10 to C14 for this setup; a shape that does not
        fit (for instance a circle when T is too short) is left out, and so is
        a path already in the list (at short T the paper's start is the
        piriform loop).
    """
    out = []
    if paper:
        try:
            d = initial_design(params)
        except NoCyclicPathError:
            pass
        else:
            out.append(Start("paper", d, f"the paper's initial design ({d.meta.get('path')})"))
    makers = []
    if reverse:
        makers.append(("circle cw", lambda: circle_start(params, clockwise=True),
                       f"the circle of radius R_u = {params.R_u:g} m flown clockwise"))
    for r in radii:
        makers.append((f"circle r={float(r):g}", lambda r=r: circle_start(params, float(r)),
                       f"a circle of radius {float(r):g} m through q_I, centred on the line "
                       "from q_I to the BS"))
    if piriform:
        makers.append(("piriform", lambda: piriform_start(params),
                       "the widest piriform loop that passes C10 to C14"))
    for name, make, note in makers:
        try:
            d = make()
        except ValueError:
            continue
        if any(np.allclose(d.q, s.design.q) for s in out):
            continue  # the same path as an earlier start (e.g. the paper's piriform at short T)
        out.append(Start(name, d, note))
    return out


# ------------------------------------------------------------------ runs
