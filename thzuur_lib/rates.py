"""SNRs and rates of the two-phase jamming scheme (Section II-C).

All rates here are per unit bandwidth, in bps/Hz: multiply by ``B`` for bps.
Arrays follow the ``(N, K)`` convention; per-slot powers ``pu``, ``pb`` and
gains ``g_bu`` are ``(N,)`` and broadcast over users.
"""
from __future__ import annotations

import numpy as np

__all__ = ["snr_bs", "snr_relay", "rate_bs", "rate_relay", "secrecy_rate", "average_secrecy_rate"]


def snr_bs(pk, pu, pb, g_ku, g_bu):
    """End-to-end SNR of the AF link at the BS (inside the log of R_b^k[n], Eq. (17)).

    ``pk g_ku pu g_bu / ((pu + pb) g_bu + pk g_ku + 1)``.

    Parameters
    ----------
    pk : (N, K) array, W
    pu, pb : (N,) arrays, W
    g_ku : (N, K) array, 1/W
    g_bu : (N,) array, 1/W
    """
    pk = np.asarray(pk, dtype=float)
    pu = np.asarray(pu, dtype=float)[:, None]
    pb = np.asarray(pb, dtype=float)[:, None]
    g_bu = np.asarray(g_bu, dtype=float)[:, None]
    sk = pk * g_ku
    return sk * pu * g_bu / ((pu + pb) * g_bu + sk + 1.0)


def snr_relay(pk, pb, g_ku, g_bu):
    """Wiretap SNR at the untrusted relay (inside the log of Eq. (18)).

    ``pk g_ku / (pb g_bu + 1)``: the BS's jamming lowers it.
    """
    pk = np.asarray(pk, dtype=float)
    pb = np.asarray(pb, dtype=float)[:, None]
    g_bu = np.asarray(g_bu, dtype=float)[:, None]
    return pk * g_ku / (pb * g_bu + 1.0)


def rate_bs(zeta, pk, pu, pb, g_ku, g_bu):
    """R_b^k[n] / B of Eq. (17) = zeta_k[n] log2(1 + SNR_b), bps/Hz, shape ``(N, K)``."""
    return np.asarray(zeta, dtype=float) * np.log2(1.0 + snr_bs(pk, pu, pb, g_ku, g_bu))


def rate_relay(zeta, pk, pb, g_ku, g_bu):
    """R_u^k[n] / B of Eq. (18) = zeta_k[n] log2(1 + SNR_u), bps/Hz, ``(N, K)``."""
    return np.asarray(zeta, dtype=float) * np.log2(1.0 + snr_relay(pk, pb, g_ku, g_bu))


def secrecy_rate(zeta, pk, pu, pb, g_ku, g_bu):
    """Per-slot secrecy rate 1/2 (R_b - R_u)^+, bps/Hz, shape ``(N, K)``.

    The 1/2 accounts for the two equal phases of each slot.
    """
    diff = rate_bs(zeta, pk, pu, pb, g_ku, g_bu) - rate_relay(zeta, pk, pb, g_ku, g_bu)
    return 0.5 * np.maximum(diff, 0.0)


def average_secrecy_rate(zeta, pk, pu, pb, g_ku, g_bu):
    """Eq. (19): ASR of each user, (1/N) sum_n 1/2 (R_b - R_u)^+, bps/Hz, ``(K,)``."""
    return secrecy_rate(zeta, pk, pu, pb, g_ku, g_bu).mean(axis=0)
