"""Ground users: where the K users stand (Section II of the paper).

Users lie in the annulus ``R1 <= ||q_k - q_b|| <= R2`` around the BS.
Three ways to place them:

* ``drop="paper"``: the authors' companion-code drop.  Radii
  ``r_k = sqrt(R1^2 + (R2^2 - R1^2) U_k)`` with ``U_k`` from MATLAB's default
  generator (numpy's ``RandomState(5489).random_sample(K)`` gives the same
  numbers) and angles ``2 pi k / K`` for ``k = 1..K``.  UE K then sits at
  angle 0, next to the start point q_I = (25, 0).
* ``seed=S``: uniform in area over the annulus, from ``numpy.random.default_rng(S)``
  (PCG64, identical on every machine).
* ``coords``: explicit coordinates in metres, checked against the annulus.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .params import Params

__all__ = ["paper_drop", "random_drop", "user_positions", "load_ue_file", "check_users"]

_TOL = 1e-9


def paper_drop(params: Params) -> np.ndarray:
    """The companion code's drop, shape ``(K, 2)`` in m."""
    K = params.K
    U = np.random.RandomState(5489).random_sample(K)
    r = np.sqrt(params.R1 ** 2 + (params.R2 ** 2 - params.R1 ** 2) * U)
    ang = 2.0 * np.pi * np.arange(1, K + 1) / K
    return np.asarray(params.q_b) + np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def random_drop(params: Params, seed: int) -> np.ndarray:
    """K users uniform in area over the annulus, shape ``(K, 2)`` in m."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    U = rng.random(params.K)
    ang = 2.0 * np.pi * rng.random(params.K)
    r = np.sqrt(params.R1 ** 2 + (params.R2 ** 2 - params.R1 ** 2) * U)
    return np.asarray(params.q_b) + np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def check_users(params: Params, ue) -> np.ndarray:
    """Validate explicit user coordinates; return them as ``(K, 2)`` floats.

    Raises ``ValueError`` if the shape is not ``(K, 2)`` with ``K == params.K``,
    a value is not finite, or a user lies outside ``R1 <= r <= R2``.
    """
    arr = np.asarray(ue, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"user coordinates must have shape (K, 2) in m, got shape {arr.shape}")
    if arr.shape[0] != params.K:
        raise ValueError(
            f"got {arr.shape[0]} users but K = {params.K}; set K={arr.shape[0]} or give {params.K} users"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("user coordinates must be finite numbers (m)")
    r = np.linalg.norm(arr - np.asarray(params.q_b), axis=1)
    bad = np.flatnonzero((r < params.R1 - _TOL) | (r > params.R2 + _TOL))
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"user {k + 1} at {arr[k].tolist()} m is {r[k]:.3f} m from the BS, outside the "
            f"users' region R1 = {params.R1} m <= r <= R2 = {params.R2} m"
        )
    return arr


def user_positions(params: Params, drop: str | None = "paper", seed: int | None = None,
                   coords=None) -> np.ndarray:
    """User coordinates ``(K, 2)`` in m from one of the three sources.

    Exactly one of ``coords``, ``seed`` or ``drop`` decides (in that order).
    """
    if coords is not None:
        return check_users(params, coords)
    if seed is not None:
        return random_drop(params, seed)
    if drop == "paper" or drop is None:
        return paper_drop(params)
    raise ValueError(f"unknown drop {drop!r}; use 'paper', a seed, or explicit coordinates")


def load_ue_file(path: str | Path) -> np.ndarray:
    """Read ``{"ue": [[x1, y1], ...]}`` (m) from a JSON file; ``(K, 2)`` array."""
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ValueError(f"--ue-file {path}: no such file") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"--ue-file {path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict) or "ue" not in data:
        raise ValueError(f'--ue-file {path}: expected an object {{"ue": [[x, y], ...]}} in metres')
    try:
        arr = np.asarray(data["ue"], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'--ue-file {path}: "ue" must be a list of [x, y] pairs of numbers') from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f'--ue-file {path}: "ue" must be a non-empty list of [x, y] pairs, got shape {arr.shape}')
    return arr
