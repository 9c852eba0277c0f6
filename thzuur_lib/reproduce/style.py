"""How Section IV's figures look: one colour, line style and marker per scheme.

Shared by the drawers of :mod:`thzuur_lib.reproduce.figures`; matplotlib is
only touched through the axes and figures passed in (no pyplot, no global
state).
"""
from __future__ import annotations

__all__ = ["LABELS", "STYLE", "MARKER", "new_figure", "mark_mode", "scheme_line",
           "legend_handles", "legend_below"]

LABELS = {"initial": "Initial", "msee-mi": "MSEE-MI", "msee-seq": "MSEE-Seq",
          "msee-ftrj": "MSEE-FTrj", "msee-fpow": "MSEE-FPow", "masr-seq": "MASR-Seq"}
STYLE = {"initial": ("0.55", "-"), "msee-mi": ("tab:blue", "-"), "msee-seq": ("tab:orange", "--"),
         "msee-ftrj": ("tab:green", "-."), "msee-fpow": ("tab:purple", "-"),
         "masr-seq": ("tab:red", "--")}
#: Markers tell apart curves that lie on top of each other (MSEE-MI and
#: MSEE-Seq; the initial design and MSEE-FTrj, which flies the initial path).
MARKER = {"initial": None, "msee-mi": "o", "msee-seq": "s", "msee-ftrj": "^",
          "msee-fpow": "v", "masr-seq": "D"}


def new_figure(fig=None, nrows=1, ncols=1, figsize=(6.4, 4.2), **kw):
    """``(fig, axes)``: ``fig`` or a new pyplot-free Figure (Agg canvas), with its panels."""
    if fig is None:
        from matplotlib.figure import Figure
        fig = Figure(figsize=figsize)
    if not fig.axes:
        fig.subplots(nrows, ncols, **kw)
    return fig, fig.axes


def mark_mode(fig, mode: str | None) -> None:
    """Write the mode (full, reduced, tiny) small in the bottom right corner."""
    if mode:
        fig.text(0.995, 0.005, f"mode: {mode}", ha="right", va="bottom", fontsize=7,
                 color="gray")


def scheme_line(ax, scheme, x, y, markers: bool = True, **kw):
    """One scheme's curve.  The initial design is a wide grey band under the
    others (MSEE-FTrj keeps its trajectory, so their curves coincide in
    Figs. 3, 5 and 10); the other schemes get a marker every few points."""
    color, ls = STYLE.get(scheme, (None, "-"))
    kw.pop("marker", None)
    if scheme == "initial":
        kw = {**kw, "lw": 5.0, "alpha": 0.45, "zorder": 1, "solid_capstyle": "round"}
        label = "Initial (grey band)"
    else:
        label = LABELS.get(scheme, scheme)
        if markers and MARKER.get(scheme):
            n = len(x)
            kw = {"marker": MARKER[scheme], "ms": 4, "markevery": max(1, n // 8),
                  "zorder": 2, **kw}
    return ax.plot(x, y, color=color, ls=ls, label=label, **kw)


def legend_handles(axes) -> dict:
    """``{label: handle}`` of every labelled artist on ``axes``, first one of each label."""
    seen: dict = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    return seen


def legend_below(fig, axes, ncol=3, **kw):
    """One legend for the whole figure, under the panels (never over a curve)."""
    seen = legend_handles(axes)
    fig.legend(list(seen.values()), list(seen), loc="upper center", ncol=ncol, fontsize=8,
               bbox_to_anchor=(0.5, 0.0), frameon=False, **kw)
