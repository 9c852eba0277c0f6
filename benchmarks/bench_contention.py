"""Does a run on the other core slow the timings a chapter glues?

The book build's background worker (``book/_ext/prefetch_runs.py``) runs the
results chapter's jobs on one core while a chapter executes on the other.
This script times one (P1) and one (P4) block on the default setup from the
initial design, ``--reps`` times each, in three phases: alone, beside a second
process that runs MSEE-FTrj and MSEE-FPow in a loop (the worker's first jobs),
and alone again.  It prints the median and the range of each phase.

``--pages p1_schedule errata ...`` also executes those chapters of ``book/``
(as the book build does: MyST -> notebook -> nbclient, one kernel each),
``--page-reps`` times alone and as many times beside the same load, alternating.

    python benchmarks/bench_contention.py [--reps 8] [--pages NAME ...] [--page-reps 2] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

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


ROOT = Path(__file__).resolve().parents[1]


def page_seconds(name: str) -> float:
    """Wall time of executing ``book/<name>.md`` in a fresh kernel, s."""
    from myst_nb.core.read import read_myst_markdown_notebook
    from myst_parser.config.main import MdParserConfig
    from nbclient import NotebookClient
    book = ROOT / "book"
    nb = read_myst_markdown_notebook((book / f"{name}.md").read_text(), config=MdParserConfig())
    client = NotebookClient(nb, timeout=1800, resources={"metadata": {"path": str(book)}})
    t0 = time.perf_counter()
    client.execute()
    return time.perf_counter() - t0


def start_load() -> subprocess.Popen:
    load = subprocess.Popen([sys.executable, "-c", LOAD], stdout=subprocess.PIPE, text=True)
    load.stdout.readline()          # "ready": imported, about to run
    return load


def stop_load(load: subprocess.Popen) -> None:
    load.kill()
    load.wait()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=8)
    ap.add_argument("--pages", nargs="*", default=[], metavar="NAME",
                    help="chapters of book/ to execute alone and beside the load")
    ap.add_argument("--page-reps", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    if args.reps < 1 or args.page_reps < 1:
        ap.error("--reps and --page-reps must be at least 1")
    for name in args.pages:
        if not (ROOT / "book" / f"{name}.md").is_file():
            ap.error(f"no chapter book/{name}.md")
    time_blocks(1)  # compile the models and warm the process
    phases = {"load_1min_at_start": os.getloadavg()[0], "cpus": os.cpu_count()}
    phases["alone"] = time_blocks(args.reps)
    load = start_load()
    try:
        phases["beside a run"] = time_blocks(args.reps)
    finally:
        stop_load(load)
    phases["alone again"] = time_blocks(args.reps)
    for phase in ("alone", "beside a run", "alone again"):
        cells = []
        for block, ts in phases[phase].items():
            ts = sorted(ts)
            cells.append(f"{block} median {ts[len(ts) // 2]:.3f} s "
                         f"(range {ts[0]:.3f} to {ts[-1]:.3f})")
        print(f"{phase:13s} " + "; ".join(cells))
    pages = {name: {"alone": [], "beside a run": []} for name in args.pages}
    for _ in range(args.page_reps):
        for name in args.pages:
            pages[name]["alone"].append(page_seconds(name))
            load = start_load()
            try:
                pages[name]["beside a run"].append(page_seconds(name))
            finally:
                stop_load(load)
    for name, ts in pages.items():
        a, b = np.median(ts["alone"]), np.median(ts["beside a run"])
        print(f"page {name:28s} alone {a:6.1f} s, beside a run {b:6.1f} s ({100 * (b / a - 1):+.0f} %)"
              f"  [{', '.join(f'{x:.1f}' for x in ts['alone'])} | "
              f"{', '.join(f'{x:.1f}' for x in ts['beside a run'])}]")
    phases["pages"] = pages
    if args.json:
        Path(args.json).write_text(json.dumps(phases, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
