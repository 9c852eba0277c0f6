"""The design variables of problem (P): schedule, powers, trajectory, velocity."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

__all__ = ["Design"]


@dataclass(frozen=True)
class Design:
    """One point of problem (P).

    Attributes
    ----------
    zeta : (N, K) array
        Schedule zeta_k[n] (binary in a returned design, C1).
    pk : (N, K) array, W
        User transmit powers p_k[n].
    pu : (N,) array, W
        Relay (UUR) forwarding power p_u[n].
    pb : (N,) array, W
        BS jamming power p_b[n].
    q : (N, 2) array, m
        Horizontal UAV position q[n], slots n = 1..N (``q[0]`` and ``q[-1]``
        are the start and end point q_I, C10).
    v : (N, 2) array, m/s
        UAV velocity v[n].
    meta : dict
        Free-form notes (e.g. which initial path was used).
    """

    zeta: np.ndarray
    pk: np.ndarray
    pu: np.ndarray
    pb: np.ndarray
    q: np.ndarray
    v: np.ndarray
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        for name in ("zeta", "pk", "pu", "pb", "q", "v"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        N, K = self.zeta.shape if self.zeta.ndim == 2 else (None, None)
        if N is None:
            raise ValueError(f"zeta must have shape (N, K), got {self.zeta.shape}")
        expect = {"pk": (N, K), "pu": (N,), "pb": (N,), "q": (N, 2), "v": (N, 2)}
        for name, shape in expect.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {getattr(self, name).shape}")

    @property
    def N(self) -> int:
        return self.zeta.shape[0]

    @property
    def K(self) -> int:
        return self.zeta.shape[1]

    def with_(self, **changes: Any) -> "Design":
        """A copy with some blocks replaced."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-ready arrays (lists)."""
        return {name: getattr(self, name).tolist() for name in ("zeta", "pk", "pu", "pb", "q", "v")}

    @classmethod
    def from_dict(cls, data: dict) -> "Design":
        return cls(**{k: np.asarray(data[k]) for k in ("zeta", "pk", "pu", "pb", "q", "v")})
