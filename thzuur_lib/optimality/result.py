"""The record of one certified bound."""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Bound"]


@dataclass(frozen=True)
class Bound:
    """A certified upper bound on the optimal MSEE of (P) for one setting.

    Attributes
    ----------
    name : str
        Short key (``"crude"``, ``"shares"``, ``"budgets"``, ``"reach"``,
        ``"path"``, ``"path+flight"``).
    title : str
        What the bound uses, in a few words.
    msee : float, Mbit/J
        The bound: no design satisfying C1 to C14 has a larger MSEE.
    rate : float or None, bps/Hz
        The bound on ``min_k ASR_k`` it divides by ``power`` (None when the
        rate and the power are bounded jointly).
    power : float, W
        The lower bound on the mean flight power it uses.
    prices : Prices or None
        The weights and budget prices the bound was evaluated at.
    details : dict
        Bound-specific numbers (JSON-ready).
    """

    name: str
    title: str
    msee: float
    rate: float | None
    power: float
    prices: object = None
    details: dict = field(default_factory=dict)

    def gap_to(self, msee: float) -> float:
        """Relative gap ``bound / msee - 1`` to an achieved MSEE (Mbit/J)."""
        return self.msee / msee - 1.0

    def to_dict(self) -> dict:
        return {"name": self.name, "title": self.title, "msee": self.msee, "rate": self.rate,
                "power": self.power,
                "prices": None if self.prices is None else self.prices.to_dict(),
                "details": self.details}
