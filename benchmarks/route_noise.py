"""How far a scheme's end point moves when only the solver's accuracy changes.

    python benchmarks/route_noise.py --ref c8c8c05 --seeds 0-9 \
        --baseline-json benchmarks/ref_base-issue9_seeds.json

Runs the code at a git ref (in a temporary worktree; ``--ref .`` runs the
working tree) with Clarabel's duality-gap tolerances tightened from their
default, 1e-8, to ``--gap`` (1e-9) wherever a solve does not set them: the
same problems, solved more accurately.  Each scheme's value (MSEE, or MASR
for MASR-Seq) is then compared with the same code's own unperturbed value on
each drop: those of ``--baseline-json`` (``bench_schemes.py --json`` output,
its ``--baseline-key`` rows) where it has them, a fresh unperturbed run
otherwise.  Every design is judged with the current library (exact formulas,
C1-C14), as ``bench_schemes.py`` does.

Issue 9 asks every scheme to reach 99 % of the reference's value on every
drop; this script measures how often the reference itself misses that mark
against its own values when nothing but the solver's accuracy changes.
The runs are deterministic, so they run ``--jobs`` at a time; their wall
times are not reported.
"""
from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from bench_schemes import ROOT, git, judge, machine, parse_seeds, run_tree, worktree

JOINT = "msee-seq,msee-mi,masr-seq"


def value(row: dict) -> float:
    return row["masr"] if row["scheme"] == "masr-seq" else row["msee"]


def run_split(src: Path, schemes: list, drops: list, label: str, jobs: int, **extra) -> list:
    """``run_tree`` over ``drops`` split round-robin into ``jobs`` child processes."""
    parts = [drops[i::jobs] for i in range(jobs) if drops[i::jobs]]
    with ThreadPoolExecutor(len(parts)) as ex:
        outs = list(ex.map(lambda pr: run_tree(src, schemes, pr[1], f"{label} {pr[0]}", **extra),
                           enumerate(parts)))
    return judge([r for o in outs for r in o])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default="c8c8c05", help="git ref to run, or . for the working tree")
    ap.add_argument("--schemes", default=JOINT)
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--no-paper", action="store_true")
    ap.add_argument("--gap", type=float, default=1e-9, help="Clarabel's tol_gap_abs/rel")
    ap.add_argument("--baseline-json", default=None,
                    help="unperturbed values of the same code (bench_schemes.py --json)")
    ap.add_argument("--baseline-key", default="ref", choices=("ref", "current"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", default=None, metavar="OUT")
    args = ap.parse_args(argv)
    schemes = [s.strip() for s in args.schemes.split(",") if s.strip()]
    drops = ([] if args.no_paper else ["paper"]) + parse_seeds(args.seeds)
    if not drops:
        ap.error("no drop to run")
    commit = git("rev-parse", "HEAD" if args.ref == "." else args.ref)
    base = {}
    if args.baseline_json:
        old = json.loads(Path(args.baseline_json).read_text())
        held = old["info"].get("ref_commit") if args.baseline_key == "ref" else old["info"]["head"]
        if args.ref != "." and held != commit:
            sys.exit(f"--baseline-json holds {held}, not {commit}")
        base = {(str(r["drop"]), r["scheme"]): r for r in old[args.baseline_key]}
    missing = [d for d in drops if any((str(d), s) not in base for s in schemes)]
    info = {"machine": machine(), "ref": args.ref, "ref_commit": commit, "gap": args.gap,
            "schemes": schemes, "drops": drops, "baseline_json": args.baseline_json,
            "baseline_run": missing}

    def go(src: Path) -> tuple:
        fresh = run_split(src, schemes, missing, "unperturbed", args.jobs) if missing else []
        tight = run_split(src, schemes, drops, f"gap {args.gap:g}", args.jobs,
                          clarabel_gap=args.gap)
        return fresh, tight

    if args.ref == ".":
        fresh, tight = go(ROOT)
    else:
        with worktree(args.ref, prefix="thzuur-noise-") as wt:
            fresh, tight = go(wt)
    base.update({(str(r["drop"]), r["scheme"]): r for r in fresh})

    rows = []
    print(f"machine: {json.dumps(info['machine'])}")
    what = (f"the working tree at {commit[:7]}" if args.ref == "." else
            f"{args.ref} ({commit[:7]})")
    print(f"{what} with Clarabel's gap tolerance {args.gap:g}, against its own unperturbed "
          "values")
    print(f"{'drop':>6} {'scheme':>9} | {'value':>9} {'tight':>9} | {'%':>7} feasible")
    for d in drops:
        for s in schemes:
            b = base[(str(d), s)]
            t = next(r for r in tight if str(r["drop"]) == str(d) and r["scheme"] == s)
            pct = 100 * value(t) / value(b)
            ok = not [c for c in t["failed"] if not (s == "masr-seq" and c == "C9")]
            rows.append({"drop": d, "scheme": s, "unperturbed": value(b), "tight": value(t),
                         "pct": pct, "feasible": ok})
            flag = "  below 99 %" if pct < 99 else ""
            print(f"{str(d):>6} {s:>9} | {value(b):9.4f} {value(t):9.4f} | {pct:7.2f} {ok}{flag}")
    pct = np.array([r["pct"] for r in rows])
    summary = {"runs": len(rows), "below_99": int((pct < 99).sum()),
               "above_101": int((pct > 101).sum()), "lowest_pct": float(pct.min()),
               "highest_pct": float(pct.max()), "mean_pct": float(pct.mean()),
               "all_feasible": all(r["feasible"] for r in rows),
               "per_scheme": {}}
    for s in schemes:
        x = np.array([r["pct"] for r in rows if r["scheme"] == s])
        summary["per_scheme"][s] = {"mean_pct": float(x.mean()), "lowest_pct": float(x.min()),
                                    "below_99": int((x < 99).sum())}
        print(f"{s:>9}: mean {x.mean():.2f} %, lowest {x.min():.2f} %, "
              f"{int((x < 99).sum())} of {x.size} below 99 %")
    print(f"all: {summary['below_99']} of {summary['runs']} below 99 %, {summary['above_101']} "
          f"above 101 %, from {summary['lowest_pct']:.2f} to {summary['highest_pct']:.2f} %; "
          f"all designs feasible: {summary['all_feasible']}")
    if args.json:
        Path(args.json).write_text(json.dumps({"info": info, "summary": summary, "rows": rows},
                                              indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
