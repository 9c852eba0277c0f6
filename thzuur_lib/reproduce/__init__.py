"""Reproduce the figures of Section IV (Figs. 2 to 10) with a cache and parallel runs.

One call, :func:`reproduce`, collects every run the figures need, runs the
missing ones in parallel and writes ``fig2.png`` .. ``fig10.png``, one CSV of
plotted data per figure, ``montecarlo.csv`` and ``summary.json``.  The parts,
one job each:

=================  ============================================================
``experiments``    :class:`Job`, :data:`MODES`, :data:`FIGURES`, :func:`figure_runs`,
                   :func:`all_jobs`, :data:`PAPER_VALUES` (specifications only)
``cache``          :func:`run_cached`, :func:`source_hash` (the core's sources),
                   the atomic, checksummed disk cache
``runner``         :func:`run_many` (loky processes or a dask cluster), :func:`scheme_runs`
``results``        accessors that read a run dict (``msee(r)``, ``design(r)``, ...)
``tables``         the numbers each figure plots, and its CSV (:func:`figure_table`)
``figures``        ``figure_2`` .. ``figure_10``: runs -> matplotlib Figure, nothing written
                   (their look, and the scenario's top view, in ``style``)
``summary``        :func:`montecarlo_table`, :func:`summary_numbers`
``claims``         the claims of Section IV and their verdicts (checks in
                   ``checks_setup``, ``checks_designs``, ``checks_sweeps``; the
                   tolerances and the weakest-scheme rule in ``verdicts``)
``explain``        the numbers behind the results chapter's explanations
``stress``         every scheme on many random settings (``python -m thzuur_lib stress``)
``pipeline``       :func:`reproduce`, which ties them together (:func:`reproduce_jobs`:
                   the jobs it runs)
``prefetch``       a background worker that runs those jobs ahead during a book build
=================  ============================================================

The command line (``python -m thzuur_lib reproduce``) is in :mod:`thzuur_lib.cli`.
Heavy imports (joblib, matplotlib, dask) happen inside the functions.
"""
from .cache import (CacheCorruptionWarning, cache_key, core_modules, default_cache_dir,
                    run_cached, source_hash)
from .claims import CLAIMS, claims_table, evaluate_claims
from .experiments import (ALL_SCHEMES, C3_READINGS, C3_SUM_FIGURES, FIGURES, MODES, OPT_SCHEMES,
                          PAPER_VALUES, FigureSpec, Job, ModeSpec, all_jobs, default_mode,
                          figure_runs, get_mode)
from .figures import (FIGURE_FUNCTIONS, figure_2, figure_3, figure_4, figure_5, figure_6,
                      figure_7, figure_8, figure_9, figure_10)
from .pipeline import reproduce, reproduce_jobs
from .runner import BACKENDS, run_many, scheme_runs
from .summary import montecarlo_table, summary_numbers
from .tables import figure_table, write_csv
from ..power import lowest_flight_power


__all__ = [
    "Job", "ModeSpec", "FigureSpec", "MODES", "FIGURES", "ALL_SCHEMES", "OPT_SCHEMES",
    "PAPER_VALUES", "default_mode", "get_mode", "default_cache_dir", "source_hash",
    "core_modules", "cache_key", "run_cached", "run_many", "scheme_runs", "BACKENDS", "figure_runs", "all_jobs",
    "figure_2", "figure_3", "figure_4", "figure_5", "figure_6", "figure_7",
    "figure_8", "figure_9", "figure_10", "FIGURE_FUNCTIONS", "figure_table", "write_csv",
    "lowest_flight_power", "C3_READINGS", "C3_SUM_FIGURES", "montecarlo_table",
    "summary_numbers", "reproduce", "reproduce_jobs", "CacheCorruptionWarning", "CLAIMS",
    "evaluate_claims",
    "claims_table",
]
