"""Conceptual diagrams of the book: the scenario, a slot's two phases, the block loop.

Each drawer is a pure function that returns a new :class:`matplotlib.figure.Figure`
(no pyplot, no global state); it computes no model quantity but places
what the parameters and the numbers it is given say.  The elements that a
reader (and a test) looks for carry a ``gid``:

* :func:`scenario_figure`: ``"users"``, ``"served-user"``, ``"bs"``, ``"uav"``,
  ``"path"``, ``"ring-R1"``, ``"ring-R2"``, ``"height"``, and the links
  ``"link-phase1"`` (user to UAV), ``"link-jam"`` (BS to UAV) and
  ``"link-phase2"`` (UAV to BS);
* :func:`slot_timeline_figure`: ``"tx-user"``, ``"tx-jam"``, ``"tx-relay"``,
  ``"rx-relay"``, ``"rx-bs"`` and the same three links;
* :func:`block_loop_figure`: ``"seq-P1"`` .. ``"seq-P4"``, ``"seq-accept-1"``
  .. ``"seq-accept-4"``, ``"mi-P1"`` .. ``"mi-P4"``, ``"mi-accept-1"`` ..
  ``"mi-accept-4"``, ``"mi-current"``, ``"mi-best"``, ``"seq-loop"``,
  ``"mi-loop"``.

The figures are sized for the book's text column (:data:`COLUMN_IN` wide at
matplotlib's 100 dpi: 660 px, 680 px with the inline backend's padding; a
figure's image is shown at most 672 px wide at a 1280 px page) with text of
:data:`TEXT_PT` points, so that their text is no smaller than the body text
(16 px).  :data:`BOOK_RC` holds the same sizes for a chapter's own
plots (``plt.rcParams.update(BOOK_RC)``).
"""
from __future__ import annotations

import io

import numpy as np
from matplotlib.figure import Figure

from ..params import Params

__all__ = ["COLUMN_IN", "TEXT_PT", "BOOK_RC", "Diagram", "project", "scenario_figure",
           "slot_timeline_figure", "block_loop_figure", "find"]

#: Width of a figure that fills the book's text column, inches (at 100 dpi).
COLUMN_IN = 6.6
#: Smallest text size in the diagrams, points (16.7 px at 100 dpi: the body text is 16 px).
TEXT_PT = 12.0
#: matplotlib settings for a chapter's own plots at the column's width.
BOOK_RC = {"font.size": TEXT_PT, "axes.titlesize": TEXT_PT, "axes.labelsize": TEXT_PT,
           "xtick.labelsize": TEXT_PT, "ytick.labelsize": TEXT_PT,
           "legend.fontsize": TEXT_PT, "figure.titlesize": TEXT_PT + 1,
           "figure.figsize": (COLUMN_IN, 4.2), "figure.dpi": 100}

_BLUE, _RED, _GREEN, _GREY = "tab:blue", "tab:red", "tab:green", "0.45"
_GATE = "#fde9a9"


class Diagram(Figure):
    """A :class:`~matplotlib.figure.Figure` that shows itself as a PNG in Jupyter.

    The drawers build their figures without pyplot, and IPython's inline
    backend only renders the figures pyplot knows; ``_repr_png_`` lets a
    notebook cell that ends with a diagram (or ``glue`` of one) show it.
    """

    def _repr_png_(self) -> bytes:
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=self.dpi, bbox_inches="tight", pad_inches=0.02)
        return buf.getvalue()


def _figure(width_in: float, height_in: float) -> Diagram:
    return Diagram(figsize=(width_in, height_in), dpi=100)


def find(fig, gid: str):
    """Every artist of ``fig`` whose ``gid`` is ``gid`` (the figure and all its axes).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    gid : str

    Returns
    -------
    list of matplotlib.artist.Artist
    """
    return fig.findobj(lambda a: a.get_gid() == gid)


# ------------------------------------------------------------------ scenario
def project(xy, z=0.0, elev: float = 28.0, azim: float = -20.0) -> np.ndarray:
    """Oblique view of ground coordinates: ``(x, y)`` at height ``z`` to the drawing plane.

    The ground plane is turned by ``azim`` degrees about the vertical, then
    seen from an elevation of ``elev`` degrees: a point moves up on the page
    by ``y' sin(elev) + z cos(elev)``.

    Parameters
    ----------
    xy : (..., 2) array
        Horizontal coordinates, m.
    z : float or (...,) array
        Height above the ground, m.
    elev, azim : float
        Viewing elevation and azimuth, degrees.

    Returns
    -------
    (..., 2) array
        Drawing coordinates, m (equal scale on both axes).

    Examples
    --------
    >>> project([0.0, 0.0], 10.0, elev=30.0, azim=0.0).round(3).tolist()
    [0.0, 8.66]
    """
    xy = np.asarray(xy, dtype=float)
    a, e = np.radians(azim), np.radians(elev)
    x = xy[..., 0] * np.cos(a) - xy[..., 1] * np.sin(a)
    y = xy[..., 0] * np.sin(a) + xy[..., 1] * np.cos(a)
    return np.stack([x, y * np.sin(e) + np.asarray(z, dtype=float) * np.cos(e)], axis=-1)


def _ring(center, r, z, elev, azim, n=240):
    t = np.linspace(0.0, 2.0 * np.pi, n)
    pts = np.asarray(center, dtype=float) + r * np.column_stack([np.cos(t), np.sin(t)])
    return project(pts, z, elev, azim)


def scenario_figure(params: Params, ue, q=None, zeta=None, slot: int | None = None, *,
                    elev: float = 28.0, azim: float = -20.0, symbols: bool = False,
                    width_in: float = COLUMN_IN):
    """The scenario in an oblique view: ring of users, BS, UAV at height H, the links.

    The users stand on the ground in the annulus ``R1 <= r <= R2`` around
    the BS; the UAV flies at height ``H`` (on the path ``q`` if given).  At
    the slot drawn, the scheduled user sends to the UAV (phase 1) while the
    BS jams the UAV; the UAV then forwards to the BS (phase 2), which
    removes its own jamming.  Everything is drawn to scale in metres.

    Parameters
    ----------
    params : Params
        Supplies ``q_b``, ``q_I``, ``R1``, ``R2``, ``H`` (m).
    ue : (K, 2) array
        User positions, m.
    q : (N, 2) array, optional
        A UAV trajectory, m, drawn at height ``H``; the UAV sits at
        ``q[slot]`` (at ``q_I`` without a path).
    zeta : (N, K) array, optional
        Schedule; the user served in ``slot`` gets the phase-1 link.  Without
        it the user nearest to the UAV is drawn as served.
    slot : int, optional
        Slot drawn (0-based), default a quarter of the way through ``q``.
    elev, azim : float
        Viewing angles, degrees (see :func:`project`).
    symbols : bool
        Also write the model's symbols: ``q_b``, ``q_k``, ``q[n]`` and the
        distances ``d_ku[n]``, ``d_bu[n]`` on the links (``gid``
        ``"symbol-dku"``, ``"symbol-dbu"``).
    width_in : float
        Figure width, inches.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; the elements carry the ``gid`` listed in the module docstring.

    Examples
    --------
    >>> import thzuur_lib as tl
    >>> p = tl.Params()
    >>> d = tl.initial_design(p)
    >>> fig = scenario_figure(p, tl.paper_drop(p), d.q, d.zeta, slot=10)
    >>> len(find(fig, "link-jam"))
    1
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    ue = np.asarray(ue, dtype=float)
    qb = np.asarray(params.q_b, dtype=float)
    qI = np.asarray(params.q_I, dtype=float)
    H = float(params.H)
    view = dict(elev=elev, azim=azim)
    if q is not None:
        q = np.asarray(q, dtype=float)
        slot = len(q) // 4 if slot is None else int(slot)
        uav_xy = q[slot]
    else:
        uav_xy = qI
    if zeta is not None and slot is not None and np.asarray(zeta)[slot].max() > 0.5:
        served = int(np.argmax(np.asarray(zeta)[slot]))
    else:
        served = int(np.argmin(np.linalg.norm(ue - uav_xy, axis=1)))

    # drawing extent: the outer ring and the flight height, plus room for labels
    outer = _ring(qb, params.R2, 0.0, **view)
    top = project(qb + params.R2 * np.array([0.0, 1.0]), H, **view)[1]
    x0, x1 = outer[:, 0].min() - 7.0, outer[:, 0].max() + 7.0
    y0, y1 = outer[:, 1].min() - 3.0, max(top, outer[:, 1].max()) + 4.0
    legend_in = 1.05
    height_in = width_in * (y1 - y0) / (x1 - x0) + legend_in
    fig = _figure(width_in, height_in)
    ax = fig.add_axes([0.0, legend_in / height_in, 1.0, 1.0 - legend_in / height_in])
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.axis("off")

    # the users' annulus on the ground, and the flying region's edge (C14)
    inner = _ring(qb, params.R1, 0.0, **view)
    verts = np.vstack([outer, inner[::-1]])
    codes = ([Path.MOVETO] + [Path.LINETO] * (len(outer) - 1)
             + [Path.MOVETO] + [Path.LINETO] * (len(inner) - 1))
    ax.add_patch(PathPatch(Path(verts, codes), facecolor="tab:green", alpha=0.13,
                           edgecolor="none", zorder=0))
    ax.plot(*outer.T, "--", color=_GREY, lw=1.0, gid="ring-R2", zorder=1)
    ax.plot(*inner.T, ":", color="tab:green", lw=1.2, gid="ring-R1", zorder=1)
    # radii, drawn towards the reader
    ang = np.radians(-90.0 - azim + 35.0)
    u = np.array([np.cos(ang), np.sin(ang)])
    a_, b1_, b2_ = project(qb, 0.0, **view), project(qb + params.R1 * u, 0.0, **view), \
        project(qb + params.R2 * u, 0.0, **view)
    ax.plot([a_[0], b2_[0]], [a_[1], b2_[1]], "-", color=_GREY, lw=0.8, zorder=1)
    ax.plot(*b1_, "|", color=_GREY, ms=8)
    ax.text(b1_[0] - 0.8, b1_[1] - 0.9, f"$R_1$ = {params.R1:.0f} m", ha="right", va="top",
            fontsize=TEXT_PT)
    ax.text(b2_[0] + 0.8, b2_[1] - 0.6, f"$R_2$ = {params.R2:.0f} m", ha="left", va="top",
            fontsize=TEXT_PT)

    # the path at height H, and q_I
    if q is not None:
        path = project(q, H, **view)
        ax.plot(*path.T, "-", color=_BLUE, lw=1.2, alpha=0.55, gid="path", zorder=2)
        # the path's label: above its highest point that is not next to the UAV
        far = np.linalg.norm(path - project(uav_xy, H, **view), axis=1) > 16.0
        i_top = int(np.argmax(np.where(far, path[:, 1], -np.inf)))
        ax.text(path[i_top, 0], path[i_top, 1] + 0.5, "UAV path at height $H$", ha="center",
                va="bottom", fontsize=TEXT_PT, color=_BLUE)
    pI = project(qI, H if q is not None else 0.0, **view)
    ax.plot(*pI, "*", color="tab:orange", mec="k", ms=13, zorder=4)
    ax.text(pI[0] + 1.0, pI[1] - 0.3, "$q_I$", fontsize=TEXT_PT, ha="left", va="top")

    # BS and users on the ground
    pb = project(qb, 0.0, **view)
    ax.plot(*pb, "ks", ms=10, gid="bs", zorder=5)
    ax.text(pb[0] - 1.6, pb[1] - 0.4, "BS $q_b$" if symbols else "BS", fontsize=TEXT_PT,
            ha="right", va="top", fontweight="bold")
    pu = project(ue, 0.0, **view)
    ax.scatter(pu[:, 0], pu[:, 1], s=55, color=_RED, edgecolor="k", lw=0.6, gid="users",
               zorder=5)
    ax.scatter([pu[served, 0]], [pu[served, 1]], s=190, facecolor="none", edgecolor=_BLUE,
               lw=2.0, gid="served-user", zorder=6)
    for k, (x, y) in enumerate(pu, start=1):
        name = f"UE{k}" + (f" $q_{{{k}}}$" if symbols and k == served + 1 else "")
        ax.text(x, y - 1.2, name, fontsize=TEXT_PT, ha="center", va="top", color=_RED)

    # the UAV at height H, its drop line and the height mark
    pv = project(uav_xy, H, **view)
    pg = project(uav_xy, 0.0, **view)
    ax.plot([pg[0], pv[0]], [pg[1], pv[1]], ":", color="k", lw=1.0, zorder=3)
    ax.plot(*pg, "o", color="k", ms=2.5)
    h = ax.annotate("", xy=pv, xytext=pg, arrowprops=dict(arrowstyle="<->", color="k", lw=0.9,
                                                          shrinkA=0, shrinkB=0))
    h.set_gid("height")
    # the height's label on the drop line, on a white ground
    ax.text(pg[0], pg[1] + 0.45 * (pv[1] - pg[1]), f"$H$ = {H:.0f} m", fontsize=TEXT_PT,
            ha="center", va="center", zorder=9,
            bbox=dict(boxstyle="round,pad=0.15", facecolor="white", edgecolor="none", alpha=0.9))
    for dx, dy in ((-1, -1), (-1, 1), (1, -1), (1, 1)):  # a small quadcopter
        ax.plot([pv[0], pv[0] + 1.1 * dx], [pv[1], pv[1] + 0.55 * dy], "-", color="k", lw=1.5,
                zorder=7)
        ax.add_patch(_ellipse((pv[0] + 1.1 * dx, pv[1] + 0.55 * dy), 1.3, 0.45))
    ax.plot(*pv, "o", color="k", ms=6, gid="uav", zorder=8)
    ax.text(pv[0], pv[1] + 1.5, "UAV at $q[n]$" if symbols else "UAV: untrusted relay",
            fontsize=TEXT_PT, ha="center", va="bottom", fontweight="bold")

    # the links of the two phases
    def link(start, end, gid, color, ls, rad):
        a = ax.annotate("", xy=end, xytext=start, zorder=6,
                        arrowprops=dict(arrowstyle="-|>,head_length=0.7,head_width=0.35",
                                        color=color, lw=2.0, ls=ls, shrinkA=7, shrinkB=7,
                                        connectionstyle=f"arc3,rad={rad}"))
        a.set_gid(gid)
        return a

    link(pu[served], pv, "link-phase1", _BLUE, "-", 0.0)
    link(pb, pv, "link-jam", _RED, "--", 0.25)
    link(pv, pb, "link-phase2", _GREEN, "-", 0.25)
    if symbols:
        m1 = 0.5 * (pu[served] + pv)           # beside the link, on the side away from the BS
        t = (pv - pu[served]) / (np.linalg.norm(pv - pu[served]) or 1.0)
        nrm = np.array([-t[1], t[0]])
        nrm = nrm if nrm @ (m1 - pb) >= 0 else -nrm
        at = m1 + 1.2 * nrm
        ax.text(at[0], at[1], "$d_{ku}[n]$", fontsize=TEXT_PT, color=_BLUE, gid="symbol-dku",
                ha="left" if nrm[0] >= 0 else "right", va="bottom" if nrm[1] >= 0 else "top")
        m2 = 0.5 * (pb + pv)
        ax.text(m2[0] + 0.6, m2[1] - 1.6, "$d_{bu}[n]$", fontsize=TEXT_PT, ha="left",
                va="top", gid="symbol-dbu")

    handles = [Line2D([], [], color=_BLUE, lw=2.0),
               Line2D([], [], color=_RED, lw=2.0, ls="--"),
               Line2D([], [], color=_GREEN, lw=2.0)]
    labels = ["phase 1: the served user sends to the UAV, which may eavesdrop",
              "phase 1: the BS jams the UAV at the same time",
              "phase 2: the UAV forwards to the BS, which removes its jamming"]
    fig.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.01, 0.01), ncol=1,
               fontsize=TEXT_PT, frameon=False, handlelength=2.2, borderaxespad=0.2)
    return fig


def _ellipse(center, w, h):
    from matplotlib.patches import Ellipse
    return Ellipse(center, w, h, facecolor="0.85", edgecolor="k", lw=0.8, zorder=7)


# ------------------------------------------------------------------ timeline
def _box(ax, cx, cy, w, h, text, gid, fc, ec="k", weight="normal", fontsize=TEXT_PT,
         rounded=True):
    from matplotlib.patches import FancyBboxPatch
    style = "round,pad=0,rounding_size=0.08" if rounded else "square,pad=0"
    patch = FancyBboxPatch((cx - w / 2, cy - h / 2), w, h, boxstyle=style,
                           facecolor=fc, edgecolor=ec, lw=1.1, gid=gid, zorder=2)
    ax.add_patch(patch)
    ax.text(cx, cy, text, ha="center", va="center", fontsize=fontsize, zorder=3,
            fontweight=weight, gid=f"{gid}-text")
    return patch


def _arrow(ax, start, end, gid, color="k", ls="-", lw=1.6, rad=0.0, style="-|>"):
    a = ax.annotate("", xy=end, xytext=start, zorder=4,
                    arrowprops=dict(arrowstyle=f"{style},head_length=0.6,head_width=0.3",
                                    color=color, lw=lw, ls=ls, shrinkA=0, shrinkB=0,
                                    connectionstyle=f"arc3,rad={rad}"))
    a.set_gid(gid)
    return a


def slot_timeline_figure(params: Params, *, user: int = 1, R_b: float | None = None,
                         R_u: float | None = None, width_in: float = COLUMN_IN):
    """The two phases of one slot on a time line: who sends, who hears what.

    Phase 1 (the first half of the slot): the scheduled user sends to the
    UAV while the BS jams the UAV; the UAV hears both and could decode the
    user at the rate ``R_u``.  Phase 2 (the second half): the UAV amplifies
    and forwards what it heard to the BS, which removes its own jamming and
    decodes at ``R_b``.  Each phase takes ``dt / 2``, hence the factor 1/2
    of the secrecy rate.

    Parameters
    ----------
    params : Params
        Supplies the slot length ``dt`` (s).
    user : int
        Number of the scheduled user (1-based), for the labels.
    R_b, R_u : float, optional
        The slot's rates at the BS and at the UAV, bps/Hz; when both are
        given they are printed with the slot's secrecy rate.
    width_in : float
        Figure width, inches.

    Returns
    -------
    matplotlib.figure.Figure
        One axes whose x axis is the time within the slot, s.

    Examples
    --------
    >>> import thzuur_lib as tl
    >>> fig = slot_timeline_figure(tl.Params(), user=2, R_b=3.0, R_u=1.0)
    >>> find(fig, "rates-text")[0].get_text()
    'here: $R_b$ = 3.00, $R_u$ = 1.00, $R_{sec}$ = 1.00 bps/Hz'

    """
    dt = float(params.dt)
    half = dt / 2
    rates = R_b is not None and R_u is not None
    height_in = 5.3 if rates else 4.85
    fig = _figure(width_in, height_in)
    ax = fig.add_axes([0.0, 0.0, 1.0, 1.0])
    left = -0.36 * dt
    ax.set_xlim(left, 1.09 * dt)
    y_bottom = -1.6 if rates else -1.15
    ax.set_ylim(y_bottom, 4.95)
    ax.axis("off")

    lanes = {"others": 4.0, "user": 3.0, "uav": 2.0, "bs": 1.0}
    names = {"others": "other users", "user": f"UE{user} (served)", "uav": "UAV (relay)",
             "bs": "BS"}
    for key, y in lanes.items():
        ax.text(left + 0.01 * dt, y, names[key], ha="left", va="center", fontsize=TEXT_PT,
                fontweight="bold" if key != "others" else "normal")
        ax.plot([0.0, dt], [y, y], "-", color="0.88", lw=0.8, zorder=0)
    # phase headers and the slot's time marks
    for x0, title in ((0.0, "phase 1"), (half, "phase 2")):
        ax.text(x0 + half / 2, 4.72, f"{title}: $\\delta_t/2$ = {1e3 * half:.0f} ms",
                ha="center", va="center", fontsize=TEXT_PT, fontweight="bold")
    for x in (0.0, half, dt):
        ax.plot([x, x], [0.45, 4.5], "-", color="0.3" if x == half else "0.6",
                lw=1.4 if x == half else 0.8, zorder=1)
    ticks = ((0.0, "$t_n$"), (half, "$t_n + \\delta_t/2$"), (dt, "$t_n + \\delta_t$"))
    for x, lab in ticks:
        ax.text(x, 0.38, lab, ha="center", va="top", fontsize=TEXT_PT)

    w, h = 0.9 * half, 0.62
    c1, c2 = half / 2, half + half / 2
    for c in (c1, c2):
        ax.text(c, lanes["others"], "silent", ha="center", va="center", fontsize=TEXT_PT,
                color=_GREY)
    ax.text(c2, lanes["user"], "silent", ha="center", va="center", fontsize=TEXT_PT,
            color=_GREY)
    _box(ax, c1, lanes["user"], w, h, f"sends $s_{{{user}}}$ with $p_{{{user}}}[n]$",
         "tx-user", "#cfe2f3", rounded=False)
    _box(ax, c1, lanes["bs"], w, h, "jams with $p_b[n]$", "tx-jam", "#f4cccc", rounded=False)
    _box(ax, c1, lanes["uav"], w, h, "hears $s_{%d}$ + jamming\n+ noise" % user, "rx-relay",
         "white", ec=_GREY, rounded=False)
    _box(ax, c2, lanes["uav"], w, h, "forwards all with $p_u[n]$", "tx-relay", "#d9ead3", rounded=False)
    _box(ax, c2, lanes["bs"], w, h, "removes its jamming,\ndecodes $s_{%d}$" % user, "rx-bs",
         "white", ec=_GREY, rounded=False)
    _arrow(ax, (c1, lanes["user"] - h / 2), (c1, lanes["uav"] + h / 2), "link-phase1", _BLUE)
    _arrow(ax, (c1, lanes["bs"] + h / 2), (c1, lanes["uav"] - h / 2), "link-jam", _RED, ls="--")
    _arrow(ax, (c2, lanes["uav"] - h / 2), (c2, lanes["bs"] + h / 2), "link-phase2", _GREEN)
    ax.text(c1 + 0.03 * dt, 2.5, "eavesdrop rate $R_u$", ha="left", va="center",
            fontsize=TEXT_PT, color=_BLUE)
    ax.text(c2 + 0.03 * dt, 1.5, "rate $R_b$", ha="left", va="center", fontsize=TEXT_PT,
            color=_GREEN)

    line = ("the data needs both halves of the slot, so it gets\n"
            "the secrecy rate $R_{sec} = (R_b - R_u)^+ / 2$")
    ax.text(0.5 * (left + dt), -0.08, line, ha="center", va="top", fontsize=TEXT_PT,
            wrap=False, gid="secrecy-text")
    if rates:
        rs = 0.5 * max(R_b - R_u, 0.0)
        ax.text(0.5 * (left + dt), -1.02,
                f"here: $R_b$ = {R_b:.2f}, $R_u$ = {R_u:.2f}, $R_{{sec}}$ = {rs:.2f} bps/Hz",
                ha="center", va="top", fontsize=TEXT_PT, gid="rates-text")
    return fig


# ---------------------------------------------------------------- block loop
_BLOCKS = (("P1", "$\\zeta$, $p_k$"), ("P2", "$p_u$"), ("P3", "$p_b$"), ("P4", "$q$, $v$"))


def block_loop_figure(params: Params | None = None, *, width_in: float = COLUMN_IN):
    """The two ways to visit the four blocks, and where the acceptance rule sits.

    Top: MSEE-Seq (Algorithm 2) solves (P1), (P2), (P3), (P4) in turn, each
    from the design the previous block left; every proposal passes the
    acceptance rule before the next block starts.  Bottom: MSEE-MI
    (Algorithm 3) solves all four from the same design, passes each through
    the acceptance rule and keeps the one with the largest exact gain.  Both
    loops repeat until a pass (a round) gains less than ``eps1``.

    Parameters
    ----------
    params : Params, optional
        Supplies ``eps1`` for the labels (default ``Params()``).
    width_in : float
        Figure width, inches.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes (MSEE-Seq above, MSEE-MI below), in box units.

    Examples
    --------
    >>> fig = block_loop_figure()
    >>> [len(find(fig, f"mi-P{i}")) for i in range(1, 5)]
    [1, 1, 1, 1]
    """
    params = Params() if params is None else params
    eps = _sci(params.eps1)
    top_h, bottom_h, note_h = 2.7, 3.55, 0.95
    height_in = top_h + bottom_h + note_h
    fig = _figure(width_in, height_in)
    ax1 = fig.add_axes([0.0, (bottom_h + note_h) / height_in, 1.0, top_h / height_in])
    ax2 = fig.add_axes([0.0, note_h / height_in, 1.0, bottom_h / height_in])
    for ax, h in ((ax1, top_h), (ax2, bottom_h)):
        ax.set_xlim(0.0, 10.0)
        ax.set_ylim(0.0, 10.0 * h / width_in)
        ax.set_aspect("equal")
        ax.axis("off")

    # --- MSEE-Seq: P1 -> accept -> P2 -> accept -> ... -> P4 -> accept -> next pass
    ax1.text(0.1, 3.7, "MSEE-Seq (Algorithm 2): the blocks in turn", ha="left", va="center",
             fontsize=TEXT_PT, fontweight="bold")
    bw, bh, gw, gh = 1.75, 0.95, 1.45, 0.62
    xs = [1.35 + 2.45 * i for i in range(4)]
    yb, yg = 2.65, 1.3
    for i, (x, (name, what)) in enumerate(zip(xs, _BLOCKS), start=1):
        _box(ax1, x, yb, bw, bh, f"{name}\n{what}", f"seq-{name}", "#dbe8f6", weight="bold")
        _box(ax1, x, yg, gw, gh, "accept?", f"seq-accept-{i}", _GATE)
        _arrow(ax1, (x, yb - bh / 2), (x, yg + gh / 2), f"seq-to-gate-{i}")
        if i < 4:
            _arrow(ax1, (x + gw / 2, yg), (xs[i] - bw / 2, yb - 0.15), f"seq-next-{i}")
    # the loop back to P1: down from the last gate, left along the bottom, up into P1
    yl = 0.35
    xl = 0.2
    ax1.plot([xs[-1], xs[-1], xl, xl], [yg - gh / 2, yl, yl, yb], "-", color="k", lw=1.6,
             gid="seq-loop")
    _arrow(ax1, (xl, yb), (xs[0] - bw / 2, yb), "seq-loop-head")
    ax1.text(0.5 * (xs[0] + xs[-1]), yl + 0.1, f"next pass, until a pass gains less than "
             f"$\\epsilon_1$ = {eps}", ha="center", va="bottom", fontsize=TEXT_PT)

    # --- MSEE-MI: current design -> P1..P4 in parallel -> accept each -> keep the best
    ax2.text(0.1, 5.02, "MSEE-MI (Algorithm 3): all four in parallel, keep the best",
             ha="left", va="center", fontsize=TEXT_PT, fontweight="bold")
    ys = [4.05, 3.05, 2.05, 1.05]
    cx, bx, gx, kx = 1.05, 3.75, 5.95, 8.45
    mid = 0.5 * (ys[0] + ys[-1])
    _box(ax2, cx, mid, 1.75, 1.35, "design\n$x^{(l)}$", "mi-current", "white", weight="bold")
    _box(ax2, kx, mid, 2.35, 1.75, "keep the\nlargest\nexact gain:\n$x^{(l+1)}$", "mi-best",
         "#d9ead3", weight="bold")
    for i, (y, (name, what)) in enumerate(zip(ys, _BLOCKS), start=1):
        _box(ax2, bx, y, bw, 0.78, f"{name}: {what}", f"mi-{name}", "#dbe8f6", weight="bold")
        _box(ax2, gx, y, gw, gh, "accept?", f"mi-accept-{i}", _GATE)
        _arrow(ax2, (cx + 1.75 / 2, mid), (bx - bw / 2, y), f"mi-fan-{i}")
        _arrow(ax2, (bx + bw / 2, y), (gx - gw / 2, y), f"mi-to-gate-{i}")
        _arrow(ax2, (gx + gw / 2, y), (kx - 2.35 / 2, mid), f"mi-in-{i}")
    yl2 = 0.22
    ax2.plot([kx, kx, cx, cx], [mid - 1.75 / 2, yl2, yl2, mid - 1.35 / 2 - 0.02], "-",
             color="k", lw=1.6, gid="mi-loop")
    _arrow(ax2, (cx, mid - 1.35 / 2 - 0.3), (cx, mid - 1.35 / 2), "mi-loop-head")
    ax2.text(0.5 * (cx + kx), yl2 + 0.08, "next round, until the best gain is below "
             f"$\\epsilon_1$", ha="center", va="bottom", fontsize=TEXT_PT)

    fig.text(0.015, 0.5 * note_h / height_in,
             "accept? is the acceptance rule (blocks.apply_block): keep a\n"
             "proposal only if C1 to C14 hold and its exact MSEE is not\n"
             "lower; otherwise keep the design the block started from.",
             ha="left", va="center", fontsize=TEXT_PT, gid="accept-note",
             bbox=dict(boxstyle="round,pad=0.3", facecolor=_GATE, edgecolor="k", lw=0.8))
    return fig


def _sci(x: float) -> str:
    """``1e-3`` as mathtext ``$10^{-3}$`` (a power of ten), other numbers as ``%g``."""
    e = np.log10(x) if x > 0 else np.nan
    if np.isfinite(e) and abs(e - round(e)) < 1e-9:
        return f"$10^{{{int(round(e))}}}$"
    return f"{x:g}"
