"""Time the README's main command on a clean clone with an empty run cache.

Clones the repository's HEAD (or ``--ref``) into a temporary folder, points
``THZUUR_CACHE`` at an empty folder, runs ``jupyter-book build .`` there (the
README's main command, full configuration) and prints the wall time and the
execution time of every chapter (from myst-nb's log).  The environment is the
current one (the install half of the README's command is timed separately
with ``--fresh-venv``, which builds a new virtual environment first).

    python benchmarks/bench_book.py [--ref REV] [--against REF] [--fresh-venv] [--keep] [--json OUT]

``--against REF`` builds REF first, then REV, one after the other in the same
call, and prints both times (and the panel's run time each build glued).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXEC_RE = re.compile(r"(book/[\w./-]+?)(?:\.md)?: Executed notebook in ([0-9.]+) seconds")


def panel_seconds(html_dir: Path) -> float | None:
    """The panel's MSEE-Seq run time glued on the explore page of a built book, s."""
    page = html_dir / "book" / "explore.html"
    if not page.is_file():
        return None
    m = re.search(r"the run took\s*<span[^>]*>([0-9.]+)</span>\s*s", page.read_text())
    return float(m.group(1)) if m else None


def build_once(ref: str, fresh_venv: bool, keep: bool) -> dict:
    """Clone ``ref``, build the book there from an empty run cache; the measurements."""
    tmp = Path(tempfile.mkdtemp(prefix="thzuur-book-"))
    clone = tmp / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "checkout", "-q", ref], cwd=clone, check=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=clone, check=True,
                            capture_output=True, text=True).stdout.strip()
    env = {k: v for k, v in os.environ.items() if k not in ("THZUUR_BOOK_MODE", "PYTHONPATH")}
    env["THZUUR_CACHE"] = str(tmp / "empty-cache")
    out = {"ref": ref, "commit": commit, "cpus": os.cpu_count(),
           "load_1min_at_start": os.getloadavg()[0],
           "started": time.strftime("%Y-%m-%d %H:%M:%S")}
    py_bin = Path(sys.executable).parent
    if fresh_venv:
        venv = tmp / "venv"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "-r", "requirements.txt"],
                       cwd=clone, check=True, env=env)
        out["install_s"] = time.perf_counter() - t0
        py_bin = venv / "bin"
        print(f"install: {out['install_s']:.0f} s", flush=True)
    else:
        # the editable install points at the repository, not the clone: put the clone first
        env["PYTHONPATH"] = str(clone)
    env["PATH"] = f"{py_bin}{os.pathsep}{env.get('PATH', '')}"
    t0 = time.perf_counter()
    proc = subprocess.run(["jupyter-book", "build", "."], cwd=clone, env=env,
                          capture_output=True, text=True)
    out["build_s"] = time.perf_counter() - t0
    log = proc.stdout + proc.stderr
    out["returncode"] = proc.returncode
    out["chapters_s"] = {m.group(1): float(m.group(2)) for m in EXEC_RE.finditer(log)}
    out["warnings"] = len(re.findall(r"WARNING", log))
    out["panel_s"] = panel_seconds(clone / "_build" / "html")
    report = clone / "_build" / "prefetch_runs.json"
    if report.is_file():    # book/_ext/prefetch_runs.py: the runs made ahead
        r = json.loads(report.read_text())
        out["prefetch"] = {k: r[k] for k in ("n_runs", "run_s", "paused_s", "exit_code")}
    for name, s in sorted(out["chapters_s"].items(), key=lambda kv: -kv[1]):
        print(f"  {name:40s} {s:7.1f} s")
    print(f"jupyter-book build . : {out['build_s']:.0f} s wall ({out['build_s'] / 60:.1f} min), "
          f"exit {proc.returncode}, {out['warnings']} warning line(s); commit {commit[:10]}; "
          f"panel {out['panel_s']} s; runs made ahead: {out.get('prefetch', 'none')}",
          flush=True)
    if proc.returncode != 0:
        print(log[-3000:])
    if not keep:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        print(f"kept {tmp}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default="HEAD")
    ap.add_argument("--against", default=None, metavar="REF",
                    help="first build REF the same way (before), then --ref (after)")
    ap.add_argument("--fresh-venv", action="store_true",
                    help="also time `pip install -r requirements.txt` into a new venv")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    runs = []
    for ref in ([args.against] if args.against else []) + [args.ref]:
        print(f"== {ref}", flush=True)
        runs.append(build_once(ref, args.fresh_venv, args.keep))
    out = runs[-1] if len(runs) == 1 else {"before": runs[0], "after": runs[1]}
    if len(runs) == 2:
        b, a = runs
        print(f"before {b['commit'][:10]}: {b['build_s']:.0f} s, after {a['commit'][:10]}: "
              f"{a['build_s']:.0f} s ({a['build_s'] - b['build_s']:+.0f} s); panel "
              f"{b['panel_s']} s -> {a['panel_s']} s")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return max(r["returncode"] for r in runs)


if __name__ == "__main__":
    sys.exit(main())
