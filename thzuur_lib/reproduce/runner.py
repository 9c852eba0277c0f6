"""Many runs at once: the cache first, then loky processes or a dask cluster.

:func:`run_many` removes duplicate jobs, reads what the cache holds, and
runs the rest longest first (:func:`expected_cost`) with a tqdm bar:
in this process (``n_jobs=1``), in joblib's ``loky`` processes, or on a
``dask.distributed`` cluster (``backend="dask"``).  Heavy imports (joblib,
dask) happen inside the functions.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .cache import default_cache_dir, lookup, run_cached
from .experiments import Job, check_job

__all__ = ["BACKENDS", "run_many", "expected_cost", "scheme_runs"]

BACKENDS = ("loky", "dask")


def _worker(index: int, job: Job, cache_dir: str):
    return index, run_cached(job, cache_dir=cache_dir)


def _dask_client(scheduler):
    try:
        import distributed
    except ImportError:
        raise ValueError("backend 'dask' needs dask and distributed: "
                         "pip install dask distributed") from None
    if scheduler is None:
        try:
            return distributed.get_client(), False
        except ValueError:
            raise ValueError("backend 'dask' needs --scheduler ADDRESS (e.g. tcp://host:8786) "
                             "or a running distributed.Client") from None
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    if hasattr(scheduler, "scheduler_address"):  # a LocalCluster or similar
        scheduler = scheduler.scheduler_address
    if not isinstance(scheduler, str) or not scheduler:
        raise ValueError(f"--scheduler must be an address like tcp://host:8786, got {scheduler!r}")
    try:
        return distributed.Client(scheduler, timeout="20s"), True
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"cannot reach the dask scheduler at {scheduler!r}: {exc}") from None


#: Rough relative cost of one run per slot and user, by scheme (from the full-mode
#: runs of 2026-12-14: MSEE-MI and MSEE-Seq cost most, the initial design nothing).
_SCHEME_WEIGHT = {"initial": 0.0, "msee-ftrj": 0.2, "msee-fpow": 0.5, "masr-seq": 0.7,
                  "msee-seq": 1.0, "msee-mi": 1.3}


def expected_cost(job: Job) -> float:
    """A job's expected run time, up to a constant: N K times the scheme's weight."""
    return job.params.N * job.params.K * _SCHEME_WEIGHT.get(job.scheme, 1.0)


def run_many(jobs: Sequence[Job], n_jobs: int = 1, backend: str = "loky", scheduler=None,
             progress: bool = True, cache_dir=None) -> list:
    """Run many jobs (cache first), in parallel; results in the order of ``jobs``.

    Parameters
    ----------
    jobs : sequence of Job
        Duplicates are run once.
    n_jobs : int
        Parallel workers (joblib's convention: -1 = all cores).  With
        ``backend="loky"`` and ``n_jobs == 1`` everything runs in this
        process.
    backend : {"loky", "dask"}
        ``"dask"`` sends the runs to a dask.distributed cluster at
        ``scheduler`` (an address, a Client or a LocalCluster; without one, the
        current default Client).  Workers must be able to import
        ``thzuur_lib`` and see ``cache_dir`` (a shared file system) for the
        cache to be shared; results always come back to this process.
    progress : bool
        A tqdm bar over the runs that are not cached.

    Returns
    -------
    list of dict
        One :func:`run_cached` dict per job.
    """
    from tqdm.auto import tqdm
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if scheduler is not None and backend != "dask":
        raise ValueError("--scheduler is only used with --backend dask")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0 \
            or n_jobs < -1:
        raise ValueError(f"n_jobs must be a positive integer or -1 (all cores), got {n_jobs!r}")
    jobs = list(jobs)
    for job in jobs:
        check_job(job)
    cache_dir = str(default_cache_dir() if cache_dir is None else Path(cache_dir))
    unique = list(dict.fromkeys(jobs))
    done: dict[Job, dict] = {}
    todo = []
    for job in unique:
        _, _, data = lookup(job, cache_dir)
        if data is not None:
            data["cache_hit"] = True
            done[job] = data
        else:
            todo.append(job)
    # longest first, so that a long run does not start last and leave the other
    # workers idle (results are keyed by job, so the order of ``todo`` is free)
    todo.sort(key=expected_cost, reverse=True)
    bar = tqdm(total=len(todo), desc="runs", unit="run", disable=not progress or not todo)
    try:
        if todo and backend == "loky" and n_jobs == 1:
            for job in todo:
                bar.set_postfix_str(job.describe())
                done[job] = run_cached(job, cache_dir=cache_dir)
                bar.update(1)
        elif todo:
            import joblib
            from joblib import Parallel, delayed
            calls = (delayed(_worker)(i, job, cache_dir) for i, job in enumerate(todo))
            if backend == "loky":
                outs = Parallel(n_jobs=n_jobs, backend="loky",
                                return_as="generator_unordered")(calls)
                for i, data in outs:
                    done[todo[i]] = data
                    bar.set_postfix_str(todo[i].describe())
                    bar.update(1)
            else:
                client, owned = _dask_client(scheduler)
                try:
                    with joblib.parallel_config(backend="dask"):
                        outs = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(calls)
                        for i, data in outs:
                            done[todo[i]] = data
                            bar.set_postfix_str(todo[i].describe())
                            bar.update(1)
                finally:
                    if owned:
                        client.close()
    finally:
        bar.close()
    return [done[job] for job in jobs]


def scheme_runs(schemes: Sequence[str], params=None, drop="paper", n_jobs: int = 2,
                progress: bool = False, cache_dir=None) -> dict:
    """``{scheme: RunResult}`` of several schemes on one setup, through the run cache.

    The chapters that show the default setup's runs call this instead of
    :func:`~thzuur_lib.schemes.run_scheme`: the runs go through
    :func:`run_many` (cache first, the rest in ``n_jobs`` processes), so the
    results chapter, which needs the same runs, reads them from the cache
    instead of running them again.  Each dict is turned back into a
    :class:`~thzuur_lib.schemes.RunResult` by
    :meth:`~thzuur_lib.schemes.RunResult.from_json`, which evaluates the
    metrics and C1 to C14 again from the stored design.

    Parameters
    ----------
    schemes : sequence of str
    params : Params, optional
        Default ``Params()`` (the paper's Table 1).
    drop : "paper" or int
    n_jobs, progress, cache_dir
        As in :func:`run_many`.
    """
    from ..params import Params
    from ..schemes import RunResult
    params = Params() if params is None else params
    jobs = [Job(s, params, drop) for s in schemes]
    runs = run_many(jobs, n_jobs=n_jobs, progress=progress, cache_dir=cache_dir)
    return {job.scheme: RunResult.from_json(r) for job, r in zip(jobs, runs)}
