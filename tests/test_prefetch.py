"""Runs made ahead during a book build (thzuur_lib.reproduce.prefetch, book/_ext/prefetch_runs.py).

* the worker runs the jobs of ``reproduce`` that are not cached, cheapest first;
* it pauses and stops only between runs: while it is paused no run is written;
* a run it makes is the run the chapter would make (same cache entry, same numbers);
* in a real jupyter-book build, the extension starts it at the first page that
  may share the machine, pauses it for the pages told to run alone, stops it at
  the results page, and that page's kernel reads the report.

The worker runs real (tiny) schemes in its own process; about 40 s in all.
"""
from __future__ import annotations

import html as html_lib
import importlib.util
import json
import re
import time
from types import SimpleNamespace

import numpy as np
import pytest
from setups import MYST_HEADER, ROOT, book_config, build_book, write_book

from thzuur_lib import reproduce as R
from thzuur_lib.reproduce import prefetch as pf
from thzuur_lib.reproduce.cache import lookup, run_cached
from thzuur_lib.reproduce.runner import expected_cost

FIGS = ["fig2"]   # tiny mode, Fig. 2 (and the default setup): 12 jobs under both readings


def _extension():
    spec = importlib.util.spec_from_file_location("prefetch_runs_ext",
                                                  ROOT / "book" / "_ext" / "prefetch_runs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _cached(jobs, cache_dir) -> int:
    return sum(lookup(j, cache_dir)[2] is not None for j in jobs)


def test_order_is_reproduce_jobs_not_cached_cheapest_first(tmp_path):
    jobs = R.reproduce_jobs("tiny", FIGS)
    order = pf.prefetch_order("tiny", FIGS, cache_dir=tmp_path)
    assert sorted(map(repr, order)) == sorted(map(repr, jobs))
    costs = [expected_cost(j) for j in order]
    assert costs == sorted(costs) and order[0].scheme == "initial"
    run_cached(order[0], cache_dir=tmp_path)
    assert order[0] not in pf.prefetch_order("tiny", FIGS, cache_dir=tmp_path)


@pytest.mark.integration  # starts the worker process
def test_worker_pauses_between_runs_resumes_and_stops(tmp_path):
    jobs = R.reproduce_jobs("tiny", FIGS)
    p = pf.Prefetcher(mode="tiny", figures=FIGS, cache_dir=tmp_path, log_path=tmp_path / "log")
    assert p.state == "new"
    p.start()
    deadline = time.monotonic() + 60
    while len(p.ran) < 3 and time.monotonic() < deadline:
        time.sleep(0.05)
    p.pause()
    assert p.state == "paused"
    n = _cached(jobs, tmp_path)
    assert n == len(p.ran) >= 3            # every run it reported is in the cache, nothing else
    time.sleep(1.5)
    assert _cached(jobs, tmp_path) == n     # paused: nothing runs
    p.resume()
    assert p.state == "running"
    report = p.stop()
    assert report["state"] == "finished" and report["exit_code"] == 0
    assert report["n_runs"] == len(report["ran"]) == _cached(jobs, tmp_path) >= n
    assert [e for _, e in report["events"]][:3] == ["started", "paused", "resumed"]
    assert report["paused_s"] >= 1.5
    cached = {lookup(j, tmp_path)[0] for j in jobs if lookup(j, tmp_path)[2] is not None}
    assert {r["key"] for r in report["ran"]} == cached


@pytest.mark.integration  # starts the worker process
def test_kill_ends_the_worker_and_leaves_the_cache_whole(tmp_path):
    jobs = R.reproduce_jobs("tiny", FIGS)
    p = pf.Prefetcher(mode="tiny", figures=FIGS, cache_dir=tmp_path)
    p.start()
    deadline = time.monotonic() + 60
    while len(p.ran) < 7 and time.monotonic() < deadline:   # past the instant initial runs
        time.sleep(0.05)
    p.kill()
    assert p.state == "finished" and p.exit_code != 0
    n = _cached(jobs, tmp_path)               # every entry reads back whole (checksums)
    assert n >= 7 and len(list(tmp_path.glob("*/*.json"))) == n
    p.stop()                                   # nothing left to stop
    assert p.state == "finished"


@pytest.mark.integration  # starts the worker process
def test_a_run_made_ahead_is_the_chapters_run(tmp_path):
    job = next(j for j in R.reproduce_jobs("tiny", FIGS) if j.scheme == "msee-ftrj")
    p = pf.Prefetcher(mode="tiny", figures=FIGS, cache_dir=tmp_path / "ahead")
    p.start()
    deadline = time.monotonic() + 60
    while lookup(job, tmp_path / "ahead")[2] is None and time.monotonic() < deadline:
        time.sleep(0.05)
    p.stop()
    ahead = lookup(job, tmp_path / "ahead")[2]
    here = run_cached(job, cache_dir=tmp_path / "here")
    assert ahead is not None and ahead["cache_key"] == here["cache_key"]
    assert ahead["msee_mbit_per_joule"] == here["msee_mbit_per_joule"]
    assert ahead["feasible"] and here["feasible"]
    for k in ("q", "zeta", "pk", "pu", "pb"):
        np.testing.assert_array_equal(ahead["design"][k], here["design"][k])


def test_worker_with_nothing_to_do_says_done(tmp_path):
    for job in R.reproduce_jobs("tiny", ["fig2"], readings=("per-user",)):
        if job.scheme == "initial":
            run_cached(job, cache_dir=tmp_path)
    p = pf.Prefetcher(mode="tiny", figures=["fig2"], cache_dir=tmp_path)
    p.stop()                                     # never started: nothing to stop
    assert p.state == "finished" and p.report()["n_runs"] == 0
    assert pf.read_report(tmp_path / "absent.json") is None


def test_extension_decisions(monkeypatch):
    ext = _extension()
    alone = ["book/algorithms", "book/explore"]
    assert ext.action("book/results", "book/results", alone) == "stop"
    assert ext.action("book/explore", "book/results", alone) == "pause"
    assert ext.action("book/bounds", "book/results", alone) == "run"
    cfg = SimpleNamespace(prefetch_runs_page="book/results", nb_execution_mode="cache")
    monkeypatch.delenv("THZUUR_PREFETCH", raising=False)
    assert ext.enabled(cfg, ["book/bounds", "book/results"])
    assert not ext.enabled(cfg, ["book/bounds"])                 # the page is not read
    assert not ext.enabled(SimpleNamespace(prefetch_runs_page="book/results",
                                           nb_execution_mode="off"), ["book/results"])
    monkeypatch.setenv("THZUUR_PREFETCH", "0")
    assert not ext.enabled(cfg, ["book/bounds", "book/results"])


SLEEP_PAGE = MYST_HEADER + """
# {title}

```{{code-cell}} ipython3
import time
time.sleep({sleep})
```
"""

RESULTS_PAGE = MYST_HEADER + """
# Results

```{code-cell} ipython3
:tags: [remove-cell]
from myst_nb import glue
from thzuur_lib.reproduce import prefetch as pf

report = pf.read_report()
glue("n_runs", report["n_runs"], display=False)
glue("events", "/".join(e for _, e in report["events"]), display=False)
```

Runs {glue:text}`n_runs`; events {glue:text}`events`.
"""


@pytest.mark.integration  # builds a tiny book with the worker
def test_book_build_runs_ahead_and_the_page_reads_the_report(tmp_path, monkeypatch):
    """``a_start`` (3 s) lets the worker run, ``b_alone`` pauses it, ``c_results`` stops it."""
    book = tmp_path / "book"
    (book / "book").mkdir(parents=True)
    config = book_config()
    # the book's own page names, whatever they are, replaced by the tiny book's
    for key, value in (("prefetch_runs_page", "book/c_results"),
                       ("prefetch_runs_alone", "[book/b_alone]")):
        config, n = re.subn(rf"^(\s*{key}:) .*$", rf"\g<1> {value}", config, flags=re.M)
        assert n == 1, key
    write_book(book, {"book/a_start": SLEEP_PAGE.format(title="Start", sleep=3),
                      "book/b_alone": SLEEP_PAGE.format(title="Alone", sleep=1),
                      "book/c_results": RESULTS_PAGE}, config=config)
    (book / "_toc.yml").write_text("format: jb-book\nroot: book/a_start\nchapters:\n"
                                   "  - file: book/b_alone\n  - file: book/c_results\n")
    monkeypatch.setenv("THZUUR_BOOK_MODE", "tiny")
    monkeypatch.setenv("THZUUR_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("THZUUR_PREFETCH", raising=False)
    monkeypatch.delenv(pf.REPORT_ENV, raising=False)
    html = (build_book(book, timeout=300) / "book" / "c_results.html").read_text()
    m = re.search(r'Runs <span class="pasted-text">(\d+)</span>; events '
                  r'<span class="pasted-text">([^<]*)</span>', html)
    assert m, "the results page did not glue the report"
    n_runs, events = int(m.group(1)), html_lib.unescape(m.group(2)).strip("'").split("/")
    assert n_runs >= 1
    assert events[:2] == ["started", "paused"] and events[-1] == "finished (exit code 0)"
    saved = json.loads((book / "_build" / "prefetch_runs.json").read_text())
    assert saved["n_runs"] == n_runs == len(saved["ran"])
    assert _cached(R.reproduce_jobs("tiny"), tmp_path / "cache") >= n_runs


def test_bad_figures_fail_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match="unknown figure"):
        pf.prefetch_order("tiny", ["fig99"], cache_dir=tmp_path)
