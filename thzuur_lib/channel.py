"""THz line-of-sight channel (Eq. (1) of the paper and the BS link).

Shape convention, kept across the library: a quantity per slot and user is
``(N, K)``; per slot ``(N,)``; trajectories ``(N, 2)``; users ``(K, 2)``.
"""
from __future__ import annotations

import numpy as np

from .params import Params

__all__ = ["distance_uav_users", "distance_uav_bs", "thz_gain", "inverse_path_loss",
           "gain_users", "gain_bs", "normalised_gain_users", "normalised_gain_bs"]


def distance_uav_users(q: np.ndarray, ue: np.ndarray, H: float) -> np.ndarray:
    """d_ku[n] = sqrt(||q[n] - q_k||^2 + H^2), shape ``(N, K)``, m.

    Parameters
    ----------
    q : (N, 2) array, m
    ue : (K, 2) array, m
    H : float, m
    """
    q = np.asarray(q, dtype=float)
    ue = np.asarray(ue, dtype=float)
    diff = q[:, None, :] - ue[None, :, :]
    return np.sqrt(np.sum(diff ** 2, axis=-1) + H ** 2)


def distance_uav_bs(q: np.ndarray, q_b, H: float) -> np.ndarray:
    """d_bu[n] = sqrt(||q[n] - q_b||^2 + H^2), shape ``(N,)``, m."""
    q = np.asarray(q, dtype=float)
    return np.sqrt(np.sum((q - np.asarray(q_b, dtype=float)) ** 2, axis=-1) + H ** 2)


def thz_gain(d, beta0: float, a_f: float):
    """Eq. (1): h = beta0 exp(-a_f d) / d^2 (linear power gain).

    Parameters
    ----------
    d : array, m
    beta0 : float, linear gain at 1 m
    a_f : float, 1/m
    """
    d = np.asarray(d, dtype=float)
    return beta0 * np.exp(-a_f * d) / d ** 2


def inverse_path_loss(d, a_f: float):
    """d^2 exp(a_f d), the inverse of Eq. (1)'s gain up to beta0: h = beta0 / (d^2 exp(a_f d)).

    The trajectory block (P4) bounds this function of the distance (the
    constraints (43e), (43f); Lemma 3's ``x^2 exp(p x)``).

    Parameters
    ----------
    d : array, m
    a_f : float, 1/m

    Returns
    -------
    array, m^2 (same shape as ``d``)
    """
    d = np.asarray(d, dtype=float)
    return d ** 2 * np.exp(a_f * d)


def gain_users(q, ue, params: Params) -> np.ndarray:
    """h_ku[n] of Eq. (1), shape ``(N, K)``."""
    return thz_gain(distance_uav_users(q, ue, params.H), params.beta0, params.a_f)


def gain_bs(q, params: Params) -> np.ndarray:
    """h_bu[n], shape ``(N,)``."""
    return thz_gain(distance_uav_bs(q, params.q_b, params.H), params.beta0, params.a_f)


def normalised_gain_users(q, ue, params: Params) -> np.ndarray:
    """g_ku[n] = h_ku[n] / N0, shape ``(N, K)``, 1/W."""
    return gain_users(q, ue, params) / params.N0


def normalised_gain_bs(q, params: Params) -> np.ndarray:
    """g_bu[n] = h_bu[n] / N0, shape ``(N,)``, 1/W."""
    return gain_bs(q, params) / params.N0
