"""How Section IV's figures look: one colour, line style and marker per scheme.

Shared by the drawers of :mod:`thzuur_lib.reproduce.figures`; matplotlib is
only touched through the axes and figures passed in (no pyplot, no global
state).  :func:`plot_geometry`, the top view of the scenario, is here because
Fig. 3 draws it; the book's chapters and widgets reach it through
:mod:`thzuur_lib.presentation.plotting`.
"""
from __future__ import annotations

import numpy as np

from ..params import Params

__all__ = ["LABELS", "STYLE", "MARKER", "HOLLOW", "FONT", "new_figure", "mark_mode",
           "scheme_line", "legend_handles", "legend_below", "legible", "plot_geometry"]

LABELS = {"initial": "Initial", "msee-mi": "MSEE-MI", "msee-seq": "MSEE-Seq",
          "msee-ftrj": "MSEE-FTrj", "msee-fpow": "MSEE-FPow", "masr-seq": "MASR-Seq"}
STYLE = {"initial": ("0.55", "-"), "msee-mi": ("tab:blue", "-"), "msee-seq": ("tab:orange", "--"),
         "msee-ftrj": ("tab:green", "-."), "msee-fpow": ("tab:purple", "-"),
         "masr-seq": ("tab:red", "--")}
#: Markers tell apart curves that lie on top of each other (MSEE-MI and
#: MSEE-Seq; the initial design and MSEE-FTrj, which flies the initial path).
MARKER = {"initial": None, "msee-mi": "o", "msee-seq": "s", "msee-ftrj": "^",
          "msee-fpow": "v", "masr-seq": "D"}
#: Schemes drawn with larger hollow markers (``{scheme: (marker size, zorder)}``): a filled
#: marker of a curve underneath shows inside them.  MSEE-FTrj shares its first steps with
#: MSEE-Seq and MASR-Seq (the same blocks on the same initial path) and is drawn on top.
HOLLOW = {"msee-seq": (7.0, 2.5), "msee-ftrj": (8.5, 3.0)}
#: The smallest font size (pt) of any text in a figure: the book's column shows a figure
#: 6.4 in wide (768 px at the pipeline's 120 dpi) 672 px wide, so 11 pt is 16 px, the body text.
FONT = 11


def new_figure(fig=None, nrows=1, ncols=1, figsize=(6.4, 4.2), **kw):
    """``(fig, axes)``: ``fig`` or a new pyplot-free Figure (Agg canvas), with its panels."""
    if fig is None:
        from matplotlib.figure import Figure
        fig = Figure(figsize=figsize, dpi=120)  # the pipeline saves at 120 dpi too
    if not fig.axes:
        fig.subplots(nrows, ncols, **kw)
    return fig, fig.axes


def mark_mode(fig, mode: str | None) -> None:
    """Mark a figure of a smaller build (reduced, tiny) in its bottom right corner; the full
    build's figures carry no mark."""
    if mode and mode != "full":
        fig.text(0.995, 0.005, f"{mode} build: fewer points than the paper's", ha="right",
                 va="bottom", fontsize=FONT, color="gray")


def scheme_line(ax, scheme, x, y, markers: bool = True, **kw):
    """One scheme's curve.  The initial design is a wide grey band under the
    others (MSEE-FTrj keeps its trajectory, so their curves coincide in
    Figs. 3, 5 and 10); the other schemes get a marker at every point of a
    short curve (at most 30 points) or at about 8 points of a long one, hollow
    and larger for the schemes of :data:`HOLLOW`."""
    color, ls = STYLE.get(scheme, (None, "-"))
    kw.pop("marker", None)
    if scheme == "initial":
        kw = {**kw, "lw": 5.0, "alpha": 0.45, "zorder": 1, "solid_capstyle": "round"}
        label = "Initial (grey band)"
    else:
        label = LABELS.get(scheme, scheme)
        if markers and MARKER.get(scheme):
            n = len(x)
            ms, z = HOLLOW.get(scheme, (5.0, 2.0))
            kw = {"marker": MARKER[scheme], "ms": ms, "zorder": z,
                  "markevery": 1 if n <= 30 else max(1, n // 8), **kw}
            if scheme in HOLLOW:
                kw = {"mfc": "none", "mew": 1.4, **kw}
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
    fig.legend(list(seen.values()), list(seen), loc="upper center", ncol=ncol, fontsize=FONT,
               bbox_to_anchor=(0.5, 0.0), frameon=False, **kw)


def legible(fig, size: float = FONT):
    """Raise every text of ``fig`` (labels, ticks, titles, legends, notes) to ``size`` pt or
    more; axis labels and titles one point larger.  Returns ``fig``."""
    def up(t, at_least):
        t.set_fontsize(max(float(t.get_fontsize()), at_least))
    for ax in fig.axes:
        ax.tick_params(which="both", labelsize=size)
        for t in (ax.xaxis.label, ax.yaxis.label, ax.title):
            up(t, size + 1)
        for t in ax.texts:
            up(t, size)
        if ax.get_legend() is not None:
            for t in ax.get_legend().get_texts():
                up(t, size)
    for leg in fig.legends:
        for t in leg.get_texts():
            up(t, size)
    for t in fig.texts:
        up(t, size)
    return fig


def plot_geometry(ax, params: Params, ue: np.ndarray, q: np.ndarray | None = None, *,
                  q_label: str = "trajectory", show_region: bool = True,
                  annotate: bool = True, arrow: bool = True):
    """Draw the top view of the scenario: BS, users, annulus, region and path.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes to draw on.
    params : Params
        Supplies ``q_b``, ``q_I``, ``R1`` and ``R2`` (m).
    ue : (K, 2) array
        User positions, m.
    q : (N, 2) array, optional
        A UAV trajectory, m; drawn as a line with slot markers.
    q_label : str
        Legend entry of the trajectory.
    show_region : bool
        Shade the users' annulus ``R1 <= r <= R2`` and draw the permitted
        flying region ``r <= R2`` (C14).
    annotate : bool
        Label the users ``UE1 .. UEK``.
    arrow : bool
        Mark the direction of flight with an arrow at the start of ``q``.

    Returns
    -------
    matplotlib.axes.Axes
        The same axes, with equal aspect and a legend.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import thzuur_lib as tl
    >>> p = tl.Params()
    >>> fig, ax = plt.subplots()
    >>> _ = plot_geometry(ax, p, tl.paper_drop(p), tl.circle_path(p))
    """
    from matplotlib.patches import Circle, Wedge

    qb = np.asarray(params.q_b, dtype=float)
    qI = np.asarray(params.q_I, dtype=float)
    ue = np.asarray(ue, dtype=float)
    if show_region:
        ax.add_patch(Wedge(qb, params.R2, 0, 360, width=params.R2 - params.R1,
                           facecolor="tab:green", alpha=0.12, edgecolor="none",
                           label="users' annulus $R_1 \\leq r \\leq R_2$"))
        ax.add_patch(Circle(qb, params.R2, fill=False, ls="--", color="tab:gray",
                            label="permitted region $r \\leq R_2$ (C14)"))
        ax.add_patch(Circle(qb, params.R1, fill=False, ls=":", color="tab:green", lw=0.8))
    if q is not None:
        q = np.asarray(q, dtype=float)
        ax.plot(q[:, 0], q[:, 1], "-", color="tab:blue", lw=1.5, label=q_label)
        ax.plot(q[:, 0], q[:, 1], ".", color="tab:blue", ms=2.5)
        if arrow and len(q) > 3:
            ax.annotate("", xy=q[max(3, len(q) // 12)], xytext=q[0],
                        arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5))
    ax.plot(*qb, "ks", ms=8, label="BS $q_b$")
    ax.plot(ue[:, 0], ue[:, 1], "o", color="tab:red", ms=7, label="users")
    ax.plot(*qI, "*", color="tab:orange", ms=14, mec="k", label="start/end $q_I$")
    if annotate:
        for k, (x, y) in enumerate(ue, start=1):
            r = np.hypot(x - qb[0], y - qb[1]) or 1.0
            off = 3.5 * np.array([x - qb[0], y - qb[1]]) / r
            ax.annotate(f"UE{k}", (x, y), xytext=(x + off[0], y + off[1]),
                        ha="center", va="center", color="tab:red")
    lim = params.R2 + 6.0
    ax.set_xlim(qb[0] - lim, qb[0] + lim)
    ax.set_ylim(qb[1] - lim, qb[1] + lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, framealpha=0.9)
    return ax
