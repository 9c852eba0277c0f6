"""The numbers Section IV quotes, from our runs: the Monte Carlo table and the summary."""
from __future__ import annotations

import math

import numpy as np

from . import results as rs
from .experiments import PAPER_VALUES
from .tables import write_csv

__all__ = ["montecarlo_rows", "montecarlo_table", "summary_numbers", "gain_pct"]

DROP_COLUMNS = ["seed", "scheme", "msee_mbit_per_joule", "gain_pct_over_initial", "feasible",
                "iterations", "afpc_w", "wall_s"]


def gain_pct(r: dict, init: dict | None):
    """MSEE gain (%) of run ``r`` over the initial design's run ``init`` (None without one)."""
    if init is None or rs.msee(init) <= 0:
        return None
    return 100.0 * (rs.msee(r) / rs.msee(init) - 1.0)


def montecarlo_rows(entries) -> tuple:
    """``(per_drop, rows)``: one tuple per drop and scheme (:data:`DROP_COLUMNS`), and
    one dict per scheme with the mean and std over the drops of its MSEE and gain."""
    by_seed: dict = {}
    for lab, r in entries:
        by_seed.setdefault(lab["seed"], {})[lab["scheme"]] = r
    per_drop, rows = [], []
    for seed in sorted(by_seed):
        init = by_seed[seed].get("initial")
        for s in rs.order(by_seed[seed]):
            r = by_seed[seed][s]
            gain = gain_pct(r, init)
            per_drop.append((seed, s, rs.msee(r), math.nan if gain is None else gain,
                             rs.feasible(r), rs.iterations(r), rs.afpc(r), rs.wall_s(r)))
    for s in rs.order({row[1] for row in per_drop}):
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
    return per_drop, rows


def montecarlo_table(entries, csv_path=None, mode=None, drops_csv_path=None) -> list:
    """Mean and std over the seeded drops of each scheme's MSEE and its gain (%)
    over the initial design of the same drop.  Returns the rows as dicts; writes
    them to ``csv_path`` and the per-drop rows to ``drops_csv_path`` when given."""
    per_drop, rows = montecarlo_rows(entries)
    header = list(rows[0]) if rows else ["scheme"]
    write_csv(csv_path, header, ([row[h] for h in header] for row in rows), mode)
    write_csv(drops_csv_path, DROP_COLUMNS, per_drop, mode)
    return rows


def summary_numbers(results: dict, mode: str) -> dict:
    """The numbers Section IV quotes, from our runs (``results``: figure -> entries)."""
    default = {lab["scheme"]: r for lab, r in results.get("fig4", [])}
    out: dict = {"mode": mode}
    init = default.get("initial")
    schemes = {}
    for s in rs.order(default):
        r = default[s]
        schemes[s] = {"msee_mbit_per_joule": rs.msee(r), "masr_bps_per_hz": rs.masr(r),
                      "afpc_w": rs.afpc(r), "iterations": rs.iterations(r),
                      "feasible": rs.feasible(r), "wall_s": rs.wall_s(r),
                      "gain_pct_over_initial": gain_pct(r, init)}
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
    out["msee_mi_minus_initial_mbit_per_joule"] = {
        f"{pa:g}": rs.msee(d["msee-mi"]) - rs.msee(d["initial"])
        for pa, d in sorted(f9.items()) if "msee-mi" in d and "initial" in d}
    out["paper"] = PAPER_VALUES
    return out
