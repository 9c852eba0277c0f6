"""One call for everything Section IV needs: runs, figures, CSVs, summary.

:func:`reproduce` collects every run the figures need, removes duplicates
(the default setup is shared by most figures), runs the missing ones
(:func:`~thzuur_lib.reproduce.runner.run_many`), draws ``fig2.png`` ..
``fig10.png`` (:mod:`~thzuur_lib.reproduce.figures`), writes one CSV of
plotted data per figure (:func:`~thzuur_lib.reproduce.tables.figure_table`),
``montecarlo.csv`` (seeded user drops) and ``summary.json`` (the numbers the
paper quotes beside ours, and the verdicts of :mod:`~thzuur_lib.reproduce.claims`).

The output folder never holds a mix of old and new files that looks
complete: everything is written into a hidden temporary folder inside it
(``.reproduce-*``), which is removed if the call is interrupted or fails;
only when every file is there are they moved into place (:func:`_publish`),
the old ``summary.json`` removed first and the new one moved last.  So an
interrupted ``reproduce`` leaves the previous run's files as they were, and
a folder without ``summary.json`` is an incomplete one.
"""
from __future__ import annotations

import dataclasses
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Sequence

from .. import interrupt
from .cache import jsonable, source_hash
from .claims import evaluate_claims
from .experiments import C3_READINGS, C3_SUM_FIGURES, FIGURES, figure_runs, get_mode
from .figures import FIGURE_FUNCTIONS
from . import results as rs
from .runner import run_many
from .summary import montecarlo_table, summary_numbers
from .tables import figure_table, write_csv

__all__ = ["reproduce", "reproduce_jobs", "check_figures"]


def check_figures(names) -> list:
    """``names`` without repeats; ``ValueError`` for a name not in FIGURES or "montecarlo"."""
    names = list(dict.fromkeys(names))
    for n in names:
        if n not in FIGURES and n != "montecarlo":
            raise ValueError(f"unknown figure {n!r}; choose from {', '.join(FIGURES)}, montecarlo")
    return names


def _wanted_runs(mode, figures, readings):
    """What :func:`reproduce` draws: ``(spec, names, with_mc, readings, wanted)``.

    ``wanted`` maps ``(reading of C3, figure name)`` to that figure's
    ``[(labels, Job), ...]``; the default setup's runs (Fig. 4) are always in it.
    """
    spec = get_mode(mode)
    names = check_figures(list(FIGURES) + ["montecarlo"] if figures is None else figures)
    with_mc = "montecarlo" in names
    names = [n for n in names if n != "montecarlo"]
    for c3 in readings:
        if c3 not in C3_READINGS:
            raise ValueError(f"unknown reading of C3 {c3!r}; choose from {', '.join(C3_READINGS)}")
    readings = ["per-user", *[c for c in dict.fromkeys(readings) if c != "per-user"]]
    wanted = {("per-user", n): figure_runs(n, spec.name) for n in names}
    if with_mc:
        wanted[("per-user", "montecarlo")] = figure_runs("montecarlo", spec.name)
    for c3 in readings:  # the summary reads the default setup from fig4's runs
        sum_names = names if c3 == "per-user" else [n for n in names if n in C3_SUM_FIGURES]
        for n in dict.fromkeys([*sum_names, "fig4"]):
            wanted.setdefault((c3, n), figure_runs(n, spec.name, c3_mode=c3))
    return spec, names, with_mc, readings, wanted


#: The parameters a sweep changes, named in a run's label when they differ from the mode's.
_SWEPT = ("T", "a_f", "P_lim", "pk_ave", "c3_mode")


def _failure_label(r: dict, base, dropped: bool = False) -> str:
    """``"masr-seq drop=paper P_lim=145: C9 by 13.7 W"``: a run and the constraints it fails."""
    setting = [f"{k}={rs.param(r, k):g}" if isinstance(rs.param(r, k), float)
               else f"{k}={rs.param(r, k)}"
               for k in _SWEPT if rs.param(r, k) != getattr(base, k)]
    fails = ", ".join(f"{c} by {v:.3g} {unit}".rstrip()
                      for c, (v, unit) in rs.failed(r, dropped=dropped).items())
    return " ".join([r["scheme"], f"drop={r.get('drop')}", *setting]) + f": {fails}"


def _publish(work: Path, out: Path, files: list) -> None:
    """Move ``files`` from ``work`` into ``out``: summary.json removed first, moved last.

    Between the two, the folder has no summary.json, so it never looks like
    a finished run while it holds some old and some new files.
    """
    files = [f for f in files if f != "summary.json"] + ["summary.json"]
    try:
        (out / "summary.json").unlink()
    except FileNotFoundError:
        pass
    for f in files:
        os.replace(work / f, out / f)


def reproduce_jobs(mode: str | None = None, figures: Sequence[str] | None = None,
                   readings: Sequence[str] = C3_READINGS) -> list:
    """The distinct :class:`~thzuur_lib.reproduce.experiments.Job` list that
    :func:`reproduce` runs with the same arguments, in its order.

    :mod:`~thzuur_lib.reproduce.prefetch` runs these ahead while a book build
    executes other chapters.
    """
    wanted = _wanted_runs(mode, figures, readings)[4]
    return list(dict.fromkeys(job for runs in wanted.values() for _, job in runs))


def reproduce(out_dir, mode: str | None = None, n_jobs: int = 1, backend: str = "loky",
              scheduler=None, progress: bool = True, cache_dir=None,
              figures: Sequence[str] | None = None,
              readings: Sequence[str] = C3_READINGS) -> dict:
    """Run (or read from the cache) everything Section IV needs and write the outputs.

    Writes into ``out_dir``: ``figN.png`` and ``figN.csv`` for N = 2..10,
    ``montecarlo.csv`` (and ``montecarlo_drops.csv``) and ``summary.json``.
    Under the second reading of C3 (``"sum"`` in ``readings``) the figures of
    :data:`C3_SUM_FIGURES` are also run and drawn as ``figN_sum.png`` /
    ``figN_sum.csv``.  ``figures`` picks a subset (names of :data:`FIGURES`
    and ``"montecarlo"``); the default setup's runs (those of Fig. 4) are
    always made, because the summary quotes them.  The summary holds the
    headline numbers under each reading (``c3_readings``) and the verdicts of
    :data:`thzuur_lib.claims.CLAIMS` (``claims``).  Returns the summary dict
    (also holding the list of files written).
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} exists and is not a directory")
    spec, names, with_mc, readings, wanted = _wanted_runs(mode, figures, readings)
    out.mkdir(parents=True, exist_ok=True)
    jobs = list(dict.fromkeys(job for runs in wanted.values() for _, job in runs))
    res = run_many(jobs, n_jobs=n_jobs, backend=backend, scheduler=scheduler,
                   progress=progress, cache_dir=cache_dir)
    work = Path(tempfile.mkdtemp(prefix=".reproduce-", dir=out))
    try:
        summary = _write_outputs(work, spec, names, with_mc, readings, wanted, jobs, res,
                                 backend, n_jobs, scheduler, t0)
        interrupt.check()         # a Ctrl-C recorded while drawing: publish nothing
        _publish(work, out, summary["files"])
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return summary


def _write_outputs(out: Path, spec, names, with_mc, readings, wanted, jobs, res, backend,
                   n_jobs, scheduler, t0) -> dict:
    """Draw the figures and write the CSVs and summary.json of :func:`reproduce` into ``out``."""
    by_job = dict(zip(jobs, res))
    by_reading = {c3: {} for c3 in readings}
    for (c3, n), runs in wanted.items():
        by_reading[c3][n] = [(lab, by_job[job]) for lab, job in runs]
    results = by_reading["per-user"]
    hits = sum(bool(r.get("cache_hit")) for r in res)

    files = []
    for c3 in readings:  # pyplot-free Figures: Agg canvas, nothing shown, nothing to close
        suffix = "" if c3 == "per-user" else f"_{c3}"
        for n in names:
            if n not in by_reading[c3]:
                continue
            stem = f"{n}{suffix}"
            entries = by_reading[c3][n]
            write_csv(out / f"{stem}.csv", *figure_table(n, entries), spec.name)
            fig = FIGURE_FUNCTIONS[n](entries, mode=spec.name)
            if suffix:
                fig.text(0.005, 0.005, f"C3 read as {c3}", ha="left", va="bottom", fontsize=10,
                         color="gray")
            fig.savefig(out / f"{stem}.png", dpi=120, bbox_inches="tight",
                        metadata={"Description": f"{FIGURES[n].title}; mode={spec.name}; "
                                                 f"c3_mode={c3}"})
            files += [f"{stem}.png", f"{stem}.csv"]
    mc = None
    if with_mc:
        mc = montecarlo_table(results["montecarlo"], csv_path=out / "montecarlo.csv",
                              mode=spec.name, drops_csv_path=out / "montecarlo_drops.csv")
        files += ["montecarlo.csv", "montecarlo_drops.csv"]
    from .. import __version__
    summary = summary_numbers(results, spec.name)
    summary["c3_readings"] = {c3: summary_numbers(by_reading[c3], spec.name) for c3 in readings}
    for v in summary["c3_readings"].values():
        v.pop("paper", None)
    summary["claims"] = [c for c3 in readings for c in evaluate_claims(by_reading[c3], c3)]
    summary["montecarlo"] = mc
    summary["mode_spec"] = {k: (list(v) if isinstance(v, tuple) else v)
                            for k, v in dataclasses.asdict(spec).items()}
    base = spec.base_params()
    summary["runs"] = {"distinct": len(jobs), "cache_hits": hits, "computed": len(jobs) - hits,
                       # infeasible: every run the checker rejects, unless what it fails is
                       # only what its scheme leaves out by design
                       "infeasible": sorted({_failure_label(r, base) for r in res
                                             if not rs.feasible(r) and (
                                                 rs.failed(r) or not rs.failed(r, dropped=True))}),
                       "dropped_by_design": sorted({_failure_label(r, base, dropped=True)
                                                    for r in res if rs.failed(r, dropped=True)})}
    summary["library"] = {"version": __version__, "source_hash": source_hash()}
    summary["backend"] = {"name": backend, "n_jobs": n_jobs,
                          "scheduler": None if scheduler is None else str(scheduler)}
    summary["wall_s"] = time.perf_counter() - t0
    files.append("summary.json")
    summary["files"] = files
    (out / "summary.json").write_text(json.dumps(jsonable(summary), indent=1))
    return summary
