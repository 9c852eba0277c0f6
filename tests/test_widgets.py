"""The book's widgets driven from Python (no browser): thzuur_lib.presentation.widgets."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import thzuur_lib as tl
from setups import SMALL
from thzuur_lib import bcd
from thzuur_lib import reproduce as R
from thzuur_lib import schemes as sch
from thzuur_lib.presentation import widgets as wd


def _titles(fig):
    return [ax.get_title() for ax in fig.axes]


@pytest.fixture(scope="module")
def explorer():
    return wd.ModelExplorer(SMALL)  # with the ipywidgets controls


def test_explorer_redraws_on_change(explorer):
    ex = explorer
    assert ex.message == "" and ex.last_figure is not None
    fig0, msee0, n0 = ex.last_figure, ex.summary["msee"], ex.n_draws
    ex.set(a_f=0.02)
    assert ex.n_draws == n0 + 1 and ex.last_figure is not fig0
    assert ex.summary["msee"] < msee0  # more absorption, less secrecy
    assert _titles(ex.last_figure)[2] != _titles(fig0)[2]  # the MSEE text changed
    # gains drawn along the path changed too
    gains = lambda fig: fig.axes[1].get_lines()[0].get_ydata()  # noqa: E731
    assert not np.allclose(gains(ex.last_figure), gains(fig0))
    # the image widget holds the new PNG
    assert ex._image.value[:4] == b"\x89PNG"
    # the same numbers as the library
    p = SMALL.replace(a_f=0.02)
    m = tl.evaluate(tl.initial_design(p), p, tl.paper_drop(p))
    assert ex.summary["msee"] == pytest.approx(m.msee)
    ex.set(a_f=SMALL.a_f)
    assert ex.summary["msee"] == pytest.approx(msee0)


def test_explorer_widget_events_and_controls(explorer):
    ex = explorer
    n0 = ex.n_draws
    ex._controls["H"].value = 20.0  # as a user moving the slider
    assert ex.n_draws == n0 + 1 and ex.values["H"] == 20.0
    assert "H = 20 m" in _titles(ex.last_figure)[0]
    ex._controls["drop"].value = "7"
    assert ex.message == ""
    assert np.allclose(ex.compute()["ue"], tl.random_drop(ex.params, 7))
    ex._controls["p_ave"].value = 2.0
    assert ex.params.pb_ave == pytest.approx(1.0) and ex.params.pk_max == pytest.approx(0.8)
    ex.set(H=SMALL.H, drop="paper", p_ave=1.0)
    assert ex.params == SMALL
    assert ex.widget is not None and hasattr(ex, "_ipython_display_")


@pytest.mark.parametrize("change, words", [
    ({"T": 1.2}, "no cyclic path"),          # too short for any loop
    ({"T": 1.1}, "multiple of dt"),          # not a multiple of the slot
    ({"H": -5.0}, "H must be"),              # invalid altitude
    ({"p_ave": 0.0}, "p_ave must be > 0"),
    ({"drop": "abc"}, "drop must be 'paper'"),
])
def test_explorer_extreme_values_give_a_message(explorer, change, words):
    ex = explorer
    saved, fig0 = dict(ex.values), ex.last_figure
    ex.set(**change)  # must not raise
    assert words in ex.message
    assert words.split()[0] in ex._msg.value  # shown in the HTML widget
    assert ex.last_figure is fig0  # the last valid figure stays
    ex.values = saved  # restore without a redraw (a redraw costs a PNG)
    ex._sync_controls()
    ex._show_message("")


def test_explorer_recovers_after_invalid_value():
    ex = wd.ModelExplorer(SMALL, build_widget=False)
    ex.set(T=1.2)
    assert ex.message
    ex.set(T=10.0)
    assert ex.message == "" and ex.summary["path"]


def test_static_figure(explorer):
    sf = wd.static_figure(explorer)
    assert sf.figure is explorer.last_figure
    assert sf._repr_png_()[:4] == b"\x89PNG"
    sf2 = wd.static_figure(wd.ModelExplorer(SMALL, build_widget=False), a_f=0.01)
    assert "MSEE" in repr(sf2)
    bad = wd.ModelExplorer(SMALL.replace(T=1.2), build_widget=False)  # never valid
    assert "no cyclic path" in bad.message
    with pytest.raises(ValueError, match="no figure"):
        wd.static_figure(bad)


@pytest.fixture
def counting(monkeypatch):
    """Count real scheme computations; the 'fake' scheme is instant."""
    calls = []
    real = sch.run_scheme

    def fake_opt(params, ue, progress=False):
        # the initial design with the jamming power halved, two 'iterations'
        r = sch.SCHEMES["initial"](params, ue)
        d = r.design.with_(pb=r.design.pb * 0.5)
        m = tl.evaluate(d, params, ue)
        return sch.RunResult("fake", d, m, tl.check_constraints(d, params),
                             [r.metrics.msee, m.msee], params=params, ue=ue)

    def counted(name, params, ue, progress=False):
        calls.append((name, params.T, params.a_f))
        return real(name, params, ue, progress=progress)

    monkeypatch.setitem(sch.SCHEMES, "fake", fake_opt)
    monkeypatch.setattr(sch, "run_scheme", counted)
    return calls


def test_panel_uses_the_run_cache(counting, run_cache):
    pan = wd.OptimisationPanel(SMALL, scheme="initial", build_widget=False)
    assert pan.last_figure is None and pan.n_runs == 0 and pan.cache_dir == run_cache
    r1 = pan.run()
    assert len(counting) == 1 and pan.n_runs == 1 and r1.feasible and not r1.cache_hit
    assert pan.last_figure is not None
    r2 = pan.run()  # same setting: from the run cache, no new computation
    assert r2.cache_hit and r2.msee == r1.msee and len(counting) == 1 and pan.n_runs == 1
    pan.set(a_f=0.01)
    pan.run()
    assert len(counting) == 2
    fig_a = pan.last_figure
    pan.set(a_f=SMALL.a_f)  # back to a setting already run: shown at once
    assert len(counting) == 2 and pan.last_result.msee == r1.msee and pan.last_figure is not fig_a
    assert "cached" in pan.status
    # the runs are the disk cache's, the one reproduce reads: one file per setting
    assert len(list((run_cache / "initial").glob("*.json"))) == 2
    assert R.run_cached(R.Job("initial", SMALL.replace(a_f=0.01)), cache_dir=run_cache)["cache_hit"]
    # a new panel (a new session) shows the run at once
    again = wd.OptimisationPanel(SMALL, scheme="initial", build_widget=False)
    assert again.last_result.msee == r1.msee and "cached" in again.status and len(counting) == 2
    # the job holds scheme, parameters and the drop
    pan.set(drop=" 3 ")
    assert pan.job() == R.Job("initial", SMALL, 3)


def test_panel_end_to_end_plots(counting, run_cache):
    pan = wd.OptimisationPanel(SMALL, scheme="initial")
    assert "fake" in pan._scheme.options
    pan._scheme.value = "fake"  # as a user picking from the dropdown
    assert pan.scheme == "fake" and pan.last_figure is None
    pan._button.click()  # as a user pressing Run
    assert counting[-1][0] == "fake" and pan._bar.value == pan._bar.max
    fig = pan.last_figure
    ttl = _titles(fig)
    assert "trajectory" in ttl[0] and "power" in ttl[1] and "MSEE" in ttl[2]
    hist = fig.axes[2].get_lines()[0].get_ydata()
    assert np.allclose(hist, pan.last_result.msee_history) and len(hist) == 2
    pb_line = [ln for ln in fig.axes[1].get_lines() if ln.get_label() == "$p_b$ (jamming)"][0]
    assert np.allclose(pb_line.get_ydata(), SMALL.pb_ave * 0.5)
    # a different scheme: different plots
    pan.set(scheme="initial")
    pan.run()
    assert _titles(pan.last_figure)[2] != ttl[2]
    assert pan._image.value[:4] == b"\x89PNG"


def test_panel_invalid_setting_and_failure(counting, monkeypatch, run_cache):
    pan = wd.OptimisationPanel(SMALL, build_widget=False)
    pan.set(T=1.2)
    assert pan.run() is None and "no cyclic path" in pan.message
    pan.set(T=1.1)
    assert pan.run() is None and "multiple of dt" in pan.message

    def boom(params, ue, progress=False):
        raise RuntimeError("solver exploded")

    monkeypatch.setitem(sch.SCHEMES, "boom", boom)
    pan.set(T=10.0, scheme="boom")
    assert pan.run() is None and "solver exploded" in pan.message
    assert not (run_cache / "boom").exists()  # a failed run leaves nothing in the cache
    with pytest.raises(ValueError, match="unknown scheme"):
        pan.set(scheme="nope")


def test_panel_bar_follows_the_driver_and_tqdm_is_restored(monkeypatch, run_cache):
    """The panel stands in for bcd's tqdm during a run only, also when the run fails."""
    original = bcd.tqdm

    def stepping(params, ue, progress=False):
        with bcd.tqdm(total=5, desc="stepping", disable=not progress, leave=False) as bar:
            for i in range(3):
                bar.update(1)
                bar.set_postfix({"msee": f"{i + 1:.3f}", "block": "p1"})
                assert bcd.tqdm is not original  # the panel's stand-in, during the run
                assert pan._bar.value == i + 1 and pan._bar.max == 5
                assert f"MSEE {i + 1:.3f}" in pan._bar_text.value
        raise RuntimeError("solver exploded")

    monkeypatch.setitem(sch.SCHEMES, "stepping", stepping)
    pan = wd.OptimisationPanel(SMALL, scheme="stepping")
    assert pan.run() is None and "solver exploded" in pan.message
    assert bcd.tqdm is original
    assert [t for t in pan.progress_trace if "/" in t[2]] == [(1, 5, "1/5"), (2, 5, "2/5"), (3, 5, "3/5")]
    assert pan._bar.description == "failed"


@pytest.mark.integration  # MSEE-Seq on the paper's setup through the panel
def test_panel_runs_the_paper_setup_with_a_moving_bar(run_cache):
    """The default panel is the paper's setup (N = 100, K = 5); one MSEE-Seq run on it."""
    original = bcd.tqdm
    pan = wd.OptimisationPanel(scheme="msee-seq")
    assert pan.params == tl.Params() and (pan.params.N, pan.params.K) == (100, 5)
    res = pan.run()
    assert res.feasible and res.params.N == 100 and res.ue.shape == (5, 2)
    assert res.msee > res.msee_history[0]  # the optimisation gained
    steps = [t for t in pan.progress_trace if "/" in t[2]]
    # one bar step per block step of the driver, against one fixed cap
    assert [v for v, _, _ in steps] == list(range(1, len(res.records) + 1))
    cap = steps[0][1]
    assert all(m == cap for _, m, _ in steps) and len(res.records) < cap
    assert pan._bar.value == pan._bar.max and pan._bar.description == "done"
    assert f"{len(res.records)} iterations" in pan._bar_text.value
    assert bcd.tqdm is original  # restored after the run
    print(f"\npanel, paper setup, msee-seq: {res.wall_s:.1f} s, MSEE {res.msee:.3f} Mbit/J, "
          f"{len(res.records)} block steps")
