"""Time every scheme, and compare the current code with the code at a git ref.

Each code version runs in its own fresh Python process (one after the other,
never side by side, so the two cores are not shared between them).  The child
process imports ``thzuur_lib`` from its own source tree, counts every convex
solve (calls of ``cvxpy.Problem.solve``; for a scheme whose blocks run in worker
processes, which that counter cannot see, the solves its records report) and
returns the designs; the parent
re-evaluates every design with the *current* library's exact formulas and
constraint checker, so both versions are judged by the same rules.

Run from the repository root:

    python benchmarks/bench_schemes.py                       # current code, paper drop
    python benchmarks/bench_schemes.py --against base-issue9 # current vs a ref, same run
    python benchmarks/bench_schemes.py --against REF --seeds 0-9 --json OUT.json

``--against REF`` checks REF out into a temporary ``git worktree`` (removed
afterwards).  ``--seeds 0-9`` adds seeded random drops to the paper drop.
``--ref-json FILE`` reuses the reference results of an earlier ``--json`` (or
``--ref-only``) output for the drops it holds and runs REF only for the others
(the file records the ref and its commit; the paper drop should always be run
again, so that both versions of it are timed in the same run).
"""
from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCHEMES = "msee-fpow,msee-ftrj,msee-seq,msee-mi,masr-seq"

# The child: runs in a fresh interpreter with ``sys.path[0]`` = the source tree to time.
CHILD = r"""
import json, sys, time
src, spec, result_file = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
sys.path.insert(0, src)
import cvxpy as cp
count = {"n": 0}
_solve = cp.Problem.solve
gap = spec.get("clarabel_gap")  # route_noise.py: a tighter default gap tolerance for Clarabel
def counting_solve(self, *a, **k):
    count["n"] += 1
    s = k.get("solver")
    if gap is not None and s is not None and "CLARABEL" in (s if isinstance(s, str) else s.name()):
        k.setdefault("tol_gap_abs", gap)
        k.setdefault("tol_gap_rel", gap)
    return _solve(self, *a, **k)
cp.Problem.solve = counting_solve
import thzuur_lib as tl
assert tl.__file__.startswith(src), (tl.__file__, src)
options = spec.get("options") or {}
out = []
for drop in spec["drops"]:
    where, _, pave = str(drop).partition("@")
    params = tl.Params().with_network_power(float(pave)) if pave else tl.Params()
    ue = tl.paper_drop(params) if where == "paper" else tl.random_drop(params, int(where))
    for name in spec["schemes"]:
        count["n"] = 0
        t0 = time.perf_counter()
        res = tl.run_scheme(name, params, ue, **({"block_options": options} if options else {}))
        wall = time.perf_counter() - t0
        solves = count["n"]
        if solves == 0 and res.records:
            # the blocks ran in worker processes, which the counter above does not see
            # (the reference code's MSEE-MI; the current code's threads are counted):
            # count the solves the records report instead
            solves = sum(int(st.get("info", {}).get("iterations") or 0)
                         for r in res.records for st in r.get("steps", []))
        out.append({"drop": drop, "scheme": name, "wall_s": wall, "solves": solves,
                    "iterations": len(res.msee_history) - 1,
                    "blocks": [rec["block"] for rec in res.records],
                    "design": res.design.to_dict(), "ue": [list(map(float, u)) for u in ue]})
        print(json.dumps({"progress": f"{drop} {name} {wall:.1f} s"}), file=sys.stderr, flush=True)
with open(result_file, "w") as fh:
    json.dump(out, fh)
"""


def machine() -> dict:
    mem = None
    try:
        with open("/proc/meminfo") as fh:
            mem = round(int(fh.readline().split()[1]) / 2 ** 20, 1)
    except OSError:
        pass
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = None
    return {"date": datetime.date.today().isoformat(), "python": platform.python_version(),
            "platform": platform.platform(), "cpus": os.cpu_count(), "mem_gib": mem,
            "load_1min_at_start": load}


def git(*args, cwd=ROOT) -> str:
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True,
                          text=True).stdout.strip()


@contextlib.contextmanager
def worktree(ref: str, prefix: str = "thzuur-ref-"):
    """The code at ``ref``, checked out in a temporary ``git worktree``; removed afterwards."""
    wt = Path(tempfile.mkdtemp(prefix=prefix)) / "tree"
    git("worktree", "add", "--detach", str(wt), ref)
    try:
        yield wt
    finally:
        git("worktree", "remove", "--force", str(wt))


def run_tree(src: Path, schemes: list, drops: list, label: str, **extra) -> list:
    """Run ``schemes`` on ``drops`` with the library found in ``src``; one child process.

    ``extra`` goes into the child's spec (``clarabel_gap=1e-9``: Clarabel's duality-gap
    tolerances where a solve does not set them, for ``route_noise.py``).
    """
    spec = json.dumps({"schemes": schemes, "drops": drops, **extra})
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    print(f"== {label}: {src}", flush=True)
    fd, result_file = tempfile.mkstemp(prefix="thzuur-bench-", suffix=".json")
    os.close(fd)
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(src), spec, result_file],
                            cwd=str(src), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, env=env)
    err_lines = []
    for line in proc.stderr:
        try:
            print(f"   {label}: {json.loads(line)['progress']}", flush=True)
        except (ValueError, KeyError, TypeError):
            err_lines.append(line)
    if proc.wait() != 0:
        sys.exit(f"{label} failed:\n{''.join(err_lines)[-3000:]}")
    rows = json.loads(Path(result_file).read_text())
    os.unlink(result_file)
    return rows


def judge(rows: list) -> list:
    """Exact metrics and C1-C14 of every returned design, with the current library."""
    import numpy as np
    import thzuur_lib as tl
    for r in rows:
        params = drop_params(tl, r["drop"])
        d = tl.Design.from_dict(r.pop("design"))
        ue = np.asarray(r["ue"])
        m = tl.evaluate(d, params, ue)
        rep = tl.check_constraints(d, params)
        r.update(msee=m.msee, masr=m.masr, afpc=m.afpc, feasible=bool(rep.feasible),
                 failed=rep.failed())
    return rows


def drop_params(tl, drop):
    """The parameters of a drop spec: the defaults, or ``with_network_power(P)`` for ``X@P``."""
    _, _, pave = str(drop).partition("@")
    return tl.Params().with_network_power(float(pave)) if pave else tl.Params()


#: Named drop sets (``--sets``).  ``seeds`` and ``angles`` are both drops of
#: ``thzuur_lib.random_drop`` (users uniform in area over the ring, at uniformly random
#: angles); ``angles`` is the second set, added by issue 24: its seed 12 is a drop on
#: which MSEE-MI once never chose (P1).  ``pave`` is the paper drop at other network
#: powers (the p_ave sweep of Fig. 9), where the schedule and the user budgets matter.
DROP_SETS = {"paper": ["paper"], "seeds": list(range(10)), "angles": list(range(10, 20)),
             "pave": ["paper@2", "paper@4", "paper@8"]}


def parse_seeds(text: str | None) -> list:
    if not text:
        return []
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def drop_set(drop) -> str:
    """The name of the :data:`DROP_SETS` set that holds ``drop`` ("other" for none)."""
    for name, members in DROP_SETS.items():
        if drop in members or str(drop) in map(str, members):
            return name
    return "other"


def set_means(c: dict, f: dict, schemes: list, drops: list) -> dict:
    """Per drop set and scheme: mean value (current, ref), mean of current/ref in %, lowest."""
    out = {}
    print(f"\n{'set':>7} {'scheme':>10} | {'drops':>5} {'mean now':>9} {'mean ref':>9} "
          f"{'mean %':>7} {'lowest %':>8} {'wall now':>8} {'wall ref':>8}")
    for name in dict.fromkeys(drop_set(d) for d in drops):
        ds = [str(d) for d in drops if drop_set(d) == name]
        for s in schemes:
            val = (lambda x: x["masr"]) if s == "masr-seq" else (lambda x: x["msee"])
            now = [val(c[(d, s)]) for d in ds]
            then = [val(f[(d, s)]) for d in ds]
            pct = [100 * a / b for a, b in zip(now, then)]
            ent = {"drops": ds, "mean_current": sum(now) / len(ds), "mean_ref": sum(then) / len(ds),
                   "mean_pct": sum(pct) / len(ds), "lowest_pct": min(pct),
                   "wall_current_s": sum(c[(d, s)]["wall_s"] for d in ds),
                   "wall_ref_s": sum(f[(d, s)]["wall_s"] for d in ds)}
            out.setdefault(name, {})[s] = ent
            print(f"{name:>7} {s:>10} | {len(ds):5d} {ent['mean_current']:9.3f} {ent['mean_ref']:9.3f} "
                  f"{ent['mean_pct']:7.2f} {ent['lowest_pct']:8.2f} {ent['wall_current_s']:8.1f} "
                  f"{ent['wall_ref_s']:8.1f}")
    return out


def table(cur: list, ref: list | None, schemes: list, drops: list) -> dict:
    key = lambda r: (str(r["drop"]), r["scheme"])  # noqa: E731
    c = {key(r): r for r in cur}
    f = {key(r): r for r in ref} if ref else {}
    summary = {"per_scheme": {}, "worst": {}}
    head = f"{'drop':>6} {'scheme':>10} | {'wall s':>7} {'solves':>6} {'MSEE':>8} {'MASR':>6}"
    if ref:
        head += f" | {'ref s':>7} {'solves':>6} {'MSEE':>8} {'MASR':>6} | {'speed-up':>8} {'value %':>8}"
    print(head)
    print("-" * len(head))
    ratios = []
    for drop in map(str, drops):
        for s in schemes:
            r = c[(drop, s)]
            line = (f"{drop:>6} {s:>10} | {r['wall_s']:7.2f} {r['solves']:6d} {r['msee']:8.3f} "
                    f"{r['masr']:6.3f}")
            if not r["feasible"]:
                line += f" INFEASIBLE {r['failed']}"
            if ref:
                b = f[(drop, s)]
                # the value each scheme optimises: MASR for masr-seq, MSEE otherwise
                val = (lambda x: x["masr"]) if s == "masr-seq" else (lambda x: x["msee"])
                pct = 100 * val(r) / val(b)
                ratios.append((pct, drop, s))
                line += (f" | {b['wall_s']:7.2f} {b['solves']:6d} {b['msee']:8.3f} {b['masr']:6.3f}"
                         f" | {b['wall_s'] / r['wall_s']:7.2f}x {pct:8.2f}")
            print(line)
    for s in schemes:
        rs = [c[(str(d), s)] for d in drops]
        ent = {"current_total_s": sum(r["wall_s"] for r in rs),
               "current_worst_s": max(r["wall_s"] for r in rs),
               "current_solves": sum(r["solves"] for r in rs),
               "all_feasible": all(r["feasible"] for r in rs)}
        if ref:
            bs = [f[(str(d), s)] for d in drops]
            ent.update(ref_total_s=sum(b["wall_s"] for b in bs),
                       ref_worst_s=max(b["wall_s"] for b in bs),
                       ref_solves=sum(b["solves"] for b in bs))
        summary["per_scheme"][s] = ent
    print()
    for drop in map(str, drops):
        tot = sum(c[(drop, s)]["wall_s"] for s in schemes)
        line = f"drop {drop:>6}: all schemes {tot:6.1f} s"
        if ref:
            btot = sum(f[(drop, s)]["wall_s"] for s in schemes)
            line += f" (ref {btot:6.1f} s, speed-up {btot / tot:.2f}x)"
        print(line)
    worst = max(cur, key=lambda r: r["wall_s"])
    summary["worst"] = {"drop": worst["drop"], "scheme": worst["scheme"], "wall_s": worst["wall_s"]}
    print(f"worst single run (current): {worst['scheme']} on drop {worst['drop']}: {worst['wall_s']:.2f} s")
    if ref:
        bworst = max(ref, key=lambda r: r["wall_s"])
        print(f"worst single run (ref):     {bworst['scheme']} on drop {bworst['drop']}: {bworst['wall_s']:.2f} s")
        low = min(ratios)
        summary["lowest_value_pct"] = {"pct": low[0], "drop": low[1], "scheme": low[2]}
        print(f"lowest current/ref value: {low[0]:.2f} % ({low[2]} on drop {low[1]})")
        tot_c = sum(r["wall_s"] for r in cur)
        tot_b = sum(r["wall_s"] for r in ref)
        sol_c = sum(r["solves"] for r in cur)
        sol_b = sum(r["solves"] for r in ref)
        summary.update(total_current_s=tot_c, total_ref_s=tot_b, speedup=tot_b / tot_c,
                       solves_current=sol_c, solves_ref=sol_b)
        print(f"everything: current {tot_c:.1f} s / {sol_c} solves, ref {tot_b:.1f} s / {sol_b} "
              f"solves: speed-up {tot_b / tot_c:.2f}x, {sol_b / max(sol_c, 1):.2f}x fewer solves")
    if ref:
        summary["per_set"] = set_means(c, f, schemes, drops)
    print(f"all current designs feasible (C1-C14): {all(r['feasible'] for r in cur)}")
    if ref:
        print(f"all ref designs feasible (C1-C14):     {all(r['feasible'] for r in ref)}")
    return summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--schemes", default=SCHEMES)
    ap.add_argument("--against", default=None, metavar="REF", help="git ref to compare with")
    ap.add_argument("--seeds", default=None, help="also seeded drops, e.g. 0-9 or 0,3,5")
    ap.add_argument("--no-paper", action="store_true", help="leave the paper drop out")
    ap.add_argument("--sets", default=None,
                    help="named drop sets, comma-separated: " + ", ".join(
                        f"{k} ({', '.join(map(str, v[:3]))}{', ...' if len(v) > 3 else ''})"
                        for k, v in DROP_SETS.items()) + "; replaces the paper drop default")
    ap.add_argument("--options", default=None, metavar="JSON",
                    help='block options for the current code\'s runs, e.g. \'{"p1": {"patience": null}}\'')
    ap.add_argument("--ref-json", default=None, help="reuse the ref results of an earlier --json")
    ap.add_argument("--ref-only", action="store_true",
                    help="run only REF (to save its results for a later --ref-json)")
    ap.add_argument("--json", default=None, metavar="OUT")
    args = ap.parse_args(argv)
    schemes = [s.strip() for s in args.schemes.split(",") if s.strip()]
    drops = ([] if args.no_paper or args.sets else ["paper"]) + parse_seeds(args.seeds)
    for name in (args.sets or "").split(","):
        if name.strip():
            if name.strip() not in DROP_SETS:
                ap.error(f"unknown drop set {name!r}; choose from {', '.join(DROP_SETS)}")
            drops += [d for d in DROP_SETS[name.strip()] if d not in drops]
    options = json.loads(args.options) if args.options else None
    if not drops:
        ap.error("no drop to run: give --seeds or drop --no-paper")
    if args.json:
        Path(args.json).resolve().parent.mkdir(parents=True, exist_ok=True)
    info = {"machine": machine(), "head": git("rev-parse", "HEAD"),
            "dirty": bool(git("status", "--porcelain", "--untracked-files=no")),
            "schemes": schemes, "drops": drops, "options": options}
    ref_rows = None
    want = [(str(d), sc) for d in drops for sc in schemes]
    if args.ref_json:
        old = json.loads(Path(args.ref_json).read_text())
        if args.against and git("rev-parse", args.against) != old["info"]["ref_commit"]:
            sys.exit(f"--ref-json holds {old['info']['ref_commit']}, not {args.against}")
        ref_rows = [r for r in old["ref"] if (str(r["drop"]), r["scheme"]) in set(want)]
        info.update(ref=old["info"]["ref"], ref_commit=old["info"]["ref_commit"],
                    ref_reused={"file": args.ref_json,
                                "drops": sorted({str(r["drop"]) for r in ref_rows})})
    have = {(str(r["drop"]), r["scheme"]) for r in ref_rows or []}
    missing_drops = [d for d in drops if any((str(d), sc) not in have for sc in schemes)]
    if args.against and missing_drops:
        info.update(ref=args.against, ref_commit=git("rev-parse", args.against))
        with worktree(args.against) as wt:
            rows = judge(run_tree(wt, schemes, missing_drops, f"ref {args.against}"))
        ref_rows = [r for r in ref_rows or [] if str(r["drop"]) not in map(str, missing_drops)] + rows
    elif args.ref_json and missing_drops:
        sys.exit(f"--ref-json lacks drops {missing_drops}; give --against to run them")
    if args.ref_only:
        if ref_rows is None:
            ap.error("--ref-only needs --against")
        Path(args.json or "ref.json").write_text(json.dumps({"info": info, "ref": ref_rows}, indent=1))
        return 0
    cur_rows = judge(run_tree(ROOT, schemes, drops, "current", options=options))
    print(f"machine: {json.dumps(info['machine'])}")
    summary = table(cur_rows, ref_rows, schemes, drops)
    if args.json:
        Path(args.json).write_text(json.dumps({"info": info, "summary": summary,
                                               "current": cur_rows, "ref": ref_rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
