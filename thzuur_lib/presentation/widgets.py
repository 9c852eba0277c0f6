"""Interactive explorers for the book's "Explore the model" chapter (ipywidgets).

Two widgets and one helper:

* :class:`ModelExplorer`: sliders for the absorption coefficient ``a_f``, the
  mission time ``T``, the average network power ``p_ave`` (split as in the
  paper's Fig. 9 by :meth:`Params.with_network_power`), the flight-power
  budget ``P_lim``, the altitude ``H`` and the users' drop (``'paper'`` or an
  integer seed).  Every change redraws at once the geometry with the initial
  trajectory (:func:`~thzuur_lib.initial.initial_design`), the channel gains
  along the path, and the per-user ASR with the MSEE of that design.
* :class:`OptimisationPanel`: a scheme picker (:data:`~thzuur_lib.schemes.SCHEMES`),
  a Run button and a progress bar that moves with the iterations of the
  block-coordinate drivers; it plots the returned trajectory, the power
  profiles and the MSEE history.  It starts on the paper's setup
  (``Params()``: N = 100, K = 5).  Runs go through the run cache of
  :mod:`thzuur_lib.reproduce` (the disk cache the results chapter fills), so
  going back to a setting already run, here or there, is instant.
* :func:`static_figure`: the figure a widget cell leaves for the reader of the
  static HTML page, where no Python runs behind the controls.

Nothing here computes a model quantity itself: every number comes from the
library (``initial_design``, ``evaluate``, ``normalised_gain_*``,
``run_cached``); the widgets only collect inputs and draw.

Both widgets have a programmatic API (``.set(...)``, ``.run()``,
``.last_figure``, ``.message``, ``.job()``) so that tests can drive them
without a browser; ``.widget`` is the ipywidgets container.
"""
from __future__ import annotations

import numpy as np

from ..channel import normalised_gain_bs, normalised_gain_users
from ..initial import initial_design
from ..metrics import evaluate
from ..params import Params
from .controls import CONTROLS, StaticFigure, _book_style, _ControlsMixin, _new_figure, users_for
from .panel import OptimisationPanel
from .plotting import plot_geometry, plot_per_user

__all__ = ["ModelExplorer", "OptimisationPanel", "StaticFigure", "static_figure", "users_for",
           "CONTROLS"]


def static_figure(widget=None, **settings) -> StaticFigure:
    """The figure a widget cell leaves for the reader of the static page.

    Parameters
    ----------
    widget : ModelExplorer or OptimisationPanel, optional
        The widget whose current figure to show.  When omitted, a
        :class:`ModelExplorer` with ``settings`` is built.
    **settings
        Control values (``a_f``, ``T``, ``p_ave``, ``P_lim``, ``H``,
        ``drop``; for a panel also ``scheme``) applied with ``.set`` first.

    Returns
    -------
    StaticFigure
        Shown as a PNG image by Jupyter and by the book's HTML.

    Raises
    ------
    ValueError
        If the widget has no figure (its current setting is invalid, or a
        panel has not run yet).
    """
    if widget is None:
        widget = ModelExplorer(build_widget=False)
    if settings:
        widget.set(**settings)
    if widget.last_figure is None:
        raise ValueError(f"no figure to show: {widget.message or 'nothing computed yet'}")
    return StaticFigure(widget.last_figure)


# --------------------------------------------------------- model explorer
class ModelExplorer(_ControlsMixin):
    """Sliders for a_f, T, p_ave, P_lim, H and the drop; live figure of the initial design.

    Parameters
    ----------
    params : Params, optional
        Starting point (default ``Params()``); the controls change
        ``a_f`` (1/m), ``T`` (s), ``p_ave`` (W, split by
        :meth:`Params.with_network_power`), ``P_lim`` (W) and ``H`` (m).
    drop : 'paper' or int
        The users' drop.
    build_widget : bool
        Build the ipywidgets controls (``False`` gives a headless explorer
        for scripts and tests; ``.set`` and ``.last_figure`` still work).

    Attributes
    ----------
    last_figure : matplotlib.figure.Figure or None
        The figure of the last valid setting.
    summary : dict or None
        Numbers of the last valid setting: ``msee`` (Mbit/J), ``asr``
        (bps/Hz per user), ``see`` (Mbit/J per user), ``afpc`` (W), ``path``.
    message : str
        Empty when the current setting is valid, else why it is not.

    Examples
    --------
    >>> ex = ModelExplorer(build_widget=False)
    >>> ex.set(a_f=0.01).summary["msee"] > 0
    True
    >>> ex.set(T=1.0).message.startswith("no cyclic path")
    True
    """

    def __init__(self, params: Params | None = None, drop="paper", build_widget: bool = True):
        self._init_values(params, drop)
        self.summary: dict | None = None
        self.n_draws = 0
        self.widget = None
        self._msg = self._image = self._readout = None
        if build_widget:
            self._build()
        self._changed()

    def _build(self) -> None:
        import ipywidgets as w

        controls = self._build_controls()
        self._msg = w.HTML()
        # the MSEE as text too (readable without the figure, and by tests)
        self._readout = w.HTML(layout=w.Layout(margin="4px 0 0 8px"))
        self._readout.add_class("thzuur-msee")
        self._image = w.Image(format="png", layout=w.Layout(max_width="100%"))
        self.widget = w.VBox([w.HBox([w.VBox(controls[:3]), w.VBox(controls[3:])]),
                              self._readout, self._msg, self._image])

    def set(self, **changes) -> "ModelExplorer":
        """Change controls (``a_f``, ``T``, ``p_ave``, ``P_lim``, ``H``, ``drop``) and redraw."""
        self._set_values(changes)
        self._sync_controls()
        self._changed()
        return self

    def compute(self) -> dict:
        """Initial design, users, gains and metrics of the current setting.

        Raises ``ValueError`` (including ``NoCyclicPathError``) for invalid settings.
        """
        p = self.params
        ue = users_for(p, self.values["drop"])
        d = initial_design(p)
        m = evaluate(d, p, ue)
        return {"params": p, "ue": ue, "design": d, "metrics": m,
                "g_ku": normalised_gain_users(d.q, ue, p), "g_bu": normalised_gain_bs(d.q, p)}

    def _changed(self) -> None:
        try:
            data = self.compute()
        except ValueError as exc:  # NoCyclicPathError is a ValueError
            if self._readout is not None:
                self._readout.value = "<b>MSEE: no valid design for this setting</b>"
            self._show_message(f"{exc}")
            return
        fig = self.draw(data)
        m = data["metrics"]
        self.summary = {"msee": m.msee, "asr": m.asr.copy(), "see": m.see.copy(), "afpc": m.afpc,
                        "path": data["design"].meta.get("path", "")}
        self.n_draws += 1
        self._show_message("")
        self._show_figure(fig)
        if self._readout is not None:  # after the figure: a new readout means a new figure
            worst = int(np.argmin(m.see)) + 1
            self._readout.value = (f"<b>MSEE = {m.msee:.3f} Mbit/J</b> (worst user UE{worst}, "
                                   f"AFPC {m.afpc:.1f} W, {self.summary['path']} loop)")

    @staticmethod
    def draw(data: dict):
        """The explorer's figure from :meth:`compute`'s output: the map with the initial
        loop (top left), the per-user ASR (top right) and the gains along the loop
        (across the bottom); ``fig.axes`` is map, gains, ASR."""
        p, ue, d, m = data["params"], data["ue"], data["design"], data["metrics"]
        with _book_style():
            fig, (a0, a1, a2) = _new_figure()
            plot_geometry(a0, p, ue, d.q, q_label=f"initial ({d.meta.get('path', '')})",
                          annotate=p.K <= 8)
            a0.set_title(f"T = {p.T:g} s, H = {p.H:g} m")
            leg = a0.get_legend()
            if leg is not None:
                leg.remove()
            t = p.slot_times()
            plot_per_user(a1, t, 10 * np.log10(data["g_ku"]), zeta=d.zeta,
                          ylabel="gain (dB, 1/W)", legend=False)
            a1.plot(t, 10 * np.log10(data["g_bu"]), "k--", lw=1.2, label="BS link $g_{bu}$")
            a1.set_xlabel("time (s)")
            a1.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
            a1.set_title(f"normalised gains along the loop, $a_f$ = {p.a_f:g} 1/m")
            k = np.arange(1, p.K + 1)
            worst = int(np.argmin(m.see))
            colors = ["tab:red" if i == worst else "tab:blue" for i in range(p.K)]
            a2.bar(k, m.asr, color=colors)
            a2.set_xticks(k, [str(i) for i in k])
            a2.set_xlabel("user (UE)")
            a2.set_ylabel("ASR (bps/Hz)")
            a2.grid(alpha=0.3, axis="y")
            a2.set_title(f"MSEE = {m.msee:.3f} Mbit/J")
        return fig
