"""Feasibility checker for the constraints C1 to C14 of problem (P).

Indexing: slots are ``n = 1..N`` in the paper and ``0..N-1`` here.  C10 pins
the first and the last slot to q_I (the paper writes ``q[0] = q[N]``; with N
positions this is ``q[1] = q[N]``, as in the paper's initial paths, where
``t`` runs over N points from pi/2 to 5 pi/2).  C11 links consecutive slots,
``q[n+1] = q[n] + v[n] dt`` for ``n = 1..N-1``, and C13 bounds
``||v[n+1] - v[n]||`` by ``a_max`` (as printed, ``c13_mode="per-slot"``) or by
``a_max dt`` (``c13_mode="physical"``).  C3 is one budget shared by the
users as printed (``c3_mode="sum"``) or one per user (``c3_mode="per-user"``).

Each constraint is reported with the largest violation in its own unit
(0 when it holds) and holds when that violation is at most ``tol`` times the
constraint's scale (its right-hand side, or 1 for C1 and C2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .design import Design
from .params import Params
from .power import flight_power

__all__ = ["ConstraintResult", "FeasibilityReport", "check_constraints", "c3_average", "CONSTRAINTS"]

CONSTRAINTS = {
    "C1": ("binary schedule zeta_k[n] in {0, 1}", ""),
    "C2": ("at most one user per slot", ""),
    "C3": ("average user power (1/N) sum_n [sum_k] zeta p_k <= p_k^ave", "W"),
    "C4": ("0 <= p_k[n] <= p_k^max", "W"),
    "C5": ("average relay power <= p_u^ave", "W"),
    "C6": ("0 <= p_u[n] <= p_u^max", "W"),
    "C7": ("average jamming power <= p_b^ave", "W"),
    "C8": ("0 <= p_b[n] <= p_b^max", "W"),
    "C9": ("average flight power <= P_lim", "W"),
    "C10": ("q[1] = q[N] = q_I", "m"),
    "C11": ("q[n+1] = q[n] + v[n] dt", "m"),
    "C12": ("||v[n]|| <= v_max", "m/s"),
    "C13": ("||v[n+1] - v[n]|| <= a_max (per slot) or a_max dt (physical)", "m/s"),
    "C14": ("||q[n] - q_b|| <= R2", "m"),
}


@dataclass(frozen=True)
class ConstraintResult:
    name: str
    holds: bool
    violation: float
    unit: str
    description: str


@dataclass(frozen=True)
class FeasibilityReport:
    """Per-constraint verdicts; ``feasible`` is True when all hold."""

    results: dict
    c13_mode: str
    tol: float = 1e-6

    @property
    def feasible(self) -> bool:
        return all(r.holds for r in self.results.values())

    def failed(self) -> list:
        return [name for name, r in self.results.items() if not r.holds]

    def violations(self) -> dict:
        return {name: r.violation for name, r in self.results.items()}

    def to_dict(self) -> dict:
        return {name: {"holds": r.holds, "violation": r.violation, "unit": r.unit}
                for name, r in self.results.items()}

    def __getitem__(self, name: str) -> ConstraintResult:
        return self.results[name]

    def __str__(self) -> str:
        lines = [f"constraints C1-C14 (C13 read {self.c13_mode}): "
                 + ("all hold" if self.feasible else "FAILED " + ", ".join(self.failed()))]
        for name, r in self.results.items():
            mark = "ok " if r.holds else "BAD"
            lines.append(f"  {mark} {name:>3}  violation {r.violation:.3g} {r.unit:<4} {r.description}")
        return "\n".join(lines)


def _pos(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.max(np.maximum(x, 0.0))) if x.size else 0.0


def c3_average(zeta, pk, params: Params):
    """Left side of C3, W: shared budget (``c3_mode="sum"``, a scalar) or per user ((K,))."""
    zp = np.asarray(zeta) * np.asarray(pk)
    if params.c3_mode == "per-user":
        return zp.mean(axis=0)
    return float(np.mean(np.sum(zp, axis=1)))


def check_constraints(design: Design, params: Params, tol: float = 1e-6,
                      c13_mode: str | None = None) -> FeasibilityReport:
    """Check a design against C1 to C14.

    Parameters
    ----------
    design : Design
    params : Params
    tol : float
        Relative tolerance (of each constraint's scale) below which a
        violation counts as zero.
    c13_mode : {"per-slot", "physical"}, optional
        Reading of C13; defaults to ``params.c13_mode``.
    """
    mode = c13_mode or params.c13_mode
    if mode not in ("per-slot", "physical"):
        raise ValueError(f"c13_mode must be 'per-slot' or 'physical', got {mode!r}")
    if design.N != params.N:
        raise ValueError(f"design has N = {design.N} slots but params give N = {params.N}")
    z, pk, pu, pb, q, v = design.zeta, design.pk, design.pu, design.pb, design.q, design.v
    qI = np.asarray(params.q_I)
    qb = np.asarray(params.q_b)
    dv_max = params.a_max if mode == "per-slot" else params.a_max * params.dt
    viol = {
        "C1": (float(np.max(np.minimum(np.abs(z), np.abs(1.0 - z)))), 1.0),
        "C2": (_pos(z.sum(axis=1) - 1.0), 1.0),
        "C3": (_pos(c3_average(z, pk, params) - params.pk_ave), params.pk_ave),
        "C4": (max(_pos(-pk), _pos(pk - params.pk_max)), params.pk_max),
        "C5": (_pos(np.mean(pu) - params.pu_ave), params.pu_ave),
        "C6": (max(_pos(-pu), _pos(pu - params.pu_max)), params.pu_max),
        "C7": (_pos(np.mean(pb) - params.pb_ave), params.pb_ave),
        "C8": (max(_pos(-pb), _pos(pb - params.pb_max)), params.pb_max),
        "C9": (_pos(np.mean(flight_power(v, params)) - params.P_lim), params.P_lim),
        "C10": (float(max(np.linalg.norm(q[0] - qI), np.linalg.norm(q[-1] - qI))), params.R_u),
        "C11": (float(np.max(np.linalg.norm(q[1:] - q[:-1] - v[:-1] * params.dt, axis=1))),
                params.v_max * params.dt),
        "C12": (_pos(np.linalg.norm(v, axis=1) - params.v_max), params.v_max),
        "C13": (_pos(np.linalg.norm(v[1:] - v[:-1], axis=1) - dv_max), dv_max),
        "C14": (_pos(np.linalg.norm(q - qb, axis=1) - params.R2), params.R2),
    }
    results = {}
    for name, (val, scale) in viol.items():
        desc, unit = CONSTRAINTS[name]
        results[name] = ConstraintResult(name, bool(val <= tol * scale), float(val), unit, desc)
    return FeasibilityReport(results=results, c13_mode=mode, tol=tol)
