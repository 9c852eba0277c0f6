"""One scheme from several start designs: the best design and the spread.

Block-coordinate ascent (Algorithms 2 and 3) ends where no single block can
raise the MSEE any more, a *block-stationary* point.  Problem (P) is not
convex, so such points need not be unique, and which one a run reaches
depends on where it starts and on the order in which it visits the blocks.
This module runs one scheme from several start designs
(:mod:`~thzuur_lib.reproduce.starts`, whose functions it re-exports) and
reports what the restarts reach: the best returned design and the spread
(min / median / max MSEE), every returned design checked against C1 to C14
with :func:`thzuur_lib.constraints.check_constraints`.  :func:`run_tasks`
runs any list of (scheme, setup, start, options) tasks in parallel with
joblib; :func:`multistart` is one scheme from several starts.  Runs from a
start design are not kept in the run cache (a :class:`~thzuur_lib.reproduce.Job`
has no start).

Units: MSEE in Mbit/J, lengths in m, times in s, powers in W.
"""
from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..constraints import check_constraints
from ..design import Design
from ..metrics import evaluate
from ..params import Params
from . import starts as _starts
from .starts import (Start, circle_start, path_start, piriform_start, resample_path,  # noqa: F401
                     standard_starts, transfer_start, widest_piriform)

#: The start designs of :mod:`~thzuur_lib.reproduce.starts`, re-exported, and the runners.
__all__ = [*_starts.__all__, "Task", "StartOutcome", "MultiStartResult", "run_tasks",
           "multistart"]


@dataclass(frozen=True)
class Task:
    """One run: ``scheme`` on ``params`` and users ``ue`` from ``start``.

    Attributes
    ----------
    scheme : str
        A name of :data:`thzuur_lib.schemes.SCHEMES` (``"msee-mi"``, ...).
    params : Params
    ue : (K, 2) array, m
    start : Start
    options : dict
        Keyword arguments for :func:`thzuur_lib.schemes.run_scheme`
        (``eps1``, ``max_passes`` / ``max_iter``, ``block_options``,
        ``tight_below``, ``n_jobs`` for MSEE-MI's own processes).
    label : str
        Free label; default ``"<scheme> from <start>"``.
    """

    scheme: str
    params: Params
    ue: np.ndarray
    start: Start
    options: dict = field(default_factory=dict)
    label: str = ""

    def describe(self) -> str:
        return self.label or f"{self.scheme} from {self.start.name}"


@dataclass
class StartOutcome:
    """What one run from one start returned.

    Attributes
    ----------
    label, scheme, start : str
    msee_start, msee : float, Mbit/J
        Exact MSEE of the start design and of the returned design (``nan``
        when the run did not run or failed).
    feasible : bool
        The returned design passes C1 to C14 (checked again here).
    failed : tuple of str
        The constraints it fails (or the start fails, when it was not run).
    iterations : int
        Iterations as the scheme counts them (block steps for the
        sequential schemes, rounds for the maximum-improvement ones).
    block_solves : int
        Block solves in all (a round of MSEE-MI solves every block).
    afpc : float, W
        Average flight power of the returned design.
    wall_s : float, s
    design : Design or None
        The returned design.
    history : list of float, Mbit/J
        MSEE of the start, then after each iteration.
    error : str
        Why the run did not run or failed ("" when it ran).
    """

    label: str
    scheme: str
    start: str
    msee_start: float
    msee: float = float("nan")
    feasible: bool = False
    failed: tuple = ()
    iterations: int = 0
    block_solves: int = 0
    afpc: float = float("nan")
    wall_s: float = 0.0
    design: Design | None = None
    history: list = field(default_factory=list)
    error: str = ""

    @property
    def ok(self) -> bool:
        """It ran, and its design passes C1 to C14."""
        return bool(not self.error and self.feasible and np.isfinite(self.msee))

    def to_dict(self) -> dict:
        """The scalar fields (JSON-ready; no design, no history)."""
        return {"label": self.label, "scheme": self.scheme, "start": self.start,
                "msee_start": self.msee_start, "msee": self.msee, "feasible": self.feasible,
                "failed": list(self.failed), "iterations": self.iterations,
                "block_solves": self.block_solves, "afpc": self.afpc, "wall_s": self.wall_s,
                "error": self.error}

    @classmethod
    def from_run(cls, data: dict, params: Params, start: str = "paper",
                 label: str = "") -> "StartOutcome":
        """An outcome from a stored run (``RunResult.to_json()``, e.g. reproduce's cache).

        The design is rebuilt and checked against C1 to C14 again.
        """
        design = Design.from_dict(data["design"])
        rep = check_constraints(design, params)
        hist = [float(x) for x in data.get("msee_history", [])]
        recs = data.get("records", [])
        return cls(label=label or f"{data['scheme']} from {start}", scheme=data["scheme"],
                   start=start, msee_start=hist[0] if hist else float("nan"),
                   msee=float(data["msee_mbit_per_joule"]), feasible=bool(rep.feasible),
                   failed=tuple(rep.failed()), iterations=max(len(hist) - 1, 0),
                   block_solves=sum(len(r.get("steps", [])) for r in recs),
                   afpc=float(data.get("afpc_w", float("nan"))),
                   wall_s=float(data.get("wall_s", 0.0)), design=design, history=hist)


def _run_task(index: int, task: Task) -> tuple[int, StartOutcome]:
    from ..schemes import run_scheme
    p, d0 = task.params, task.start.design
    out = StartOutcome(label=task.describe(), scheme=task.scheme, start=task.start.name,
                       msee_start=float("nan"))
    try:
        out.msee_start = evaluate(d0, p, task.ue).msee
        rep0 = check_constraints(d0, p)
    except Exception as exc:  # a start of the wrong shape, ...
        out.error = f"start cannot be evaluated: {type(exc).__name__}: {exc}"
        return index, out
    if not rep0.feasible:
        out.failed = tuple(rep0.failed())
        out.error = "start fails " + ", ".join(
            f"{c} by {rep0[c].violation:.3g} {rep0[c].unit}".strip() for c in rep0.failed())
        return index, out
    t0 = time.perf_counter()
    try:
        res = run_scheme(task.scheme, p, task.ue, start=d0, **task.options)
    except Exception as exc:  # one failed run must not end the others
        out.error = f"{type(exc).__name__}: {exc}"
        out.wall_s = time.perf_counter() - t0
        out.history = [out.msee_start]
        if not isinstance(exc, ValueError):
            out.error += "\n" + traceback.format_exc(limit=3)[-600:]
        return index, out
    rep = res.report                      # C1-C14 of the returned design, checked by run_scheme
    out.msee = float(res.metrics.msee)
    out.afpc = float(res.metrics.afpc)
    out.feasible = bool(rep.feasible)
    out.failed = tuple(rep.failed())
    out.iterations = len(res.msee_history) - 1
    out.block_solves = sum(len(r.get("steps", [])) for r in res.records)
    out.wall_s = time.perf_counter() - t0
    out.design = res.design
    out.history = [float(x) for x in res.msee_history]
    return index, out


def run_tasks(tasks: Sequence[Task], n_jobs: int = 1, progress: bool = False) -> list:
    """Run every task, ``n_jobs`` at a time; outcomes in the order of ``tasks``.

    Parameters
    ----------
    tasks : sequence of Task
        Put the longest first: with ``n_jobs > 1`` the tasks start in this
        order, so a long one started last leaves the other workers idle.
    n_jobs : int
        Parallel processes (joblib's loky backend; -1 = all cores).  With 1,
        everything runs in this process.  Inside a worker, MSEE-MI solves its
        blocks in one process (see :func:`thzuur_lib.schemes.default_mi_jobs`),
        so the pools do not nest.
    progress : bool
        A tqdm bar over the tasks.

    Returns
    -------
    list of StartOutcome
        A start that fails C1 to C14 is not run (its outcome says why); a
        run that raises is reported in ``error``, not re-raised.
    """
    from tqdm.auto import tqdm
    tasks = list(tasks)
    for t in tasks:
        if not isinstance(t, Task):
            raise ValueError(f"expected Task objects, got {type(t).__name__}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0 \
            or n_jobs < -1:
        raise ValueError(f"n_jobs must be a positive integer or -1 (all cores), got {n_jobs!r}")
    outs: list = [None] * len(tasks)
    with tqdm(total=len(tasks), desc="starts", unit="run", disable=not progress) as bar:
        if n_jobs == 1 or len(tasks) <= 1:
            for i, t in enumerate(tasks):
                bar.set_postfix_str(t.describe())
                outs[i] = _run_task(i, t)[1]
                bar.update(1)
        else:
            from joblib import Parallel, delayed
            gen = Parallel(n_jobs=n_jobs, backend="loky", return_as="generator_unordered")(
                delayed(_run_task)(i, t) for i, t in enumerate(tasks))
            for i, o in gen:
                outs[i] = o
                bar.set_postfix_str(tasks[i].describe())
                bar.update(1)
    return outs


@dataclass
class MultiStartResult:
    """The outcomes of one scheme from several starts.

    Attributes
    ----------
    scheme : str
    outcomes : list of StartOutcome
        One per start, in the order given.
    """

    scheme: str
    outcomes: list

    @property
    def valid(self) -> list:
        """The outcomes that ran and whose design passes C1 to C14."""
        return [o for o in self.outcomes if o.ok]

    @property
    def best(self) -> StartOutcome:
        """The valid outcome with the highest MSEE.

        Raises
        ------
        ValueError
            When no start gave a feasible design.
        """
        if not self.valid:
            raise ValueError(f"{self.scheme}: no start gave a feasible design ("
                             + "; ".join(f"{o.start}: {o.error or 'fails ' + ', '.join(o.failed)}"
                                         for o in self.outcomes) + ")")
        return max(self.valid, key=lambda o: o.msee)

    def spread(self) -> dict:
        """Min, median and max MSEE (Mbit/J) over the valid outcomes, and their range.

        Returns
        -------
        dict
            ``n_starts``, ``n_valid``, ``min``, ``median``, ``max``,
            ``range`` (max - min, Mbit/J), ``range_pct`` (of max, %),
            ``best_start``, ``worst_start``; NaN entries without a valid
            outcome.
        """
        vals = np.array([o.msee for o in self.valid], dtype=float)
        if vals.size == 0:
            nan = float("nan")
            return {"n_starts": len(self.outcomes), "n_valid": 0, "min": nan, "median": nan,
                    "max": nan, "range": nan, "range_pct": nan, "best_start": None,
                    "worst_start": None}
        worst = min(self.valid, key=lambda o: o.msee)
        return {"n_starts": len(self.outcomes), "n_valid": int(vals.size),
                "min": float(vals.min()), "median": float(np.median(vals)),
                "max": float(vals.max()), "range": float(vals.max() - vals.min()),
                "range_pct": float(100.0 * (vals.max() - vals.min()) / abs(vals.max())),
                "best_start": self.best.start, "worst_start": worst.start}

    def table(self) -> list:
        """One dict per start (:meth:`StartOutcome.to_dict`)."""
        return [o.to_dict() for o in self.outcomes]


def multistart(scheme: str, params: Params, ue: np.ndarray, starts: Sequence[Start] | None = None,
               n_jobs: int = 1, progress: bool = False, **options) -> MultiStartResult:
    """Run ``scheme`` from every start and report the best design and the spread.

    Parameters
    ----------
    scheme : str
        ``"msee-mi"``, ``"msee-seq"``, ... (:func:`thzuur_lib.schemes.run_scheme`).
    params : Params
    ue : (K, 2) array, m
        User positions.
    starts : sequence of Start, optional
        Default :func:`standard_starts` (the paper's design, the circle
        flown the other way, the widest piriform loop).
    n_jobs : int
        Starts run in parallel (joblib, loky); default 1.
    progress : bool
        A tqdm bar over the starts.
    **options
        Passed to every run (``eps1``, ``block_options``, ...).

    Returns
    -------
    MultiStartResult
        ``.best`` (highest MSEE among the feasible designs), ``.spread()``,
        ``.table()``.

    Examples
    --------
    >>> import thzuur_lib as tl
    >>> from thzuur_lib.reproduce.multistart import multistart
    >>> p = tl.Params(K=2, dt=0.5)
    >>> ms = multistart("msee-fpow", p, tl.paper_drop(p))    # doctest: +SKIP
    >>> ms.spread()["range"] >= 0                             # doctest: +SKIP
    True
    """
    starts = standard_starts(params) if starts is None else list(starts)
    if not starts:
        raise ValueError("multistart needs at least one start")
    names = [s.name for s in starts]
    if len(set(names)) != len(names):
        raise ValueError(f"start names must be distinct, got {names}")
    ue = np.asarray(ue, dtype=float)
    tasks = [Task(scheme, params, ue, s, dict(options)) for s in starts]
    return MultiStartResult(scheme, run_tasks(tasks, n_jobs=n_jobs, progress=progress))
