"""Block-coordinate drivers: sequential (Algorithm 2) and maximum improvement (Algorithm 3).

Both drivers share the acceptance rule of :func:`thzuur_lib.blocks.apply_block`
(exact objective, feasibility C1 to C14, never a loss), so the objective
history never falls.

* :func:`run_sequential` (MSEE-Seq, MASR-Seq): the blocks in turn; one
  *iteration* is one block step, as the counter ``l`` of Algorithm 2 counts
  them.  The loop stops when a whole pass over the blocks raises the
  objective by a fraction below ``eps1``.
* :func:`run_max_improvement` (MSEE-MI, MSEE-FTrj): every block is solved from
  the same point (in ``n_jobs`` threads when ``n_jobs > 1``) and the one with
  the largest exact gain is kept; one iteration is one such round.  The loop
  stops when the best fractional gain is below ``eps1``.  Threads, not
  processes: most of a block's time is spent inside Clarabel, which releases
  the GIL, and threads cost nothing to start, where two loky processes took
  about 1 s (measured on the paper drop: MSEE-FTrj 1.95 s with threads
  against 3.30 s when it started the processes).

Inexact early, tight at the end.  The blocks stop early by default (the
stall rules of (P1) and (P4)), which is cheap while the loop is far from
converged, but the loop's stopping test must not be fooled by a block that
stopped early.  Both drivers therefore switch to :data:`TIGHT_OPTIONS` once a
pass (or round) gains less than ``tight_below * eps1``, and they stop only
after a tight pass (or round) gains less than ``eps1``.  ``tight_below=None``
keeps the inexact blocks to the end.  Before that, the blocks run with
:data:`LOOSE_OPTIONS` (the caller's ``block_options`` override both).
"""
from __future__ import annotations

import contextlib
import time
from typing import Sequence

import numpy as np
from tqdm.auto import tqdm

from .blocks import apply_block, objective_value
from .design import Design
from .metrics import evaluate
from .params import Params

__all__ = ["run_sequential", "run_max_improvement", "iteration_record", "TIGHT_OPTIONS",
           "LOOSE_OPTIONS", "P1_STALL_TOL", "check_block_options"]

#: Stall rule of (P1) inside the drivers: a solve whose best rounding rises by less than
#: 1e-4 (relative, a tenth of the default ``eps1``) counts as no progress (the block's
#: own default, 1e-5, let a visit go on for ten solves that gained 1e-4 in all).
P1_STALL_TOL = 1e-4

#: Block options of the *tight* phase (see the module docstring): (P1) waits four
#: non-improving solves instead of three, (P4) stalls at a 0.02 % rise instead of 0.2 %.
TIGHT_OPTIONS = {"p1": {"patience": 4, "stall_tol": P1_STALL_TOL}, "p4": {"stall_tol": 2e-4}}

#: Block options of the *loose* phase: (P4) hands its objective to the solver unscaled
#: (``objective_scale=1``; its own default, used in the tight phase and by a block run
#: alone, is :data:`~thzuur_lib.subproblems.p4_trajectory.OBJECTIVE_SCALE`).  The
#: scaled solve is accurate near a Dinkelbach fixed point, and it makes every (P4)
#: visit cheaper; but with it from the first pass the joint schemes ended lower
#: (MSEE-Seq on seeds 0, 6, 9: 47.26, 46.44, 46.45 Mbit/J against 48.58, 47.50, 47.22
#: unscaled throughout; with the scale in the tight phase only: 48.60, 47.31, 46.71, in
#: 85, 79 and 63 solves against 97, 91 and 120).  Block ascent on a non-convex problem
#: ends at a point that depends on the route, and the looser early steps led to
#: better end points on most drops tried.  (P4) also stops Clarabel at a duality gap of
#: 1e-5 instead of 1e-6 (``gap_tol``): the unscaled objective is near 0 at the optimum, so
#: the gap test is an absolute one, and the last 5 to 10 of the 30 to 45 interior-point
#: iterations of a loose (P4.5) solve only took the gap from 1e-5 to 1e-6 (the P4 chapter
#: measures one).  ``bench_schemes.py --against 6741c85 --seeds 0-9`` (paper drop and ten
#: seeds): MSEE-Seq 67.1 s against 72.9 s, MSEE-MI 82.8 against 95.1 s, MASR-Seq 55.7
#: against 58.8 s; mean MSEE of 99.64 % (MSEE-Seq) and 99.53 % (MSEE-MI) of the
#: reference c8c8c05 on the seeds, against 99.46 % and 99.19 %.
LOOSE_OPTIONS = {"p1": {"stall_tol": P1_STALL_TOL},
                 "p4": {"objective_scale": 1.0, "gap_tol": 1e-5}}


def _options(b: str, opts: dict, tight: bool, tight_options: dict, loose_options: dict) -> dict:
    """A block's options: the tight or the loose phase's, overridden by the caller's own."""
    return {**(tight_options if tight else loose_options).get(b, {}), **opts.get(b, {})}


def _blocks():
    from .subproblems import BLOCKS
    return BLOCKS


def check_block_options(blocks: Sequence[str], *option_sets: dict | None) -> None:
    """``ValueError`` for a block name or a block option that does not exist.

    A block's failure never stops a run (:func:`~thzuur_lib.blocks.apply_block`
    records it), so a misspelt option would otherwise only show as a block
    that is rejected at every visit.
    """
    from .subproblems import block_options
    fns = _blocks()
    for b in blocks:
        if b not in fns:
            raise ValueError(f"unknown block {b!r}; choose from {', '.join(fns)}")
    for opts in option_sets:
        for b, o in (opts or {}).items():
            if b not in fns:
                raise ValueError(f"options for unknown block {b!r}; choose from {', '.join(fns)}")
            takes = block_options(fns[b])
            unknown = [] if takes is None else sorted(set(o) - set(takes))
            if unknown:
                raise ValueError(f"unknown option(s) {unknown} for block {b}; it takes "
                                 f"{', '.join(takes)}")


def _setup(design, params, ue, blocks, objective, eps1, block_options, tight_options,
           loose_options):
    """What both drivers start from: eps1, the options, the start value and history."""
    eps1 = params.eps1 if eps1 is None else eps1
    opts = block_options or {}
    tight_opts = TIGHT_OPTIONS if tight_options is None else tight_options
    loose_opts = LOOSE_OPTIONS if loose_options is None else loose_options
    check_block_options(blocks, opts, tight_opts, loose_opts)
    cur = objective_value(design, params, ue, objective)
    return eps1, opts, (tight_opts, loose_opts), cur, [evaluate(design, params, ue).msee]


def iteration_record(it: int, block: str, design: Design, params: Params, ue, t0: float,
                     steps: list) -> dict:
    m = evaluate(design, params, ue)
    return {"iteration": it, "block": block, "msee": m.msee, "masr": m.masr, "afpc": m.afpc,
            "elapsed_s": time.perf_counter() - t0, "steps": steps}


def _bar(progress: bool, total: int, desc: str):
    return tqdm(total=total, desc=desc, disable=not progress, leave=False, unit="it")


def run_sequential(design: Design, params: Params, ue: np.ndarray, blocks: Sequence[str],
                   objective: str = "msee", eps1: float | None = None, max_passes: int = 30,
                   progress: bool = False, desc: str = "seq", block_options: dict | None = None,
                   tight_below: float | None = 10.0, tight_options: dict | None = None,
                   loose_options: dict | None = None):
    """Algorithm 2 over ``blocks`` from ``design``.

    Returns
    -------
    design : Design
        Final design (feasible, binary).
    history : list of float
        Exact MSEE (Mbit/J) of the start, then after each block step.
    records : list of dict
        One per block step: block, verdict, solver status and times, MSEE,
        MASR, AFPC.
    """
    eps1, opts, phase_opts, cur, history = _setup(design, params, ue, blocks, objective, eps1,
                                                  block_options, tight_options, loose_options)
    fns = _blocks()
    tight = False
    t0 = time.perf_counter()
    records = []
    it = 0
    with _bar(progress, max_passes * len(blocks), desc) as bar:
        for _ in range(max_passes):
            start = cur
            for b in blocks:
                design, rec = apply_block(b, fns[b], design, params, ue, objective=objective,
                                          current_value=cur,
                                          **_options(b, opts, tight, *phase_opts))
                rec["tight"] = tight
                cur = rec["after"]
                it += 1
                records.append(iteration_record(it, b, design, params, ue, t0, [rec]))
                history.append(records[-1]["msee"])
                bar.update(1)
                bar.set_postfix({"msee": f"{history[-1]:.3f}", "block": b})
            if start <= 0:
                break
            gain = (cur - start) / abs(start)
            if gain < eps1:
                if tight or tight_below is None:
                    break
                tight = True          # confirm the stop with tight blocks
            elif tight_below is not None and gain < tight_below * eps1:
                tight = True
    return design, history, records


def _solve_one(b, design, params, ue, objective, cur, options):
    return apply_block(b, _blocks()[b], design, params, ue, objective=objective,
                       current_value=cur, **options)


def run_max_improvement(design: Design, params: Params, ue: np.ndarray, blocks: Sequence[str],
                        objective: str = "msee", eps1: float | None = None, max_iter: int = 40,
                        n_jobs: int = 1, progress: bool = False, desc: str = "mi",
                        block_options: dict | None = None, tight_below: float | None = 10.0,
                        tight_options: dict | None = None, loose_options: dict | None = None):
    """Algorithm 3 over ``blocks`` from ``design``; ``n_jobs`` threads per round.

    Returns ``(design, history, records)`` as :func:`run_sequential`; each
    record's ``steps`` holds the outcome of every block of that round.
    """
    eps1, opts, phase_opts, cur, history = _setup(design, params, ue, blocks, objective, eps1,
                                                  block_options, tight_options, loose_options)
    tight = False
    t0 = time.perf_counter()
    records = []
    pool = contextlib.nullcontext()
    quiet = contextlib.nullcontext()
    if n_jobs != 1 and len(blocks) > 1:
        from .interrupt import ThreadPool
        from .solver import quiet_inaccurate
        pool = ThreadPool(n_jobs)     # non-daemon threads, stopped cleanly by Ctrl-C
        quiet = quiet_inaccurate()    # the solver's warning filter, once for all threads
    with _bar(progress, max_iter, desc) as bar, quiet, pool as parallel:
        for it in range(1, max_iter + 1):
            if parallel is not None:
                outs = parallel.map(_solve_one, [(b, design, params, ue, objective, cur,
                                                  _options(b, opts, tight, *phase_opts))
                                                 for b in blocks])
            else:
                outs = [_solve_one(b, design, params, ue, objective, cur,
                                   _options(b, opts, tight, *phase_opts)) for b in blocks]
            steps = [rec for _, rec in outs]
            best = int(np.argmax([rec["after"] for rec in steps]))
            new_design, best_rec = outs[best]
            gain = best_rec["after"] - cur
            if best_rec["accepted"] and gain > 0:
                design, cur = new_design, best_rec["after"]
                chosen = blocks[best]
            else:
                chosen = "none"
            records.append(iteration_record(it, chosen, design, params, ue, t0, steps))
            history.append(records[-1]["msee"])
            bar.update(1)
            bar.set_postfix({"msee": f"{history[-1]:.3f}", "block": chosen})
            for rec in steps:
                rec["tight"] = tight
            old = cur - gain
            if old <= 0:
                break
            if chosen == "none" or gain / abs(old) < eps1:
                if tight or tight_below is None:
                    break
                tight = True          # confirm the stop with tight blocks
            elif tight_below is not None and gain / abs(old) < tight_below * eps1:
                tight = True
    return design, history, records
