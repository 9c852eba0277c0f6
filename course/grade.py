"""Grade a folder of submitted notebooks into a score table, with otter-grader.

::

    python course/grade.py SUBMISSIONS_DIR --out scores.csv
    python course/grade.py SUBMISSIONS_DIR --out scores.csv --autograder course/assignment1/dist/autograder.zip --jobs 2

Every ``*.ipynb`` in ``SUBMISSIONS_DIR`` is run from top to bottom by
otter's local runner (``otter.api.grade_submission``, the library call
behind ``otter run``; no Docker), in a child process with a time limit, and
scored by the public and hidden tests of the autograder.  The table has one
row per notebook: the points per question, the total, the status
(``graded``; ``error`` when the file could not be graded at all, for instance
a file that is not a notebook; ``timeout``) and the feedback: for each failed
test, the first line of its message (for the hidden tests, the message of
the ``thzuur_lib.presentation.exercises`` checker).  Without ``--autograder`` the default
assignment is built first (``course/build.py``) if its autograder is
missing or older than its source.
"""
from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import os
import re
import signal
import sys
import tempfile
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import build as _build  # noqa: E402  (course/build.py, beside this file)

#: statuses of a row
GRADED, ERROR, TIMEOUT = "graded", "error", "timeout"


@dataclass
class Row:
    """The grade of one submitted notebook."""

    submission: str
    scores: dict = field(default_factory=dict)   # question -> points earned
    possible: dict = field(default_factory=dict)  # question -> points possible
    status: str = GRADED
    feedback: list = field(default_factory=list)  # "q1: message" per failed test case

    @property
    def total(self) -> float:
        return float(sum(self.scores.values()))

    @property
    def max_total(self) -> float:
        return float(sum(self.possible.values()))


def questions(autograder: str | Path) -> dict:
    """``{question: points possible}`` from the test files in ``autograder.zip``."""
    from otter.test_files.exception_test import ExceptionTestFile

    out = {}
    with tempfile.TemporaryDirectory() as tmp, zipfile.ZipFile(autograder) as zf:
        names = sorted(n for n in zf.namelist() if re.fullmatch(r"tests/[^/]+\.py", n))
        if not names:
            raise ValueError(f"{autograder} holds no test files (tests/*.py)")
        zf.extractall(tmp, members=names)
        for n in names:
            tf = ExceptionTestFile.from_file(os.path.join(tmp, n))
            out[tf.name] = float(tf.possible)
    return dict(sorted(out.items(), key=lambda kv: _natural(kv[0])))


def _natural(s: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


def _first_line(message: str | None) -> str:
    """The informative line of an otter test-case message.

    Otter's message is "Error at line ... in test q1:", the failing source
    line, then "ExceptionType: text".  Keep "text" (for a checker, its
    diagnosis) and, for an exception other than AssertionError, its type.
    """
    lines = [ln.strip() for ln in (message or "").splitlines() if ln.strip()]
    for i, ln in enumerate(lines):
        m = re.match(r"^([A-Za-z_][\w.]*(?:Error|Exception|Exit|Interrupt)):\s*(.*)$", ln)
        if m:
            text = m.group(2) or (lines[i + 1] if i + 1 < len(lines) else "")
            return text if m.group(1) == "AssertionError" else f"{m.group(1)}: {text}"
    return lines[-1] if lines else "failed"


def _grade_child(path: str, autograder: str, conn) -> None:
    """Runs in a forked child: grade one notebook, send a plain dict back."""
    os.setpgrp()  # the kernel joins this process group, so a timeout can end both
    try:
        from otter.api import grade_submission

        with _build._quiet(True):
            res = grade_submission(path, autograder, quiet=True)
        if res.catastrophic_error:
            raise res.catastrophic_error
        scores, feedback = {}, []
        for name, tf in res.results.items():
            scores[name] = float(tf.score)
            for tcr in tf.test_case_results:
                if not tcr.passed:
                    feedback.append(f"{name}: {_first_line(tcr.message)}")
        conn.send({"status": GRADED, "scores": scores, "feedback": feedback})
    except BaseException as exc:  # noqa: BLE001  (any failure is a row, not a crash)
        conn.send({"status": ERROR, "scores": {}, "feedback": [f"{type(exc).__name__}: {exc}"]})
    finally:
        conn.close()


def _finish(proc, conn, row: Row) -> Row:
    try:
        msg = conn.recv() if conn.poll() else None
    except EOFError:
        msg = None
    proc.join()
    if msg is None:
        row.status, row.feedback = ERROR, [f"the grading process ended with exit code {proc.exitcode}"]
    else:
        row.status, row.feedback = msg["status"], msg["feedback"]
        row.scores.update({q: s for q, s in msg["scores"].items() if q in row.scores})
    return row


def _kill(proc) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the child's own group: it and its kernel
    except ProcessLookupError:
        pass
    proc.join()


def _context():
    """A multiprocessing context whose children start from a clean, pre-imported state.

    ``forkserver`` forks each child from a server process that imported otter
    once, so a child costs little and inherits none of the caller's threads
    (plain ``fork`` from a busy process, e.g. a test session, can deadlock).
    """
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["otter.api"])
        return ctx
    return mp.get_context("spawn")


def grade_folder(submissions: str | Path, autograder: str | Path, jobs: int = 1,
                 timeout: float = 600.0) -> list[Row]:
    """Grade every ``*.ipynb`` of ``submissions`` with ``autograder``.

    Parameters
    ----------
    submissions : path
        Folder of submitted notebooks (not searched recursively).
    autograder : path
        ``autograder.zip`` from ``course/build.py`` (or ``otter assign``).
    jobs : int
        Notebooks graded at the same time (one child process and kernel each).
    timeout : float
        Seconds allowed per notebook; a notebook that takes longer scores 0
        with status ``timeout``.  A notebook whose grading ends with status
        ``error`` is graded once more, alone (a kernel can fail to start when
        two start at once); its feedback then says so.

    Returns
    -------
    list of Row
        In the order of the file names.
    """
    autograder = str(Path(autograder).resolve())
    possible = questions(autograder)
    paths = sorted(Path(submissions).glob("*.ipynb"), key=lambda p: _natural(p.name))
    if not paths:
        raise FileNotFoundError(f"no *.ipynb in {submissions}")
    ctx = _context()
    rows = {p.name: Row(p.name, {q: 0.0 for q in possible}, dict(possible)) for p in paths}
    _grade_batch(paths, rows, autograder, jobs, timeout, ctx)
    # a notebook that could not be graded at all gets one more attempt, alone: a
    # kernel that fails to start beside another one is not the student's fault
    again = [p for p in paths if rows[p.name].status == ERROR]
    first = {p.name: list(rows[p.name].feedback) for p in again}
    for p in again:
        rows[p.name] = Row(p.name, {q: 0.0 for q in possible}, dict(possible))
    _grade_batch(again, rows, autograder, 1, timeout, ctx)
    for p in again:
        if rows[p.name].status != ERROR:
            rows[p.name].feedback.append("graded at the second attempt; the first ended with: "
                                         + "; ".join(first[p.name]))
    return [rows[p.name] for p in paths]


def _grade_batch(paths, rows: dict, autograder: str, jobs: int, timeout: float, ctx) -> None:
    """Grade ``paths`` into ``rows``, ``jobs`` child processes at a time."""
    pending, running = list(paths), {}
    while pending or running:
        while pending and len(running) < max(1, jobs):
            p = pending.pop(0)
            recv, send = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_grade_child, args=(str(p.resolve()), autograder, send))
            proc.start()
            send.close()
            running[p.name] = (proc, recv, time.monotonic())
        time.sleep(0.05)
        for name, (proc, recv, t0) in list(running.items()):
            if recv.poll() or not proc.is_alive():
                _finish(proc, recv, rows[name])
                del running[name]
            elif time.monotonic() - t0 > timeout:
                _kill(proc)
                rows[name].status = TIMEOUT
                rows[name].feedback = [f"not finished after {timeout:g} s"]
                del running[name]


def write_csv(rows: list[Row], path: str | Path) -> None:
    """One row per submission: points per question, total, maximum, status, feedback.

    The feedback cell holds one line per failed test case, ``"q1: message"``.
    """
    qs = list(rows[0].possible) if rows else []
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["submission", *qs, "total", "possible", "status", "feedback"])
        for r in rows:
            w.writerow([r.submission, *(_num(r.scores[q]) for q in qs), _num(r.total),
                        _num(r.max_total), r.status, "\n".join(r.feedback)])


def _num(x: float) -> str:
    return f"{x:g}"


def format_table(rows: list[Row]) -> str:
    """A plain-text score table for the terminal."""
    qs = list(rows[0].possible) if rows else []
    head = ["submission", *(f"{q} /{_num(rows[0].possible[q])}" for q in qs),
            f"total /{_num(rows[0].max_total)}" if rows else "total", "status"]
    body = [[r.submission, *(_num(r.scores[q]) for q in qs), _num(r.total), r.status] for r in rows]
    widths = [max(len(str(c)) for c in col) for col in zip(head, *body)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join(fmt.format(*line) for line in [head, *body])


def _default_autograder() -> Path:
    ag = _build.default_out() / "autograder.zip"
    if not ag.exists() or ag.stat().st_mtime < _build.DEFAULT_SOURCE.stat().st_mtime:
        print(f"building {ag} from {_build.DEFAULT_SOURCE.name} ...", file=sys.stderr)
        _build.build()
    return ag


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python course/grade.py",
                                 description="Grade a folder of submitted notebooks into a score table.")
    ap.add_argument("submissions", help="folder of submitted .ipynb files")
    ap.add_argument("--out", default="scores.csv", help="CSV file to write (default: scores.csv)")
    ap.add_argument("--autograder", default=None,
                    help="autograder.zip (default: course/assignment1's, built if needed)")
    ap.add_argument("--jobs", type=int, default=1, help="notebooks graded at once (default 1)")
    ap.add_argument("--timeout", type=float, default=600.0,
                    help="seconds per notebook (default 600)")
    args = ap.parse_args(argv)
    ag = Path(args.autograder) if args.autograder else _default_autograder()
    rows = grade_folder(args.submissions, ag, jobs=args.jobs, timeout=args.timeout)
    write_csv(rows, args.out)
    print(format_table(rows))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
