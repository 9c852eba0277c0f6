"""Build an assignment: the student notebook and the autograder, with otter-grader.

The source of an assignment is one MyST Markdown notebook in otter-assign's
format (``course/assignment1/assignment1.md``: questions, solutions between
``# BEGIN SOLUTION`` / ``# END SOLUTION``, public and ``# HIDDEN`` tests).
This script converts it to ``.ipynb`` with jupytext, runs ``otter assign``
and checks that the reference solutions earn full marks::

    python course/build.py                      # course/assignment1 -> course/assignment1/dist
    python course/build.py --out /tmp/a1        # elsewhere

It writes ``OUT/student/assignment1.ipynb`` (to hand out: no solutions, no
hidden tests), ``OUT/autograder/assignment1.ipynb`` (the solutions) and
``OUT/autograder.zip`` (the hidden tests and otter's configuration, for
``course/grade.py``).  Nothing here needs Docker.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import logging
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_SOURCE = HERE / "assignment1" / "assignment1.md"


def default_out(source: Path = DEFAULT_SOURCE) -> Path:
    """Where :func:`build` writes by default: ``dist/`` beside the source."""
    return Path(source).resolve().parent / "dist"


def build(source: Path = DEFAULT_SOURCE, out: Path | None = None, check: bool = True,
          quiet: bool = True) -> Path:
    """Build the student notebook and ``autograder.zip`` of one assignment.

    Parameters
    ----------
    source : path
        The assignment's MyST notebook in otter-assign format.
    out : path, optional
        Output folder (replaced); default ``dist/`` beside ``source``.
    check : bool
        Grade the solutions notebook with the new autograder and raise
        ``RuntimeError`` unless it earns every point.
    quiet : bool
        Hide otter's and the kernel's chatter.

    Returns
    -------
    Path
        The path of ``autograder.zip``.
    """
    import jupytext
    from otter.assign import main as otter_assign

    source = Path(source).resolve()
    out = Path(out).resolve() if out is not None else default_out(source)
    if out.exists():
        shutil.rmtree(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        master = Path(tmp) / (source.stem + ".ipynb")
        jupytext.write(jupytext.read(source), master, fmt="ipynb")
        # run_tests: the check below grades the solutions with the real autograder
        with _quiet(quiet):
            otter_assign(str(master), str(out), no_run_tests=True, no_pdfs=True)
    zips = sorted((out / "autograder").glob("*-autograder_*.zip"))
    if len(zips) != 1:
        raise RuntimeError(f"otter assign wrote {len(zips)} autograder zips in {out / 'autograder'}")
    ag = out / "autograder.zip"
    shutil.move(zips[0], ag)
    if check:
        from otter.api import grade_submission

        solutions = out / "autograder" / (source.stem + ".ipynb")
        with _quiet(quiet):
            res = grade_submission(str(solutions), str(ag), quiet=True)
        if res.catastrophic_error or res.total != res.possible or res.possible == 0:
            detail = res.summary() if not res.catastrophic_error else repr(res.catastrophic_error)
            raise RuntimeError(f"the reference solutions of {source.name} earn {res.total} of "
                               f"{res.possible} points:\n{detail}")
    return ag


@contextlib.contextmanager
def _quiet(on: bool):
    """Silence stdout, stderr (the kernel's), warnings and otter's logger while ``on``."""
    if not on:
        yield
        return
    logger = logging.getLogger("otter")
    level = logger.level
    logger.setLevel(logging.ERROR)
    sink = io.StringIO()
    saved_fd = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # otter's own deprecation warnings (pandas)
            os.dup2(devnull.fileno(), 2)  # the kernel's "running over TCP" notice
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
                yield
    finally:
        os.dup2(saved_fd, 2)
        os.close(saved_fd)
        logger.setLevel(level)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python course/build.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("source", nargs="?", default=str(DEFAULT_SOURCE),
                    help="assignment source (MyST notebook in otter-assign format)")
    ap.add_argument("--out", default=None, help="output folder (default: dist/ beside the source)")
    ap.add_argument("--no-check", action="store_true",
                    help="do not grade the reference solutions after building")
    ap.add_argument("--verbose", action="store_true", help="show otter's output")
    args = ap.parse_args(argv)
    ag = build(Path(args.source), Path(args.out) if args.out else None,
               check=not args.no_check, quiet=not args.verbose)
    root = ag.parent
    print(f"student notebook: {root / 'student' / (Path(args.source).stem + '.ipynb')}")
    print(f"autograder:       {ag}")
    if not args.no_check:
        print("the reference solutions earn full marks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
