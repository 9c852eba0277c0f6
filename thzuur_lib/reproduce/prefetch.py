"""Run the results chapter's jobs ahead, in one background process.

A book build executes its chapters one after another, and most of them use
one core: on a two-core machine the other core idles for about 100 s before
the results chapter starts.  :class:`Prefetcher` fills it.  It starts a
worker process (``python -m thzuur_lib.reproduce.prefetch``) that runs the
jobs of :func:`~thzuur_lib.reproduce.pipeline.reproduce_jobs`, cheapest
first, through the run cache (:func:`~thzuur_lib.reproduce.cache.run_cached`),
so the results chapter later reads them from the cache instead of running
them.  The results are the same: every run is deterministic, and the worker
runs each scheme exactly as ``reproduce`` would (MSEE-MI with one thread, as
in reproduce's worker processes).

The worker only ever stops *between* runs, so the time a run reports is the
time it took (never a time it spent paused).  The controller talks to it over
its stdin and stdout, one line per message:

* ``pause``: finish the current run, answer ``paused`` and wait;
* ``resume``: go on with the next job;
* ``stop``: finish the current run, answer ``stopped`` and exit.

The worker answers ``ran {json}`` after each run (scheme, drop, cache key, run
time), and ``done`` once no job is left.  ``book/_ext/prefetch_runs.py``
drives it during a book build: it starts it at the first chapter that may share
the machine, pauses it for the chapters that time a run or run their own
processes, and stops it when the results chapter starts; the report it leaves
(:func:`read_report`) lets that chapter say how many of its runs were made
ahead.
"""
from __future__ import annotations

import argparse
import json
import os
import queue
import select
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Sequence

from .cache import default_cache_dir, lookup, run_cached
from .experiments import C3_READINGS
from .pipeline import reproduce_jobs
from .runner import expected_cost

__all__ = ["Prefetcher", "prefetch_order", "read_report", "REPORT_ENV", "main"]

#: Environment variable holding the path of the report of this build's worker.
REPORT_ENV = "THZUUR_PREFETCH_REPORT"


def prefetch_order(mode: str | None = None, figures: Sequence[str] | None = None,
                   readings: Sequence[str] = C3_READINGS, cache_dir=None) -> list:
    """The jobs the worker runs, in its order: those of ``reproduce`` not yet cached,
    cheapest first (:func:`~thzuur_lib.reproduce.runner.expected_cost`), so that
    a pause or a stop never waits long for the run in progress."""
    cache_dir = default_cache_dir() if cache_dir is None else Path(cache_dir)
    jobs = [j for j in reproduce_jobs(mode, figures, readings) if lookup(j, cache_dir)[2] is None]
    return sorted(jobs, key=expected_cost)


# ------------------------------------------------------------------ the worker
def _command(block: bool) -> str | None:
    """The next command on stdin (``"stop"`` at end of file), or None if none is waiting."""
    if not block and not select.select([sys.stdin], [], [], 0)[0]:
        return None
    line = sys.stdin.readline()
    return line.strip() if line else "stop"


def _say(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def main(argv: Sequence[str] | None = None) -> int:
    """The worker: run the jobs of :func:`prefetch_order`, obeying stdin between runs."""
    ap = argparse.ArgumentParser(prog="python -m thzuur_lib.reproduce.prefetch",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--mode", default=None, help="MODES key (default $THZUUR_BOOK_MODE or full)")
    ap.add_argument("--cache-dir", default=None, help="run cache (default $THZUUR_CACHE)")
    ap.add_argument("--figures", default=None, help="comma-separated subset, as for reproduce")
    args = ap.parse_args(argv)
    # one core: the build runs a chapter on the other one (and reproduce's own
    # workers run MSEE-MI with one thread too, so the runs are the same)
    os.environ["THZUUR_MI_JOBS"] = "1"
    figures = None if args.figures is None else [f for f in args.figures.split(",") if f]
    cache_dir = default_cache_dir() if args.cache_dir is None else Path(args.cache_dir)
    for job in prefetch_order(args.mode, figures, cache_dir=cache_dir):
        cmd = _command(block=False)
        while cmd == "pause":
            _say("paused")
            cmd = _command(block=True)
        if cmd == "stop":
            _say("stopped")
            return 0
        data = run_cached(job, cache_dir=cache_dir)
        if data["cache_hit"]:                       # run meanwhile by a chapter
            continue
        _say("ran " + json.dumps({"scheme": job.scheme, "drop": job.drop,
                                  "key": data["cache_key"], "wall_s": data["wall_s"]}))
    _say("done")
    return 0


# -------------------------------------------------------------- the controller
class Prefetcher:
    """Start, pause, resume and stop the worker; collect what it ran.

    Parameters
    ----------
    mode, figures, cache_dir
        As for :func:`~thzuur_lib.reproduce.pipeline.reproduce` (defaults:
        ``$THZUUR_BOOK_MODE``, every figure, ``$THZUUR_CACHE``).
    log_path : path, optional
        The worker's stderr goes there (default: discarded).
    timeout : float, s
        Longest wait for the worker to reach the end of a run; after it, the
        worker is killed (its run in progress is lost, nothing half-written is
        left in the cache).

    ``state`` is ``"new"``, ``"running"``, ``"paused"`` or ``"finished"``.
    """

    def __init__(self, mode: str | None = None, figures: Sequence[str] | None = None,
                 cache_dir=None, log_path=None, timeout: float = 600.0):
        self.mode, self.figures, self.cache_dir = mode, figures, cache_dir
        self.log_path, self.timeout = log_path, float(timeout)
        self.state = "new"
        self.ran: list = []
        self.events: list = []          # (time since start, what), for the report
        self.exit_code = None
        self._proc = None
        self._lines: queue.Queue = queue.Queue()
        self._t0 = None
        self._paused_at = None
        self.paused_s = 0.0

    # -- the worker's messages
    def _read(self) -> None:
        for line in self._proc.stdout:
            line = line.strip()
            if line.startswith("ran "):
                self.ran.append(json.loads(line[4:]))
            elif line:
                self._lines.put(line)
        self._lines.put("eof")

    def _wait_for(self, *answers: str) -> str:
        deadline = time.monotonic() + self.timeout
        while True:
            try:
                line = self._lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                self._proc.kill()
                self._note("killed after a wait of %.0f s" % self.timeout)
                return "killed"
            if line in answers or line == "eof":
                return line

    def _note(self, what: str) -> None:
        self.events.append((round(time.perf_counter() - self._t0, 2), what))

    def _send(self, text: str) -> bool:
        try:
            self._proc.stdin.write(text + "\n")
            self._proc.stdin.flush()
            return True
        except (BrokenPipeError, ValueError, OSError):
            return False

    def _finish(self) -> None:
        if self._paused_at is not None:
            self.paused_s += time.perf_counter() - self._paused_at
            self._paused_at = None
        try:
            self.exit_code = self._proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self.exit_code = self._proc.wait()
        self.state = "finished"
        self._note(f"finished (exit code {self.exit_code})")

    # -- the controls
    def start(self) -> None:
        """Start the worker (once; later calls do nothing)."""
        if self.state != "new":
            return
        cmd = [sys.executable, "-m", "thzuur_lib.reproduce.prefetch"]
        if self.mode is not None:
            cmd += ["--mode", str(self.mode)]
        if self.cache_dir is not None:
            cmd += ["--cache-dir", str(self.cache_dir)]
        if self.figures is not None:
            cmd += ["--figures", ",".join(self.figures)]
        err = open(self.log_path, "w") if self.log_path is not None else subprocess.DEVNULL
        try:
            self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                          stderr=err, text=True, bufsize=1)
        finally:
            if err is not subprocess.DEVNULL:
                err.close()
        self._t0 = time.perf_counter()
        threading.Thread(target=self._read, daemon=True).start()
        self.state = "running"
        self._note("started")

    def pause(self) -> None:
        """Return once the worker is between runs and waiting (or has finished)."""
        if self.state != "running":
            return
        answer = self._wait_for("paused", "done") if self._send("pause") else "eof"
        if answer == "paused":
            self.state = "paused"
            self._paused_at = time.perf_counter()
            self._note("paused")
        else:
            self._finish()

    def resume(self) -> None:
        """Let a paused worker go on (start it if it is new)."""
        if self.state == "new":
            self.start()
        elif self.state == "paused":
            self.paused_s += time.perf_counter() - self._paused_at
            self._paused_at = None
            if self._send("resume"):
                self.state = "running"
                self._note("resumed")
            else:
                self._finish()

    def stop(self) -> dict:
        """Stop the worker after its run in progress; the :meth:`report`."""
        if self.state in ("running", "paused"):
            if self._send("stop"):
                self._wait_for("stopped", "done")
            self._finish()
        elif self.state == "new":
            self.state = "finished"
        return self.report()

    def kill(self) -> None:
        """End the worker at once (its run in progress is lost; the cache stays whole)."""
        if self._proc is not None and self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        if self._proc is not None:
            self.exit_code = self._proc.returncode
        self.state = "finished"

    def report(self) -> dict:
        """What the worker ran: ``ran`` (one dict per run), ``n_runs``, ``run_s``
        (sum of their times, s), ``paused_s``, ``events`` and ``exit_code``."""
        return {"ran": list(self.ran), "n_runs": len(self.ran),
                "run_s": float(sum(r["wall_s"] for r in self.ran)),
                "paused_s": float(self.paused_s), "events": list(self.events),
                "exit_code": self.exit_code, "state": self.state}


def read_report(path=None) -> dict | None:
    """The report this build's worker left (``$THZUUR_PREFETCH_REPORT``), or None."""
    path = os.environ.get(REPORT_ENV, "") if path is None else str(path)
    if not path or not Path(path).is_file():
        return None
    return json.loads(Path(path).read_text())


if __name__ == "__main__":
    sys.exit(main())
