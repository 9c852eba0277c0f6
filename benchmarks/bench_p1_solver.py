"""Clarabel's settings for block (P1), compared on the same problems.

One run of a scheme (MSEE-Seq on the paper drop by default) follows the library's own
route; every (P1.2) it solves is also solved, on the same data, with Clarabel's
default step-length rule (``min_switch_step_length=0.1``: switch to dual scaling for
the exponential cones after a short step) instead of the library's
(``min_switch_step_length=0``, :data:`thzuur_lib.subproblems.p1_schedule_power.P1_ATTEMPTS`).
``--block p4`` does the same for the (P4.5) models, to show why (P4) keeps the default.

Prints, per block and per pair of statuses, the number of solves, the interior-point
iterations and the solver wall time of both settings, the largest relative difference
of the model's optimal value, and the machine.  Run:
``python benchmarks/bench_p1_solver.py [--scheme msee-seq] [--drop paper|SEED] [--block p1]``.
"""
from __future__ import annotations

import argparse
import collections
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_schemes import machine  # noqa: E402

from thzuur_lib import Params, bcd, run_scheme, user_positions  # noqa: E402
from thzuur_lib import solver as _solver  # noqa: E402
from thzuur_lib.subproblems import p1_schedule_power, p4_trajectory  # noqa: E402

#: Clarabel's own default (``clarabel.DefaultSettings().min_switch_step_length``).
CLARABEL_DEFAULT_SWITCH = 0.1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", default="msee-seq")
    ap.add_argument("--drop", default="paper", help="'paper' or a seed")
    ap.add_argument("--block", choices=("p1", "p4"), default="p1")
    args = ap.parse_args(argv)
    warnings.filterwarnings("ignore", message="Solution may be inaccurate")

    # the block's chains: (P4) has a second one for the drivers' loose phase (gap_tol)
    chains = {"p1": (p1_schedule_power.P1_ATTEMPTS,),
              "p4": (p4_trajectory.P4_ATTEMPTS,
                     _solver.gap_attempts(bcd.LOOSE_OPTIONS["p4"]["gap_tol"]))}[args.block]
    switch = chains[0][0][2].get("min_switch_step_length", CLARABEL_DEFAULT_SWITCH)
    other = CLARABEL_DEFAULT_SWITCH if switch == 0 else 0.0
    rows = []
    library_solve = _solver.solve_problem

    def both(prob, attempts=_solver.ATTEMPTS, accept=None):
        if not any(attempts is c for c in chains):
            return library_solve(prob, attempts, accept)
        _, solver, lib_opts = attempts[0]
        t0 = time.perf_counter()
        prob.solve(solver=solver, warm_start=False,
                   **{**lib_opts, "min_switch_step_length": other})
        alt = (prob.status, prob.solver_stats.num_iters, time.perf_counter() - t0, prob.value)
        # the library's own solve last, so that the run keeps its own route (the
        # iterations are those of the attempt that answered, nearly always the first)
        info = library_solve(prob, attempts, accept)
        rows.append(((info.status, prob.solver_stats.num_iters, info.wall_s, prob.value), alt))
        return info

    _solver.solve_problem = both
    try:
        p = Params()
        ue = user_positions(p, drop=args.drop)
        run = run_scheme(args.scheme, p, ue)
    finally:
        _solver.solve_problem = library_solve

    print(f"{args.scheme}, drop {args.drop}: every {args.block} model solved with "
          f"min_switch_step_length = {switch:g} (library) and {other:g}; "
          f"the run's MSEE {run.metrics.msee:.3f} Mbit/J")
    groups = collections.defaultdict(list)
    for lib, alt in rows:
        groups[(lib[0], alt[0])].append((lib, alt))
    print(f"{'status (library / other)':40s} {'solves':>6s} {'iterations':>17s} {'wall s':>15s} "
          f"{'max rel. diff':>13s}")
    for (s_lib, s_alt), g in sorted(groups.items()):
        it = (sum(x[0][1] for x in g), sum(x[1][1] for x in g))
        wall = (sum(x[0][2] for x in g), sum(x[1][2] for x in g))
        diff = max((abs(a[3] - b[3]) / max(abs(a[3]), 1e-12) for a, b in g
                    if a[3] is not None and b[3] is not None), default=float("nan"))
        print(f"{s_lib + ' / ' + s_alt:40s} {len(g):6d} {it[0]:8d} {it[1]:8d} "
              f"{wall[0]:7.2f} {wall[1]:7.2f} {diff:13.1e}")
    it = (sum(x[0][1] for x in rows), sum(x[1][1] for x in rows))
    wall = (sum(x[0][2] for x in rows), sum(x[1][2] for x in rows))
    print(f"{'all':40s} {len(rows):6d} {it[0]:8d} {it[1]:8d} {wall[0]:7.2f} {wall[1]:7.2f}")
    print("machine:", machine())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
