"""Time the README's main command on a clean clone with an empty run cache.

Clones the repository's HEAD (or ``--ref``) into a temporary folder, points
``THZUUR_CACHE`` at an empty folder, runs ``jupyter-book build .`` there (the
README's main command, full configuration) and prints the wall time and the
execution time of every chapter (from myst-nb's log).  The environment is the
current one (the install half of the README's command is timed separately
with ``--fresh-venv``, which builds a new virtual environment first).

    python benchmarks/bench_book.py [--ref REV] [--fresh-venv] [--keep] [--json OUT]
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default="HEAD")
    ap.add_argument("--fresh-venv", action="store_true",
                    help="also time `pip install -r requirements.txt` into a new venv")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="thzuur-book-"))
    clone = tmp / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "checkout", "-q", args.ref], cwd=clone, check=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=clone, check=True,
                            capture_output=True, text=True).stdout.strip()
    env = {k: v for k, v in os.environ.items() if k not in ("THZUUR_BOOK_MODE", "PYTHONPATH")}
    env["THZUUR_CACHE"] = str(tmp / "empty-cache")
    out = {"ref": args.ref, "commit": commit, "cpus": os.cpu_count(),
           "load_1min_at_start": os.getloadavg()[0]}
    py_bin = Path(sys.executable).parent
    if args.fresh_venv:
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
    for name, s in sorted(out["chapters_s"].items(), key=lambda kv: -kv[1]):
        print(f"  {name:40s} {s:7.1f} s")
    print(f"jupyter-book build . : {out['build_s']:.0f} s wall ({out['build_s'] / 60:.1f} min), "
          f"exit {proc.returncode}, {out['warnings']} warning line(s); commit {commit[:10]}")
    if proc.returncode != 0:
        print(log[-3000:])
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    if not args.keep:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        print(f"kept {tmp}")
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main())
