"""Reproduce the figures of Section IV (Figs. 2 to 10) with a cache and parallel runs.

One call, :func:`reproduce`, collects every run the figures need, removes
duplicates (the default setup is shared by most figures), runs the missing
ones in parallel (joblib's ``loky`` processes or a ``dask`` cluster) and
writes ``fig2.png`` .. ``fig10.png``, one CSV of plotted data per figure,
``montecarlo.csv`` (seeded user drops) and ``summary.json`` (the numbers the
paper quotes beside ours).

* :data:`FIGURES` says which runs each figure needs; :data:`MODES` says how
  many sweep points and drops a *mode* uses: ``"full"`` (the paper's
  sweeps, 10 drops), ``"reduced"`` (2 to 3 points per sweep, 3 drops; for
  CI, chosen with ``THZUUR_BOOK_MODE=reduced``) and ``"tiny"`` (a small
  network, 1 to 2 points, 2 drops; for tests).  Every output records its mode.
* :func:`run_cached` keeps one JSON file per run (``RunResult.to_json()``)
  in a disk cache keyed by the scheme, every parameter, the users'
  coordinates, ``thzuur_lib.__version__`` and a hash of the library's source
  files, so a change to the model or a solver invalidates old runs.  The cache
  lives in ``$THZUUR_CACHE`` or ``.cache/thzuur`` under the repository root.
* :func:`run_many` runs many jobs with a tqdm progress bar.
* Both readings of C3 (:data:`C3_READINGS`): everything runs with one budget
  per user; the figures of :data:`C3_SUM_FIGURES` (the default setup and
  Fig. 9) also run with the printed shared budget, drawn as ``figN_sum.png``.
* ``summary.json`` holds the headline numbers under each reading
  (``c3_readings``) and the verdicts of every claim of Section IV
  (``claims``, from :mod:`thzuur_lib.claims`).

Command line: ``python -m thzuur_lib reproduce --out DIR [--jobs J]
[--mode full|reduced|tiny] [--backend loky|dask] [--scheduler ADDR]
[--no-progress]``.

Heavy imports (joblib, matplotlib, dask) happen inside the functions, so
importing this module (the command line does) stays cheap.
"""
from __future__ import annotations

import csv
import dataclasses
import functools
import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from .params import Params

__all__ = [
    "Job", "ModeSpec", "FigureSpec", "MODES", "FIGURES", "ALL_SCHEMES", "OPT_SCHEMES",
    "PAPER_VALUES", "default_mode", "default_cache_dir", "source_hash", "cache_key",
    "run_cached", "run_many", "figure_runs", "all_jobs", "params_from_dict",
    "figure_2", "figure_3", "figure_4", "figure_5", "figure_6", "figure_7", "figure_8",
    "figure_9", "figure_10", "lowest_flight_power", "C3_READINGS", "C3_SUM_FIGURES",
    "montecarlo_table", "summary_numbers", "reproduce",
    "add_reproduce_parser", "cmd_reproduce", "CacheCorruptionWarning",
]

ALL_SCHEMES = ("initial", "msee-mi", "msee-seq", "msee-ftrj", "msee-fpow", "masr-seq")
OPT_SCHEMES = ALL_SCHEMES[1:]
BACKENDS = ("loky", "dask")

#: Numbers quoted in Section IV of the paper (for the summary, beside ours).
PAPER_VALUES = {
    "gain_pct": {"msee-mi": 52.1, "msee-seq": 52.1, "msee-fpow": 19.7, "msee-ftrj": 10.6},
    "iterations": {"msee-mi": 12, "msee-seq": 29, "masr-seq": 36},
    "masr_seq_msee_mbit_per_joule": 43.13,
    "msee_mi_minus_initial_mbit_per_joule": {"1": 16.0, "8": 19.0},
    "note": "Fig. 2's text says T = 100 s; Table 1 (and every other figure) uses T = 10 s, "
            "which is what we run.",
}

_LABELS = {"initial": "Initial", "msee-mi": "MSEE-MI", "msee-seq": "MSEE-Seq",
           "msee-ftrj": "MSEE-FTrj", "msee-fpow": "MSEE-FPow", "masr-seq": "MASR-Seq"}
_STYLE = {"initial": ("0.55", "-"), "msee-mi": ("tab:blue", "-"), "msee-seq": ("tab:orange", "--"),
          "msee-ftrj": ("tab:green", "-."), "msee-fpow": ("tab:purple", "-"),
          "masr-seq": ("tab:red", "--")}
#: Markers tell apart curves that lie on top of each other (MSEE-MI and
#: MSEE-Seq; the initial design and MSEE-FTrj, which flies the initial path).
_MARKER = {"initial": None, "msee-mi": "o", "msee-seq": "s", "msee-ftrj": "^",
           "msee-fpow": "v", "masr-seq": "D"}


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
        from .geometry import user_positions
        if self.drop == "paper":
            return user_positions(self.params, drop="paper")
        return user_positions(self.params, seed=self.drop)

    def describe(self) -> str:
        return f"{self.scheme} drop={self.drop}"


def _check_job(job: Job) -> None:
    from . import schemes as _schemes
    if not isinstance(job, Job):
        raise ValueError(f"expected a Job, got {type(job).__name__}")
    if job.scheme not in _schemes.SCHEMES:
        raise ValueError(f"unknown scheme {job.scheme!r}; choose one of "
                         f"{', '.join(_schemes.scheme_names())}")
    if not (job.drop == "paper" or (isinstance(job.drop, (int, np.integer))
                                   and not isinstance(job.drop, bool) and job.drop >= 0)):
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


def _mode(mode: str | None) -> ModeSpec:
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
    m = _mode(mode)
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


# --------------------------------------------------------------------- cache
_SOURCE_EXCLUDE = {"reproduce.py", "plotting.py", "cli.py", "__main__.py", "widgets.py", "exercises.py", "browsercheck.py", "stress.py", "claims.py"}


@functools.lru_cache(maxsize=None)
def source_hash() -> str:
    """SHA-256 of the library's model and solver sources (every ``.py`` file of
    the package except the ones that only draw or parse: reproduce, plotting, cli)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        if path.name in _SOURCE_EXCLUDE and path.parent == root:
            continue
        h.update(str(path.relative_to(root)).encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def default_cache_dir() -> Path:
    """``$THZUUR_CACHE`` or ``<repository root>/.cache/thzuur``."""
    env = os.environ.get("THZUUR_CACHE", "").strip()
    if env:
        return Path(env)
    return Path(__file__).resolve().parent.parent / ".cache" / "thzuur"


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    return repr(x)


def cache_key(scheme: str, params: Params, ue) -> str:
    """Hex key of one run: scheme, every parameter, users, version, source hash."""
    from . import __version__
    payload = {"scheme": scheme, "params": params.to_dict(derived=False),
               "ue": np.asarray(ue, dtype=float).round(12).tolist(),
               "version": __version__, "source": source_hash()}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _cache_path(cache_dir: Path, scheme: str, key: str) -> Path:
    return Path(cache_dir) / scheme / f"{key}.json"


def _resolve_job(job_or_scheme, params=None, drop="paper") -> Job:
    if isinstance(job_or_scheme, Job):
        return job_or_scheme
    if params is None:
        raise ValueError("run_cached needs params when given a scheme name")
    return Job(str(job_or_scheme), params, drop)


class CacheCorruptionWarning(UserWarning):
    """A cache file could not be read back intact; it is set aside and recomputed."""


_CHECKSUM = "_sha256"  # stored beside the run's fields, never returned


def _digest(data: dict) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _write_entry(path: Path, data: dict) -> None:
    """Write one cache file atomically: a unique temporary file in the same
    folder, flushed to disk, then ``os.replace`` over ``path``.  A reader sees
    either no file or a whole one, never a half-written one, whether the
    writer is killed (SIGINT, SIGKILL) or two writers race on one key."""
    import tempfile
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = dict(data)
    payload[_CHECKSUM] = _digest(data)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(json.dumps(payload))
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _read_entry(path: Path, key: str) -> dict | None:
    """One cache file's run, or ``None`` if absent or damaged.

    A damaged file (not JSON, not a run, another run's key, or a checksum
    that does not match its content) is reported with a
    :class:`CacheCorruptionWarning`, moved aside to ``<name>.corrupt`` (so the
    report is made once and the evidence kept) and treated as absent, so the
    run is recomputed.  Files written before checksums existed are accepted
    when their key matches.
    """
    import warnings
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        problem = f"cannot be read ({exc})"
    else:
        problem = None
        try:
            data = json.loads(raw.decode("utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            problem = f"is not valid JSON ({exc})"
        else:
            if not isinstance(data, dict):
                problem = "does not hold a run"
            elif data.get("cache_key") != key:
                problem = f"holds key {data.get('cache_key')!r}, not {key!r}"
            elif _CHECKSUM in data and data.pop(_CHECKSUM) != _digest(data):
                problem = "fails its checksum"
            elif not {"scheme", "msee_mbit_per_joule", "feasible"} <= set(data):
                problem = "lacks the fields of a run"
            else:
                return data
    aside = path.with_name(path.name + ".corrupt")
    try:
        os.replace(path, aside)
        where = f"; moved to {aside.name}"
    except OSError:
        where = ""
    warnings.warn(f"cache file {path} {problem}{where}; recomputing that run",
                  CacheCorruptionWarning, stacklevel=3)
    return None


def _lookup(job: Job, cache_dir) -> tuple[str, Path, dict | None]:
    key = cache_key(job.scheme, job.params, job.ue())
    path = _cache_path(Path(cache_dir), job.scheme, key)
    return key, path, _read_entry(path, key)


def run_cached(scheme, params: Params | None = None, drop="paper", cache_dir=None,
               progress: bool = False) -> dict:
    """Run ``scheme`` on ``params`` and a drop, or read the run from the disk cache.

    Parameters
    ----------
    scheme : str or Job
    params : Params
        Ignored when ``scheme`` is a :class:`Job`.
    drop : "paper" or int
        The users: the paper's drop or the seed of a random drop.
    cache_dir : path, optional
        Default :func:`default_cache_dir`.

    Returns
    -------
    dict
        ``RunResult.to_json()`` plus ``drop``, ``cache_key``, ``version`` and
        ``source_hash``, and an unstored ``cache_hit`` (bool).  A second call
        with the same inputs reads the file and runs nothing.
    """
    from . import __version__
    from . import schemes as _schemes
    job = _resolve_job(scheme, params, drop)
    _check_job(job)
    cache_dir = default_cache_dir() if cache_dir is None else Path(cache_dir)
    key, path, data = _lookup(job, cache_dir)
    if data is not None:
        data["cache_hit"] = True
        return data
    ue = job.ue()
    # MSEE-MI picks its own number of processes (one inside a loky worker,
    # see schemes.default_mi_jobs), so parallel runs do not nest pools
    res = _schemes.run_scheme(job.scheme, job.params, ue, progress=progress)
    data = _jsonable(res.to_json())
    data.update({"drop": job.drop, "cache_key": key, "version": __version__,
                 "source_hash": source_hash()})
    _write_entry(path, data)  # atomic: killed or parallel writers never leave half a file
    data = json.loads(json.dumps(data))  # same types whether fresh or cached
    data["cache_hit"] = False
    return data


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


def _expected_cost(job: Job) -> float:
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
        _check_job(job)
    cache_dir = str(default_cache_dir() if cache_dir is None else Path(cache_dir))
    unique = list(dict.fromkeys(jobs))
    done: dict[Job, dict] = {}
    todo = []
    for job in unique:
        _, _, data = _lookup(job, cache_dir)
        if data is not None:
            data["cache_hit"] = True
            done[job] = data
        else:
            todo.append(job)
    # longest first, so that a long run does not start last and leave the other
    # workers idle (results are keyed by job, so the order of ``todo`` is free)
    todo.sort(key=_expected_cost, reverse=True)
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


# ------------------------------------------------------------------- helpers
def params_from_dict(d: dict) -> Params:
    """A Params from ``Params.to_dict()`` output (derived entries ignored)."""
    names = {f.name for f in dataclasses.fields(Params)}
    return Params(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()
                     if k in names})


def _msee(r: dict) -> float:
    return float(r["msee_mbit_per_joule"])


def _iterations(r: dict) -> int:
    return max(len(r.get("msee_history", [])) - 1, 0)


def _write_csv(path, header: Sequence[str], rows: Iterable[Sequence], mode: str | None) -> None:
    if path is None:
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["mode", *header])
        for row in rows:
            w.writerow([mode or "", *[_fmt(x) for x in row]])


def _fmt(x):
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return repr(float(x)) if math.isfinite(x) else str(float(x))
    return x


def _fig(fig, nrows=1, ncols=1, figsize=(6.4, 4.2), **kw):
    """``fig`` or a new pyplot-free Figure (Agg canvas; no global state)."""
    if fig is None:
        from matplotlib.figure import Figure
        fig = Figure(figsize=figsize)
    if not fig.axes:
        fig.subplots(nrows, ncols, **kw)
    return fig, fig.axes


def _mark_mode(fig, mode: str | None) -> None:
    if mode:
        fig.text(0.995, 0.005, f"mode: {mode}", ha="right", va="bottom", fontsize=7,
                 color="gray")


def _by_scheme(entries) -> dict:
    out: dict = {}
    for labels, r in entries:
        out.setdefault(labels["scheme"], []).append((labels, r))
    return out


def _order(schemes) -> list:
    return [s for s in ALL_SCHEMES if s in schemes] + [s for s in schemes if s not in ALL_SCHEMES]


def _line(ax, scheme, x, y, markers: bool = True, **kw):
    """One scheme's curve.  The initial design is a wide grey band under the
    others (MSEE-FTrj keeps its trajectory, so their curves coincide in
    Figs. 3, 5 and 10); the other schemes get a marker every few points."""
    color, ls = _STYLE.get(scheme, (None, "-"))
    kw.pop("marker", None)
    if scheme == "initial":
        kw = {**kw, "lw": 5.0, "alpha": 0.45, "zorder": 1, "solid_capstyle": "round"}
        label = "Initial (grey band)"
    else:
        label = _LABELS.get(scheme, scheme)
        if markers and _MARKER.get(scheme):
            n = len(x)
            kw = {"marker": _MARKER[scheme], "ms": 4, "markevery": max(1, n // 8),
                  "zorder": 2, **kw}
    return ax.plot(x, y, color=color, ls=ls, label=label, **kw)


def _legend_below(fig, axes, ncol=3, **kw):
    """One legend for the whole figure, under the panels (never over a curve)."""
    seen = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen), loc="upper center", ncol=ncol, fontsize=8,
               bbox_to_anchor=(0.5, 0.0), frameon=False, **kw)


def _time_axis(r: dict) -> tuple[Params, np.ndarray]:
    p = params_from_dict(r["params"])
    return p, p.dt * np.arange(1, p.N + 1)


# ------------------------------------------------------------ figure drawers
def figure_2(entries, fig=None, csv_path=None, mode=None):
    """Fig. 2: exact MSEE (Mbit/J) against the iteration index, one curve per scheme."""
    fig, (ax,) = _fig(fig)
    rows = []
    for s, items in sorted(_by_scheme(entries).items(), key=lambda kv: _order([kv[0]])):
        for _, r in items:
            h = [float(x) for x in r["msee_history"]]
            _line(ax, s, np.arange(len(h)), h, markevery=1)
            rows += [(s, i, v) for i, v in enumerate(h)]
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration")
    ax.set_ylabel("MSEE (Mbit/J)")
    ax.set_title("Convergence of the MSEE schemes")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    _mark_mode(fig, mode)
    _write_csv(csv_path, ["scheme", "iteration", "msee_mbit_per_joule"], rows, mode)
    return fig


def figure_3(entries, fig=None, csv_path=None, mode=None):
    """Fig. 3: the trajectories of every scheme, one panel per mission time T."""
    from .plotting import plot_geometry
    Ts = sorted({labels["T"] for labels, _ in entries})
    ncols = 1 if len(Ts) <= 1 else 2  # two panels a row: legible at the book's column width
    nrows = max(1, math.ceil(len(Ts) / ncols))
    fig, axes = _fig(fig, nrows, ncols, figsize=(3.7 * ncols, 3.7 * nrows), squeeze=False)
    rows = []
    for ax, T in zip(axes, Ts):
        items = [(lab, r) for lab, r in entries if lab["T"] == T]
        r0 = items[0][1]
        p = params_from_dict(r0["params"])
        ue = np.asarray(r0["ue"], dtype=float)
        plot_geometry(ax, p, ue, None, annotate=True)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        for s in _order([lab["scheme"] for lab, _ in items]):
            r = next(r for lab, r in items if lab["scheme"] == s)
            q = np.asarray(r["design"]["q"], dtype=float)
            _line(ax, s, q[:, 0], q[:, 1], lw=1.2, markers=False)
            rows += [(T, s, n + 1, x, y) for n, (x, y) in enumerate(q.tolist())]
        rows += [(T, "UE", k + 1, x, y) for k, (x, y) in enumerate(ue.tolist())]
        rows.append((T, "BS", 0, *map(float, p.q_b)))
        ax.set_title(f"T = {T:g} s ({r0['design_meta'].get('path', 'path')} start)", fontsize=10)
        ax.tick_params(labelsize=8)
        if list(axes).index(ax) % ncols:
            ax.set_ylabel("")
    _mark_mode(fig, mode)
    fig.tight_layout()
    spare = list(axes)[len(Ts):]
    for ax in spare:
        ax.set_axis_off()
    if spare:  # the legend goes into the empty panel
        seen = {}
        for ax in axes[:len(Ts)]:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                seen.setdefault(lab, h)
        spare[0].legend(list(seen.values()), list(seen), loc="center", fontsize=8,
                        frameon=False)
    else:
        _legend_below(fig, axes[:len(Ts)], ncol=3)
    _write_csv(csv_path, ["T_s", "series", "n", "x_m", "y_m"], rows, mode)
    return fig


def figure_4(entries, fig=None, csv_path=None, mode=None):
    """Fig. 4: MASR (bps/Hz) and AFPC (W) against the iteration index.

    Iteration 0 is the start (the initial design's figures)."""
    fig, (ax1, ax2) = _fig(fig, 1, 2, figsize=(8.5, 3.8))
    groups = _by_scheme(entries)
    start = groups.get("initial", [(None, None)])[0][1]
    rows = []
    for s in _order([s for s in groups if s != "initial"]):
        r = groups[s][0][1]
        it = [0] + [int(rec["iteration"]) for rec in r["records"]]
        if start is not None:
            masr0, afpc0 = start["masr_bps_per_hz"], start["afpc_w"]
        else:
            masr0, afpc0 = math.nan, math.nan
        masr = [masr0] + [float(rec["masr"]) for rec in r["records"]]
        afpc = [afpc0] + [float(rec["afpc"]) for rec in r["records"]]
        _line(ax1, s, it, masr)
        _line(ax2, s, it, afpc)
        rows += [(s, i, a, b) for i, a, b in zip(it, masr, afpc)]
    if start is not None and rows:
        p = params_from_dict(start["params"])
        ax2.axhline(p.P_lim, color="gray", lw=0.8, ls=":", label="$P_{lim}$")
    ax1.set(xlabel="iteration", ylabel="MASR (bps/Hz)", title="Minimum ASR")
    ax2.set(xlabel="iteration", ylabel="AFPC (W)", title="Average flight power")
    from matplotlib.ticker import MaxNLocator
    for ax in (ax1, ax2):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)
    _mark_mode(fig, mode)
    fig.tight_layout()
    _legend_below(fig, (ax1, ax2), ncol=6)
    _write_csv(csv_path, ["scheme", "iteration", "masr_bps_per_hz", "afpc_w"], rows, mode)
    return fig


def figure_5(entries, fig=None, csv_path=None, mode=None):
    """Fig. 5: speed ||v[n]|| (m/s) and flight power P_f[n] (W) against time."""
    from .power import flight_power
    fig, (ax1, ax2) = _fig(fig, 2, 1, figsize=(7, 6.0), sharex=True)
    groups = _by_scheme(entries)
    rows = []
    for s in _order(groups):
        r = groups[s][0][1]
        p, t = _time_axis(r)
        v = np.asarray(r["design"]["v"], dtype=float)
        speed = np.linalg.norm(v, axis=1)
        pf = np.asarray(flight_power(v, p), dtype=float)
        _line(ax1, s, t, speed)
        _line(ax2, s, t, pf)
        rows += [(s, n + 1, tt, a, b) for n, (tt, a, b) in enumerate(zip(t, speed, pf))]
    ax1.set(ylabel="speed (m/s)", title="Velocity and instantaneous flight power")
    ax2.set(xlabel="time (s)", ylabel="flight power (W)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    _mark_mode(fig, mode)
    fig.tight_layout()
    _legend_below(fig, (ax1, ax2), ncol=3)
    _write_csv(csv_path, ["scheme", "n", "t_s", "speed_mps", "flight_power_w"], rows, mode)
    return fig


def figure_6(entries, fig=None, csv_path=None, mode=None):
    """Fig. 6: p_k of the scheduled user, p_u, p_b (W) and the schedule against time.

    One panel per scheme; the scheduled user (1..K, 0 = nobody) is a step
    curve on the right axis."""
    groups = _by_scheme(entries)
    names = _order(groups)
    ncols = min(2, max(1, len(names)))
    nrows = int(math.ceil(len(names) / ncols))
    fig, axes = _fig(fig, nrows, ncols, figsize=(4.4 * ncols, 2.7 * nrows), sharex=True,
                     squeeze=False)
    rows = []
    for ax, s in zip(axes, names):
        r = groups[s][0][1]
        p, t = _time_axis(r)
        d = r["design"]
        zeta = np.asarray(d["zeta"], dtype=float)
        pk = np.asarray(d["pk"], dtype=float)
        pu = np.asarray(d["pu"], dtype=float)
        pb = np.asarray(d["pb"], dtype=float)
        on = zeta.max(axis=1) > 0.5
        user = np.where(on, zeta.argmax(axis=1) + 1, 0)
        pk_s = np.where(on, pk[np.arange(len(user)), zeta.argmax(axis=1)], 0.0)
        ax.plot(t, pk_s, color="tab:red", label="$p_k$ (scheduled UE)")
        ax.plot(t, pu, color="tab:blue", label="$p_u$ (relay)")
        ax.plot(t, pb, color="k", ls="--", label="$p_b$ (jamming)")
        ax.set_title(_LABELS.get(s, s), fontsize=10)
        ax.set_ylabel("power (W)", fontsize=8)
        if ax in axes[-ncols:]:
            ax.set_xlabel("time (s)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax2 = ax.twinx()
        ax2.step(t, user, where="mid", color="tab:green", alpha=0.6, lw=1.0,
                 label="scheduled UE (right axis; 0 = none)")
        ax2.set_ylim(-0.3, zeta.shape[1] + 0.5)
        ax2.set_yticks(range(zeta.shape[1] + 1))
        ax2.tick_params(labelsize=7, colors="tab:green")
        ax2.set_ylabel("UE", color="tab:green", fontsize=8)
        if ax is axes[0]:
            handles = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
        rows += [(s, n + 1, tt, int(u), a, b, c)
                 for n, (tt, u, a, b, c) in enumerate(zip(t, user, pk_s, pu, pb))]
    for ax in axes[len(names):]:
        ax.set_visible(False)
    _mark_mode(fig, mode)
    fig.tight_layout()
    if names:
        fig.legend(handles, [h.get_label() for h in handles], loc="upper center", ncol=2,
                   fontsize=8, bbox_to_anchor=(0.5, 0.0), frameon=False)
    _write_csv(csv_path, ["scheme", "n", "t_s", "scheduled_ue", "pk_scheduled_w", "pu_w", "pb_w"],
               rows, mode)
    return fig


def _sweep_figure(entries, xname, xlabel, ylabel, title, value, fig, csv_path, mode, extra=None,
                  logx=False):
    fig, (ax,) = _fig(fig, figsize=(6.4, 4.0))
    groups = _by_scheme(entries)
    rows = []
    for s in _order(groups):
        pts = sorted(((lab[xname], r) for lab, r in groups[s]), key=lambda xr: xr[0])
        xs = [x for x, _ in pts]
        ys = [value(r) for _, r in pts]
        _line(ax, s, xs, ys, markevery=1)
        rows += [(x, s, y, bool(r["feasible"]), _iterations(r), r["afpc_w"],
                  *(extra(r) if extra else ())) for (x, r), y in zip(pts, ys)]
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    if logx:
        from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter
        xs_all = sorted({lab[xname] for lab, _ in entries})
        ax.set_xscale("log", base=2)
        ax.xaxis.set_major_locator(FixedLocator(xs_all))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(alpha=0.3)
    _mark_mode(fig, mode)
    fig.tight_layout()
    _legend_below(fig, (ax,), ncol=3)
    return fig, rows


def figure_7(entries, fig=None, csv_path=None, mode=None):
    """Fig. 7: MSEE (Mbit/J) against the absorption coefficient a_f (1/m)."""
    fig, rows = _sweep_figure(entries, "a_f", "molecular absorption coefficient $a_f$ (1/m)",
                              "MSEE (Mbit/J)", "Effect of THz molecular absorption", _msee,
                              fig, csv_path, mode)
    _write_csv(csv_path, ["a_f_per_m", "scheme", "msee_mbit_per_joule", "feasible",
                          "iterations", "afpc_w"], rows, mode)
    return fig


def figure_8(entries, fig=None, csv_path=None, mode=None):
    """Fig. 8: MSEE (Mbit/J) against the mission time T (s)."""
    fig, rows = _sweep_figure(entries, "T", "mission time $T$ (s)", "MSEE (Mbit/J)",
                              "Effect of the mission time", _msee, fig, csv_path, mode)
    _write_csv(csv_path, ["T_s", "scheme", "msee_mbit_per_joule", "feasible", "iterations",
                          "afpc_w"], rows, mode)
    return fig


def figure_9(entries, fig=None, csv_path=None, mode=None):
    """Fig. 9: MSEE (Mbit/J) against the average network power p_ave (W)."""
    fig, rows = _sweep_figure(entries, "p_ave", "average network power $p^{ave}$ (W)",
                              "MSEE (Mbit/J)", "Effect of the network transmit power", _msee,
                              fig, csv_path, mode, logx=True)
    _write_csv(csv_path, ["p_ave_w", "scheme", "msee_mbit_per_joule", "feasible", "iterations",
                          "afpc_w"], rows, mode)
    return fig


def lowest_flight_power(params: Params) -> float:
    """The least flight power P_f(v) (W) over the speeds 0 <= v <= v_max, Eq. (11).

    No trajectory can average less, so no P_lim below it is feasible."""
    from .power import flight_power, speed_of_least_power
    return float(flight_power(np.array(speed_of_least_power(params)), params))


def _afpcr(r: dict) -> float:
    return float(r["afpc_w"]) / float(r["params"]["P_lim"])


def figure_10(entries, fig=None, csv_path=None, mode=None):
    """Fig. 10: AFPCR = AFPC / P_lim against the flight power limit P_lim (W)."""
    fig, rows = _sweep_figure(entries, "P_lim", "flight power limit $P_{lim}$ (W)",
                              "AFPCR = AFPC / $P_{lim}$", "Average flight power ratio",
                              _afpcr, fig, csv_path, mode,
                              extra=lambda r: (_msee(r),))
    if entries:
        ax = fig.axes[0]
        lims = np.array(sorted({lab["P_lim"] for lab, _ in entries}), dtype=float)
        floor = lowest_flight_power(params_from_dict(entries[0][1]["params"]))
        ax.plot(lims, floor / lims, color="k", lw=0.8, ls=":", zorder=0)
        ax.axhline(1.0, color="k", lw=0.8, zorder=0)
        ax.annotate("budget used up (AFPCR = 1)", (lims[-1], 1.0), fontsize=7, ha="right",
                    va="bottom")
        ax.annotate(f"least any path can fly: {floor:.1f} W / $P_{{lim}}$",
                    (lims[-1], floor / lims[-1]), fontsize=7, ha="right", va="top")
    _write_csv(csv_path, ["P_lim_w", "scheme", "afpcr", "feasible", "iterations", "afpc_w",
                          "msee_mbit_per_joule"], rows, mode)
    return fig


FIGURE_FUNCTIONS = {"fig2": figure_2, "fig3": figure_3, "fig4": figure_4, "fig5": figure_5,
                    "fig6": figure_6, "fig7": figure_7, "fig8": figure_8, "fig9": figure_9,
                    "fig10": figure_10}


# ------------------------------------------------------- tables and summary
def montecarlo_table(entries, csv_path=None, mode=None, drops_csv_path=None) -> list:
    """Mean and std over the seeded drops of each scheme's MSEE and its gain (%)
    over the initial design of the same drop.  Returns the rows as dicts."""
    by_seed: dict = {}
    for lab, r in entries:
        by_seed.setdefault(lab["seed"], {})[lab["scheme"]] = r
    per_drop, rows = [], []
    for seed in sorted(by_seed):
        init = by_seed[seed].get("initial")
        for s in _order(by_seed[seed]):
            r = by_seed[seed][s]
            gain = (100.0 * (_msee(r) / _msee(init) - 1.0)
                    if init is not None and _msee(init) > 0 else math.nan)
            per_drop.append((seed, s, _msee(r), gain, bool(r["feasible"]), _iterations(r),
                             float(r["afpc_w"]), float(r["wall_s"])))
    for s in _order({row[1] for row in per_drop}):
        mine = [row for row in per_drop if row[1] == s]
        ms = np.array([row[2] for row in mine])
        gs = np.array([row[3] for row in mine])
        ddof = 1 if len(mine) > 1 else 0
        rows.append({"scheme": s, "n_drops": len(mine),
                     "n_feasible": int(sum(row[4] for row in mine)),
                     "msee_mean": float(ms.mean()), "msee_std": float(ms.std(ddof=ddof)),
                     "gain_pct_mean": float(np.nanmean(gs)) if np.isfinite(gs).any() else math.nan,
                     "gain_pct_std": float(np.nanstd(gs, ddof=ddof)) if np.isfinite(gs).sum() > 1
                     else math.nan,
                     "iterations_mean": float(np.mean([row[5] for row in mine])),
                     "seeds": " ".join(str(row[0]) for row in mine)})
    header = list(rows[0]) if rows else ["scheme"]
    _write_csv(csv_path, header, ([row[h] for h in header] for row in rows), mode)
    _write_csv(drops_csv_path, ["seed", "scheme", "msee_mbit_per_joule", "gain_pct_over_initial",
                                "feasible", "iterations", "afpc_w", "wall_s"], per_drop, mode)
    return rows


def summary_numbers(results: dict, mode: str) -> dict:
    """The numbers Section IV quotes, from our runs (``results``: figure -> entries)."""
    default = {lab["scheme"]: r for lab, r in results.get("fig4", [])}
    out: dict = {"mode": mode}
    init = default.get("initial")
    schemes = {}
    for s in _order(default):
        r = default[s]
        schemes[s] = {"msee_mbit_per_joule": _msee(r), "masr_bps_per_hz": r["masr_bps_per_hz"],
                      "afpc_w": r["afpc_w"], "iterations": _iterations(r),
                      "feasible": bool(r["feasible"]), "wall_s": r["wall_s"],
                      "gain_pct_over_initial": (100.0 * (_msee(r) / _msee(init) - 1.0)
                                                if init and _msee(init) > 0 else None)}
    out["default_setup"] = schemes
    out["gain_pct_over_initial"] = {s: v["gain_pct_over_initial"] for s, v in schemes.items()
                                    if s != "initial"}
    out["iterations"] = {s: schemes[s]["iterations"] for s in ("msee-mi", "msee-seq", "masr-seq")
                         if s in schemes}
    if "masr-seq" in schemes:
        out["masr_seq_msee_mbit_per_joule"] = schemes["masr-seq"]["msee_mbit_per_joule"]
    f9 = {}
    for lab, r in results.get("fig9", []):
        f9.setdefault(lab["p_ave"], {})[lab["scheme"]] = r
    diff = {}
    for pa, d in sorted(f9.items()):
        if "msee-mi" in d and "initial" in d:
            diff[f"{pa:g}"] = _msee(d["msee-mi"]) - _msee(d["initial"])
    out["msee_mi_minus_initial_mbit_per_joule"] = diff
    out["paper"] = PAPER_VALUES
    return out


# ----------------------------------------------------------------- reproduce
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
    from .claims import evaluate_claims
    t0 = time.perf_counter()
    spec = _mode(mode)
    names = list(FIGURES) + ["montecarlo"] if figures is None else list(dict.fromkeys(figures))
    for n in names:
        if n not in FIGURES and n != "montecarlo":
            raise ValueError(f"unknown figure {n!r}; choose from {', '.join(FIGURES)}, montecarlo")
    with_mc = "montecarlo" in names
    names = [n for n in names if n != "montecarlo"]
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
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
    jobs = list(dict.fromkeys(job for runs in wanted.values() for _, job in runs))
    res = run_many(jobs, n_jobs=n_jobs, backend=backend, scheduler=scheduler,
                   progress=progress, cache_dir=cache_dir)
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
            fig = FIGURE_FUNCTIONS[n](by_reading[c3][n], csv_path=out / f"{stem}.csv",
                                      mode=spec.name)
            if suffix:
                fig.text(0.005, 0.005, f"C3 read as {c3}", ha="left", va="bottom", fontsize=7,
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
    from . import __version__
    summary = summary_numbers(results, spec.name)
    summary["c3_readings"] = {c3: summary_numbers(by_reading[c3], spec.name) for c3 in readings}
    for v in summary["c3_readings"].values():
        v.pop("paper", None)
    summary["claims"] = [c for c3 in readings for c in evaluate_claims(by_reading[c3], c3)]
    summary["montecarlo"] = mc
    summary["mode_spec"] = {k: (list(v) if isinstance(v, tuple) else v)
                            for k, v in dataclasses.asdict(spec).items()}
    summary["runs"] = {"distinct": len(jobs), "cache_hits": hits, "computed": len(jobs) - hits,
                       "infeasible": sorted({f"{r['scheme']} drop={r.get('drop')}"
                                             for r in res if not r["feasible"]})}
    summary["library"] = {"version": __version__, "source_hash": source_hash()}
    summary["backend"] = {"name": backend, "n_jobs": n_jobs,
                          "scheduler": None if scheduler is None else str(scheduler)}
    summary["wall_s"] = time.perf_counter() - t0
    files.append("summary.json")
    summary["files"] = files
    (out / "summary.json").write_text(json.dumps(_jsonable(summary), indent=1))
    return summary


# ------------------------------------------------------------- command line
def add_reproduce_parser(subparsers):
    """Add ``reproduce`` to the command line's subparsers; returns the parser."""
    pr = subparsers.add_parser(
        "reproduce", help="run every scheme Section IV needs and write Figs. 2-10, CSVs, "
                          "montecarlo.csv and summary.json")
    pr.add_argument("--out", required=True, metavar="DIR", help="output directory")
    pr.add_argument("--jobs", type=int, default=1, metavar="J",
                    help="parallel runs (-1 = all cores; default 1)")
    pr.add_argument("--mode", default=None, choices=list(MODES),
                    help="sweep size (default $THZUUR_BOOK_MODE or 'full')")
    pr.add_argument("--backend", default="loky", choices=list(BACKENDS),
                    help="joblib backend (default loky)")
    pr.add_argument("--scheduler", default=None, metavar="ADDR",
                    help="dask scheduler address, e.g. tcp://127.0.0.1:8786 (with --backend dask)")
    pr.add_argument("--cache", default=None, metavar="DIR",
                    help="cache directory (default $THZUUR_CACHE or .cache/thzuur)")
    pr.add_argument("--figures", default=None, metavar="LIST",
                    help="comma-separated subset, e.g. fig2,fig7,montecarlo (default all)")
    pr.add_argument("--no-progress", action="store_true", help="no progress bar")
    pr.set_defaults(func=cmd_reproduce)
    return pr


def cmd_reproduce(args) -> int:
    """Run :func:`reproduce` from parsed arguments; print the headline numbers."""
    if args.scheduler is not None and args.backend != "dask":
        raise ValueError("--scheduler is only used with --backend dask")
    if args.jobs == 0 or args.jobs < -1:
        raise ValueError(f"--jobs must be a positive integer or -1, got {args.jobs}")
    figures = None
    if getattr(args, "figures", None):
        figures = [f.strip() for f in args.figures.split(",") if f.strip()]
        for n in figures:
            if n not in FIGURES and n != "montecarlo":
                raise ValueError(f"unknown figure {n!r}; choose from {', '.join(FIGURES)}, "
                                 "montecarlo")
    from .cli import check_output_dir  # output folders first, before any run
    check_output_dir(args.out, "--out")
    if getattr(args, "cache", None):
        check_output_dir(args.cache, "--cache")
    s = reproduce(args.out, mode=args.mode, n_jobs=args.jobs, backend=args.backend,
                  scheduler=args.scheduler, progress=not args.no_progress,
                  cache_dir=getattr(args, "cache", None), figures=figures)
    print(f"mode {s['mode']}: {s['runs']['distinct']} runs "
          f"({s['runs']['cache_hits']} from the cache), {s['wall_s']:.1f} s")
    for sch, v in s["default_setup"].items():
        g = v["gain_pct_over_initial"]
        print(f"  {sch:>10}: MSEE {v['msee_mbit_per_joule']:.3f} Mbit/J"
              + ("" if sch == "initial" or g is None else f" ({g:+.1f} % over initial)")
              + f", {v['iterations']} iteration(s)" + ("" if v["feasible"] else ", INFEASIBLE"))
    for c3 in C3_READINGS:
        mine = [c["verdict"] for c in s.get("claims", []) if c["c3_mode"] == c3]
        if mine:
            print(f"  claims, C3 {c3}: {mine.count('holds')} hold, {mine.count('partly')} partly, "
                  f"{mine.count('does not hold')} do not (of {len(mine)})")
    print(f"wrote {len(s['files'])} files to {args.out}")
    return 0
