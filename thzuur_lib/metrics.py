"""Exact performance of a design: ASR, SEE (Eq. (20)), MSEE, MASR, AFPC.

Everything here uses the paper's formulas directly (no convex model).  Rates
are per Hz (bps/Hz); the MSEE is reported in Mbit/J,
``B * min_k ASR_k / mean(P_f) / 1e6``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .channel import normalised_gain_bs, normalised_gain_users
from .design import Design
from .params import Params
from .power import flight_power
from .rates import average_secrecy_rate

__all__ = ["Metrics", "evaluate", "asr", "see", "msee", "masr", "afpc", "mbit_per_joule"]


@dataclass(frozen=True)
class Metrics:
    """Exact figures of one design.

    Attributes
    ----------
    asr : (K,) array, bps/Hz
        Average secrecy rate of each user, Eq. (19) divided by B.
    afpc : float, W
        Average flight power (1/N) sum P_f[n].
    see : (K,) array, Mbit/J
        Secrecy energy efficiency of each user, Eq. (20).
    msee : float, Mbit/J
        min_k SEE_k.
    masr : float, bps/Hz
        min_k ASR_k.
    """

    asr: np.ndarray
    afpc: float
    see: np.ndarray
    msee: float
    masr: float

    def to_dict(self) -> dict:
        return {"asr_bps_per_hz": self.asr.tolist(), "afpc_w": self.afpc,
                "see_mbit_per_joule": self.see.tolist(), "msee_mbit_per_joule": self.msee,
                "masr_bps_per_hz": self.masr}


def mbit_per_joule(rate, power, params: Params):
    """Eq. (20) in Mbit/J: ``B rate / power / 1e6``.

    The one place where a secrecy rate per Hz and a flight power become a
    secrecy energy efficiency; the blocks use it for their model values too.

    Parameters
    ----------
    rate : float or array, bps/Hz
        An (average) secrecy rate, e.g. ASR_k of Eq. (19) divided by B.
    power : float or array, W
        The flight power it is spent against, e.g. the AFPC.
    params : Params
        For the bandwidth ``B_hz`` (Hz).

    Returns
    -------
    float or array, Mbit/J

    Examples
    --------
    >>> round(mbit_per_joule(1.0, 100.0, Params()), 6)   # 10 GHz, 1 bps/Hz, 100 W
    100.0
    """
    return params.B_hz * rate / power / 1e6


def asr(design: Design, params: Params, ue: np.ndarray) -> np.ndarray:
    """ASR of each user, bps/Hz, shape ``(K,)`` (Eq. (19) / B)."""
    g_ku = normalised_gain_users(design.q, ue, params)
    g_bu = normalised_gain_bs(design.q, params)
    return average_secrecy_rate(design.zeta, design.pk, design.pu, design.pb, g_ku, g_bu)


def afpc(design: Design, params: Params) -> float:
    """Average flight power consumption, W."""
    return float(np.mean(flight_power(design.v, params)))


def see(design: Design, params: Params, ue: np.ndarray) -> np.ndarray:
    """Eq. (20): SEE of each user, Mbit/J: B ASR_k / mean(P_f) / 1e6."""
    return mbit_per_joule(asr(design, params, ue), afpc(design, params), params)


def msee(design: Design, params: Params, ue: np.ndarray) -> float:
    """Objective of (P): min_k SEE_k, Mbit/J."""
    return float(np.min(see(design, params, ue)))


def masr(design: Design, params: Params, ue: np.ndarray) -> float:
    """min_k ASR_k, bps/Hz."""
    return float(np.min(asr(design, params, ue)))


def evaluate(design: Design, params: Params, ue: np.ndarray) -> Metrics:
    """All exact figures of a design at once."""
    a = asr(design, params, ue)
    p = afpc(design, params)
    s = mbit_per_joule(a, p, params)
    return Metrics(asr=a, afpc=p, see=s, msee=float(s.min()), masr=float(a.min()))
