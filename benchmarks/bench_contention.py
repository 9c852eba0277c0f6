"""Does a run on the other core slow the timings a chapter glues?

The book build's background worker (``book/_ext/prefetch_runs.py``) runs the
results chapter's jobs on one core while a chapter executes on the other.
This script times one (P1) and one (P4) block on the default setup from the
initial design, ``--reps`` times each, in three phases: alone, beside a second
process that runs MSEE-FTrj and MSEE-FPow in a loop (the worker's first jobs),
and alone again.  It prints the median and the range of each phase.

    python benchmarks/bench_contention.py [--reps 8] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

LOAD = """
import time
import thzuur_lib as tl
from thzuur_lib import schemes
p = tl.Params(); ue = tl.paper_drop(p)
print("ready", flush=True)
while True:
    schemes.run_scheme("msee-ftrj", p, ue); schemes.run_scheme("msee-fpow", p, ue)
"""


def time_blocks(reps: int) -> dict:
    import thzuur_lib as tl
    from thzuur_lib.subproblems.p1_schedule_power import solve_p1
    from thzuur_lib.subproblems.p4_trajectory import solve_p4
    p = tl.Params()
    ue = tl.paper_drop(p)
    d0 = tl.initial_design(p)
    out = {"p1": [], "p4": []}
    for _ in range(reps):
        for name, fn in (("p1", solve_p1), ("p4", solve_p4)):
            t0 = time.perf_counter()
            fn(d0, p, ue)
            out[name].append(time.perf_counter() - t0)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=8)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    if args.reps < 1:
        ap.error("--reps must be at least 1")
    time_blocks(1)  # compile the models and warm the process
    phases = {"load_1min_at_start": os.getloadavg()[0], "cpus": os.cpu_count()}
    phases["alone"] = time_blocks(args.reps)
    load = subprocess.Popen([sys.executable, "-c", LOAD], stdout=subprocess.PIPE, text=True)
    try:
        load.stdout.readline()          # "ready": imported, about to run
        phases["beside a run"] = time_blocks(args.reps)
    finally:
        load.kill()
        load.wait()
    phases["alone again"] = time_blocks(args.reps)
    for phase in ("alone", "beside a run", "alone again"):
        cells = []
        for block, ts in phases[phase].items():
            ts = sorted(ts)
            cells.append(f"{block} median {ts[len(ts) // 2]:.3f} s "
                         f"(range {ts[0]:.3f} to {ts[-1]:.3f})")
        print(f"{phase:13s} " + "; ".join(cells))
    if args.json:
        Path(args.json).write_text(json.dumps(phases, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
