"""Where each claim of Section IV is registered, beside the function that checks it.

A check module writes the claim's words above its check::

    @claim("fig2-iterations", text="...", rule="...")
    def f2_iter(res): ...

and a check built by a factory is registered with a call,
``f2_joint_gain = claim("fig2-joint-gain", text=..., rule=...)(gain_claim(JOINT))``.
The figure is the part of the id before its first hyphen.
:data:`~thzuur_lib.reproduce.claims.CLAIMS` lists the registered claims
by figure number, each figure's claims in the order their module defines them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

__all__ = ["Claim", "claim", "registered"]


@dataclass(frozen=True)
class Claim:
    """One claim of Section IV: ``check(results)`` -> ``(verdict, numbers, note)`` or None."""

    id: str
    figure: str
    text: str
    rule: str
    check: Callable[[dict], tuple | None]


_REGISTRY: dict = {}  # id -> Claim, in the order of registration


def claim(id: str, *, text: str, rule: str):
    """A decorator that registers ``check`` as the check of claim ``id`` and returns it unchanged.

    Registering an id again from the module that holds it (a reload) replaces it in place;
    from another module it is an error.
    """
    figure = id.split("-", 1)[0]
    if not (figure.startswith("fig") and figure[3:].isdigit() and figure != id):
        raise ValueError(f"claim id {id!r} does not start with its figure, as 'fig2-...'")

    def register(check):
        old = _REGISTRY.get(id)
        if old is not None and old.check.__module__ != check.__module__:
            raise ValueError(f"claim {id!r} is already checked in {old.check.__module__}")
        _REGISTRY[id] = Claim(id, figure, text, rule, check)
        return check
    return register


def registered() -> list:
    """The registered claims by figure number; each figure's claims keep their order."""
    return sorted(_REGISTRY.values(), key=lambda c: int(c.figure[3:]))
