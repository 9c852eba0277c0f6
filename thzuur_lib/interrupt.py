"""Ctrl-C at any moment: an interrupt that is recorded, checked and never lost.

Python turns SIGINT into a ``KeyboardInterrupt`` raised in the main thread,
which is enough for plain Python code but not for three things the library
does:

* **Libraries that swallow it.**  An interrupt that lands while cvxpy imports
  its SWIG extension is cleared by that extension, and SCS installs its own
  SIGINT handler while it solves and reports the status ``"interrupted"``
  instead of raising.  :func:`recording_sigint` (entered by the command line)
  installs a handler that *records* the signal before it raises (inside an
  import it only records, see :func:`_importing`), so :func:`check` can
  raise it after the call that lost it;
  :func:`thzuur_lib.solver.solve_problem` checks before and after every
  attempt and raises on SCS's status.
* **Worker threads inside a solver.**  MSEE-MI solves the blocks of a round
  in threads (:func:`thzuur_lib.bcd.run_max_improvement`).  Daemon threads
  (joblib's threading backend) still inside Clarabel when the interpreter
  shuts down abort it (``Fatal Python error: Aborted``, exit 134).
  :class:`ThreadPool` runs them in non-daemon threads and, on an interrupt,
  tells them to stop at their next solver call (:func:`check`), waits until
  every one has returned, and only then re-raises.
* **The interpreter's start.**  ``python -m thzuur_lib`` spends about half a
  second importing numpy and the library before the command line runs;
  :func:`exit_on_sigint_while_starting` (installed by the package's
  ``__init__`` for that command only) ends the process there with one line
  and status 130, since nothing has been computed yet.
* **The interpreter's end.**  Once the command has returned, Python runs its
  exit callbacks and then tears itself down; late in that teardown no Python
  handler can run and CPython resets SIGINT to the system's default, so a
  Ctrl-C there ended a finished command by the signal (status -2, not a
  word on stderr; 39 of 60 interrupts sent just after ``params`` printed).
  The same function registers the process's last exit callback, which
  ignores SIGINT from then on: a command that has finished keeps its status.

The record is cleared when :func:`recording_sigint` exits, so a library user
who presses Ctrl-C in a notebook is not interrupted again at the next solve.
"""
from __future__ import annotations

import atexit
import contextlib
import os
import signal
import sys
import threading

# concurrent.futures (and the logging it imports) only when a pool starts: this module is
# the first the package imports, and exit_on_sigint_while_starting must follow at once

__all__ = ["INTERRUPTED", "check", "record", "recording_sigint", "ThreadPool",
           "exit_on_sigint_while_starting", "started_as_command"]

#: Set by the handler of :func:`recording_sigint` (and by :func:`record`) when a SIGINT
#: arrived, whether or not the ``KeyboardInterrupt`` it raised survived.
INTERRUPTED = threading.Event()

_local = threading.local()  # ``stop``: the event of the ThreadPool running this thread's task
_recording = threading.Event()  # set while recording_sigint's handler is installed


def record() -> None:
    """Note an interrupt that a library reported instead of raising (SCS's status).

    Only while :func:`recording_sigint` is in force: outside it (a library
    user's session) the ``KeyboardInterrupt`` raised by the caller is the
    whole story, and no later solve is stopped.
    """
    if _recording.is_set():
        INTERRUPTED.set()


def check() -> None:
    """Raise ``KeyboardInterrupt`` if an interrupt was recorded or this thread's pool stops.

    Called between solver calls (:func:`thzuur_lib.solver.solve_problem`) and
    by the command line after each command.
    """
    stop = getattr(_local, "stop", None)
    if INTERRUPTED.is_set() or (stop is not None and stop.is_set()):
        raise KeyboardInterrupt


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _importing(frame) -> bool:
    """Whether ``frame`` runs inside an import.

    A ``KeyboardInterrupt`` raised there may be cleared by an extension
    module's initialisation (cvxpy's SWIG modules do); worse, when it passes
    through code that the extension runs with ``PyRun_*``, Python notes an
    unhandled interrupt and ends the process by SIGINT (status -2, not 130)
    even after the command line has caught it.  So an interrupt that lands
    in an import is only recorded; :func:`check` raises it after the import.
    """
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


@contextlib.contextmanager
def recording_sigint():
    """Inside the block, SIGINT is recorded in :data:`INTERRUPTED`, then raised.

    Outside the main thread, or when SIGINT is ignored (a background job of
    a non-interactive shell, whose parent asked for exactly that), nothing
    is changed.  The previous handler and an empty record are restored on
    exit.
    """
    old = signal.getsignal(signal.SIGINT) if _in_main_thread() else signal.SIG_IGN
    if old is signal.SIG_IGN:
        yield
        return

    def handler(signum, frame):
        INTERRUPTED.set()
        if _importing(frame):
            return          # raised by the next check(), outside the import (see _importing)
        raise KeyboardInterrupt

    old_hook = sys.unraisablehook

    def unraisable(info):
        # a KeyboardInterrupt raised where Python cannot raise it (a weakref callback of
        # importlib, a __del__) is printed as "Exception ignored in ..." and dropped: it is
        # recorded already, so it is honoured later, without the traceback
        if not (info.exc_type is not None and issubclass(info.exc_type, KeyboardInterrupt)):
            old_hook(info)

    INTERRUPTED.clear()
    signal.signal(signal.SIGINT, handler)
    sys.unraisablehook = unraisable
    _recording.set()
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.SIG_DFL if old is None else old)
        sys.unraisablehook = old_hook
        _recording.clear()
        INTERRUPTED.clear()


def started_as_command(argv=None) -> bool:
    """Whether this interpreter was started as ``python [options] -m thzuur_lib ...``."""
    argv = list(getattr(sys, "orig_argv", []) if argv is None else argv)
    i = 1
    while i < len(argv):
        a = argv[i]
        if a == "-m":
            return argv[i + 1:i + 2] == ["thzuur_lib"]
        if a in ("-X", "-W"):       # options that take a value
            i += 2
            continue
        if a == "-c" or not a.startswith("-"):
            return False            # a command string or a script
        i += 1
    return False


def exit_on_sigint_while_starting(prog: str = "python -m thzuur_lib") -> None:
    """Until the command line takes over, SIGINT ends the process: one line, status 130.

    Used only while the command's modules are imported: nothing has been
    computed, so nothing is lost.  Ignored SIGINT stays ignored.  Also
    registers the last exit callback, which ignores SIGINT once the command
    has finished, so that the interpreter's teardown cannot end it by the
    signal.
    """
    if not _in_main_thread() or signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        return

    def handler(signum, frame):
        os.write(2, f"{prog}: interrupted\n".encode())
        os._exit(130)

    signal.signal(signal.SIGINT, handler)
    # registered before any other library's, so it runs last: after it only the
    # interpreter's teardown is left, where a Ctrl-C would end the finished command by
    # SIGINT without a word (see the module's docstring)
    atexit.register(signal.signal, signal.SIGINT, signal.SIG_IGN)


def _run_task(stop: threading.Event, fn, args):
    _local.stop = stop
    try:
        check()            # stopped before it started
        return fn(*args)
    finally:
        _local.stop = None


class ThreadPool:
    """A pool of ``n_jobs`` non-daemon threads that an interrupt shuts down cleanly.

    Use it as a context manager; :meth:`map` runs ``fn(*args)`` for each
    tuple of ``arg_tuples`` and returns the results in order (a task's
    exception is raised once every task has returned).  A
    ``KeyboardInterrupt`` in the calling thread (Ctrl-C) or in a task sets
    the pool's stop event: tasks not started are dropped, running ones raise
    ``KeyboardInterrupt`` at their next :func:`check` (the next solver
    call), and :meth:`map` waits for every thread to return before it
    re-raises, so no thread is left inside a solver when the interpreter
    exits.  ``n_jobs=-1`` means one thread per
    core (joblib's convention: ``n_jobs < 0`` leaves ``-1 - n_jobs`` cores).
    """

    def __init__(self, n_jobs: int):
        if n_jobs < 0:
            n_jobs = max(1, (os.cpu_count() or 1) + 1 + n_jobs)
        self.n_jobs = max(1, int(n_jobs))
        self._stop = threading.Event()
        self._executor = None

    def __enter__(self) -> "ThreadPool":
        from concurrent.futures import ThreadPoolExecutor
        self._executor = ThreadPoolExecutor(max_workers=self.n_jobs,
                                            thread_name_prefix="thzuur-pool")
        return self

    def __exit__(self, *exc) -> None:
        self._shutdown()

    def map(self, fn, arg_tuples) -> list:
        if self._executor is None:
            raise RuntimeError("ThreadPool.map outside its with-block")
        futures = [self._executor.submit(_run_task, self._stop, fn, tuple(a))
                   for a in arg_tuples]
        try:
            return [f.result() for f in futures]
        except Exception:         # a task failed: let the others finish, then raise its error
            self._wait(futures)
            raise
        except BaseException:     # Ctrl-C: drop what has not started, stop what runs
            self._stop.set()
            for f in futures:
                f.cancel()
            self._wait(futures)
            raise

    @staticmethod
    def _wait(futures) -> None:
        """Wait for every running task, through further Ctrl-C presses."""
        from concurrent.futures import wait
        while True:
            try:
                wait(futures)
                return
            except KeyboardInterrupt:
                continue

    def _shutdown(self) -> None:
        ex, self._executor = self._executor, None
        if ex is None:
            return
        while True:
            try:
                ex.shutdown(wait=True, cancel_futures=True)
                return
            except KeyboardInterrupt:
                self._stop.set()
