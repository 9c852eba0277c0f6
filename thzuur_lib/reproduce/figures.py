"""Figs. 2 to 10 of Section IV: pure functions from runs to a matplotlib Figure.

Each ``figure_N(entries, fig=None, mode=None)`` takes the entries of
:func:`~thzuur_lib.reproduce.experiments.figure_runs` with their runs
(``[(labels, run), ...]``), reads them through
:mod:`~thzuur_lib.reproduce.results` and the series of
:mod:`~thzuur_lib.reproduce.tables`, and returns a pyplot-free
:class:`~matplotlib.figure.Figure` (drawn into ``fig`` when given).  Nothing
is written: the CSV files come from :func:`~thzuur_lib.reproduce.tables.figure_table`
and the PNGs from :func:`~thzuur_lib.reproduce.pipeline.reproduce`.
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import user_positions
from ..initial import initial_design
from ..power import lowest_flight_power
from .explain import serving_distance
from . import results as rs
from .style import (LABELS, MARKER, STYLE, legend_below, legend_handles, legible, mark_mode,
                    new_figure, plot_geometry, scheme_line)
from .tables import (convergence_series, iteration_series, power_series, speed_power_series,
                     sweep_series)

__all__ = ["drop_figure", "figure_2", "figure_3", "figure_4", "figure_5", "figure_6", "figure_7", "figure_8",
           "figure_9", "figure_10", "FIGURE_FUNCTIONS"]


def _integer_ticks(*axes) -> None:
    from matplotlib.ticker import MaxNLocator
    for ax in axes:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)


def drop_figure(params, drops=("paper",), fig=None):
    """The initial design on each drop of ``drops`` (``"paper"`` or seeds), one top view each.

    The initial path is drawn in the colour of the user it serves in each slot, and each
    user in its colour with its mean distance to the relay while served
    (:func:`~thzuur_lib.reproduce.explain.serving_distance`, m).
    """
    fig, axes = new_figure(fig, 1, len(drops), figsize=(3.2 * len(drops), 3.7), squeeze=False)
    design = initial_design(params)
    q, served = design.q, np.asarray(design.zeta).argmax(axis=1)
    on = np.asarray(design.zeta).max(axis=1) > 0.5
    for ax, drop in zip(axes, drops):
        ue = user_positions(params, drop=drop)
        plot_geometry(ax, params, ue, None, annotate=False)
        ax.get_legend().remove()
        dist = serving_distance(design, ue)
        for k in range(len(ue)):
            mine = on & (served == k)
            ax.plot(q[mine, 0], q[mine, 1], ".", color=f"C{k}", ms=4)
            ax.plot(*ue[k], "o", color=f"C{k}", ms=9, mec="k", label=f"UE{k + 1}")
        worst = int(np.nanargmax(dist))
        out = ue[worst] / max(np.linalg.norm(ue[worst]), 1e-9)
        ax.annotate(f"UE{worst + 1}: {dist[worst]:.0f} m", ue[worst],
                    xytext=ue[worst] - 13 * out, ha="center", va="center",
                    color=f"C{worst}", arrowprops=dict(arrowstyle="-", color=f"C{worst}"))
        name = "the paper's drop" if drop == "paper" else f"drop {drop}"
        ax.set_title(name)
    for ax in axes[1:]:
        ax.set_ylabel("")
    legible(fig)
    fig.tight_layout()
    keep = {lab: h for lab, h in legend_handles(axes[:1]).items() if lab != "users"}
    fig.legend(list(keep.values()), list(keep), loc="upper center", ncol=4,
               bbox_to_anchor=(0.5, 0.0), frameon=False)
    return legible(fig)


def figure_2(entries, fig=None, mode=None):
    """Fig. 2: exact MSEE (Mbit/J) against the iteration index, one curve per scheme."""
    fig, (ax,) = new_figure(fig)
    for s, h in convergence_series(entries).items():
        scheme_line(ax, s, np.arange(len(h)), h, markevery=1)
    _integer_ticks(ax)
    ax.set_xlabel("iteration")
    ax.set_ylabel("MSEE (Mbit/J)")
    ax.set_title("Convergence of the MSEE schemes")
    ax.legend(loc="lower right")
    mark_mode(fig, mode)
    return legible(fig)


def figure_3(entries, fig=None, mode=None):
    """Fig. 3: the trajectories of every scheme, one panel per mission time T."""
    Ts = sorted({labels["T"] for labels, _ in entries})
    ncols = 1 if len(Ts) <= 1 else 2  # two panels a row: legible at the book's column width
    nrows = max(1, math.ceil(len(Ts) / ncols))
    fig, axes = new_figure(fig, nrows, ncols, figsize=(6.4 / 2 * ncols, 3.3 * nrows),
                           squeeze=False)
    for i, (ax, T) in enumerate(zip(axes, Ts)):
        items = [(lab, r) for lab, r in entries if lab["T"] == T]
        r0 = items[0][1]
        plot_geometry(ax, rs.params(r0), rs.users(r0), None, annotate=True)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        for s in rs.order([lab["scheme"] for lab, _ in items]):
            q = rs.design_array(next(r for lab, r in items if lab["scheme"] == s), "q")
            scheme_line(ax, s, q[:, 0], q[:, 1], lw=1.2, markers=False)
        path = rs.design_meta(r0).get("path", "path")
        ax.set_title(f"T = {T:g} s ({path} start)")
        if i % ncols:
            ax.set_ylabel("")
    mark_mode(fig, mode)
    legible(fig)
    fig.tight_layout()
    spare = list(axes)[len(Ts):]
    for ax in spare:
        ax.set_axis_off()
    if spare:  # the legend goes into the empty panel
        seen = legend_handles(axes[:len(Ts)])
        spare[0].legend(list(seen.values()), list(seen), loc="center", frameon=False)
    else:
        legend_below(fig, axes[:len(Ts)], ncol=2)
    return legible(fig)


def figure_4(entries, fig=None, mode=None):
    """Fig. 4: MASR (bps/Hz) and AFPC (W) against the iteration index.

    Iteration 0 is the start (the initial design's figures); the AFPC panel also draws
    P_lim and the least average flight power any path can have."""
    fig, (ax1, ax2) = new_figure(fig, 2, 1, figsize=(6.4, 6.6), sharex=True)
    series = iteration_series(entries)
    for s, (it, masr, afpc) in series.items():
        scheme_line(ax1, s, it, masr)
        scheme_line(ax2, s, it, afpc)
    start = rs.by_scheme(entries).get("initial")
    if start and series:
        ax2.axhline(rs.param(start[0][1], "P_lim"), color="gray", lw=0.8, ls=":",
                    label="$P_{lim}$")
        floor = lowest_flight_power(rs.params(start[0][1]))
        ax2.axhline(floor, color="k", lw=0.8, ls=(0, (1, 3)), zorder=0,
                    label=f"least flight power of any path ({floor:.1f} W)")
    ax1.set(ylabel="MASR (bps/Hz)", title="Minimum ASR")
    ax2.set(xlabel="iteration", ylabel="AFPC (W)", title="Average flight power")
    _integer_ticks(ax1, ax2)
    mark_mode(fig, mode)
    legible(fig)
    fig.tight_layout()
    legend_below(fig, (ax1, ax2), ncol=2)
    return fig


def figure_5(entries, fig=None, mode=None):
    """Fig. 5: speed ||v[n]|| (m/s) and flight power P_f[n] (W) against time."""
    fig, (ax1, ax2) = new_figure(fig, 2, 1, figsize=(6.4, 6.0), sharex=True)
    for s, (t, speed, pf) in speed_power_series(entries).items():
        scheme_line(ax1, s, t, speed)
        scheme_line(ax2, s, t, pf)
    ax1.set(ylabel="speed (m/s)", title="Velocity and instantaneous flight power")
    ax2.set(xlabel="time (s)", ylabel="flight power (W)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    mark_mode(fig, mode)
    legible(fig)
    fig.tight_layout()
    legend_below(fig, (ax1, ax2), ncol=3)
    return fig


def _schedule_axis(ax, t, user, K):
    """The scheduled user (1..K, 0 = nobody) as a step curve on a right axis."""
    ax2 = ax.twinx()
    ax2.step(t, user, where="mid", color="tab:green", alpha=0.6, lw=1.0,
             label="scheduled UE (right axis; 0 = none)")
    ax2.set_ylim(-0.3, K + 0.5)
    ax2.set_yticks(range(K + 1))
    ax2.tick_params(colors="tab:green")
    ax2.set_ylabel("UE", color="tab:green")
    return ax2


def figure_6(entries, fig=None, mode=None):
    """Fig. 6: p_k of the scheduled user, p_u, p_b (W) and the schedule against time.

    One panel per scheme; the scheduled user (1..K, 0 = nobody) is a step
    curve on the right axis."""
    series = power_series(entries)
    names = list(series)
    ncols = min(2, max(1, len(names)))
    nrows = int(math.ceil(len(names) / ncols))
    fig, axes = new_figure(fig, nrows, ncols, figsize=(6.4 / 2 * ncols, 2.6 * nrows),
                           sharex=True, squeeze=False)
    groups = rs.by_scheme(entries)
    handles = []
    for ax, s in zip(axes, names):
        t, user, pk_s, pu, pb = series[s]
        ax.plot(t, pk_s, color="tab:red", label="$p_k$ (scheduled UE)")
        ax.plot(t, pu, color="tab:blue", label="$p_u$ (relay)")
        ax.plot(t, pb, color="k", ls="--", label="$p_b$ (jamming)")
        ax.set_title(LABELS.get(s, s))
        if not names.index(s) % ncols:
            ax.set_ylabel("power (W)")
        if ax in axes[-ncols:]:
            ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
        ax2 = _schedule_axis(ax, t, user, int(rs.param(groups[s][0][1], "K")))
        if ax is axes[0]:
            handles = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    for ax in axes[len(names):]:
        ax.set_visible(False)
    mark_mode(fig, mode)
    legible(fig)
    fig.tight_layout()
    if names:
        fig.legend(handles, [h.get_label() for h in handles], loc="upper center", ncol=2,
                   bbox_to_anchor=(0.5, 0.0), frameon=False)
    return legible(fig)


def _sweep_axes(ax, entries, name, xlabel, ylabel, title, logx=False, dodge=0.0):
    """Draw the curves of sweep ``name`` on ``ax``; each scheme's points move ``dodge``
    (in x units) further to the right than the previous scheme's, around the true x."""
    series = sweep_series(entries, name)
    for i, (s, pts) in enumerate(series.items()):
        shift = dodge * (i - (len(series) - 1) / 2)
        scheme_line(ax, s, [x + shift for x, _, _ in pts], [y for _, y, _ in pts])
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    if logx:
        from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter
        ax.set_xscale("log", base=2)
        ax.xaxis.set_major_locator(FixedLocator(sorted({x for pts in series.values()
                                                          for x, _, _ in pts})))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(alpha=0.3)
    return series


def _sweep_figure(entries, name, xlabel, ylabel, title, fig, mode, logx=False):
    fig, (ax,) = new_figure(fig, figsize=(6.4, 4.0))
    _sweep_axes(ax, entries, name, xlabel, ylabel, title, logx=logx)
    mark_mode(fig, mode)
    legible(fig)
    fig.tight_layout()
    legend_below(fig, (ax,), ncol=3)
    return fig


def figure_7(entries, fig=None, mode=None):
    """Fig. 7: MSEE (Mbit/J) against the absorption coefficient a_f (1/m)."""
    return _sweep_figure(entries, "fig7", "molecular absorption coefficient $a_f$ (1/m)",
                         "MSEE (Mbit/J)", "Effect of THz molecular absorption", fig, mode)


def figure_8(entries, fig=None, mode=None):
    """Fig. 8: MSEE (Mbit/J) against the mission time T (s)."""
    return _sweep_figure(entries, "fig8", "mission time $T$ (s)", "MSEE (Mbit/J)",
                         "Effect of the mission time", fig, mode)


def figure_9(entries, fig=None, mode=None):
    """Fig. 9: MSEE (Mbit/J) against the average network power p_ave (W)."""
    return _sweep_figure(entries, "fig9", "average network power $p^{ave}$ (W)",
                         "MSEE (Mbit/J)", "Effect of the network transmit power", fig, mode,
                         logx=True)


def figure_10(entries, fig=None, mode=None):
    """Fig. 10: AFPCR = AFPC / P_lim against the flight power limit P_lim (W), and below it
    each scheme's AFPC above the least flight power any path can have (W, log axis).

    Each scheme's points are shifted sideways by a small step so that equal values stay
    visible; an infeasible design (C1 to C14 fail, as MASR-Seq's above P_lim) is a cross."""
    fig, (ax, ax2) = new_figure(fig, 2, 1, figsize=(6.4, 7.0), sharex=True,
                                gridspec_kw={"height_ratios": (3, 2)})
    if not entries:
        return fig
    lims = np.array(sorted({lab["P_lim"] for lab, _ in entries}), dtype=float)
    step = 0.012 * (lims[-1] - lims[0]) if len(lims) > 1 else 0.0
    series = _sweep_axes(ax, entries, "fig10", "", "AFPCR = AFPC / $P_{lim}$",
                         "Average flight power ratio", dodge=step)
    floor = lowest_flight_power(rs.params(entries[0][1]))
    ax.plot(lims, floor / lims, color="k", lw=0.8, ls=":", zorder=0,
            label=f"least any path can fly ({floor:.1f} W) / $P_{{lim}}$")
    ax.axhline(1.0, color="k", lw=0.8, zorder=0, label="budget used up (AFPCR = 1)")
    bad = False
    for i, (s, pts) in enumerate(series.items()):
        shift = step * (i - (len(series) - 1) / 2)
        xs = [x + shift for x, _, _ in pts]
        above = [rs.afpc(r) - floor for _, _, r in pts]
        color, ls = STYLE.get(s, ("k", "-"))
        if s == "initial":
            ax2.plot(xs, above, color=color, lw=5.0, alpha=0.45, zorder=1)
        else:
            scheme_line(ax2, s, xs, above)
        for (x, y, r), xx, a in zip(pts, xs, above):
            if not rs.feasible(r):
                bad = True
                for axis, yy in ((ax, y), (ax2, a)):
                    axis.plot([xx], [yy], ls="none", marker="X", ms=11, mfc="white",
                              mec=color, mew=1.6, zorder=5)
    if bad:
        ax.plot([], [], ls="none", marker="X", ms=11, mfc="white", mec="0.3", mew=1.6,
                label="infeasible design (AFPC above $P_{lim}$)")
    from matplotlib.ticker import LogFormatter
    ax2.set_yscale("log")
    ax2.yaxis.set_major_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 1)))
    ax2.set(xlabel="flight power limit $P_{lim}$ (W)",
            ylabel="AFPC $-$ least possible (W)")
    ax2.grid(alpha=0.3, which="both")
    mark_mode(fig, mode)
    legible(fig)
    fig.tight_layout()
    legend_below(fig, (ax,), ncol=2)
    return fig


FIGURE_FUNCTIONS = {"fig2": figure_2, "fig3": figure_3, "fig4": figure_4, "fig5": figure_5,
                    "fig6": figure_6, "fig7": figure_7, "fig8": figure_8, "fig9": figure_9,
                    "fig10": figure_10}
