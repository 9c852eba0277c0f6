"""What each figure of Section IV plots, as numbers, and its CSV file.

The ``*_series`` functions turn a figure's entries (``[(labels, run), ...]``)
into the curves it draws; :mod:`thzuur_lib.reproduce.figures` draws them and
:func:`figure_table` lays the same numbers out as the rows of ``figN.csv``
(:func:`write_csv`), so the picture and the file cannot disagree.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from ..power import flight_power
from . import results as rs

__all__ = ["convergence_series", "iteration_series", "speed_power_series", "power_series",
           "sweep_series", "SWEEPS", "figure_table", "write_csv"]

#: Sweep figures: name -> (label key, value of a run, CSV column of x, of the value,
#: extra CSV columns and their values)
SWEEPS = {
    "fig7": ("a_f", rs.msee, "a_f_per_m", "msee_mbit_per_joule", ()),
    "fig8": ("T", rs.msee, "T_s", "msee_mbit_per_joule", ()),
    "fig9": ("p_ave", rs.msee, "p_ave_w", "msee_mbit_per_joule", ()),
    "fig10": ("P_lim", rs.afpcr, "P_lim_w", "afpcr", (("msee_mbit_per_joule", rs.msee),)),
}


def _first_runs(entries) -> dict:
    """``{scheme: its first run}`` in the paper's order of schemes."""
    groups = rs.by_scheme(entries)
    return {s: groups[s][0][1] for s in rs.order(groups)}


def convergence_series(entries) -> dict:
    """Fig. 2: ``{scheme: MSEE history}`` (Mbit/J per iteration)."""
    return {s: rs.history(r) for s, r in _first_runs(entries).items()}


def iteration_series(entries) -> dict:
    """Fig. 4: ``{scheme: (iterations, MASR, AFPC)}``; iteration 0 is the initial design."""
    groups = rs.by_scheme(entries)
    start = groups.get("initial", [(None, None)])[0][1]
    masr0, afpc0 = (rs.masr(start), rs.afpc(start)) if start is not None else (math.nan, math.nan)
    out = {}
    for s in rs.order([s for s in groups if s != "initial"]):
        r = groups[s][0][1]
        it = [0] + [int(x) for x in rs.record_series(r, "iteration")]
        out[s] = (it, [masr0] + rs.record_series(r, "masr"), [afpc0] + rs.record_series(r, "afpc"))
    return out


def speed_power_series(entries) -> dict:
    """Fig. 5: ``{scheme: (t, speed, flight power)}`` (s, m/s, W per slot)."""
    out = {}
    for s, r in _first_runs(entries).items():
        v = rs.design_array(r, "v")
        out[s] = (rs.slot_times(r), np.linalg.norm(v, axis=1),
                  np.asarray(flight_power(v, rs.params(r)), dtype=float))
    return out


def power_series(entries) -> dict:
    """Fig. 6: ``{scheme: (t, scheduled user, p_k of it, p_u, p_b)}``; user 1..K, 0 = none."""
    out = {}
    for s, r in _first_runs(entries).items():
        zeta, pk = rs.design_array(r, "zeta"), rs.design_array(r, "pk")
        on = zeta.max(axis=1) > 0.5
        k = zeta.argmax(axis=1)
        out[s] = (rs.slot_times(r), np.where(on, k + 1, 0),
                  np.where(on, pk[np.arange(len(k)), k], 0.0),
                  rs.design_array(r, "pu"), rs.design_array(r, "pb"))
    return out


def sweep_series(entries, name: str) -> dict:
    """Figs. 7 to 10: ``{scheme: [(x, value, run), ...]}`` sorted by x."""
    xname, value = SWEEPS[name][:2]
    groups = rs.by_scheme(entries)
    out = {}
    for s in rs.order(groups):
        pts = sorted(((lab[xname], r) for lab, r in groups[s]), key=lambda xr: xr[0])
        out[s] = [(x, value(r), r) for x, r in pts]
    return out


# -------------------------------------------------------------------- rows
def _rows_fig3(entries):
    rows = []
    for T in sorted({lab["T"] for lab, _ in entries}):
        items = [(lab, r) for lab, r in entries if lab["T"] == T]
        for s in rs.order([lab["scheme"] for lab, _ in items]):
            q = rs.design_array(next(r for lab, r in items if lab["scheme"] == s), "q")
            rows += [(T, s, n + 1, x, y) for n, (x, y) in enumerate(q.tolist())]
        r0 = items[0][1]
        rows += [(T, "UE", k + 1, x, y) for k, (x, y) in enumerate(rs.users(r0).tolist())]
        rows.append((T, "BS", 0, *map(float, rs.param(r0, "q_b"))))
    return ["T_s", "series", "n", "x_m", "y_m"], rows


def _rows_sweep(entries, name):
    _, _, xcol, ycol, extra = SWEEPS[name]
    rows = [(x, s, y, rs.feasible(r), rs.iterations(r), rs.afpc(r), *(f(r) for _, f in extra))
            for s, pts in sweep_series(entries, name).items() for x, y, r in pts]
    return [xcol, "scheme", ycol, "feasible", "iterations", "afpc_w",
            *(c for c, _ in extra)], rows


def figure_table(name: str, entries) -> tuple:
    """``(header, rows)`` of the plotted data of figure ``name`` (``"fig2"`` .. ``"fig10"``)."""
    if name == "fig2":
        return ["scheme", "iteration", "msee_mbit_per_joule"], [
            (s, i, v) for s, h in convergence_series(entries).items() for i, v in enumerate(h)]
    if name == "fig3":
        return _rows_fig3(entries)
    if name == "fig4":
        return ["scheme", "iteration", "masr_bps_per_hz", "afpc_w"], [
            (s, *row) for s, cols in iteration_series(entries).items() for row in zip(*cols)]
    if name == "fig5":
        return ["scheme", "n", "t_s", "speed_mps", "flight_power_w"], [
            (s, n + 1, *row) for s, cols in speed_power_series(entries).items()
            for n, row in enumerate(zip(*cols))]
    if name == "fig6":
        return ["scheme", "n", "t_s", "scheduled_ue", "pk_scheduled_w", "pu_w", "pb_w"], [
            (s, n + 1, t, int(u), a, b, c) for s, cols in power_series(entries).items()
            for n, (t, u, a, b, c) in enumerate(zip(*cols))]
    if name in SWEEPS:
        return _rows_sweep(entries, name)
    raise ValueError(f"unknown figure {name!r}")


def _fmt(x):
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return repr(float(x)) if math.isfinite(x) else str(float(x))
    return x


def write_csv(path, header: Sequence[str], rows: Iterable[Sequence], mode: str | None) -> None:
    """Write ``rows`` under ``header`` to ``path``, each row led by the mode (nothing if no path)."""
    if path is None:
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["mode", *header])
        for row in rows:
            w.writerow([mode or "", *[_fmt(x) for x in row]])
