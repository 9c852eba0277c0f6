"""Propulsion power of the rotary-wing relay (Eq. (11), after Zeng et al. 2019).

Eq. (11) has three terms.  The paper's under-brace labels swap two names:
the term ``(1/2) d0 rho s A ||v||^3`` is the **parasite** (fuselage drag)
power and ``Pi (sqrt(1 + ||v||^4 / (4 nu0^4)) - ||v||^2 / (2 nu0^2))^(1/2)``
is the **induced** power.  The functions below use the correct names.
"""
from __future__ import annotations

import numpy as np

from .params import Params

__all__ = ["blade_profile_power", "parasite_power", "induced_power", "flight_power",
           "flight_power_terms", "speed_of_least_power", "average_flight_power",
           "lowest_flight_power"]


def _speed(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return np.linalg.norm(v, axis=-1) if v.ndim >= 2 and v.shape[-1] == 2 else np.abs(v)


def blade_profile_power(speed, params: Params):
    """P0 (1 + 3 V^2 / (Omega^2 r^2)), W; ``speed`` in m/s."""
    V = np.asarray(speed, dtype=float)
    return params.P0 * (1.0 + 3.0 * V ** 2 / params.U_tip ** 2)


def parasite_power(speed, params: Params):
    """(1/2) d0 rho s A V^3, W (labelled "induced" in the paper's Eq. (11))."""
    V = np.asarray(speed, dtype=float)
    return 0.5 * params.d0 * params.rho * params.s * params.A * V ** 3


def induced_power(speed, params: Params):
    """Pi (sqrt(1 + V^4/(4 nu0^4)) - V^2/(2 nu0^2))^(1/2), W.

    Labelled "parasite" in the paper's Eq. (11).  Written in the cancellation-
    free form ``Pi / sqrt(sqrt(1 + x^2) + x)`` with ``x = V^2 / (2 nu0^2)``.
    """
    V = np.asarray(speed, dtype=float)
    x = V ** 2 / (2.0 * params.nu0 ** 2)
    return params.Pi / np.sqrt(np.sqrt(1.0 + x ** 2) + x)


def flight_power_terms(v, params: Params) -> dict:
    """The three terms of Eq. (11) for velocities ``v`` ((N, 2), m/s) or speeds."""
    V = _speed(v)
    return {"blade_profile": blade_profile_power(V, params),
            "parasite": parasite_power(V, params),
            "induced": induced_power(V, params)}


def flight_power(v, params: Params):
    """Eq. (11): P_f[n], W.

    ``v`` is either velocities of shape ``(N, 2)`` (m/s) or speeds of shape
    ``(N,)`` or a scalar (m/s).
    """
    t = flight_power_terms(v, params)
    return t["blade_profile"] + t["parasite"] + t["induced"]


def average_flight_power(v, params: Params) -> float:
    """AFPC: (1/N) sum_n P_f[n], W."""
    return float(np.mean(flight_power(v, params)))


def speed_of_least_power(params: Params) -> float:
    """Speed (m/s) that minimises Eq. (11), by bounded scalar minimisation."""
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda V: float(flight_power(np.array(V), params)),
                          bounds=(0.0, params.v_max), method="bounded",
                          options={"xatol": 1e-8})
    return float(res.x)


def lowest_flight_power(params: Params) -> float:
    """The least flight power P_f(v) (W) over the speeds 0 <= v <= v_max, Eq. (11).

    No trajectory can average less, so no P_lim below it is feasible."""
    return float(flight_power(np.array(speed_of_least_power(params)), params))
