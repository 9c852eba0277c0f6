"""What Section IV runs: jobs, modes (sweep sizes) and the runs each figure needs.

* :class:`Job`: one run, a scheme on a parameter set and a drop of users.
* :data:`MODES`: how many sweep points and drops a *mode* uses:
  ``"full"`` (the paper's sweeps, 10 drops), ``"reduced"`` (2 to 3 points per
  sweep, 3 drops; chosen with ``THZUUR_BOOK_MODE=reduced``) and ``"tiny"``
  (a small network, 1 to 2 points, 2 drops; for tests).
* :data:`FIGURES` and :func:`figure_runs`: which runs each figure needs, as
  ``[(labels, Job), ...]``; :func:`all_jobs`: every distinct job.
* Both readings of C3 (:data:`C3_READINGS`): everything runs with one budget
  per user; the figures of :data:`C3_SUM_FIGURES` (the default setup and
  Fig. 9) also run with the printed shared budget.
* :data:`PAPER_VALUES`: the numbers Section IV quotes, beside ours.

Pure specifications: nothing here runs a scheme or draws.
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from ..geometry import parse_drop, user_positions
from ..params import Params

__all__ = ["Job", "check_job", "ModeSpec", "MODES", "get_mode", "default_mode", "FigureSpec",
           "FIGURES", "ALL_SCHEMES", "OPT_SCHEMES", "PAPER_VALUES", "C3_READINGS",
           "C3_SUM_FIGURES", "figure_runs", "all_jobs"]

ALL_SCHEMES = ("initial", "msee-mi", "msee-seq", "msee-ftrj", "msee-fpow", "masr-seq")
OPT_SCHEMES = ALL_SCHEMES[1:]

#: Numbers quoted in Section IV of the paper (for the summary, beside ours).
PAPER_VALUES = {
    "gain_pct": {"msee-mi": 52.1, "msee-seq": 52.1, "msee-fpow": 19.7, "msee-ftrj": 10.6},
    "iterations": {"msee-mi": 12, "msee-seq": 29, "masr-seq": 36},
    "masr_seq_msee_mbit_per_joule": 43.13,
    "msee_mi_minus_initial_mbit_per_joule": {"1": 16.0, "8": 19.0},
    "note": "Fig. 2's text says T = 100 s; Table 1 (and every other figure) uses T = 10 s, "
            "which is what we run.",
}



# ---------------------------------------------------------------------- jobs
@dataclass(frozen=True)
class Job:
    """One run: a scheme on a parameter set and a drop of users.

    ``drop`` is ``"paper"`` (the companion code's drop) or an integer seed
    of :func:`thzuur_lib.geometry.random_drop`.
    """

    scheme: str
    params: Params
    drop: Any = "paper"

    def ue(self) -> np.ndarray:
        """The users' coordinates ``(K, 2)``, m."""
        return user_positions(self.params, drop=self.drop)

    def describe(self) -> str:
        return f"{self.scheme} drop={self.drop}"


def check_job(job: Job) -> None:
    """``ValueError`` unless ``job`` is a :class:`Job` of a registered scheme and a valid drop."""
    from .. import schemes as _schemes
    if not isinstance(job, Job):
        raise ValueError(f"expected a Job, got {type(job).__name__}")
    if job.scheme not in _schemes.SCHEMES:
        raise ValueError(f"unknown scheme {job.scheme!r}; choose one of "
                         f"{', '.join(_schemes.scheme_names())}")
    try:
        ok = parse_drop(job.drop) == job.drop      # "paper" or a seed; never "7" or None
    except ValueError:
        ok = False
    if not ok:
        raise ValueError(f"drop must be 'paper' or an integer seed >= 0, got {job.drop!r}")


# --------------------------------------------------------------------- modes
@dataclass(frozen=True)
class ModeSpec:
    """Sweep points and drops of one mode (all times s, powers W)."""

    name: str
    fig3_T: tuple
    a_f: tuple
    T: tuple
    p_ave: tuple
    P_lim: tuple
    seeds: tuple
    base: tuple = ()  # Params changes applied to every run, as (name, value) pairs
    description: str = ""
    #: p_ave points of Fig. 9 under the second reading of C3 (empty: the same as p_ave)
    c3_sum_p_ave: tuple = ()

    def base_params(self) -> Params:
        return Params().replace(**dict(self.base))


MODES = {
    "full": ModeSpec(
        name="full", fig3_T=(7.0, 10.0, 20.0),
        a_f=(0.005, 0.01, 0.015, 0.025),
        T=(7.0, 8.0, 9.0, 10.0, 12.0),
        p_ave=(1.0, 2.0, 4.0, 8.0),
        P_lim=(145.0, 160.0, 200.0, 230.0),
        seeds=tuple(range(10)),
        description="the paper's sweep ranges (4 or 5 points each), Table 1 network, 10 seeded drops",
        c3_sum_p_ave=(1.0, 8.0)),
    "reduced": ModeSpec(
        name="reduced", fig3_T=(7.0, 10.0), a_f=(0.005, 0.025), T=(7.0, 10.0),
        p_ave=(1.0, 8.0), P_lim=(145.0, 200.0), seeds=(0, 1, 2),
        description="2 points per sweep, Table 1 network, 3 seeded drops (CI)"),
    "tiny": ModeSpec(
        name="tiny", fig3_T=(7.0,), a_f=(0.005, 0.025), T=(7.0, 10.0),
        p_ave=(1.0, 8.0), P_lim=(150.0, 200.0), seeds=(0, 1),
        base=(("K", 3), ("dt", 0.2)),
        description="K = 3 users, dt = 0.2 s, 1-2 points per sweep, 2 drops (tests)"),
}


def default_mode() -> str:
    """``$THZUUR_BOOK_MODE`` or ``"full"``."""
    return os.environ.get("THZUUR_BOOK_MODE", "").strip() or "full"


def get_mode(mode: str | None) -> ModeSpec:
    """The :class:`ModeSpec` called ``mode`` (``None``: :func:`default_mode`)."""
    name = default_mode() if mode is None else mode
    if name not in MODES:
        raise ValueError(f"unknown mode {name!r}; choose one of {', '.join(MODES)} "
                         "(or set THZUUR_BOOK_MODE)")
    return MODES[name]


# ------------------------------------------------------------------- figures
@dataclass(frozen=True)
class FigureSpec:
    """Which runs a figure needs: ``runs(mode)`` -> list of ``(labels, Job)``."""

    name: str
    title: str
    needs: str
    runs: Callable[[ModeSpec], list] = field(repr=False)


def _default_runs(schemes: Sequence[str], m: ModeSpec, **labels) -> list:
    p = m.base_params()
    return [({"scheme": s, **labels}, Job(s, p)) for s in schemes]


def _sweep_runs(m: ModeSpec, xname: str, xs, make, schemes=ALL_SCHEMES) -> list:
    p = m.base_params()
    return [({"scheme": s, xname: float(x)}, Job(s, make(p, x))) for x in xs for s in schemes]


FIGURES = {
    "fig2": FigureSpec(
        "fig2", "Convergence: MSEE against iteration",
        "msee-mi, msee-seq, msee-ftrj, msee-fpow on the default setup (paper drop)",
        lambda m: _default_runs(("msee-mi", "msee-seq", "msee-ftrj", "msee-fpow"), m)),
    "fig3": FigureSpec(
        "fig3", "Trajectories for several mission times T",
        "every scheme (initial included) for each T of the mode (7, 10, 20 s in full)",
        lambda m: _sweep_runs(m, "T", m.fig3_T, lambda p, T: p.replace(T=float(T)))),
    "fig4": FigureSpec(
        "fig4", "MASR and AFPC against iteration",
        "initial (iteration 0), msee-mi, msee-seq, msee-ftrj, msee-fpow, masr-seq, default setup",
        lambda m: _default_runs(ALL_SCHEMES, m)),
    "fig5": FigureSpec(
        "fig5", "Speed and instantaneous flight power against time",
        "every scheme on the default setup",
        lambda m: _default_runs(ALL_SCHEMES, m)),
    "fig6": FigureSpec(
        "fig6", "Powers and schedule against time",
        "every scheme and the initial design on the default setup",
        lambda m: _default_runs(ALL_SCHEMES, m)),
    "fig7": FigureSpec(
        "fig7", "MSEE against the molecular absorption coefficient a_f",
        "every scheme for each a_f of the mode (0.005 .. 0.025 1/m in full)",
        lambda m: _sweep_runs(m, "a_f", m.a_f, lambda p, a: p.replace(a_f=float(a)))),
    "fig8": FigureSpec(
        "fig8", "MSEE against the mission time T",
        "every scheme for each T of the mode (7 .. 15 s in full; multiples of dt)",
        lambda m: _sweep_runs(m, "T", m.T, lambda p, T: p.replace(T=float(T)))),
    "fig9": FigureSpec(
        "fig9", "MSEE against the average network power p_ave",
        "every scheme for each p_ave of the mode (1 .. 8 W in full), split 0.1/0.5/0.4",
        lambda m: _sweep_runs(m, "p_ave", m.p_ave, lambda p, x: p.with_network_power(float(x)))),
    "fig10": FigureSpec(
        "fig10", "AFPCR = AFPC / P_lim against P_lim",
        "every scheme for each P_lim of the mode (145 .. 230 W in full: the lowest is just "
        "above the initial design's AFPC, which C9 needs; below lowest_flight_power no path "
        "is feasible)",
        lambda m: _sweep_runs(m, "P_lim", m.P_lim, lambda p, x: p.replace(P_lim=float(x)))),
}


#: The two readings of C3 (``Params.c3_mode``): one budget per user (the
#: library's default) and the printed shared budget.
C3_READINGS = ("per-user", "sum")
#: Figures also run under the second reading ("sum"): the default setup's
#: figures (their runs are the six default-setup runs) and Fig. 9's sweep.
C3_SUM_FIGURES = ("fig2", "fig4", "fig5", "fig6", "fig9")


def _montecarlo_runs(m: ModeSpec) -> list:
    p = m.base_params()
    return [({"scheme": s, "seed": int(seed)}, Job(s, p, int(seed)))
            for seed in m.seeds for s in ALL_SCHEMES]


def figure_runs(name: str, mode: str | None = None, c3_mode: str = "per-user") -> list:
    """``[(labels, Job), ...]`` that figure ``name`` (or ``"montecarlo"``) needs.

    ``c3_mode="sum"`` gives the same runs under the printed reading of C3
    (only for the figures of :data:`C3_SUM_FIGURES`)."""
    m = get_mode(mode)
    if c3_mode not in C3_READINGS:
        raise ValueError(f"c3_mode must be one of {C3_READINGS}, got {c3_mode!r}")
    if name == "montecarlo":
        runs = _montecarlo_runs(m)
    elif name not in FIGURES:
        raise ValueError(f"unknown figure {name!r}; choose one of {', '.join(FIGURES)} "
                         "or 'montecarlo'")
    elif c3_mode != "per-user" and name == "fig9" and m.c3_sum_p_ave:
        runs = FIGURES[name].runs(dataclasses.replace(m, p_ave=tuple(m.c3_sum_p_ave)))
    else:
        runs = FIGURES[name].runs(m)
    if c3_mode == "per-user":
        return runs
    if name not in C3_SUM_FIGURES:
        raise ValueError(f"{name} is not run under c3_mode={c3_mode!r}; only "
                         f"{', '.join(C3_SUM_FIGURES)} are")
    return [(lab, Job(job.scheme, job.params.replace(c3_mode=c3_mode), job.drop))
            for lab, job in runs]


def all_jobs(mode: str | None = None, figures: Iterable[str] | None = None,
             readings: Sequence[str] = C3_READINGS) -> list:
    """Every distinct Job of the chosen figures (all, and the Monte Carlo table),
    under each reading of C3 in ``readings`` (the second one only for
    :data:`C3_SUM_FIGURES`)."""
    names = list(FIGURES) + ["montecarlo"] if figures is None else list(figures)
    seen, out = set(), []
    for c3 in readings:
        for n in names:
            if c3 != "per-user" and n not in C3_SUM_FIGURES:
                continue
            for _, job in figure_runs(n, mode, c3_mode=c3):
                if job not in seen:
                    seen.add(job)
                    out.append(job)
    return out
