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
* ``coords``: explicit coordinates in metres.  Users outside the annulus
  are accepted with a :class:`UsersOutsideRingWarning`: the model (Eq. (1),
  a UAV at altitude H > 0) is defined for any finite ground position.  They
  are refused only when the THz gain to them underflows to 0 somewhere in
  the flying region (a user so far away that no rate exists).
"""
from __future__ import annotations

import json
import numbers
import warnings
from pathlib import Path

import numpy as np

from .channel import thz_gain
from .params import COORD_LIMIT, Params

__all__ = ["paper_drop", "random_drop", "user_positions", "load_ue_file", "check_users",
           "parse_drop", "UsersOutsideRingWarning"]

_TOL = 1e-9


class UsersOutsideRingWarning(UserWarning):
    """Explicit users lie outside the drop ring R1 <= r <= R2 (accepted)."""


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
    a value is not finite, or a user is so far from the flying region that
    the THz gain of Eq. (1) underflows to 0 (the rates are then undefined).
    A user outside the drop ring ``R1 <= r <= R2`` is accepted with one
    :class:`UsersOutsideRingWarning` naming the users concerned.
    """
    arr = _coordinates(ue)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"user coordinates must have shape (K, 2) in m, got shape {arr.shape}")
    if arr.shape[0] != params.K:
        raise ValueError(
            f"got {arr.shape[0]} users but K = {params.K}; set K={arr.shape[0]} or give {params.K} users"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("user coordinates must be finite numbers (m)")
    if np.any(np.abs(arr) > COORD_LIMIT):
        k = int(np.flatnonzero(np.any(np.abs(arr) > COORD_LIMIT, axis=1))[0])
        raise ValueError(f"user {k + 1} at {arr[k].tolist()} m: coordinates must be at most "
                         f"{COORD_LIMIT:g} m in size")
    r = np.linalg.norm(arr - np.asarray(params.q_b), axis=1)
    # farthest the UAV can be from each user inside C14's disc of radius R2
    d_far = np.sqrt((r + params.R2) ** 2 + params.H ** 2)
    with np.errstate(under="ignore", over="ignore"):
        g_far = thz_gain(d_far, params.beta0, params.a_f) / params.N0
    dead = np.flatnonzero(~(np.isfinite(g_far) & (g_far > 0)))
    if dead.size:
        k = int(dead[0])
        raise ValueError(
            f"user {k + 1} at {arr[k].tolist()} m is {r[k]:.4g} m from the BS: the THz gain to it "
            f"underflows to 0 (a_f = {params.a_f} 1/m), so the model has no rate for it"
        )
    bad = np.flatnonzero((r < params.R1 - _TOL) | (r > params.R2 + _TOL))
    if bad.size:
        which = ", ".join(f"user {k + 1} at {r[k]:.3f} m" for k in bad[:5])
        more = "" if bad.size <= 5 else f" and {bad.size - 5} more"
        warnings.warn(
            f"{bad.size} user(s) outside the drop ring R1 = {params.R1} m <= r <= R2 = "
            f"{params.R2} m ({which}{more} from the BS); accepted, the model is defined there",
            UsersOutsideRingWarning, stacklevel=3)
    return arr


def _is_number(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))


def _leaves(x):
    if isinstance(x, (list, tuple)):
        for y in x:
            yield from _leaves(y)
    else:
        yield x


def _coordinates(ue) -> np.ndarray:
    """``ue`` as a float array; ``ValueError`` for strings, booleans or other non-numbers.

    ``numpy.asarray(..., dtype=float)`` alone would read ``"25"`` as 25.0 and
    ``True`` as 1.0.
    """
    if isinstance(ue, np.ndarray):
        if ue.dtype.kind not in "iuf":
            raise ValueError(f"user coordinates must be numbers (m), got an array of {ue.dtype}")
        return ue.astype(float)
    bad = next((x for x in _leaves(ue) if not _is_number(x)), None) \
        if isinstance(ue, (list, tuple)) else ue
    if bad is not None or not isinstance(ue, (list, tuple)):
        raise ValueError(f"user coordinates must be numbers (m), got {bad!r} "
                         f"({type(bad).__name__})")
    try:
        return np.asarray(ue, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("user coordinates must be a list of [x, y] pairs of numbers (m)") from None


def parse_drop(drop) -> str | int:
    """A drop of users as ``"paper"`` or an integer seed >= 0; ``ValueError`` otherwise.

    The one reader of a drop, used by the command line (``--drop``,
    ``--seed``), the reproduction jobs and the widgets' text field: it takes
    ``"paper"`` (any case, or ``None`` / ``""``), an integer, or an integer
    typed as text (``" 7 "``).

    Examples
    --------
    >>> parse_drop("Paper"), parse_drop(" 7 "), parse_drop(3)
    ('paper', 7, 3)
    """
    if drop is None:
        return "paper"
    if isinstance(drop, (int, np.integer)) and not isinstance(drop, bool):
        seed = int(drop)
    elif isinstance(drop, str):
        text = drop.strip().lower()
        if text in ("paper", ""):
            return "paper"
        try:
            seed = int(text)
        except ValueError:
            raise ValueError(f"unknown drop {drop!r}: a drop must be 'paper' or an integer "
                             "seed >= 0") from None
    else:
        raise ValueError(f"unknown drop {drop!r}: a drop must be 'paper' or an integer seed >= 0")
    if seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {drop!r}")
    return seed


def user_positions(params: Params, drop: str | int | None = "paper", seed: int | None = None,
                   coords=None) -> np.ndarray:
    """User coordinates ``(K, 2)`` in m from one of the three sources.

    Exactly one of ``coords``, ``seed`` or ``drop`` decides (in that order);
    ``drop`` is read by :func:`parse_drop` (``"paper"`` or a seed).
    """
    if coords is not None:
        return check_users(params, coords)
    if seed is not None:
        return random_drop(params, seed)
    drop = parse_drop(drop)
    return paper_drop(params) if drop == "paper" else random_drop(params, drop)


def _refuse_duplicates(pairs):
    keys = [k for k, _ in pairs]
    dup = next((k for k in keys if keys.count(k) > 1), None)
    if dup is not None:
        raise _FileError(f"the key {dup!r} appears twice in one object")
    return dict(pairs)


def _refuse_constant(name):
    raise _FileError(f"{name} is not a number (JSON has no {name})")


class _FileError(Exception):
    """What is wrong with the content of a ``--ue-file`` (without the file's name)."""


def load_ue_file(path: str | Path) -> np.ndarray:
    """Read ``{"ue": [[x1, y1], ...]}`` (m) from a JSON file; ``(K, 2)`` array.

    Every error names the file and is one ``ValueError``: a missing file, a
    folder, an unreadable file, bytes that are not UTF-8 text, invalid JSON,
    a key given twice (JSON's "the last one wins" would hide the first),
    ``NaN`` / ``Infinity``, and coordinates that are strings or booleans.
    """
    what = f"--ue-file {path}"
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{what}: no such file") from None
    except IsADirectoryError:
        raise ValueError(f"{what} is a folder; give a JSON file") from None
    except OSError as exc:
        raise ValueError(f"{what}: cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{what}: not a text file (byte 0x{raw[exc.start]:02x} at position "
                         f"{exc.start} is not UTF-8); expected JSON") from None
    try:
        data = json.loads(text, object_pairs_hook=_refuse_duplicates,
                          parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{what}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except _FileError as exc:
        raise ValueError(f"{what}: {exc}") from None
    except RecursionError:
        raise ValueError(f"{what}: nested too deeply to be a list of users") from None
    if not isinstance(data, dict) or "ue" not in data:
        raise ValueError(f'{what}: expected an object {{"ue": [[x, y], ...]}} in metres')
    ue = data["ue"]
    if not isinstance(ue, list) or not all(isinstance(u, list) for u in ue):
        raise ValueError(f'{what}: "ue" must be a list of [x, y] pairs of numbers')
    for k, u in enumerate(ue):
        bad = next((x for x in u if not _is_number(x)), None)
        if bad is not None:
            raise ValueError(f'{what}: user {k + 1} has {json.dumps(bad)} ({type(bad).__name__}); '
                             'coordinates must be numbers in metres')
    try:
        arr = np.asarray(ue, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f'{what}: "ue" must be a list of [x, y] pairs of numbers') from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f'{what}: "ue" must be a non-empty list of [x, y] pairs, got shape {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: coordinates must be finite numbers (m)")
    return arr
