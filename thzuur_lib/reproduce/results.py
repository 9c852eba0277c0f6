"""Reading runs: small accessors over the dicts that the run cache returns.

A run is ``RunResult.to_json()`` plus the cache's fields (``drop``,
``cache_key``, ...).  The figures, the claims, the summary and the widgets
read runs only through these functions, so the JSON layout is named in one
place.  ``entries`` are ``[(labels, run), ...]`` as :func:`figure_runs`
pairs them; ``results`` maps a figure name to its entries.
"""
from __future__ import annotations

import numpy as np

from ..design import Design
from ..params import Params
from .experiments import ALL_SCHEMES

__all__ = ["msee", "masr", "afpc", "afpcr", "feasible", "failed", "DROPPED_BY_DESIGN", "wall_s", "history", "iterations",
           "records", "record_series", "params", "param", "users", "design", "design_array",
           "design_meta", "speeds", "slot_times", "by_scheme", "order", "default_setup",
           "sweep", "aligned", "RunView"]


# ------------------------------------------------------------------ one run
def msee(r: dict) -> float:
    """MSEE of the returned design, Mbit/J."""
    return float(r["msee_mbit_per_joule"])


def masr(r: dict) -> float:
    """MASR of the returned design, bps/Hz."""
    return float(r["masr_bps_per_hz"])


def afpc(r: dict) -> float:
    """AFPC of the returned design, W."""
    return float(r["afpc_w"])


def param(r: dict, name: str):
    """One parameter of the run (``"dt"``, ``"P_lim"``, ...), without building a Params."""
    return r["params"][name]


def afpcr(r: dict) -> float:
    """AFPC / P_lim (Fig. 10), dimensionless."""
    return afpc(r) / float(param(r, "P_lim"))


def feasible(r: dict) -> bool:
    """Whether the returned design passes C1 to C14."""
    return bool(r["feasible"])


#: Constraints a scheme leaves out by design: MASR-Seq, the paper's third
#: benchmark, maximises the MASR without the flight-power limit C9.
DROPPED_BY_DESIGN = {"masr-seq": ("C9",)}


def failed(r: dict, dropped: bool = False) -> dict:
    """The constraints the returned design fails, ``{name: (violation, unit)}``.

    Those the scheme leaves out by design (:data:`DROPPED_BY_DESIGN`) are
    left out, or, with ``dropped=True``, are the only ones returned.
    """
    out = {}
    mine = DROPPED_BY_DESIGN.get(r["scheme"], ())
    for name, c in r.get("violations", {}).items():
        if not c["holds"] and (name in mine) == dropped:
            out[name] = (float(c["violation"]), c.get("unit", ""))
    return out


def wall_s(r: dict) -> float:
    """Wall time of the run, s."""
    return float(r["wall_s"])


def history(r: dict) -> list:
    """Exact MSEE after each iteration, the start first, Mbit/J."""
    return [float(x) for x in r.get("msee_history", [])]


def iterations(r: dict) -> int:
    """Number of iterations (0 for the initial design)."""
    return max(len(r.get("msee_history", [])) - 1, 0)


def records(r: dict) -> list:
    """The drivers' per-iteration records (dicts)."""
    return list(r.get("records", []))


def record_series(r: dict, key: str) -> list:
    """One field of every record (``"masr"``, ``"afpc"``, ``"iteration"``) as floats."""
    return [float(rec[key]) for rec in r.get("records", [])]


def params(r: dict) -> Params:
    """The run's :class:`Params`."""
    return Params.from_dict(r["params"])


def users(r: dict) -> np.ndarray:
    """The users' coordinates ``(K, 2)``, m."""
    return np.asarray(r["ue"], dtype=float)


def design(r: dict) -> Design:
    """The returned :class:`Design`."""
    return Design.from_dict(r["design"])


def design_array(r: dict, name: str) -> np.ndarray:
    """One field of the returned design (``q``, ``v``, ``zeta``, ``pk``, ``pu``, ``pb``)."""
    return np.asarray(r["design"][name], dtype=float)


def design_meta(r: dict) -> dict:
    """What the design says of itself (``path``, ``T_min_circle_s``, ...)."""
    return dict(r.get("design_meta", {}))


def speeds(r: dict) -> np.ndarray:
    """||v[n]||, shape ``(N,)``, m/s."""
    return np.linalg.norm(design_array(r, "v"), axis=1)


def slot_times(r: dict) -> np.ndarray:
    """Start time of each slot (:meth:`Params.slot_times`), s."""
    return params(r).slot_times()


class RunView:
    """A run dict read through the accessors above, as attributes (for the widgets).

    ``RunView(r).msee`` is ``msee(r)``; ``.run`` is the dict itself.
    """

    def __init__(self, run: dict):
        self.run = run
        self.scheme = run["scheme"]
        self.params = params(run)
        self.ue = users(run)
        self.design = design(run)
        self.msee = msee(run)
        self.msee_history = history(run)
        self.records = records(run)
        self.feasible = feasible(run)
        self.failed = [k for k, v in run.get("violations", {}).items() if not v["holds"]]
        self.wall_s = wall_s(run)
        self.cache_hit = bool(run.get("cache_hit"))

    def __repr__(self) -> str:
        return f"<RunView {self.scheme}: MSEE {self.msee:.3f} Mbit/J>"


# ------------------------------------------------------------ many runs
def by_scheme(entries) -> dict:
    """``{scheme: [(labels, run), ...]}`` of a figure's entries."""
    out: dict = {}
    for labels, r in entries:
        out.setdefault(labels["scheme"], []).append((labels, r))
    return out


def order(schemes) -> list:
    """``schemes`` in the paper's order (initial, MSEE-MI, ...), unknown ones last."""
    return [s for s in ALL_SCHEMES if s in schemes] + [s for s in schemes if s not in ALL_SCHEMES]


def default_setup(results: dict) -> dict:
    """``{scheme: run}`` of the default setup (Figs. 2, 4, 5 and 6 share it)."""
    out: dict = {}
    for fig in ("fig2", "fig4", "fig5", "fig6"):
        for lab, r in results.get(fig, []):
            out.setdefault(lab["scheme"], r)
    return out


def sweep(results: dict, fig: str, x: str) -> dict:
    """``{scheme: [(x, run), ...]}`` of a sweep figure, sorted by x."""
    out: dict = {}
    for lab, r in results.get(fig, []):
        out.setdefault(lab["scheme"], []).append((float(lab[x]), r))
    return {s: sorted(v, key=lambda t: t[0]) for s, v in out.items()}


def aligned(sw: dict, schemes=None) -> tuple:
    """The sweep points that every one of ``schemes`` has, and each scheme's runs at them.

    A check that compares schemes point by point reads them here, so that a
    sweep in which some run is missing (a trimmed result set, a run left
    out) compares runs at the same x, never the i-th run of each curve.

    Parameters
    ----------
    sw : dict
        ``{scheme: [(x, run), ...]}`` as :func:`sweep` returns it.
    schemes : sequence of str, optional
        The schemes to align; all of ``sw`` by default.

    Returns
    -------
    xs : list of float
        The common x values, ascending (empty when there is none).
    runs : dict
        ``{scheme: [run at each of xs]}``.
    """
    schemes = list(sw) if schemes is None else list(schemes)
    at = {s: dict(sw[s]) for s in schemes}
    xs = sorted(set.intersection(*(set(m) for m in at.values()))) if at else []
    return xs, {s: [at[s][x] for x in xs] for s in schemes}
