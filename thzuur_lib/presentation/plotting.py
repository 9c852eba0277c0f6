"""Drawing and table helpers for the book's chapters.

Nothing here computes a model quantity: every function takes numbers that
the rest of the library has produced and only draws them (matplotlib) or
lays them out as an HTML table.  matplotlib is imported lazily so that the
library itself does not depend on it.
"""
from __future__ import annotations

import html
from typing import Sequence

import numpy as np

from ..constraints import FeasibilityReport
from ..metrics import Metrics
# The top view of the scenario is drawn by the figures of Section IV too (Fig. 3), so it
# lives one layer down, in reproduce/ (presentation may import it; the reverse would not do).
from ..reproduce.style import plot_geometry

__all__ = ["plot_geometry", "plot_per_user", "constraint_table_html", "metrics_table_html",
           "COLUMN_WIDTH_IN", "BOOK_RC"]

#: Width of a figure that fills the book's text column (about 680 px in a
#: 1280 px window) at its natural size when drawn at 100 dpi, in inches.
COLUMN_WIDTH_IN = 6.8

#: matplotlib settings for the book's figures: 100 dpi, so that a figure
#: :data:`COLUMN_WIDTH_IN` wide is shown unscaled, and 12 pt text, which is
#: 16.7 px on the page, no smaller than the body text (16 px).  Use
#: ``plt.rcParams.update(BOOK_RC)`` or ``matplotlib.rc_context(BOOK_RC)``.
BOOK_RC = {
    "figure.dpi": 100, "savefig.dpi": 100,
    "font.size": 12, "axes.titlesize": 12, "axes.labelsize": 12,
    "xtick.labelsize": 12, "ytick.labelsize": 12, "legend.fontsize": 12,
    "figure.titlesize": 12,
}


def plot_per_user(ax, t: np.ndarray, values: np.ndarray, *, zeta: np.ndarray | None = None,
                  ylabel: str = "", style: str = "-", label_fmt: str = "UE{k}",
                  legend: bool = True):
    """Draw one curve per user against time, optionally shading served slots.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    t : (N,) array
        Slot times, s.
    values : (N, K) array
        Quantity per slot and user (any unit; say it in ``ylabel``).
    zeta : (N, K) array, optional
        Schedule; where ``zeta[n, k] == 1`` the curve of user k is drawn thick.
    ylabel : str
    style : str
        matplotlib line style of the thin curves.
    label_fmt : str
        Legend label, formatted with ``k`` (1-based).
    legend : bool

    Returns
    -------
    matplotlib.axes.Axes
    """
    values = np.asarray(values, dtype=float)
    colors = [f"C{k % 10}" for k in range(values.shape[1])]
    for k in range(values.shape[1]):
        ax.plot(t, values[:, k], style, color=colors[k], lw=1.0,
                label=label_fmt.format(k=k + 1))
        if zeta is not None:
            served = np.where(np.asarray(zeta)[:, k] > 0.5, values[:, k], np.nan)
            ax.plot(t, served, "-", color=colors[k], lw=3.5, alpha=0.8)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8, ncol=min(values.shape[1], 5))
    return ax


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def constraint_table_html(report: FeasibilityReport) -> str:
    """An HTML table of a :class:`FeasibilityReport` (one row per constraint).

    Parameters
    ----------
    report : FeasibilityReport
        Output of :func:`thzuur_lib.check_constraints`.

    Returns
    -------
    str
        HTML; show it with ``IPython.display.HTML``.
    """
    rows = []
    for name, r in report.results.items():
        rows.append([name, html.escape(r.description), "yes" if r.holds else "<b>NO</b>",
                     f"{r.violation:.3g}", html.escape(r.unit)])
    return _table(["constraint", "meaning", "holds", "largest violation", "unit"], rows)


def metrics_table_html(metrics: Metrics, bandwidth_hz: float) -> str:
    """An HTML table of per-user ASR (bps/Hz and Mbit/s) and SEE (Mbit/J).

    Parameters
    ----------
    metrics : Metrics
        Output of :func:`thzuur_lib.evaluate`.
    bandwidth_hz : float
        Bandwidth B, Hz, to express the ASR in Mbit/s.

    Returns
    -------
    str
        HTML; the worst user's row is in bold.
    """
    worst = int(np.argmin(metrics.see))
    rows = []
    for k, (a, s) in enumerate(zip(metrics.asr, metrics.see)):
        cells = [f"UE{k + 1}", f"{a:.4f}", f"{a * bandwidth_hz / 1e6:.1f}", f"{s:.2f}"]
        if k == worst:
            cells = [f"<b>{c}</b>" for c in cells]
        rows.append(cells)
    return _table(["user", "ASR (bps/Hz)", "ASR (Mbit/s)", "SEE (Mbit/J)"], rows)
