"""The optimisation panel of the "Explore the model" chapter: a scheme, a Run button, a bar.

Every run goes through the run cache of :mod:`thzuur_lib.reproduce`; see
:class:`OptimisationPanel`.
"""
from __future__ import annotations

import time

import numpy as np

from .. import schemes as _schemes
from ..geometry import parse_drop
from ..initial import initial_design
from ..params import Params
from ..reproduce.cache import default_cache_dir, lookup, run_cached
from ..reproduce.experiments import Job, check_job
from ..reproduce.results import RunView
from .controls import _book_style, _ControlsMixin, _new_figure
from .plotting import plot_geometry, plot_per_user

__all__ = ["OptimisationPanel"]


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
    cache_dir : path, optional
        The run cache (default :func:`~thzuur_lib.reproduce.cache.default_cache_dir`,
        the one the results chapter fills).

    Notes
    -----
    Every run goes through the run cache of :mod:`thzuur_lib.reproduce`
    (:func:`~thzuur_lib.reproduce.cache.run_cached`), so a setting that was
    run before, here or by ``reproduce``, is shown at once, and a run made
    here is kept for the next session.  The progress bar counts the driver's
    iterations (block steps of MSEE-Seq, rounds of MSEE-MI) against its cap
    (``max_passes`` times the number of blocks, or ``max_iter``); a run
    usually converges well before the cap, and the bar then jumps to full.
    The drivers of :mod:`thzuur_lib.bcd` report their iterations to a tqdm
    bar when run with ``progress=True``; during :meth:`run` the panel stands
    in for tqdm there (:class:`_IterationFeed`), so the bar moves and no tqdm
    widget is left in the output.

    Attributes
    ----------
    last_result : RunView or None
        The run shown, read through :class:`~thzuur_lib.reproduce.results.RunView`.
    last_figure : matplotlib.figure.Figure or None
    message : str
    n_runs : int
        Number of scheme runs actually computed (cache misses).
    progress_trace : list of (int, int, str)
        ``(value, max, text)`` of the bar at each step of the last :meth:`run`.
    setup_s : float
        Time the constructor spent importing the solver stack (cvxpy and the
        blocks), s: about 1 s the first time in a kernel, about 0 after.  It is
        paid when the panel appears instead of at the first click of Run.
    """

    _extra_keys = ("scheme",)

    def __init__(self, params: Params | None = None, scheme: str = "initial", drop="paper",
                 build_widget: bool = True, cache_dir=None):
        t0 = time.perf_counter()
        from .. import subproblems  # noqa: F401  (imports cvxpy; see ``setup_s``)
        self.setup_s = time.perf_counter() - t0
        self._init_values(params, drop)
        if scheme not in _schemes.SCHEMES:
            raise ValueError(f"unknown scheme {scheme!r}; choose one of {', '.join(_schemes.SCHEMES)}")
        self.scheme = scheme
        self.cache_dir = default_cache_dir() if cache_dir is None else cache_dir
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

    def job(self) -> Job:
        """The :class:`~thzuur_lib.reproduce.experiments.Job` of the current setting
        (``ValueError`` for an invalid one)."""
        job = Job(self.scheme, self.params, parse_drop(self.values["drop"]))
        check_job(job)
        return job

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
            data = lookup(self.job(), self.cache_dir)[2]
        except ValueError as exc:
            self._show_message(str(exc))
            return
        if data is not None:
            data["cache_hit"] = True
            self._display(RunView(data), cached=True)
        else:
            self._show_message("")
            self._progress(0, "press Run", detail="")

    def run(self):
        """Run the chosen scheme on the current setting (or take it from the run cache).

        Returns the run as a :class:`~thzuur_lib.reproduce.results.RunView`, or
        ``None`` when the setting is invalid or the scheme failed (``.message``
        says why).
        """
        try:
            job = self.job()
            p = job.params
            job.ue()
        except ValueError as exc:
            self._show_message(str(exc))
            return None
        self.progress_trace = []
        self._progress(0, "running", detail=f"{self.scheme} on N = {p.N}, K = {p.K}", trace=True)
        self._show_message("")
        try:
            with _IterationFeed.installed(self) as feeding:  # feeding: tqdm replaced
                if self._out is not None:
                    with self._out:
                        self._out.clear_output()
                        data = run_cached(job, cache_dir=self.cache_dir, progress=feeding)
                else:
                    data = run_cached(job, cache_dir=self.cache_dir, progress=feeding)
        except ValueError as exc:  # invalid setting, NoCyclicPathError
            self._progress(0, "failed", detail="")
            self._show_message(str(exc))
            return None
        except Exception as exc:  # a solver failure must not leave a traceback
            self._progress(0, "failed", detail="")
            self._show_message(f"{self.scheme} failed: {type(exc).__name__}: {exc}")
            return None
        res = RunView(data)
        if not res.cache_hit:
            self.n_runs += 1
            n_it = len(res.msee_history) - 1
            self._progress(n_it, "plotting", maximum=max(n_it, 1), detail=f"{n_it} iterations",
                           trace=True)
        self._display(res, cached=res.cache_hit)
        return res

    def _display(self, res: RunView, cached: bool) -> None:
        self.last_result = res
        fig = self.draw(res)
        self._show_figure(fig)
        n_it = len(res.msee_history) - 1
        self._progress(1, "cached" if cached else "done",
                       detail=f"{n_it} iterations, {res.wall_s:.1f} s", trace=not cached)
        feas = "feasible" if res.feasible else "INFEASIBLE: " + ", ".join(res.failed)
        self._show_message("" if res.feasible else feas)
        self.status = (f"{res.scheme}: MSEE {res.msee:.3f} Mbit/J, {feas}, "
                       f"{res.wall_s:.1f} s" + (" (cached)" if cached else ""))

    @staticmethod
    def draw(res: RunView):
        """Trajectory (top left), MSEE history (top right) and power profiles (across
        the bottom) of a run; ``fig.axes`` is trajectory, powers, history."""
        p, d = res.params, res.design
        with _book_style():
            fig, (a0, a1, a2) = _new_figure()
            plot_geometry(a0, p, res.ue, d.q, q_label=res.scheme, annotate=p.K <= 8)
            try:
                q0 = initial_design(p).q
                a0.plot(q0[:, 0], q0[:, 1], ":", color="tab:gray", lw=1.0)
            except ValueError:
                pass
            leg = a0.get_legend()
            if leg is not None:
                leg.remove()
            a0.set_title(f"trajectory ({res.scheme})")
            t = p.slot_times()
            plot_per_user(a1, t, d.pk, zeta=d.zeta, ylabel="power (W)", label_fmt="$p_{{{k}}}$",
                          legend=False)
            a1.plot(t, d.pu, "k-", lw=1.2, label="$p_u$ (relay)")
            a1.plot(t, d.pb, "k--", lw=1.2, label="$p_b$ (jamming)")
            a1.set_xlabel("time (s)")
            a1.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
            a1.set_title("power profiles")
            h = np.asarray(res.msee_history, dtype=float)
            a2.plot(np.arange(len(h)), h, "o-", ms=4)
            a2.set_xlabel("iteration")
            a2.set_ylabel("MSEE (Mbit/J)")
            a2.grid(alpha=0.3)
            a2.set_title(f"MSEE = {res.msee:.3f} Mbit/J in {res.wall_s:.1f} s")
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

        from .. import bcd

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
