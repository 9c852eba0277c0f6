"""Benchmark of block (P4): one Dinkelbach solve on the default setup.

Params(), paper_drop, from initial_design.  Prints the wall time, the time
inside the solvers (sum of solver_stats.solve_time over all attempts), the
share, the number of Dinkelbach rounds, the MSEE before and after, and the
machine.  Run: ``python benchmarks/bench_p4.py``.
"""
from __future__ import annotations

import datetime
import os
import platform
import time
import warnings

from thzuur_lib import Params, evaluate, initial_design, paper_drop
from thzuur_lib.subproblems.p4_trajectory import solve_p4
from _machine import memory_gb  # benchmarks/_machine.py: the script folder is on sys.path


def main() -> None:
    warnings.filterwarnings("ignore")
    p = Params()
    ue = paper_drop(p)
    d = initial_design(p)
    before = evaluate(d, p, ue).msee
    t0 = time.perf_counter()
    prop = solve_p4(d, p, ue)
    wall = time.perf_counter() - t0
    after = evaluate(prop.design, p, ue).msee
    info = prop.info
    print("block (P4), default setup: Params(), paper_drop, initial_design")
    print(f"  N = {p.N}, K = {p.K}, scheduled pairs = {info['pairs']}")
    print(f"  wall time          {wall:8.2f} s")
    print(f"  inside the solvers {prop.solver_s:8.2f} s  (share {prop.solver_s / wall:.1%})")
    print(f"  Dinkelbach rounds  {info['iterations']:8d}  (stop: {info['stop']})")
    print(f"  solver attempts    {info['attempts']}")
    print(f"  round wall times   {[round(x, 2) for x in info['round_wall_s']]}")
    print(f"  MSEE before        {before:8.3f} Mbit/J")
    print(f"  MSEE after         {after:8.3f} Mbit/J  (model value {prop.model_value:.3f} Mbit/J)")
    print(f"  machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"nproc = {os.cpu_count()}, memory = {memory_gb():.1f} GB, "
          f"python {platform.python_version()}")
    print(f"  date: {datetime.datetime.now().isoformat(timespec='seconds')}")


if __name__ == "__main__":
    main()
