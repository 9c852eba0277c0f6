"""Ctrl-C at any moment: exit 130 and one line, no abort, no interrupt lost.

The subprocess tests start the command line as a user does and send it
SIGINT; each child gets SIGINT back to its default (:func:`setups.default_sigint`),
so they pass whether pytest itself was started with SIGINT ignored or not
(``bash -c 'python -m pytest & wait $!'``).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import cvxpy as cp
import numpy as np
import pytest

from setups import ROOT, default_sigint
from thzuur_lib import solver as S

ONE_LINE = ["python -m thzuur_lib: interrupted"]


def _start(args, env=None, **kw):
    return subprocess.Popen([sys.executable, *args], cwd=ROOT, env=dict(os.environ, **(env or {})),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint, **kw)


def _cpu_s(pid: int) -> float:
    """CPU time (user + system) of process ``pid`` so far, s (Linux's /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _interrupt_after(args, delay, env=None, cpu=False):
    """Start, wait ``delay`` seconds (of the child's CPU time with ``cpu``: as far into
    the run whatever the machine's load), send SIGINT; ``(status, stderr, s to exit)``."""
    p = _start(args, env=env)
    if cpu:
        t0 = time.perf_counter()
        while p.poll() is None and _cpu_s(p.pid) < delay and time.perf_counter() - t0 < 120:
            time.sleep(0.02)
    else:
        time.sleep(delay)
    assert p.poll() is None, ("finished before the interrupt", p.communicate())
    p.send_signal(signal.SIGINT)
    t0 = time.perf_counter()
    out, err = p.communicate(timeout=60)
    return p.returncode, err, time.perf_counter() - t0


# ------------------------------------------------------------ real runs
@pytest.mark.integration  # a paper-size MSEE-MI run, twice
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the CPU time in /proc")
@pytest.mark.parametrize("cpu_s", [4.0, 6.0])
def test_msee_mi_interrupted_mid_solve_exits_130_with_one_line(cpu_s):
    """MSEE-MI's blocks run in two threads, most of the time inside Clarabel.

    With joblib's daemon threads an interrupt here aborted the interpreter
    (``FATAL: exception not rethrown``, exit 134) in 15 of 16 trials.  The
    interrupt comes after ``cpu_s`` seconds of the run's CPU time, inside its
    rounds (the imports and the start take about 2 s of it; the whole run 9 to
    13 s, so at 8 s a quiet machine had already finished it).
    """
    rc, err, wall = _interrupt_after(["-m", "thzuur_lib", "run", "--scheme", "msee-mi",
                                      "--no-progress"], cpu_s, env={"THZUUR_MI_JOBS": "2"},
                                     cpu=True)
    assert rc == 130, err
    assert err.splitlines() == ONE_LINE, err
    assert wall < 20, wall


@pytest.mark.integration  # 20 starts of the command
def test_an_interrupt_while_a_finished_command_exits_never_kills_it():
    """Ctrl-C just after the command printed its result, while Python shuts down.

    Late in the teardown CPython resets SIGINT to the system's default, so such an
    interrupt ended the command by the signal (-2) without a word, 39 times in 60.
    Now the command either keeps its status (0: it had finished) or, while Python
    code still runs, says it was interrupted (130, one line).
    """
    import random
    import select
    rng = random.Random(0)
    full = subprocess.run([sys.executable, "-m", "thzuur_lib", "params"], cwd=ROOT,
                          capture_output=True, text=True, check=True).stdout
    for _ in range(20):
        p = _start(["-m", "thzuur_lib", "params"])
        select.select([p.stdout], [], [], 60)  # the result is being written
        time.sleep(rng.uniform(0.0, 0.08))
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert p.returncode in (0, 130), (p.returncode, err)
        assert err.splitlines() == ([] if p.returncode == 0 else ONE_LINE), err
        if p.returncode == 0:
            assert out == full  # finished: the whole table, and its status kept


@pytest.mark.parametrize("delay", [0.4, 1.0])
def test_interrupt_while_starting_exits_130_with_one_line(delay):
    """While the command's modules are imported (numpy, the library, cvxpy), before any run."""
    rc, err, _ = _interrupt_after(["-m", "thzuur_lib", "run", "--scheme", "msee-mi",
                                   "--no-progress"], delay, env={"THZUUR_MI_JOBS": "2"})
    assert rc == 130, err
    assert err.splitlines() == ONE_LINE, err


SWALLOW = textwrap.dedent("""
    import os, signal, sys
    import thzuur_lib as tl
    from thzuur_lib import cli, schemes

    @schemes.register_scheme("swallow")
    def run(params, ue, progress=False, **options):
        try:   # a library that clears the KeyboardInterrupt (cvxpy's SWIG import did)
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                sum(range(100))
        except KeyboardInterrupt:
            pass
        return schemes.run_initial(params, ue)

    sys.exit(cli.main(["run", "--scheme", "swallow", "--no-progress"]))
""")


def test_an_interrupt_a_library_swallowed_is_still_honoured():
    p = _start(["-c", SWALLOW])
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, (out, err)
    assert err.splitlines() == ONE_LINE


SCS_RUN = textwrap.dedent("""
    import os, signal, sys, threading, time
    import numpy as np, cvxpy as cp, scs
    from thzuur_lib import solver as S

    rng = np.random.default_rng(0)
    A, b = rng.standard_normal((300, 150)), rng.standard_normal(300)
    x = cp.Variable(150)
    prob = cp.Problem(cp.Minimize(cp.norm(A @ x - b, 1) + cp.norm(x, 2)), [x >= -1, x <= 1])
    real = scs.solve

    def solve(*a, **k):   # SIGINT every 0.2 s until SCS returns: one lands while it iterates
        done = threading.Event()

        def ctrl_c():
            while not done.wait(0.2):
                os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=ctrl_c, daemon=True).start()
        try:
            r = real(*a, **k)
        finally:
            done.set()
        print("scs:", r["info"]["status"], flush=True)
        return r

    scs.solve = solve
    opts = {"max_iters": 10 ** 8, "eps_abs": 1e-15, "eps_rel": 1e-15, "time_limit_secs": 30,
            "acceleration_lookback": 0}
    scs_attempt = [a for a in S.ATTEMPTS if a[0] == "scs"][0]
    try:
        info = S.solve_problem(prob, attempts=[(scs_attempt[0], scs_attempt[1], opts)])
        print("returned", info.status, info.log)
    except KeyboardInterrupt:
        print("KeyboardInterrupt")
""")


def test_an_interrupted_scs_solve_raises_keyboard_interrupt():
    """SCS catches SIGINT itself and returns "interrupted"; that is not a failed solve."""
    p = _start(["-c", SCS_RUN])
    out, err = p.communicate(timeout=60)
    assert "scs: interrupted" in out, (out, err)
    assert out.strip().splitlines()[-1] == "KeyboardInterrupt", (out, err)


# ------------------------------------------------------------ the pieces
def _tiny_problem():
    x = cp.Variable(3)
    return cp.Problem(cp.Minimize(cp.sum_squares(x - np.arange(3.0))), [x >= 0])


def test_solve_problem_raises_on_a_recorded_interrupt():
    from thzuur_lib import interrupt
    assert S.solve_problem(_tiny_problem()).status == cp.OPTIMAL
    interrupt.INTERRUPTED.set()
    try:
        with pytest.raises(KeyboardInterrupt):
            S.solve_problem(_tiny_problem())
    finally:
        interrupt.INTERRUPTED.clear()
    assert S.solve_problem(_tiny_problem()).status == cp.OPTIMAL


def _pool_threads():
    return [t for t in threading.enumerate() if t.name.startswith("thzuur-pool")]


def test_thread_pool_stops_every_thread_before_it_reraises_ctrl_c():
    from thzuur_lib import interrupt
    started, stopped = threading.Event(), []

    def solving():          # a block between two solver calls
        started.set()
        deadline = time.perf_counter() + 20   # never left running if the pool fails
        try:
            while time.perf_counter() < deadline:
                time.sleep(0.01)
                interrupt.check()
        except KeyboardInterrupt:
            stopped.append(threading.current_thread().name)
            raise

    def ctrl_c():           # Ctrl-C (a real SIGINT) while the main thread waits in map()
        started.wait(10)
        time.sleep(0.1)
        os.kill(os.getpid(), signal.SIGINT)

    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        threading.Thread(target=ctrl_c, daemon=True).start()
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            with interrupt.ThreadPool(2) as pool:
                pool.map(lambda f: f(), [(solving,), (solving,)])
    finally:
        signal.signal(signal.SIGINT, old)
    assert len(stopped) == 2 and not _pool_threads()
    assert time.perf_counter() - t0 < 5


def test_thread_pool_returns_results_in_order_and_raises_a_task_error():
    from thzuur_lib import interrupt
    with interrupt.ThreadPool(2) as pool:
        assert pool.map(lambda a, b: a * b, [(i, 2) for i in range(5)]) == [0, 2, 4, 6, 8]
        with pytest.raises(ZeroDivisionError):
            pool.map(lambda a: 1 / a, [(1,), (0,)])
        assert pool.map(lambda a: -a, [(1,), (2,)]) == [-1, -2]     # still usable
    assert not _pool_threads()


def test_ignored_sigint_stays_ignored():
    """A background job of a non-interactive shell is started with SIGINT ignored: keep it."""
    from thzuur_lib import interrupt
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with interrupt.recording_sigint():
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        signal.signal(signal.SIGINT, signal.default_int_handler)
        with interrupt.recording_sigint():
            assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, old)


def test_started_as_command():
    from thzuur_lib import interrupt
    py = sys.executable
    assert interrupt.started_as_command([py, "-m", "thzuur_lib", "run"])
    assert interrupt.started_as_command([py, "-X", "dev", "-u", "-m", "thzuur_lib"])
    assert not interrupt.started_as_command([py, "-m", "thzuur_lib.reproduce.prefetch"])
    assert not interrupt.started_as_command([py, "-m", "pytest"])
    assert not interrupt.started_as_command([py, "script.py", "-m", "thzuur_lib"])
    assert not interrupt.started_as_command([py, "-c", "import thzuur_lib", "-m", "thzuur_lib"])
