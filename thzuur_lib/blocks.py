"""The acceptance rule shared by every block and every algorithm.

A block solver (``solve_p1`` ... ``solve_p4`` in :mod:`thzuur_lib.subproblems`)
returns a :class:`BlockProposal`.  :func:`apply_block` turns it into a step:

* the proposal's exact objective is evaluated with the model's formulas
  (MSEE, or min ASR for MASR-Seq), and its feasibility with
  :func:`~thzuur_lib.constraints.check_constraints`;
* it is accepted only if it is feasible and its objective does not fall
  below the current one; otherwise the current design is kept;
* a solver exception never escapes: it is recorded and the design is kept.

Every call returns a record (a dict) with the block name, the verdict and the
reason, the solver status, the objective before and after, the convex
model's own estimate, the wall time and the time inside the solver.
"""
from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .constraints import check_constraints
from .design import Design
from .metrics import evaluate
from .params import Params

__all__ = ["BlockProposal", "apply_block", "objective_value", "failed_constraints", "OBJECTIVES"]

OBJECTIVES = ("msee", "masr")


@dataclass
class BlockProposal:
    """What a block solver proposes.

    Attributes
    ----------
    design : Design
        The proposed design (binary schedule; all blocks other than the
        solved one unchanged).
    status : str
        Solver status of the last convex solve (``"optimal"``, ...).
    solve_s : float
        Wall time of the whole block (all SCA / Dinkelbach rounds), s.
    solver_s : float
        Time inside the solver(s), s.
    model_value : float or None
        The convex model's estimate of the objective at its optimum, in the
        objective's reporting unit (Mbit/J for MSEE, bps/Hz for MASR).
    info : dict
        Block-specific details (inner iterations, penalty, relaxed MSEE, ...).
    """

    design: Design
    status: str
    solve_s: float = 0.0
    solver_s: float = 0.0
    model_value: float | None = None
    info: dict = field(default_factory=dict)


def objective_value(design: Design, params: Params, ue: np.ndarray, objective: str = "msee") -> float:
    """Exact objective: MSEE (Mbit/J) or min-ASR (bps/Hz)."""
    m = evaluate(design, params, ue)
    if objective == "msee":
        return m.msee
    if objective == "masr":
        return m.masr
    raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")


def failed_constraints(design: Design, params: Params, objective: str = "msee"):
    """The feasibility part of the acceptance rule: ``(report, failed names)``.

    C1 to C14 must hold, except C9 for ``objective="masr"`` (MASR-Seq ignores
    the flight-power limit).  Every block calls this one function.
    """
    rep = check_constraints(design, params)
    failed = rep.failed()
    if objective == "masr":
        failed = [c for c in failed if c != "C9"]
    return rep, failed


def apply_block(name: str, solver_fn: Callable[..., BlockProposal], design: Design,
                params: Params, ue: np.ndarray, objective: str = "msee",
                current_value: float | None = None, **kwargs) -> tuple[Design, dict]:
    """Run one block and apply the acceptance rule.

    Parameters
    ----------
    name : str
        Block name for the record (``"p1"``, ...).
    solver_fn : callable
        ``solver_fn(design, params, ue, objective=..., **kwargs) -> BlockProposal``.
    design : Design
        Current (feasible) design.
    objective : {"msee", "masr"}
    current_value : float, optional
        Exact objective of ``design`` (computed if not given).

    Returns
    -------
    design : Design
        The proposal if accepted, else ``design``.
    record : dict
    """
    before = objective_value(design, params, ue, objective) if current_value is None else current_value
    t0 = time.perf_counter()
    rec = {"block": name, "objective": objective, "before": before, "after": before,
           "accepted": False, "reason": "", "status": "", "model_value": None,
           "solve_s": 0.0, "solver_s": 0.0}
    try:
        prop = solver_fn(design, params, ue, objective=objective, **kwargs)
    except Exception as exc:  # a failed block never crashes a run
        rec.update(status="exception", reason=f"{type(exc).__name__}: {str(exc)[:200]}",
                   solve_s=time.perf_counter() - t0,
                   traceback=traceback.format_exc(limit=3)[-600:])
        return design, rec
    rec.update(status=prop.status, model_value=prop.model_value, solve_s=prop.solve_s,
               solver_s=prop.solver_s,
               info={k: v for k, v in prop.info.items()
                     if isinstance(v, (int, float, str, bool, type(None), list))})
    try:
        value = objective_value(prop.design, params, ue, objective)
        rep, failed = failed_constraints(prop.design, params, objective)
    except Exception as exc:
        rec.update(reason=f"could not evaluate proposal: {type(exc).__name__}: {exc}")
        return design, rec
    rec["proposal_value"] = value
    if failed:
        worst = {c: rep[c].violation for c in failed}
        rec["reason"] = "infeasible proposal: " + ", ".join(f"{c} by {v:.3g} {rep[c].unit}" for c, v in worst.items())
        return design, rec
    if not np.isfinite(value) or value < before:
        rec["reason"] = f"objective would fall from {before:.6g} to {value:.6g}"
        return design, rec
    rec.update(accepted=True, after=value, reason="accepted")
    return prop.design, rec
