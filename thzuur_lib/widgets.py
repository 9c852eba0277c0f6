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
  (``Params()``: N = 100, K = 5).  Results are cached by
  ``(scheme, parameters, drop)``, so going back to a setting already run is
  instant.
* :func:`static_figure`: the figure a widget cell leaves for the reader of the
  static HTML page, where no Python runs behind the controls.

Nothing here computes a model quantity itself: every number comes from the
library (``initial_design``, ``evaluate``, ``normalised_gain_*``,
``run_scheme``); the widgets only collect inputs and draw.

Both widgets have a programmatic API (``.set(...)``, ``.run()``,
``.last_figure``, ``.message``, ``.cache``) so that tests can drive them
without a browser; ``.widget`` is the ipywidgets container.
"""
from __future__ import annotations

import io
import json
import math
import time
from typing import Any

import numpy as np

from . import schemes as _schemes
from .channel import normalised_gain_bs, normalised_gain_users
from .geometry import paper_drop, random_drop
from .initial import initial_design
from .metrics import evaluate
from .params import Params
from .plotting import plot_geometry, plot_per_user

__all__ = ["ModelExplorer", "OptimisationPanel", "StaticFigure", "static_figure",
           "parse_drop", "users_for"]

#: controls shared by both widgets: name -> (description, min, max, step, unit)
CONTROLS = {
    "a_f": ("a_f", 0.0, 0.05, 0.001, "1/m"),
    "T": ("T", 1.0, 30.0, 0.5, "s"),
    "p_ave": ("p_ave", 0.05, 10.0, 0.05, "W"),
    "P_lim": ("P_lim", 100.0, 400.0, 5.0, "W"),
    "H": ("H", 1.0, 50.0, 1.0, "m"),
}


# ----------------------------------------------------------------- helpers
def parse_drop(drop: Any) -> str | int:
    """``'paper'`` or a non-negative integer seed; ``ValueError`` otherwise.

    Accepts the strings typed in the widget's text field (``" 7 "``).
    """
    if isinstance(drop, (int, np.integer)) and not isinstance(drop, bool):
        if drop < 0:
            raise ValueError(f"drop seed must be an integer >= 0, got {drop!r}")
        return int(drop)
    text = str(drop).strip().lower()
    if text in ("paper", ""):
        return "paper"
    try:
        seed = int(text)
    except ValueError:
        raise ValueError(f"drop must be 'paper' or an integer seed >= 0, got {drop!r}") from None
    if seed < 0:
        raise ValueError(f"drop seed must be an integer >= 0, got {drop!r}")
    return seed


def users_for(params: Params, drop: str | int) -> np.ndarray:
    """User positions ``(K, 2)`` (m) for ``'paper'`` or an integer seed."""
    drop = parse_drop(drop)
    return paper_drop(params) if drop == "paper" else random_drop(params, drop)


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


def _params_key(params: Params) -> str:
    return json.dumps(params.to_dict(derived=False), sort_keys=True)


def _png(fig, dpi: int = 100) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _new_figure(width: float, height: float, ncols: int):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(1, ncols)
    return fig, axes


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

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)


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
        """The explorer's figure from :meth:`compute`'s output."""
        p, ue, d, m = data["params"], data["ue"], data["design"], data["metrics"]
        fig, (a0, a1, a2) = _new_figure(13.0, 4.0, 3)
        plot_geometry(a0, p, ue, d.q, q_label=f"initial ({d.meta.get('path', '')})")
        a0.set_title(f"T = {p.T:g} s, H = {p.H:g} m", fontsize=10)
        t = np.arange(p.N) * p.dt
        plot_per_user(a1, t, 10 * np.log10(data["g_ku"]), zeta=d.zeta,
                      ylabel="normalised gain (dB, 1/W)", legend=False)
        a1.plot(t, 10 * np.log10(data["g_bu"]), "k--", lw=1.2, label="BS link $g_{bu}$")
        a1.legend(fontsize=8, loc="best")
        a1.set_title(f"gains along the path, a_f = {p.a_f:g} 1/m", fontsize=10)
        k = np.arange(1, p.K + 1)
        worst = int(np.argmin(m.see))
        colors = ["tab:red" if i == worst else "tab:blue" for i in range(p.K)]
        a2.bar(k, m.asr, color=colors)
        a2.set_xticks(k, [f"UE{i}" for i in k])
        a2.set_ylabel("ASR (bps/Hz)")
        a2.grid(alpha=0.3, axis="y")
        a2.set_title(f"MSEE = {m.msee:.3f} Mbit/J (AFPC {m.afpc:.1f} W)", fontsize=10)
        return fig


# ------------------------------------------------------ optimisation panel
class OptimisationPanel(_ControlsMixin):
    """Pick a scheme, press Run, see the trajectory, the powers and the MSEE history.

    Parameters
    ----------
    params : Params, optional
        Starting point (default ``Params()``, the paper's setup: N = 100
        slots, K = 5 users).  A small instance (for instance
        ``Params().replace(K=2, T=5.0, dt=0.2)``) runs in a fraction of the time.
    scheme : str
        Initial choice, one of :data:`~thzuur_lib.schemes.SCHEMES`.
    drop : 'paper' or int
    build_widget : bool
        Build the ipywidgets controls (``False`` for scripts and tests).

    Notes
    -----
    The progress bar counts the driver's iterations (block steps of
    MSEE-Seq, rounds of MSEE-MI) against its cap (``max_passes`` times the
    number of blocks, or ``max_iter``); a run usually converges well before
    the cap, and the bar then jumps to full.  The drivers of
    :mod:`thzuur_lib.bcd` report their iterations to a tqdm bar when run with
    ``progress=True``; during :meth:`run` the panel stands in for tqdm there
    (:class:`_IterationFeed`), so the bar moves and no tqdm widget is left in
    the output.

    Attributes
    ----------
    cache : dict
        ``{(scheme, parameters as sorted JSON, drop): RunResult}``.
    last_result : RunResult or None
    last_figure : matplotlib.figure.Figure or None
    message : str
    n_runs : int
        Number of scheme runs actually computed (cache misses).
    progress_trace : list of (int, int, str)
        ``(value, max, text)`` of the bar at each step of the last :meth:`run`.
    """

    _extra_keys = ("scheme",)

    def __init__(self, params: Params | None = None, scheme: str = "initial", drop="paper",
                 build_widget: bool = True):
        self._init_values(params, drop)
        if scheme not in _schemes.SCHEMES:
            raise ValueError(f"unknown scheme {scheme!r}; choose one of {', '.join(_schemes.SCHEMES)}")
        self.scheme = scheme
        self.cache: dict = {}
        self.last_result = None
        self.n_runs = 0
        self.progress_trace: list = []
        self.status = ""
        self.widget = None
        self._msg = self._image = self._bar = self._bar_text = self._out = None
        if build_widget:
            self._build()
        self._changed()

    def _build(self) -> None:
        import ipywidgets as w

        controls = self._build_controls()
        self._scheme = w.Dropdown(options=list(_schemes.SCHEMES), value=self.scheme,
                                  description="scheme", style={"description_width": "80px"},
                                  layout=w.Layout(width="330px"))
        self._scheme.observe(self._on_scheme, names="value")
        self._button = w.Button(description="Run", button_style="primary", icon="play")
        self._button.on_click(lambda _b: self.run())
        self._bar = w.IntProgress(value=0, min=0, max=1, description="idle",
                                  style={"description_width": "80px"})
        self._bar_text = w.Label()
        self._msg = w.HTML()
        self._out = w.Output()
        self._image = w.Image(format="png", layout=w.Layout(max_width="100%"))
        self.widget = w.VBox([
            w.HBox([w.VBox([self._scheme] + controls[:2]), w.VBox(controls[2:])]),
            w.HBox([self._button, self._bar, self._bar_text]), self._msg, self._out, self._image])

    def _on_scheme(self, change) -> None:
        if self._suspend:
            return
        self.scheme = change["new"]
        self._changed()

    def key(self) -> tuple:
        """Cache key of the current setting: (scheme, sorted-JSON parameters, drop)."""
        return (self.scheme, _params_key(self.params), parse_drop(self.values["drop"]))

    def set(self, **changes) -> "OptimisationPanel":
        """Change ``scheme`` and/or the controls; shows a cached result at once, else waits for Run."""
        scheme = changes.pop("scheme", None)
        if scheme is not None:
            if scheme not in _schemes.SCHEMES:
                raise ValueError(f"unknown scheme {scheme!r}; choose one of {', '.join(_schemes.SCHEMES)}")
            self.scheme = scheme
        self._set_values(changes)
        self._sync_controls()
        if scheme is not None and getattr(self, "_scheme", None) is not None:
            self._suspend = True
            try:
                self._scheme.value = scheme
            finally:
                self._suspend = False
        self._changed()
        return self

    def _progress(self, value: int, text: str, maximum: int = 1, detail: str | None = None,
                  trace: bool = False) -> None:
        if trace:
            self.progress_trace.append((value, maximum, text))
        if self._bar is not None:
            self._bar.max = max(maximum, 1)
            self._bar.value = min(value, self._bar.max)
            self._bar.description = text
            if detail is not None:
                self._bar_text.value = detail

    def _changed(self) -> None:
        """After a change: show the cached run of this setting, if any."""
        try:
            key = self.key()
        except ValueError as exc:
            self._show_message(str(exc))
            return
        if key in self.cache:
            self._display(self.cache[key], cached=True)
        else:
            self._show_message("")
            self._progress(0, "press Run", detail="")

    def run(self):
        """Run the chosen scheme on the current setting (or take it from the cache).

        Returns the :class:`~thzuur_lib.schemes.RunResult`, or ``None`` when the
        setting is invalid or the scheme failed (``.message`` says why).
        """
        try:
            key = self.key()
            p = self.params
            ue = users_for(p, self.values["drop"])
        except ValueError as exc:
            self._show_message(str(exc))
            return None
        if key in self.cache:
            res = self.cache[key]
            self._display(res, cached=True)
            return res
        self.progress_trace = []
        self._progress(0, "running", detail=f"{self.scheme} on N = {p.N}, K = {p.K}", trace=True)
        self._show_message("")
        try:
            with _IterationFeed.installed(self) as feeding:  # feeding: tqdm replaced
                if self._out is not None:
                    with self._out:
                        self._out.clear_output()
                        res = _schemes.run_scheme(self.scheme, p, ue, progress=feeding)
                else:
                    res = _schemes.run_scheme(self.scheme, p, ue, progress=feeding)
        except ValueError as exc:  # invalid setting, NoCyclicPathError
            self._progress(0, "failed", detail="")
            self._show_message(str(exc))
            return None
        except Exception as exc:  # a solver failure must not leave a traceback
            self._progress(0, "failed", detail="")
            self._show_message(f"{self.scheme} failed: {type(exc).__name__}: {exc}")
            return None
        self.n_runs += 1
        self.cache[key] = res
        n_it = len(res.msee_history) - 1
        self._progress(n_it, "plotting", maximum=max(n_it, 1), detail=f"{n_it} iterations",
                       trace=True)
        self._display(res, cached=False)
        return res

    def _display(self, res, cached: bool) -> None:
        self.last_result = res
        fig = self.draw(res)
        self._show_figure(fig)
        n_it = len(res.msee_history) - 1
        self._progress(1, "cached" if cached else "done",
                       detail=f"{n_it} iterations, {res.wall_s:.1f} s", trace=not cached)
        feas = "feasible" if res.report.feasible else "INFEASIBLE: " + ", ".join(res.report.failed())
        self._show_message("" if res.report.feasible else feas)
        self.status = (f"{res.scheme}: MSEE {res.metrics.msee:.3f} Mbit/J, {feas}, "
                       f"{res.wall_s:.1f} s" + (" (cached)" if cached else ""))

    @staticmethod
    def draw(res):
        """Trajectory, power profiles and MSEE history of a RunResult."""
        p, d = res.params, res.design
        fig, (a0, a1, a2) = _new_figure(13.0, 4.0, 3)
        plot_geometry(a0, p, res.ue, d.q, q_label=res.scheme)
        try:
            q0 = initial_design(p).q
            a0.plot(q0[:, 0], q0[:, 1], ":", color="tab:gray", lw=1.0)
        except ValueError:
            pass
        a0.set_title(f"trajectory ({res.scheme})", fontsize=10)
        t = np.arange(p.N) * p.dt
        plot_per_user(a1, t, d.pk, zeta=d.zeta, ylabel="power (W)", label_fmt="$p_{{{k}}}$",
                      legend=False)
        a1.plot(t, d.pu, "k-", lw=1.2, label="$p_u$ (relay)")
        a1.plot(t, d.pb, "k--", lw=1.2, label="$p_b$ (jamming)")
        a1.legend(fontsize=8, ncol=2, loc="best")
        a1.set_title("power profiles", fontsize=10)
        h = np.asarray(res.msee_history, dtype=float)
        a2.plot(np.arange(len(h)), h, "o-", ms=4)
        a2.set_xlabel("iteration")
        a2.set_ylabel("MSEE (Mbit/J)")
        a2.grid(alpha=0.3)
        a2.set_title(f"MSEE = {res.metrics.msee:.3f} Mbit/J in {res.wall_s:.1f} s", fontsize=10)
        return fig


class _IterationFeed:
    """A stand-in for tqdm in :mod:`thzuur_lib.bcd` while a panel runs.

    The drivers open ``tqdm(total=..., desc=..., disable=...)`` and call
    ``update(1)`` then ``set_postfix({"msee": ..., "block": ...})`` after each
    iteration; this class takes those calls and moves the panel's bar.
    :meth:`installed` puts it in place of ``bcd.tqdm`` for the duration of
    one run and restores tqdm afterwards, also on an error; it yields
    ``False`` (and the panel runs the scheme without ``progress``) if the
    drivers no longer have a ``tqdm`` to replace.
    """

    def __init__(self, panel: "OptimisationPanel", total=None, desc: str = "", disable: bool = False,
                 **_ignored):
        self.panel, self.total, self.desc, self.disable, self.n = panel, int(total or 0), desc, disable, 0

    @classmethod
    def installed(cls, panel: "OptimisationPanel"):
        import contextlib

        from . import bcd

        @contextlib.contextmanager
        def patch():
            original = getattr(bcd, "tqdm", None)
            if original is None:  # the drivers no longer use tqdm: the bar only shows start and end
                yield False
                return
            bcd.tqdm = lambda *args, **kwargs: cls(panel, *args, **kwargs)
            try:
                yield True
            finally:
                bcd.tqdm = original
        return patch()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def update(self, n: int = 1) -> None:
        self.n += n
        if not self.disable:
            self.panel._progress(self.n, f"{self.n}/{self.total}", maximum=self.total,
                                 detail=f"iteration {self.n} (at most {self.total})", trace=True)

    def set_postfix(self, ordered_dict=None, refresh: bool = True, **kwargs) -> None:
        info = dict(ordered_dict or {}, **kwargs)
        if self.disable or "msee" not in info:
            return
        detail = f"iteration {self.n} (at most {self.total}), MSEE {info['msee']} Mbit/J"
        if info.get("block"):
            detail += f" after {info['block']}"
        self.panel._progress(self.n, f"{self.n}/{self.total}", maximum=self.total, detail=detail)

    def close(self) -> None:
        pass
