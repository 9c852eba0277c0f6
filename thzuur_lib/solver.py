"""Solving a cvxpy model with Clarabel, and what to do when that fails.

:func:`solve_problem` tries, in order (the documented fallback chain):

1. Clarabel with its default tolerances;
2. Clarabel with more iterations, static regularisation raised and looser
   tolerances (``max_iter=400, static_regularization_constant=1e-7,
   tol_gap_abs=tol_gap_rel=tol_feas=1e-7``), which often rescues
   ``optimal_inaccurate`` or numerical-error exits on badly scaled
   exponential-cone models;
3. SCS (installed with cvxpy), a first-order conic solver
   (``max_iters=5000, eps_abs=eps_rel=1e-6``: a rescue, not a precise answer),
   through :data:`SCS_SOLVER`.

Ctrl-C is never counted as a failed solve: SCS catches SIGINT itself and
returns the status ``"interrupted"``, which :class:`SCS` turns into a
``KeyboardInterrupt``, and :func:`solve_problem` calls
:func:`thzuur_lib.interrupt.check` before and after every attempt, so an
interrupt that a library swallowed, or the shutdown of MSEE-MI's thread pool,
stops the run at its next solve.

Every Clarabel attempt goes through :data:`CLARABEL`, an instance of
:class:`Clarabel`: cvxpy's Clarabel interface with a faster reordering of a
model's rows (same problem data; (P1.2) compiles in 0.03 s instead of 0.3 to
1.0 s on the default setup, a plain (P4.5) rebuild in 33 ms instead of
39 ms).  Every Clarabel attempt uses the settings :data:`CLARABEL_BASE`: the
``faer`` sparse LDL factorisation on one thread instead of the default
``qdldl``.  Measured on the default setup (N = 100, K = 5): one (P1.2) solve
0.085 s against 0.11 to 0.17 s, same 40 interior-point iterations and the
same answer; one (P4.5) solve 68 iterations and 0.22 s against 135 and
0.5 s.  One thread keeps runs deterministic and leaves the second core to
the parallel runs of ``reproduce``.

An ``optimal`` attempt ends the chain.  An ``optimal_inaccurate`` attempt
(Clarabel's "almost solved") ends it too when the caller gives no ``accept``
check or when ``accept()`` approves the current variable values; otherwise
the chain goes on, and if no later attempt is optimal the first inaccurate
answer is restored.  Either way the caller must treat the answer as a
proposal: evaluate the exact objective and the constraints (the blocks do,
through :func:`thzuur_lib.blocks.apply_block`).
"""
from __future__ import annotations

import contextlib
import functools
import threading
import time
import warnings
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from cvxpy.constraints import SOC, ExpCone, NonNeg, Zero
from cvxpy.reductions.dcp2cone.cone_matrix_stuffing import ParamConeProg
from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import CLARABEL as _CvxpyClarabel
from cvxpy.reductions.solvers.conic_solvers.scs_conif import SCS as _CvxpySCS

from . import interrupt

__all__ = ["SolveInfo", "solve_problem", "ATTEMPTS", "CLARABEL_BASE", "quiet_inaccurate",
           "Clarabel", "CLARABEL", "gap_attempts", "SCS", "SCS_SOLVER"]


def _spacing_rows(spacing: int, streak: int, num_blocks: int, offset: int) -> np.ndarray:
    """The row of each column of ``ConicSolver.get_spacing_matrix`` (same arguments).

    That matrix has one 1 per column, at these rows; the formula is cvxpy's own,
    without building the sparse matrix (``tests/test_solver_format.py`` compares
    the two).
    """
    return (np.arange(num_blocks * (streak + spacing)).reshape(num_blocks, streak + spacing)
            [:, :streak].ravel() + offset)


def _block_destinations(constr, exp_cone_order):
    """``(dest, sign)`` of one constraint's rows in cvxpy's cone layout, or ``None``.

    cvxpy reorders the rows of each cone constraint (a SOC's ``t`` before its
    ``X``, an exponential cone's three arguments interleaved) with a matrix
    built from :meth:`ConicSolver.get_spacing_matrix`; every such matrix has a
    single 1 per column, so it is the permutation ``row = dest[col]``, which
    :func:`_spacing_rows` computes with cvxpy's formula.  Zero rows are negated.
    """
    h = sum(arg.size for arg in constr.args)
    if type(constr) is Zero:
        return np.arange(h), -1.0
    if type(constr) is NonNeg:
        return np.arange(h), 1.0
    if type(constr) is SOC and constr.axis == 0:
        x_dim = constr.args[1].shape[0] if constr.args[1].shape else 1
        nb = constr.args[0].size
        parts = [_spacing_rows(x_dim, 1, nb, 0),
                 _spacing_rows(1, x_dim, nb, 1)]
    elif type(constr) is ExpCone:
        parts = [_spacing_rows(len(exp_cone_order) - 1, 1, arg.size, exp_cone_order[i])
                 for i, arg in enumerate(constr.args)]
    else:
        return None
    dest = np.concatenate(parts).astype(np.int64)
    if dest.size != h or np.any(np.bincount(dest, minlength=h) != 1):
        return None            # not a permutation of the constraint's rows
    return dest, 1.0


class Clarabel(_CvxpyClarabel):
    """cvxpy's Clarabel interface with a faster ``format_constraints``.

    Compiling a parametrised (DPP) model, cvxpy reorders the rows of its
    parameter tensor with a sparse product whose cost grows with (number of
    variables + 1) x (number of parameter entries + 1), not with the tensor's
    nonzeros: 0.75 s of the 0.85 s that (P1.2) took to compile on the default
    setup (N = 100, K = 5), and 3.5 s of 4.6 s for a DPP (P4.5).  The
    reordering is a signed row permutation (see :func:`_block_destinations`),
    which this class applies to the tensor's nonzeros directly.  The problem
    data handed to Clarabel are the same, entry for entry
    (``tests/test_solver_format.py`` compares them for every block's model);
    constraint types other than zero, nonnegative, SOC and exponential cones
    go through cvxpy's own code.  Models without parameters take the same
    path: their tensor has a single column, and cvxpy's product still cost
    about 9 ms per (P4.5) rebuild, 0.23 s of a 7.1 s MSEE-Seq run on the
    default setup (measured on 792afef).  It is registered under its own
    name, as cvxpy requires for a custom solver.
    """

    def name(self):
        return "CLARABEL_THZUUR"

    @classmethod
    def format_constraints(cls, problem, exp_cone_order):
        A = problem.A
        parts = [_block_destinations(c, exp_cone_order) for c in problem.constraints]
        if not parts or any(x is None for x in parts):
            return super().format_constraints(problem, exp_cone_order)
        dest, sign, offset = [], [], 0
        for d, sg in parts:
            dest.append(d + offset)
            sign.append(np.full(d.size, sg))
            offset += d.size
        dest, sign = np.concatenate(dest), np.concatenate(sign)
        m = offset
        if A.shape[0] != m * (problem.x.size + 1):
            return super().format_constraints(problem, exp_cone_order)
        coo = A.tocoo()
        r = coo.row.astype(np.int64)
        i = r % m
        restructured = type(coo)((coo.data * sign[i], (dest[i] + (r - i), coo.col.astype(np.int64))),
                                 shape=A.shape)
        return ParamConeProg(
            problem.q, problem.x, restructured, problem.variables, problem.var_id_to_col,
            problem.constraints, problem.parameters, problem.param_id_to_col, P=problem.P,
            formatted=True, lower_bounds=problem.lower_bounds,
            upper_bounds=problem.upper_bounds, lb_tensor=problem.lb_tensor,
            ub_tensor=problem.ub_tensor, dir_cones=problem.dir_cones)


#: The solver instance every Clarabel attempt uses.
CLARABEL = Clarabel()

#: SCS's status code for "interrupted" (SIGINT during the solve), versions 2 and 3.
_SCS_INTERRUPTED = -5


class SCS(_CvxpySCS):
    """cvxpy's SCS interface, except that an interrupted solve raises ``KeyboardInterrupt``.

    SCS handles SIGINT itself while it iterates and returns the status
    ``"interrupted"``; cvxpy maps that to a solver error, which the fallback
    chain would count as a failed attempt and go on.  Registered under its
    own name, as cvxpy requires for a custom solver.
    """

    def name(self):
        return "SCS_THZUUR"

    def invert(self, solution, inverse_data):
        info = solution.get("info", {}) if isinstance(solution, dict) else {}
        code = info.get("status_val", info.get("statusVal"))
        if code == _SCS_INTERRUPTED or str(info.get("status", "")).lower() == "interrupted":
            interrupt.record()
            raise KeyboardInterrupt("SCS was interrupted (SIGINT)")
        return super().invert(solution, inverse_data)


#: The solver instance of the SCS attempt.
SCS_SOLVER = SCS()

#: Settings shared by every Clarabel attempt (see the module docstring).
CLARABEL_BASE = {"direct_solve_method": "faer", "max_threads": 1}

ATTEMPTS = (
    ("clarabel", CLARABEL, {**CLARABEL_BASE}),
    ("clarabel-robust", CLARABEL, {**CLARABEL_BASE, "max_iter": 400,
                                       "static_regularization_constant": 1e-7,
                                       "tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7}),
    ("scs", SCS_SOLVER, {"max_iters": 5000, "eps_abs": 1e-6, "eps_rel": 1e-6}),
)


@functools.lru_cache(maxsize=None)
def gap_attempts(gap_tol: float, **settings) -> tuple:
    """Clarabel at the duality-gap tolerance ``gap_tol``, then robust Clarabel (no SCS).

    The chain of blocks (P1) and (P4): the first attempt, named ``clarabel-gap<tol>``
    (``clarabel-gap1e-6``), sets ``tol_gap_abs = tol_gap_rel = gap_tol`` and the Clarabel
    ``settings`` on top of :data:`CLARABEL_BASE`; the second is ``ATTEMPTS[1]``.  One
    tuple per set of arguments (cached), so a chain can be told by identity.
    """
    if not 0.0 < gap_tol < 1.0:
        raise ValueError(f"gap_tol must be in (0, 1), got {gap_tol!r}")
    name = f"clarabel-gap{gap_tol:.0e}".replace("e-0", "e-")
    return ((name, CLARABEL, {**CLARABEL_BASE, "tol_gap_abs": gap_tol, "tol_gap_rel": gap_tol,
                              **settings}), ATTEMPTS[1])


@dataclass
class SolveInfo:
    """Outcome of :func:`solve_problem`.

    Attributes
    ----------
    status : str
        cvxpy status of the kept attempt, or ``"failed"``.
    attempt : str
        Name of the kept attempt (``"clarabel"``, ``"clarabel-robust"``, ``"scs"``).
    solver_s : float
        Time spent inside the solver(s), s (sum over attempts).
    wall_s : float
        Wall time including cvxpy's compilation, s.
    log : list of str
        One line per attempt.
    """

    status: str = "failed"
    attempt: str = ""
    solver_s: float = 0.0
    wall_s: float = 0.0
    log: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


@contextlib.contextmanager
def quiet_inaccurate():
    """Silence cvxpy's "Solution may be inaccurate" warning inside the block.

    The status says it already, and the caller records it.  Python's warning
    filters belong to the process, and ``warnings.catch_warnings`` is not
    thread-safe, so :func:`solve_problem` only enters this in the main thread;
    a caller that solves in threads (MSEE-MI's parallel round,
    :func:`thzuur_lib.bcd.run_max_improvement`) enters it once around them.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Solution may be inaccurate")
        yield


def _quiet():
    in_main = threading.current_thread() is threading.main_thread()
    return quiet_inaccurate() if in_main else contextlib.nullcontext()


@functools.lru_cache(maxsize=1)
def _installed() -> frozenset:
    """``cp.installed_solvers()`` once per process (it imports every solver: 7 ms a call)."""
    return frozenset(cp.installed_solvers())


def _is_installed(solver) -> bool:
    if isinstance(solver, str):
        return solver in _installed()
    if isinstance(solver, _CvxpySCS):
        return _CvxpySCS().name() in _installed()
    return True


def solve_problem(prob: cp.Problem, attempts=ATTEMPTS, accept=None) -> SolveInfo:
    """Solve ``prob`` through the fallback chain; never raises ``SolverError``.

    Parameters
    ----------
    prob : cvxpy.Problem
    attempts : sequence of (name, solver, options)
        The chain, :data:`ATTEMPTS` by default.
    accept : callable, optional
        ``accept() -> bool`` judges an ``optimal_inaccurate`` answer from the
        variables' current values; ``None`` accepts it.
    """
    info = SolveInfo()
    t0 = time.perf_counter()
    for name, solver, opts in attempts:
        if not _is_installed(solver):
            info.log.append(f"{name}: not installed")
            continue
        interrupt.check()       # an interrupt recorded but swallowed, or the pool stops
        t_attempt = time.perf_counter()
        try:
            with _quiet():
                # warm_start=False: cvxpy's default (True) hands a re-solved problem to
                # the cached Clarabel object through ``update()``, which keeps the
                # equilibration of the first data set and every setting of an earlier
                # attempt (a robust retry's tolerances leaked into the next default
                # solve); on (P1.2) re-solved at a new point that gave a model value
                # 4 % low and a rounding 30 % below the fresh solve's.
                prob.solve(solver=solver, warm_start=False, **opts)
            status = prob.status
        except (cp.error.SolverError, ArithmeticError, ValueError) as exc:
            status = f"error: {type(exc).__name__}: {str(exc)[:120]}"
        interrupt.check()       # a SIGINT the solver or cvxpy swallowed during the attempt
        wall_attempt = time.perf_counter() - t_attempt
        stats = getattr(prob, "solver_stats", None)
        if stats is not None and stats.solve_time is not None:
            # solvers differ in what they count; never more than the attempt's wall time
            info.solver_s += min(float(stats.solve_time), wall_attempt)
        info.log.append(f"{name}: {status}")
        if status == cp.OPTIMAL:
            info.status, info.attempt = status, name
            break
        if status == cp.OPTIMAL_INACCURATE and info.status == "failed":
            info.status, info.attempt = status, name
            if accept is None or accept():
                break
            # keep trying for an accurate answer, but remember the variables
            info._values = {v.id: v.value for v in prob.variables()}  # type: ignore[attr-defined]
    else:
        # no attempt was optimal: restore the inaccurate one if there was one
        vals = getattr(info, "_values", None)
        if vals is not None:
            for v in prob.variables():
                v.value = vals.get(v.id)
    info.wall_s = time.perf_counter() - t0
    return info
