"""Named schemes and their run records.

A scheme is a function ``(params, ue, progress) -> RunResult``.  The
registry maps the names that the command line accepts (``initial``, and the
optimisation schemes that later modules register) to these functions.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .constraints import FeasibilityReport, check_constraints
from .design import Design
from .initial import initial_design
from .metrics import Metrics, evaluate
from .params import Params

__all__ = ["RunResult", "SCHEMES", "register_scheme", "run_scheme", "scheme_names",
           "InfeasibleStartError"]


@dataclass
class RunResult:
    """What one run of a scheme returns.

    Attributes
    ----------
    scheme : str
    design : Design
        The returned (binary, feasible) design.
    metrics : Metrics
        Exact figures of ``design``.
    report : FeasibilityReport
        C1 to C14 for ``design``.
    msee_history : list of float, Mbit/J
        The starting design's MSEE first, then one entry per iteration.
    records : list of dict
        Per-iteration details (block, solver status, times, ...).
    wall_s : float
        Wall time of the run, s.
    params : Params
    ue : (K, 2) array, m
    """

    scheme: str
    design: Design
    metrics: Metrics
    report: FeasibilityReport
    msee_history: list
    records: list = field(default_factory=list)
    wall_s: float = 0.0
    params: Params | None = None
    ue: np.ndarray | None = None

    def to_json(self) -> dict:
        out = {
            "scheme": self.scheme,
            **self.metrics.to_dict(),
            "feasible": self.report.feasible,
            "c13_mode": self.report.c13_mode,
            "violations": self.report.to_dict(),
            "msee_history": [float(x) for x in self.msee_history],
            "records": self.records,
            "wall_s": self.wall_s,
            "params": self.params.to_dict() if self.params is not None else None,
            "ue": None if self.ue is None else np.asarray(self.ue).tolist(),
            "design": self.design.to_dict(),
            "design_meta": {k: v for k, v in self.design.meta.items()
                            if isinstance(v, (int, float, str, bool))},
        }
        return out

    @classmethod
    def from_json(cls, data: dict) -> "RunResult":
        """The run of a :meth:`to_json` dict (for example a cache entry).

        The metrics and the C1 to C14 report are evaluated again from the
        stored design, parameters and users with the exact formulas; the
        stored figures are not trusted.  ``records`` and ``wall_s`` are the
        stored ones (``wall_s`` is the time of the run that made the entry).
        """
        from .design import Design
        if data.get("params") is None or data.get("ue") is None:
            raise ValueError("the run dict has no params or ue; it was not made by to_json")
        params = Params.from_dict(data["params"])
        ue = np.asarray(data["ue"], dtype=float)
        d = Design.from_dict(data["design"])
        d = d.with_(meta={**d.meta, **data.get("design_meta", {})})
        return cls(scheme=data["scheme"], design=d, metrics=evaluate(d, params, ue),
                   report=check_constraints(d, params),
                   msee_history=[float(x) for x in data["msee_history"]],
                   records=list(data.get("records", [])), wall_s=float(data.get("wall_s", 0.0)),
                   params=params, ue=ue)


SCHEMES: dict[str, Callable[..., RunResult]] = {}


def register_scheme(name: str):
    """Decorator: make ``fn(params, ue, progress=False) -> RunResult`` a named scheme."""
    def deco(fn):
        SCHEMES[name] = fn
        return fn
    return deco


def scheme_names() -> list:
    return list(SCHEMES)


def finish(scheme: str, design: Design, params: Params, ue: np.ndarray, history: list,
           records: list, t0: float) -> RunResult:
    """Build a RunResult with exact metrics and the feasibility report."""
    return RunResult(scheme=scheme, design=design, metrics=evaluate(design, params, ue),
                     report=check_constraints(design, params), msee_history=list(history),
                     records=records, wall_s=time.perf_counter() - t0, params=params,
                     ue=np.asarray(ue))


@register_scheme("initial")
def run_initial(params: Params, ue: np.ndarray, progress: bool = False, **options) -> RunResult:
    """The initial feasible design of Section IV (no optimisation)."""
    t0 = time.perf_counter()
    d = initial_design(params)
    m = evaluate(d, params, ue)
    return finish("initial", d, params, ue, [m.msee], [], t0)


def run_scheme(name: str, params: Params, ue: np.ndarray, progress: bool = False,
               **options) -> RunResult:
    """Run the scheme called ``name``; ``ValueError`` for an unknown name.

    ``options`` go to the scheme (for the optimisers: ``n_jobs``, ``start``,
    ``eps1``, ``max_passes`` / ``max_iter``, ``block_options``).
    """
    if name not in SCHEMES:
        raise ValueError(f"unknown scheme {name!r}; choose one of {', '.join(SCHEMES)}")
    return SCHEMES[name](params, ue, progress=progress, **options)


# ----------------------------------------------------------------- optimisers
class InfeasibleStartError(ValueError):
    """The start design fails a constraint that none of the scheme's blocks can change.

    For example MSEE-FTrj keeps the initial trajectory, so a P_lim below the
    initial loop's average flight power (C9) cannot be met by any of its
    designs; the run ends with this error instead of returning an infeasible
    design.
    """


def _check_start(name: str, design: Design, params: Params, blocks, objective: str) -> None:
    rep = check_constraints(design, params)
    failed = [c for c in rep.failed() if not (objective == "masr" and c == "C9")]
    from .subproblems.common import BLOCK_SPECS
    stuck = [c for c in failed if not any(c in BLOCK_SPECS[b].constraints for b in blocks)]
    if stuck:
        what = ", ".join(f"{c} by {rep[c].violation:.3g} {rep[c].unit}".strip() for c in stuck)
        raise InfeasibleStartError(
            f"{name} cannot reach a feasible design: the start design fails {what}, and "
            f"none of its blocks ({', '.join(blocks)}) changes what that constraint limits")


def default_mi_jobs() -> int:
    """Threads for the blocks of one maximum-improvement round (Algorithm 3).

    The paper solves the blocks of a round "in parallel"; so does the library,
    with two threads (:func:`thzuur_lib.bcd.run_max_improvement` says why
    threads), when it runs in a main process on a machine with at least two
    cores.  Inside a worker process (``reproduce``'s loky pool, which already
    runs several schemes at once) it stays at one.  ``$THZUUR_MI_JOBS``
    overrides both.  The answer does not depend on it: every block is
    deterministic, so one and two threads give the same design.
    """
    import multiprocessing
    env = os.environ.get("THZUUR_MI_JOBS", "").strip()
    if env:
        try:
            n = int(env)
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"THZUUR_MI_JOBS must be a positive integer (threads of an MSEE-MI "
                             f"round), got {env!r}")
        return n
    if multiprocessing.current_process().name != "MainProcess":
        return 1
    return 2 if (os.cpu_count() or 1) >= 2 else 1


def _bcd_scheme(name: str, blocks, mode: str, objective: str = "msee", defaults=None):
    def run(params: Params, ue: np.ndarray, progress: bool = False, n_jobs: int | None = None,
            start: Design | None = None, **options) -> RunResult:
        from .bcd import run_max_improvement, run_sequential
        options = {**(defaults or {}), **options}
        if n_jobs is None:
            n_jobs = default_mi_jobs() if mode == "mi" else 1
        t0 = time.perf_counter()
        d0 = initial_design(params) if start is None else start
        _check_start(name, d0, params, blocks, objective)
        if mode == "seq":
            d, hist, recs = run_sequential(d0, params, ue, blocks, objective=objective,
                                           progress=progress, desc=name, **options)
        else:
            d, hist, recs = run_max_improvement(d0, params, ue, blocks, objective=objective,
                                                n_jobs=n_jobs, progress=progress, desc=name,
                                                **options)
        return finish(name, d, params, ue, hist, recs, t0)
    run.__name__ = "run_" + name.replace("-", "_")
    run.__doc__ = f"{name}: {mode} block-coordinate ascent of the {objective} over blocks {list(blocks)}."
    return register_scheme(name)(run)


# MSEE-FPow has one block, so nothing else moves between its visits: (P4) runs
# Dinkelbach to |F| <= eps2 at every visit (no inexact step, no tight phase), with its
# accurately scaled objective (no loose options).  With the
# inexact (P4) the loop's stopping test stopped too early on some drops (seed 8: 96.5 %
# of the exact-P4 MSEE).
run_msee_fpow = _bcd_scheme("msee-fpow", ["p4"], "seq",
                            defaults={"block_options": {"p4": {"stall_tol": None}},
                                      "tight_below": None, "loose_options": {}})
run_msee_ftrj = _bcd_scheme("msee-ftrj", ["p1", "p2", "p3"], "mi")
run_msee_seq = _bcd_scheme("msee-seq", ["p1", "p2", "p3", "p4"], "seq")
run_msee_mi = _bcd_scheme("msee-mi", ["p1", "p2", "p3", "p4"], "mi")
run_masr_seq = _bcd_scheme("masr-seq", ["p1", "p2", "p3", "p4"], "seq", objective="masr")
