"""Stress test: every scheme on many random settings, with a verdict per run.

``python -m thzuur_lib stress`` (:mod:`thzuur_lib.cli.experiments`) draws
settings, runs every scheme asked for on each, and prints a summary table.

A *setting* (:func:`draw_setting`) is drawn from
``numpy.random.default_rng([S, i])`` for draw ``i``, so draw ``i`` is the
same whatever ``N``, the schemes or the number of processes.  It varies

* K from 1 to 10 users, the slot length ``dt`` (0.2 to 0.5 s) and the
  mission time T (5 to 15 s, a multiple of ``dt``, 10 to 30 slots, so that
  one run takes seconds, not minutes);
* the absorption coefficient ``a_f`` (0.001 to 0.03 1/m), the average
  network power ``p_ave`` (0.5 to 8 W, split as in Fig. 9), the flight-power
  limit ``P_lim`` (140 to 240 W) and the altitude ``H`` (5 to 30 m);
* both readings of C3 (``c3_mode``) and of C13 (``c13_mode``); half of the
  physical-C13 draws fly at least 11 s (``dt`` = 0.5 s), long enough for an
  initial path, the other half need not;
* the users: the paper's drop, a seeded random drop, or explicit
  coordinates (radii 0.5 R1 to 1.2 R2, so some users stand outside the drop
  ring, which the model accepts with a warning).

For each run (:func:`run_one`) it records: whether the returned design
passes C1 to C14 (:func:`thzuur_lib.check_constraints`; MASR-Seq is exempt
from C9, the flight-power limit it ignores by design), whether the objective
history ever falls (``RunResult.msee_history`` for the MSEE schemes, the
records' ``masr`` for MASR-Seq), an exception that escaped, the solver
fallbacks the blocks used (the attempts after the first of
:data:`thzuur_lib.solver.ATTEMPTS`), block exceptions, warnings, and the wall
time.  A setting with no initial cyclic path (physical C13, short mission)
ends with :class:`~thzuur_lib.initial.NoCyclicPathError`, counted apart.
"""
from __future__ import annotations

import math
import time
import traceback
import warnings
from collections import Counter
from typing import Sequence

import numpy as np

from ..params import C3_MODES, C13_MODES, Params
from .results import DROPPED_BY_DESIGN

__all__ = ["DEFAULT_SCHEMES", "draw_setting", "setting_params", "setting_users", "run_one",
           "stress", "summarise", "format_summary"]

DEFAULT_SCHEMES = ("msee-mi", "msee-seq", "msee-ftrj", "msee-fpow", "masr-seq")
DT_CHOICES = (0.2, 0.25, 0.4, 0.5)
T_RANGE = (5.0, 15.0)      # s
N_RANGE = (10, 30)         # slots
T_LONG = 11.0              # s: half the physical-C13 draws fly at least this long
K_RANGE = (1, 10)
A_F_RANGE = (0.001, 0.03)  # 1/m
P_AVE_RANGE = (0.5, 8.0)   # W, log-uniform
P_LIM_RANGE = (140.0, 240.0)  # W
H_RANGE = (5.0, 30.0)      # m
USER_KINDS = ("paper", "seed", "coords")

#: Statuses of a run, in the order the summary lists them.
STATUSES = ("ok", "no-initial-path", "infeasible", "fall", "crash")


# ------------------------------------------------------------------ settings
def draw_setting(seed: int, index: int) -> dict:
    """Random setting number ``index`` of stream ``seed`` (a JSON-ready dict).

    Keys: ``index``, ``seed``, ``changes`` (``Params.replace`` arguments),
    ``p_ave`` (W), ``users`` (``{"kind": "paper"}``, ``{"kind": "seed",
    "seed": s}`` or ``{"kind": "coords", "coords": [[x, y], ...]}`` in m).
    """
    rng = np.random.default_rng([int(seed), int(index)])
    K = int(rng.integers(K_RANGE[0], K_RANGE[1] + 1))
    c13 = str(rng.choice(C13_MODES))
    # the physical reading (a_max dt per slot) needs a long mission for an initial path:
    # half of its draws get T >= T_LONG, the other half may end with NoCyclicPathError
    long_flight = c13 == "physical" and bool(rng.random() < 0.5)
    dt = float(rng.choice(DT_CHOICES[-1:] if long_flight else DT_CHOICES))
    t_lo = T_LONG if long_flight else T_RANGE[0]
    n_lo = max(K, N_RANGE[0], math.ceil(t_lo / dt - 1e-9))
    n_hi = max(n_lo, min(N_RANGE[1], math.floor(T_RANGE[1] / dt + 1e-9)))
    N = int(rng.integers(n_lo, n_hi + 1))
    T = round(N * dt, 9)
    p_ave = float(np.exp(rng.uniform(math.log(P_AVE_RANGE[0]), math.log(P_AVE_RANGE[1]))))
    changes = {
        "K": K, "dt": dt, "T": T,
        "a_f": round(float(rng.uniform(*A_F_RANGE)), 6),
        "P_lim": round(float(rng.uniform(*P_LIM_RANGE)), 3),
        "H": round(float(rng.uniform(*H_RANGE)), 3),
        "c3_mode": str(rng.choice(C3_MODES)),
        "c13_mode": c13,
    }
    kind = str(rng.choice(USER_KINDS))
    if kind == "paper":
        users = {"kind": "paper"}
    elif kind == "seed":
        users = {"kind": "seed", "seed": int(rng.integers(0, 2 ** 31))}
    else:
        p = Params()
        r = rng.uniform(0.5 * p.R1, 1.2 * p.R2, size=K)
        ang = rng.uniform(0.0, 2.0 * np.pi, size=K)
        xy = np.asarray(p.q_b) + np.column_stack([r * np.cos(ang), r * np.sin(ang)])
        users = {"kind": "coords", "coords": np.round(xy, 4).tolist()}
    return {"index": int(index), "seed": int(seed), "changes": changes,
            "p_ave": round(p_ave, 6), "users": users}


def setting_params(setting: dict) -> Params:
    """The :class:`Params` of a setting (Table 1 with its changes)."""
    return Params().with_network_power(setting["p_ave"]).replace(**setting["changes"])


def setting_users(setting: dict, params: Params) -> np.ndarray:
    """The users ``(K, 2)`` (m) of a setting."""
    from ..geometry import user_positions
    u = setting["users"]
    if u["kind"] == "coords":
        return user_positions(params, coords=u["coords"])
    return user_positions(params, drop=int(u["seed"]) if u["kind"] == "seed" else "paper")


def setting_command(setting: dict, scheme: str) -> str:
    """A command line that re-runs one scheme on this setting."""
    sets = " ".join(f"--set {k}={v}" for k, v in setting["changes"].items())
    return (f"python -m thzuur_lib stress --seed {setting['seed']} --draws {setting['index'] + 1} "
            f"--only {setting['index']} --schemes {scheme}   # p_ave={setting['p_ave']} W, {sets}")


# --------------------------------------------------------------------- one run
def _attempt_names(info: dict) -> list:
    """The solver attempts of one block step (``info["attempts"]``, the block protocol's key)."""
    val = info.get("attempts")
    return [a for a in val if isinstance(a, str)] if isinstance(val, list) else []


def _solver_usage(records: list) -> dict:
    """Solver attempts, fallbacks and block exceptions over a run's records."""
    attempts, statuses, exceptions = Counter(), Counter(), []
    for rec in records:
        for step in rec.get("steps", []) or []:
            status = str(step.get("status", ""))
            statuses[status.split(";")[0]] += 1
            if status == "exception":
                exceptions.append(f"{step.get('block')}: {step.get('reason', '')}"[:200])
            for a in _attempt_names(step.get("info") or {}):
                attempts[a] += 1
    from ..solver import ATTEMPTS
    rescue = {name for name, _, _ in ATTEMPTS[1:]}  # the chain's fallbacks (robust Clarabel, SCS)
    fallbacks = {a: n for a, n in attempts.items() if a in rescue}
    return {"attempts": dict(attempts), "fallbacks": fallbacks, "statuses": dict(statuses),
            "block_exceptions": exceptions}


def _falls(values: Sequence[float]) -> tuple[int, float]:
    """Number of steps where ``values`` falls, and the largest fall."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return 0, 0.0
    drop = v[:-1] - v[1:]
    bad = drop > 1e-12 * np.maximum(1.0, np.abs(v[:-1]))
    bad |= ~np.isfinite(v[1:])
    return int(bad.sum()), float(np.nanmax(np.where(bad, drop, 0.0))) if bad.any() else 0.0


def run_one(setting: dict, scheme: str) -> dict:
    """Run ``scheme`` on ``setting``; a record of what happened (never raises)."""
    from ..constraints import check_constraints
    from ..initial import NoCyclicPathError, initial_design
    from ..schemes import InfeasibleStartError
    from ..metrics import evaluate
    from ..schemes import run_scheme

    ch = setting["changes"]
    rec = {"draw": setting["index"], "scheme": scheme, "K": ch["K"], "T": ch["T"], "dt": ch["dt"],
           "N": int(round(ch["T"] / ch["dt"])), "c3_mode": ch["c3_mode"],
           "c13_mode": ch["c13_mode"], "users": setting["users"]["kind"],
           "status": "crash", "reason": "", "feasible": None, "failed": [], "falls": 0,
           "max_fall": 0.0, "msee": None, "masr": None, "iterations": None,
           "start_feasible": None, "start_failed": [], "fallbacks": {}, "attempts": {},
           "block_exceptions": [], "warnings": {}, "wall_s": 0.0}
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            params = setting_params(setting)
            ue = setting_users(setting, params)
            try:
                d0 = initial_design(params)
            except NoCyclicPathError as exc:
                rec.update(status="no-initial-path", reason=str(exc))
                return _finish(rec, caught, t0)
            start_rep = check_constraints(d0, params)
            m0 = evaluate(d0, params, ue)
            rec.update(start_feasible=start_rep.feasible, start_failed=start_rep.failed())
            opts = {} if scheme == "initial" else {"start": d0}
            try:
                res = run_scheme(scheme, params, ue, **opts)
            except InfeasibleStartError as exc:
                # the scheme cannot change what the infeasible start violates
                # (MSEE-FTrj and C9): counted with the settings that have no usable start
                rec.update(status="no-initial-path", reason=str(exc))
                return _finish(rec, caught, t0)
        except Exception as exc:  # what the stress test is looking for
            rec.update(status="crash", reason=f"{type(exc).__name__}: {str(exc)[:300]}",
                       traceback=traceback.format_exc(limit=6)[-1500:])
            return _finish(rec, caught, t0)
        try:
            # MASR-Seq ignores the flight-power limit C9 by design
            failed = [c for c in res.report.failed()
                      if c not in DROPPED_BY_DESIGN.get(scheme, ())]
            if scheme == "masr-seq":  # its objective is the MASR
                history = [m0.masr] + [float(r["masr"]) for r in res.records]
            else:
                history = list(res.msee_history)
            n_fall, worst = _falls(history)
            usage = _solver_usage(res.records)
            rec.update(feasible=not failed, failed=failed, falls=n_fall, max_fall=worst,
                       msee=float(res.metrics.msee), masr=float(res.metrics.masr),
                       start_msee=float(m0.msee), iterations=len(res.msee_history) - 1,
                       fallbacks=usage["fallbacks"], attempts=usage["attempts"],
                       solver_statuses=usage["statuses"],
                       block_exceptions=usage["block_exceptions"])
            if failed:
                rec.update(status="infeasible", reason="fails " + ", ".join(
                    f"{c} by {res.report[c].violation:.3g} {res.report[c].unit}" for c in failed)
                    + ("" if rec["start_feasible"] else
                       " (the initial design already fails " + ", ".join(rec["start_failed"]) + ")"))
            elif n_fall:
                rec.update(status="fall", reason=f"objective falls {n_fall} time(s), by up to {worst:.3g}")
            else:
                rec.update(status="ok")
        except Exception as exc:  # a result the checks cannot read is a crash too
            rec.update(status="crash", reason=f"unreadable result: {type(exc).__name__}: {exc}"[:300],
                       traceback=traceback.format_exc(limit=6)[-1500:])
    return _finish(rec, caught, t0)


def _finish(rec: dict, caught, t0: float) -> dict:
    def key(x):
        if x.category.__name__ in _EXPECTED_WARNINGS:  # one key, whatever users it names
            return f"{x.category.__name__}: users outside the drop ring, accepted"
        return f"{x.category.__name__}: {' '.join(str(x.message).split())[:120]}"
    w = Counter(key(x) for x in caught)
    rec["warnings"] = dict(w)
    rec["wall_s"] = time.perf_counter() - t0
    return rec


def _run_task(setting: dict, scheme: str) -> dict:
    return run_one(setting, scheme)


# ------------------------------------------------------------------- a sweep
def stress(draws: int, seed: int = 0, schemes: Sequence[str] = DEFAULT_SCHEMES, n_jobs: int = 1,
           progress: bool = True, only: Sequence[int] | None = None) -> dict:
    """Run every scheme on ``draws`` random settings; returns settings, runs, summary.

    Parameters
    ----------
    draws : int
        Number of settings (draws ``0 .. draws - 1`` of stream ``seed``).
    seed : int
        Stream of :func:`draw_setting`.
    schemes : sequence of str
        Registered scheme names (default: the five optimisers).
    n_jobs : int
        Parallel processes (joblib loky; -1 = all cores).
    only : sequence of int, optional
        Run only these draw indices (to reproduce one finding).
    """
    from tqdm.auto import tqdm
    from ..schemes import SCHEMES
    if isinstance(draws, bool) or not isinstance(draws, (int, np.integer)) or draws < 1:
        raise ValueError(f"--draws must be an integer >= 1, got {draws!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"--seed must be an integer >= 0, got {seed!r}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0 \
            or n_jobs < -1:
        raise ValueError(f"--jobs must be a positive integer or -1 (all cores), got {n_jobs!r}")
    schemes = list(dict.fromkeys(schemes))
    if not schemes:
        raise ValueError("--schemes needs at least one scheme")
    for s in schemes:
        if s not in SCHEMES:
            raise ValueError(f"unknown scheme {s!r}; choose from {', '.join(SCHEMES)}")
    indices = list(range(int(draws)))
    if only is not None:
        bad = [i for i in only if not 0 <= int(i) < draws]
        if bad:
            raise ValueError(f"--only {bad[0]} is not a draw index 0..{draws - 1}")
        indices = sorted({int(i) for i in only})
    t0 = time.perf_counter()
    settings = [draw_setting(seed, i) for i in indices]
    tasks = [(st, s) for st in settings for s in schemes]
    runs = []
    counts = Counter()
    bar = tqdm(total=len(tasks), desc="stress", unit="run", disable=not progress)
    try:
        if n_jobs == 1:
            outs = (run_one(st, s) for st, s in tasks)
        else:
            from joblib import Parallel, delayed
            outs = Parallel(n_jobs=n_jobs, backend="loky", return_as="generator_unordered")(
                delayed(_run_task)(st, s) for st, s in tasks)
        for rec in outs:
            runs.append(rec)
            counts[rec["status"]] += 1
            bar.update(1)
            bar.set_postfix_str(" ".join(f"{k}={v}" for k, v in sorted(counts.items())))
    finally:
        bar.close()
    order = {(st["index"], s): i for i, (st, s) in enumerate(tasks)}
    runs.sort(key=lambda r: order[(r["draw"], r["scheme"])])
    wall = time.perf_counter() - t0
    return {"seed": int(seed), "draws": int(draws), "indices": indices, "schemes": schemes,
            "n_jobs": n_jobs, "settings": settings, "runs": runs,
            "summary": summarise(runs, schemes), "wall_s": wall}


def summarise(runs: Sequence[dict], schemes: Sequence[str] | None = None) -> dict:
    """Counts per scheme and in total (``{"per_scheme": {...}, "total": {...}}``)."""
    schemes = list(schemes) if schemes is not None else list(dict.fromkeys(r["scheme"] for r in runs))

    def count(rs):
        walls = [r["wall_s"] for r in rs if r["status"] != "no-initial-path"]
        return {
            "runs": len(rs),
            "completed": sum(r["feasible"] is not None for r in rs),
            "no_initial_path": sum(r["status"] == "no-initial-path" for r in rs),
            "infeasible": sum(r["feasible"] is False for r in rs),
            "crashes": sum(r["status"] == "crash" for r in rs),
            "falls": sum(r["falls"] > 0 for r in rs),
            "infeasible_start": sum(r["start_feasible"] is False for r in rs),
            "with_fallback": sum(bool(r["fallbacks"]) for r in rs),
            "fallback_attempts": dict(sum((Counter(r["fallbacks"]) for r in rs), Counter())),
            "block_exceptions": sum(len(r["block_exceptions"]) for r in rs),
            "with_warnings": sum(any(not w.startswith(_EXPECTED_WARNINGS) for w in r["warnings"])
                                 for r in rs),
            "warnings": dict(sum((Counter({w: 1 for w in r["warnings"]}) for r in rs), Counter())),
            "wall_median_s": float(np.median(walls)) if walls else 0.0,
            "wall_max_s": float(np.max(walls)) if walls else 0.0,
            "wall_sum_s": float(np.sum([r["wall_s"] for r in rs])),
        }

    per = {s: count([r for r in runs if r["scheme"] == s]) for s in schemes}
    return {"per_scheme": per, "total": count(list(runs))}


#: Warnings that accepted input gives by design; the "warned" column leaves them out.
_EXPECTED_WARNINGS = ("UsersOutsideRingWarning",)

_COLUMNS = (("runs", "runs"), ("completed", "done"), ("no_initial_path", "no path"),
            ("infeasible", "infeasible"), ("crashes", "crashes"), ("falls", "falls"),
            ("with_fallback", "fallback"), ("block_exceptions", "block exc"),
            ("with_warnings", "warned"), ("wall_median_s", "median s"), ("wall_max_s", "max s"))


def format_summary(result: dict, problems: int = 20) -> str:
    """The summary table, a list of the runs that went wrong, and the verdict line."""
    summ = result["summary"]
    rows = [("scheme", *[h for _, h in _COLUMNS])]
    for name, c in [*summ["per_scheme"].items(), ("all", summ["total"])]:
        rows.append((name, *[f"{c[k]:.1f}" if k.startswith("wall") else str(c[k])
                             for k, _ in _COLUMNS]))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.rjust(w) if i else cell.ljust(w) for i, (cell, w)
                       in enumerate(zip(row, widths))) for row in rows]
    lines.insert(1, "-" * len(lines[0]))
    lines.insert(-1, "-" * len(lines[0]))
    tot = summ["total"]
    if tot["fallback_attempts"]:
        lines.append("solver fallbacks used: " + ", ".join(
            f"{a} x{n}" for a, n in sorted(tot["fallback_attempts"].items())))
    for w, n in sorted(tot["warnings"].items(), key=lambda wn: -wn[1]):
        tag = " (expected: accepted input)" if w.startswith(_EXPECTED_WARNINGS) else ""
        lines.append(f"warning in {n} run(s){tag}: {w[:110]}")
    if tot["infeasible_start"]:
        lines.append(f"{tot['infeasible_start']} run(s) started from an initial design that "
                     "fails C1-C14 (see 'start_failed' in --json)")
    bad = [r for r in result["runs"] if r["status"] not in ("ok",)]
    shown = [r for r in bad if r["status"] != "no-initial-path"][:problems]
    no_path = [r for r in bad if r["status"] == "no-initial-path"]
    if no_path:
        lines.append(f"{len(no_path)} run(s) ended without a usable initial design (NoCyclicPathError or InfeasibleStartError, "
                     f"recorded), e.g. draw {no_path[0]['draw']}: {no_path[0]['reason'][:160]}")
    by_index = {st["index"]: st for st in result["settings"]}
    for r in shown:
        lines.append(f"  draw {r['draw']} {r['scheme']}: {r['status']}: {r['reason'][:200]}")
        lines.append(f"    reproduce: {setting_command(by_index[r['draw']], r['scheme'])}")
    lines.append(
        f"{len(result['indices'])} draw(s) x {len(result['schemes'])} scheme(s) = "
        f"{tot['runs']} runs, seed {result['seed']}: {tot['infeasible']} infeasible / "
        f"{tot['crashes']} crashes / {tot['falls']} falls; {tot['no_initial_path']} without an "
        f"initial path; wall {result['wall_s']:.1f} s")
    return "\n".join(lines)
