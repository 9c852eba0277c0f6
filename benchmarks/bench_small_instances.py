"""The global optimum of small instances, beside MSEE-Seq and MSEE-MI.

Each instance is Table 1 with K = 1 or 2 users and N = 3 or 4 slots of 1 s
(``thzuur_lib.optimality.small_instance``), under one reading of C3 (for one
user the two readings coincide).  For each: MSEE-Seq and MSEE-MI from the
hovering start (the library's initial path needs N >= 10 at this slot length),
then the branch and bound of ``thzuur_lib.optimality.global_optimum`` with their
designs as first incumbents, to a relative gap of ``--gap`` (N = 3) or 1 %
(N = 4) or ``--time`` seconds.  Every design reported passes C1 to C14 and is
evaluated with the exact formulas.

Run: ``nice -n 10 python benchmarks/bench_small_instances.py --json benchmarks/small_instances.json``
(one process, one core).  Prints a Markdown table and the machine.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import time

from thzuur_lib.optimality import small_instance, solve_small_instance
from _machine import memory_gb  # benchmarks/_machine.py: the script folder is on sys.path

#: (K, N, drop, c3_mode): "paper" is UE1 (K = 1) or UE1 and UE5 (K = 2) of the paper's drop.
INSTANCES = [
    (1, 3, "paper", "per-user"), (1, 3, 7, "per-user"),
    (2, 3, "paper", "per-user"), (2, 3, "paper", "sum"),
    (2, 3, 11, "per-user"), (2, 3, 11, "sum"),
    (1, 4, "paper", "per-user"), (1, 4, 7, "per-user"),
    (2, 4, "paper", "per-user"), (2, 4, "paper", "sum"),
    (2, 4, 11, "per-user"), (2, 4, 11, "sum"),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gap", type=float, default=0.002, help="target gap for N = 3 (default 0.2 %%)")
    ap.add_argument("--time", type=float, default=1200.0, help="time limit per instance, s")
    ap.add_argument("--only", default=None, help="comma-separated instance numbers (1-based)")
    ap.add_argument("--json", default=None, help="write the rows to this file")
    args = ap.parse_args()
    pick = (range(len(INSTANCES)) if args.only is None
            else [int(i) - 1 for i in args.only.split(",")])
    rows = []
    t_all = time.perf_counter()
    for i in pick:
        K, N, drop, mode = INSTANCES[i]
        p, ue = small_instance(K, N, drop, mode)
        row = solve_small_instance(p, ue, gap=args.gap if N == 3 else 0.01,
                                   time_limit=args.time)
        row.update({"instance": i + 1, "drop": drop, "ue": ue.tolist()})
        rows.append(row)
        best_bcd = max(row["bcd"].values())
        print(f"{i + 1:>2} K={K} N={N} drop={drop} C3 {mode}: seq {row['bcd']['msee-seq']:.3f} "
              f"mi {row['bcd']['msee-mi']:.3f} opt in [{row['lower']:.3f}, {row['upper']:.3f}] "
              f"gap {100 * row['gap']:.2f} % ({'closed' if row['closed'] else 'open'}), "
              f"BCD at {100 * (best_bcd / row['lower'] - 1):+.2f} % of the best design, "
              f"{row['nodes']} nodes, {row['bcd_s'] + row['search_s']:.0f} s", flush=True)
    wall = time.perf_counter() - t_all
    print()
    print("| # | K | N | users | C3 | MSEE-Seq | MSEE-MI | best design | upper bound | gap % "
          "| Seq below best % | MI below best % | nodes | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        seq, mi = r["bcd"]["msee-seq"], r["bcd"]["msee-mi"]
        users = ("UE1" if r["K"] == 1 else "UE1, UE5") if r["drop"] == "paper" else f"seed {r['drop']}"
        c3 = "either" if r["K"] == 1 else r["c3_mode"]
        print(f"| {r['instance']} | {r['K']} | {r['N']} | {users} | {c3} | {seq:.3f} | {mi:.3f} "
              f"| {r['lower']:.3f} | {r['upper']:.3f} | {100 * r['gap']:.2f} "
              f"| {100 * (1 - seq / r['lower']):.2f} | {100 * (1 - mi / r['lower']):.2f} "
              f"| {r['nodes']} | {r['bcd_s'] + r['search_s']:.0f} |")
    print()
    print(f"total {wall:.0f} s; {platform.node()}, {os.cpu_count()} cores, {memory_gb():.1f} GB, "
          f"{platform.system()} {platform.machine()}, Python {platform.python_version()}, "
          f"{datetime.datetime.now().isoformat(timespec='minutes')}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "wall_s": wall, "machine": platform.node(),
                       "date": datetime.datetime.now().isoformat(timespec="minutes")}, fh, indent=1)


if __name__ == "__main__":
    main()
