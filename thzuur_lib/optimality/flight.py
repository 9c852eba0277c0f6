"""Certified lower bounds on the flight power of Eq. (11).

Eq. (11) is the sum of a blade-profile and a parasite term, both increasing
in the speed ``V``, and an induced term, decreasing in ``V``.  Its derivative
divided by ``V``,

    P'(V) / V = 6 P0 / U_tip^2 + 3 c V - (Pi / (2 nu0^2)) sqrt(sqrt(1+x^2) - x) / sqrt(1+x^2),

with ``c = d0 rho s A / 2`` and ``x = V^2 / (2 nu0^2)``, is strictly
increasing in ``V`` (the last term shrinks in magnitude as ``x`` grows), so
``P'`` changes sign at most once: ``P`` decreases up to one speed ``v*`` and
increases after it (:func:`least_power_bracket` brackets ``v*`` by the sign
of ``P'``).  The least power over any speed interval therefore sits at the
end of the interval nearest ``v*``, and within the bracket it is bounded
below by the increasing terms at the bracket's left end plus the decreasing
one at its right end.  All functions return values in W and take speeds in m/s.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..params import Params
from ..power import blade_profile_power, induced_power, parasite_power, flight_power

__all__ = ["flight_power_slope", "least_power_bracket", "certified_least_power",
           "flight_power_floor"]

_REL = 1e-9  # relative margin for floating-point rounding


def flight_power_slope(speed, params: Params):
    """dP/dV of Eq. (11), W per (m/s), for speeds ``V >= 0`` (m/s)."""
    V = np.asarray(speed, dtype=float)
    x = V ** 2 / (2.0 * params.nu0 ** 2)
    c = 0.5 * params.d0 * params.rho * params.s * params.A
    r = np.sqrt(1.0 + x ** 2)
    induced = -params.Pi / (2.0 * params.nu0 ** 2) * np.sqrt(r - x) / r
    return V * (6.0 * params.P0 / params.U_tip ** 2 + 3.0 * c * V + induced)


@functools.lru_cache(maxsize=64)
def least_power_bracket(params: Params, width: float = 1e-6) -> tuple[float, float]:
    """An interval ``[v_lo, v_hi]`` (m/s) within ``[0, v_max]`` holding the least-power speed.

    Found by bisection on the sign of :func:`flight_power_slope`; by the
    single sign change of ``P'`` (module docstring) ``P`` decreases on
    ``[0, v_lo]`` and increases on ``[v_hi, v_max]``.  When ``P' < 0`` on all of
    ``[0, v_max]`` the bracket is ``[v_max, v_max]``.
    """
    vmax = params.v_max
    if flight_power_slope(vmax, params) <= 0:
        return vmax, vmax
    lo, hi = 0.0, vmax
    while hi - lo > width:
        mid = 0.5 * (lo + hi)
        if flight_power_slope(mid, params) < 0:
            lo = mid
        else:
            hi = mid
    return lo, hi


def _rising(V, params):
    return blade_profile_power(V, params) + parasite_power(V, params)


def certified_least_power(params: Params) -> float:
    """A certified lower bound (W) on ``min P(V)`` over ``0 <= V <= v_max``.

    ``rising(v_lo) + induced(v_hi)`` on the bracket of :func:`least_power_bracket`;
    within about ``1e-5`` W of :func:`thzuur_lib.power.lowest_flight_power`.
    """
    lo, hi = least_power_bracket(params)
    val = float(_rising(lo, params) + induced_power(hi, params))
    return val * (1.0 - _REL)


def flight_power_floor(lo, hi, params: Params):
    """Certified lower bounds (W) on ``min P(V)`` over speed intervals ``[lo, hi]`` (m/s).

    Parameters
    ----------
    lo, hi : arrays (broadcast), m/s
        Interval ends; clipped to ``[0, v_max]``.  An interval with
        ``lo > v_max`` holds no admissible speed and gets ``+inf``.

    Returns
    -------
    array, W
        ``P(hi)`` when the interval lies left of the least-power bracket,
        ``P(lo)`` when it lies right of it, :func:`certified_least_power`
        otherwise.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    lo_c = np.clip(lo, 0.0, params.v_max)
    hi_c = np.clip(hi, 0.0, params.v_max)
    v_lo, v_hi = least_power_bracket(params)
    floor = np.full(np.broadcast(lo_c, hi_c).shape, certified_least_power(params))
    left = hi_c <= v_lo
    right = lo_c >= v_hi
    floor = np.where(left, flight_power(hi_c, params) * (1.0 - _REL), floor)
    floor = np.where(right, flight_power(lo_c, params) * (1.0 - _REL), floor)
    return np.where(lo > params.v_max * (1.0 + 1e-12), math.inf, floor)
