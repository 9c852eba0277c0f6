"""Time every scheme on the paper's drop at the default setup.

Prints, per scheme: wall time, iterations, the time inside the solver and its
share of the wall time, final MSEE and gain over the initial design; then the
speed-up of MSEE-MI's parallel step (n_jobs=2 against n_jobs=1) and the
machine.  Run from the repository root:

    python benchmarks/bench_schemes.py [--schemes msee-fpow,msee-ftrj,...] [--json OUT]
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time

import thzuur_lib as tl


def machine() -> dict:
    mem = None
    try:
        with open("/proc/meminfo") as fh:
            mem = round(int(fh.readline().split()[1]) / 2 ** 20, 1)
    except OSError:
        pass
    return {"date": datetime.date.today().isoformat(), "python": platform.python_version(),
            "platform": platform.platform(), "cpus": os.cpu_count(), "mem_gib": mem,
            "thzuur_lib": tl.__version__}


def solver_seconds(res) -> float:
    return sum(s.get("solver_s", 0.0) for r in res.records for s in r.get("steps", []))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--schemes", default="msee-fpow,msee-ftrj,msee-seq,msee-mi,masr-seq")
    ap.add_argument("--json", default=None)
    ap.add_argument("--no-speedup", action="store_true", help="skip the n_jobs=2 MSEE-MI run")
    args = ap.parse_args(argv)
    params = tl.Params()
    ue = tl.paper_drop(params)
    init = tl.run_scheme("initial", params, ue)
    rows = []
    t_all = time.perf_counter()
    for name in args.schemes.split(","):
        res = tl.run_scheme(name, params, ue)
        s = solver_seconds(res)
        rows.append({"scheme": name, "wall_s": res.wall_s, "iterations": len(res.msee_history) - 1,
                     "solver_s": s, "solver_share": s / res.wall_s if res.wall_s else 0.0,
                     "msee": res.metrics.msee, "masr": res.metrics.masr, "afpc": res.metrics.afpc,
                     "gain_pct": 100 * (res.metrics.msee / init.metrics.msee - 1),
                     "feasible": res.report.feasible})
        r = rows[-1]
        print(f"{name:>10}: wall {r['wall_s']:7.1f} s, {r['iterations']:3d} it, solver "
              f"{r['solver_s']:6.1f} s ({100 * r['solver_share']:4.1f} %), MSEE {r['msee']:.3f} "
              f"Mbit/J ({r['gain_pct']:+.1f} %), feasible {r['feasible']}", flush=True)
    total = time.perf_counter() - t_all
    print(f"all schemes: {total:.1f} s; initial MSEE {init.metrics.msee:.3f} Mbit/J")
    out = {"machine": machine(), "initial_msee": init.metrics.msee, "schemes": rows,
           "total_s": total}
    if not args.no_speedup:
        t = {}
        for n_jobs in (1, 2):
            t0 = time.perf_counter()
            res = tl.run_scheme("msee-mi", params, ue, n_jobs=n_jobs)
            t[n_jobs] = (time.perf_counter() - t0, len(res.msee_history) - 1, res.metrics.msee)
        per_it = {k: v[0] / max(v[1], 1) for k, v in t.items()}
        out["mi_speedup"] = {"n_jobs_1_s": t[1][0], "n_jobs_2_s": t[2][0],
                             "per_iteration_1_s": per_it[1], "per_iteration_2_s": per_it[2],
                             "speedup_per_iteration": per_it[1] / per_it[2],
                             "same_msee": abs(t[1][2] - t[2][2]) < 1e-9}
        print(f"MSEE-MI parallel step: {per_it[1]:.2f} s/it with 1 process, {per_it[2]:.2f} s/it "
              f"with 2 (speed-up {per_it[1] / per_it[2]:.2f}x), same MSEE: {out['mi_speedup']['same_msee']}")
    print("machine:", json.dumps(out["machine"]))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
