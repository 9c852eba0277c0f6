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

from ..power import lowest_flight_power
from . import results as rs
from .style import (LABELS, legend_below, legend_handles, mark_mode, new_figure,
                    plot_geometry, scheme_line)
from .tables import (convergence_series, iteration_series, power_series, speed_power_series,
                     sweep_series)

__all__ = ["figure_2", "figure_3", "figure_4", "figure_5", "figure_6", "figure_7", "figure_8",
           "figure_9", "figure_10", "FIGURE_FUNCTIONS"]


def _integer_ticks(*axes) -> None:
    from matplotlib.ticker import MaxNLocator
    for ax in axes:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)


def figure_2(entries, fig=None, mode=None):
    """Fig. 2: exact MSEE (Mbit/J) against the iteration index, one curve per scheme."""
    fig, (ax,) = new_figure(fig)
    for s, h in convergence_series(entries).items():
        scheme_line(ax, s, np.arange(len(h)), h, markevery=1)
    _integer_ticks(ax)
    ax.set_xlabel("iteration")
    ax.set_ylabel("MSEE (Mbit/J)")
    ax.set_title("Convergence of the MSEE schemes")
    ax.legend(fontsize=8, loc="lower right")
    mark_mode(fig, mode)
    return fig


def figure_3(entries, fig=None, mode=None):
    """Fig. 3: the trajectories of every scheme, one panel per mission time T."""
    Ts = sorted({labels["T"] for labels, _ in entries})
    ncols = 1 if len(Ts) <= 1 else 2  # two panels a row: legible at the book's column width
    nrows = max(1, math.ceil(len(Ts) / ncols))
    fig, axes = new_figure(fig, nrows, ncols, figsize=(3.7 * ncols, 3.7 * nrows), squeeze=False)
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
        ax.set_title(f"T = {T:g} s ({path} start)", fontsize=10)
        ax.tick_params(labelsize=8)
        if i % ncols:
            ax.set_ylabel("")
    mark_mode(fig, mode)
    fig.tight_layout()
    spare = list(axes)[len(Ts):]
    for ax in spare:
        ax.set_axis_off()
    if spare:  # the legend goes into the empty panel
        seen = legend_handles(axes[:len(Ts)])
        spare[0].legend(list(seen.values()), list(seen), loc="center", fontsize=8,
                        frameon=False)
    else:
        legend_below(fig, axes[:len(Ts)], ncol=3)
    return fig


def figure_4(entries, fig=None, mode=None):
    """Fig. 4: MASR (bps/Hz) and AFPC (W) against the iteration index.

    Iteration 0 is the start (the initial design's figures)."""
    fig, (ax1, ax2) = new_figure(fig, 1, 2, figsize=(8.5, 3.8))
    series = iteration_series(entries)
    for s, (it, masr, afpc) in series.items():
        scheme_line(ax1, s, it, masr)
        scheme_line(ax2, s, it, afpc)
    start = rs.by_scheme(entries).get("initial")
    if start and series:
        ax2.axhline(rs.param(start[0][1], "P_lim"), color="gray", lw=0.8, ls=":",
                    label="$P_{lim}$")
    ax1.set(xlabel="iteration", ylabel="MASR (bps/Hz)", title="Minimum ASR")
    ax2.set(xlabel="iteration", ylabel="AFPC (W)", title="Average flight power")
    _integer_ticks(ax1, ax2)
    mark_mode(fig, mode)
    fig.tight_layout()
    legend_below(fig, (ax1, ax2), ncol=6)
    return fig


def figure_5(entries, fig=None, mode=None):
    """Fig. 5: speed ||v[n]|| (m/s) and flight power P_f[n] (W) against time."""
    fig, (ax1, ax2) = new_figure(fig, 2, 1, figsize=(7, 6.0), sharex=True)
    for s, (t, speed, pf) in speed_power_series(entries).items():
        scheme_line(ax1, s, t, speed)
        scheme_line(ax2, s, t, pf)
    ax1.set(ylabel="speed (m/s)", title="Velocity and instantaneous flight power")
    ax2.set(xlabel="time (s)", ylabel="flight power (W)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    mark_mode(fig, mode)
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
    ax2.tick_params(labelsize=7, colors="tab:green")
    ax2.set_ylabel("UE", color="tab:green", fontsize=8)
    return ax2


def figure_6(entries, fig=None, mode=None):
    """Fig. 6: p_k of the scheduled user, p_u, p_b (W) and the schedule against time.

    One panel per scheme; the scheduled user (1..K, 0 = nobody) is a step
    curve on the right axis."""
    series = power_series(entries)
    names = list(series)
    ncols = min(2, max(1, len(names)))
    nrows = int(math.ceil(len(names) / ncols))
    fig, axes = new_figure(fig, nrows, ncols, figsize=(4.4 * ncols, 2.7 * nrows), sharex=True,
                           squeeze=False)
    groups = rs.by_scheme(entries)
    handles = []
    for ax, s in zip(axes, names):
        t, user, pk_s, pu, pb = series[s]
        ax.plot(t, pk_s, color="tab:red", label="$p_k$ (scheduled UE)")
        ax.plot(t, pu, color="tab:blue", label="$p_u$ (relay)")
        ax.plot(t, pb, color="k", ls="--", label="$p_b$ (jamming)")
        ax.set_title(LABELS.get(s, s), fontsize=10)
        ax.set_ylabel("power (W)", fontsize=8)
        if ax in axes[-ncols:]:
            ax.set_xlabel("time (s)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax2 = _schedule_axis(ax, t, user, int(rs.param(groups[s][0][1], "K")))
        if ax is axes[0]:
            handles = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    for ax in axes[len(names):]:
        ax.set_visible(False)
    mark_mode(fig, mode)
    fig.tight_layout()
    if names:
        fig.legend(handles, [h.get_label() for h in handles], loc="upper center", ncol=2,
                   fontsize=8, bbox_to_anchor=(0.5, 0.0), frameon=False)
    return fig


def _sweep_figure(entries, name, xlabel, ylabel, title, fig, mode, logx=False):
    fig, (ax,) = new_figure(fig, figsize=(6.4, 4.0))
    series = sweep_series(entries, name)
    for s, pts in series.items():
        scheme_line(ax, s, [x for x, _, _ in pts], [y for _, y, _ in pts], markevery=1)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    if logx:
        from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter
        ax.set_xscale("log", base=2)
        ax.xaxis.set_major_locator(FixedLocator(sorted({x for pts in series.values()
                                                          for x, _, _ in pts})))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(alpha=0.3)
    mark_mode(fig, mode)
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
    """Fig. 10: AFPCR = AFPC / P_lim against the flight power limit P_lim (W)."""
    fig = _sweep_figure(entries, "fig10", "flight power limit $P_{lim}$ (W)",
                        "AFPCR = AFPC / $P_{lim}$", "Average flight power ratio", fig, mode)
    if entries:
        ax = fig.axes[0]
        lims = np.array(sorted({lab["P_lim"] for lab, _ in entries}), dtype=float)
        floor = lowest_flight_power(rs.params(entries[0][1]))
        ax.plot(lims, floor / lims, color="k", lw=0.8, ls=":", zorder=0)
        ax.axhline(1.0, color="k", lw=0.8, zorder=0)
        ax.annotate("budget used up (AFPCR = 1)", (lims[-1], 1.0), fontsize=7, ha="right",
                    va="bottom")
        ax.annotate(f"least any path can fly: {floor:.1f} W / $P_{{lim}}$",
                    (lims[-1], floor / lims[-1]), fontsize=7, ha="right", va="top")
    return fig


FIGURE_FUNCTIONS = {"fig2": figure_2, "fig3": figure_3, "fig4": figure_4, "fig5": figure_5,
                    "fig6": figure_6, "fig7": figure_7, "fig8": figure_8, "fig9": figure_9,
                    "fig10": figure_10}
