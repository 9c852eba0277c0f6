"""What the two widgets share: the parameter controls, the drop, the static figure.

See :mod:`thzuur_lib.presentation.widgets` for the widgets themselves.
"""
from __future__ import annotations

import io
import math

import numpy as np

from ..geometry import user_positions
from ..params import Params
from .plotting import BOOK_RC, COLUMN_WIDTH_IN

__all__ = ["CONTROLS", "StaticFigure", "users_for"]

#: controls shared by both widgets: name -> (description, min, max, step, unit)
CONTROLS = {
    "a_f": ("a_f", 0.0, 0.05, 0.001, "1/m"),
    "T": ("T", 1.0, 30.0, 0.5, "s"),
    "p_ave": ("p_ave", 0.05, 10.0, 0.05, "W"),
    "P_lim": ("P_lim", 100.0, 400.0, 5.0, "W"),
    "H": ("H", 1.0, 50.0, 1.0, "m"),
}


# ----------------------------------------------------------------- helpers
def users_for(params: Params, drop: str | int) -> np.ndarray:
    """User positions ``(K, 2)`` (m) for ``'paper'`` or an integer seed (as typed: ``" 7 "``)."""
    return user_positions(params, drop=drop)


def _network_power(params: Params) -> float:
    return params.pk_ave + params.pu_ave + params.pb_ave


def _params_from(base: Params, values: dict) -> Params:
    """``base`` with the controls' values; ``ValueError`` for invalid ones."""
    changes = {k: float(values[k]) for k in ("a_f", "T", "P_lim", "H")}
    p = base.replace(**changes)
    p_ave = float(values["p_ave"])
    if not math.isclose(p_ave, _network_power(base), rel_tol=1e-12):
        p = p.with_network_power(p_ave)
    return p


def _png(fig, dpi: int = 100) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


#: height of the widgets' figures, in: a top row of two panels over one panel
#: across the whole width, for the book's text column (:data:`COLUMN_WIDTH_IN`)
FIGURE_HEIGHT_IN = 7.4


def _new_figure(width: float = COLUMN_WIDTH_IN, height: float = FIGURE_HEIGHT_IN):
    """A figure for the book's text column and its three axes, in this order: the
    top left panel (a map), the panel across the bottom (curves along the slots)
    and the top right panel.  Drawn with :data:`~thzuur_lib.presentation.plotting.BOOK_RC`
    (12 pt text) inside the ``rc_context`` the caller opens."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=[1.15, 1.0], width_ratios=[1.25, 1.0])
    top_left = fig.add_subplot(grid[0, 0])
    bottom = fig.add_subplot(grid[1, :])
    top_right = fig.add_subplot(grid[0, 1])
    return fig, (top_left, bottom, top_right)


def _book_style():
    """The rc settings every widget figure is drawn with (12 pt text, 100 dpi)."""
    import matplotlib

    return matplotlib.rc_context(BOOK_RC)


class StaticFigure:
    """A matplotlib figure that a notebook cell shows as a PNG image.

    Returned by :func:`static_figure`; the figure itself is ``.figure``.
    Built on :class:`matplotlib.figure.Figure` (no pyplot), so it never
    appears twice in a notebook.
    """

    def __init__(self, figure, dpi: int = 100):
        self.figure = figure
        self.dpi = dpi

    def _repr_png_(self) -> bytes:
        return _png(self.figure, self.dpi)

    def __repr__(self) -> str:
        titles = [ax.get_title() for ax in self.figure.axes if ax.get_title()]
        return f"<StaticFigure: {' | '.join(titles)}>"


# ------------------------------------------------------------ base widget
class _ControlsMixin:
    """Parameter controls shared by the explorer and the panel."""

    def _init_values(self, params: Params | None, drop) -> None:
        self.base = Params() if params is None else params
        self.values = {"a_f": self.base.a_f, "T": self.base.T,
                       "p_ave": _network_power(self.base), "P_lim": self.base.P_lim,
                       "H": self.base.H, "drop": drop}
        self.message = ""
        self.last_figure = None
        self._controls: dict = {}
        self._suspend = False

    @property
    def params(self) -> Params:
        """The :class:`Params` of the current control values (may raise ValueError)."""
        return _params_from(self.base, self.values)

    def _build_controls(self):
        import ipywidgets as w

        for name, (desc, lo, hi, step, unit) in CONTROLS.items():
            val = float(self.values[name])
            sl = w.FloatSlider(value=min(max(val, lo), hi), min=min(lo, val), max=max(hi, val),
                               step=step, description=f"{desc} ({unit})",
                               continuous_update=False, readout_format=".3g",
                               style={"description_width": "80px"},
                               layout=w.Layout(width="330px"))
            sl.observe(self._on_control(name), names="value")
            self._controls[name] = sl
        dr = w.Text(value=str(self.values["drop"]), description="drop",
                    placeholder="'paper' or a seed", continuous_update=False,
                    style={"description_width": "80px"}, layout=w.Layout(width="330px"))
        dr.observe(self._on_control("drop"), names="value")
        self._controls["drop"] = dr
        return list(self._controls.values())

    def _on_control(self, name):
        def handler(change):
            if self._suspend:
                return
            self.values[name] = change["new"]
            self._changed()
        return handler

    def _sync_controls(self) -> None:
        if not self._controls:
            return
        self._suspend = True
        try:
            for name, ctl in self._controls.items():
                val = self.values[name]
                if name == "drop":
                    ctl.value = str(val)
                    continue
                val = float(val)
                if val < ctl.min:
                    ctl.min = val
                if val > ctl.max:
                    ctl.max = val
                ctl.value = val
        finally:
            self._suspend = False

    def _set_values(self, changes: dict) -> None:
        known = set(self.values) | set(getattr(self, "_extra_keys", ()))
        unknown = sorted(set(changes) - known)
        if unknown:
            raise ValueError(f"unknown control(s) {unknown}; valid: {sorted(known)}")
        for k, v in changes.items():
            if k == "drop":
                pass  # validated by compute()/key(): an invalid drop gives a message
            elif k in self.values:
                v = float(v)
            self.values[k] = v

    def _show_message(self, text: str) -> None:
        self.message = text
        if getattr(self, "_msg", None) is not None:
            import html as _html
            self._msg.value = ("" if not text else
                               f'<div style="color:#a00;white-space:pre-wrap">{_html.escape(text)}</div>')

    def _show_figure(self, fig) -> None:
        self.last_figure = fig
        if getattr(self, "_image", None) is not None:
            self._image.value = _png(fig)
        if hasattr(self._image, "add_class"):
            # the book's CSS hides this copy on the static page, where the numbered
            # figure below the widget shows the same picture (book/_static/layout.css)
            self._image.add_class("thzuur-live-figure")

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
