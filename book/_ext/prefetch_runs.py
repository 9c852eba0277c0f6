"""Use the idle core: run the results chapter's jobs while earlier chapters execute.

Sphinx executes the chapters one after another; most of them use one core,
and the results chapter, which uses two, comes late (pages are read in
alphabetical order).  This extension starts a background worker
(:class:`thzuur_lib.reproduce.prefetch.Prefetcher`) that runs the results
chapter's jobs, cheapest first, into the run cache while the other chapters
execute, so that chapter finds them there:

* the worker starts when the first page that may share the machine is read;
* it pauses (after its run in progress) while a page of
  ``prefetch_runs_alone`` executes: pages that time a run for the reader or
  start their own worker processes (the optimisation panel's timing, the
  algorithms chapter's two runs at a time);
* it stops (after its run in progress) when ``prefetch_runs_page`` is read,
  and its report goes to ``_build/prefetch_runs.json``, whose path the
  chapter's kernel finds in ``$THZUUR_PREFETCH_REPORT``, so the page can say
  how many runs were made ahead.

Nothing starts when that page is not read in this build, when notebooks are
not executed, off POSIX, or with ``THZUUR_PREFETCH=0``.  The worker's stderr
goes to ``_build/prefetch_runs.log``.  The runs are the same as the chapter's
own (deterministic, through the same cache), so only the wall time changes.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from sphinx.util import logging

logger = logging.getLogger(__name__)

DEFAULT_PAGE = "book/results"
DEFAULT_ALONE = ("book/algorithms", "book/explore")


def action(docname: str, page: str, alone) -> str:
    """What the worker does while ``docname`` executes: ``"stop"``, ``"pause"`` or ``"run"``."""
    if docname == page:
        return "stop"
    return "pause" if docname in set(alone) else "run"


def enabled(config, docnames) -> bool:
    """Whether this build starts a worker (see the module docstring)."""
    return (config.prefetch_runs_page in set(docnames)
            and getattr(config, "nb_execution_mode", "off") != "off"
            and os.environ.get("THZUUR_PREFETCH", "1").strip() != "0"
            and os.name == "posix")


def _before_read(app, env, docnames) -> None:
    if getattr(app, "_thzuur_prefetch", None) is not None or not enabled(app.config, docnames):
        return
    from thzuur_lib.reproduce.prefetch import Prefetcher

    build = Path(app.outdir).parent
    build.mkdir(parents=True, exist_ok=True)
    app._thzuur_prefetch = Prefetcher(log_path=build / "prefetch_runs.log")


def _source_read(app, docname: str, source: list) -> None:
    pre = getattr(app, "_thzuur_prefetch", None)
    if pre is None or pre.state == "finished":
        return
    what = action(docname, app.config.prefetch_runs_page, app.config.prefetch_runs_alone)
    try:
        if what == "run":
            pre.resume()
        elif what == "pause":
            pre.pause()
        else:
            _stop(app, pre)
    except Exception as exc:  # the worker only saves time: the build goes on without it
        logger.info(f"prefetch_runs: worker given up at {docname} ({type(exc).__name__}: {exc}); "
                    "the results chapter runs what is missing")
        pre.kill()
        app._thzuur_prefetch = None


def _stop(app, pre) -> None:
    from thzuur_lib.reproduce.prefetch import REPORT_ENV

    report = pre.stop()
    path = Path(app.outdir).parent / "prefetch_runs.json"
    path.write_text(json.dumps(report, indent=1))
    os.environ[REPORT_ENV] = str(path)      # the next kernels inherit it
    logger.info(f"prefetch_runs: {report['n_runs']} runs made ahead "
                f"({report['run_s']:.0f} s of run time; paused {report['paused_s']:.0f} s; "
                f"exit code {report['exit_code']})")


def _finished(app, exc) -> None:
    pre = getattr(app, "_thzuur_prefetch", None)
    if pre is not None and pre.state != "finished":
        try:
            pre.stop()
        except Exception:
            pre.kill()


def setup(app):
    app.add_config_value("prefetch_runs_page", DEFAULT_PAGE, "env")
    app.add_config_value("prefetch_runs_alone", list(DEFAULT_ALONE), "env")
    app.connect("env-before-read-docs", _before_read)
    app.connect("source-read", _source_read)
    app.connect("build-finished", _finished)
    return {"parallel_read_safe": False, "parallel_write_safe": True}
