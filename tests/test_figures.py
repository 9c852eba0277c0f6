"""The figures of Section IV and the numbers the results chapter's explanations quote.

The figures are drawn from hand-made or initial-design runs (no optimiser
runs here): a full build's figures carry no mode mark, infeasible points are
drawn as crosses with a legend entry, curves that may lie under another are
drawn hollow and on top, and no text is smaller than the body text.  The
measures of :mod:`thzuur_lib.reproduce.explain` are checked on cases whose
answer is known.
"""
from __future__ import annotations

import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib.reproduce import explain as E
from thzuur_lib.reproduce import figures as F
from thzuur_lib.reproduce.style import FONT


def initial_run(params, drop="paper", scheme="initial", **over):
    """The initial design's run record (RunResult.to_json) under another scheme's name."""
    r = tl.run_scheme("initial", params, tl.user_positions(params, drop=drop)).to_json()
    r["scheme"] = scheme
    r.update(over)
    return r


@pytest.fixture(scope="module")
def p():
    return tl.Params(K=3, dt=0.2)


@pytest.fixture(scope="module")
def setup(p):
    """A default setup of every scheme (each the initial design, MSEE-MI a little higher)."""
    out = []
    for s in ("initial", "msee-mi", "msee-seq", "msee-ftrj", "msee-fpow", "masr-seq"):
        r = initial_run(p, scheme=s)
        r["msee_history"] = [r["msee_mbit_per_joule"]] * 3
        r["records"] = [{"iteration": i, "masr": r["masr_bps_per_hz"], "afpc": r["afpc_w"]}
                        for i in (1, 2)]
        out.append(({"scheme": s}, r))
    return out


def fig10_entries(p):
    """Fig. 10 at two limits; MASR-Seq's design is infeasible at the lower one."""
    out = []
    for lim in (150.0, 200.0):
        q = p.replace(P_lim=lim)
        for s in ("initial", "msee-mi", "msee-seq", "masr-seq"):
            r = initial_run(q, scheme=s)
            if s == "masr-seq" and lim == 150.0:
                r["feasible"] = False
                r["afpc_w"] = 160.0
            out.append(({"scheme": s, "P_lim": lim}, r))
    return out


def texts(fig):
    """Every text artist of a figure: labels, ticks, titles, legends, notes."""
    fig.canvas.draw()
    out = list(fig.texts)
    for ax in fig.axes:
        out += [ax.xaxis.label, ax.yaxis.label, ax.title, *ax.texts,
                *ax.get_xticklabels(), *ax.get_yticklabels()]
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
    for leg in fig.legends:
        out += leg.get_texts()
    return [t for t in out if t.get_text()]


def test_the_full_build_draws_no_mode_mark_and_a_smaller_build_does(setup):
    full = F.figure_2(setup, mode="full")
    assert not [t for t in full.texts if "full" in t.get_text()]
    reduced = F.figure_2(setup, mode="reduced")
    assert [t for t in reduced.texts if "reduced" in t.get_text()]


def test_an_infeasible_point_is_a_cross_with_a_legend_entry(p):
    fig = F.figure_10(fig10_entries(p), mode="full")
    top = fig.axes[0]
    crosses = [ln for ln in top.get_lines() if ln.get_marker() == "X" and len(ln.get_xdata())]
    assert len(crosses) == 1 and crosses[0].get_xdata()[0] == pytest.approx(150.0, abs=3.0)
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert any("infeasible" in lab for lab in labels)


def test_equal_curves_stay_visible(p, setup):
    # Fig. 10: equal schemes are drawn side by side, not on top of each other
    fig = F.figure_10(fig10_entries(p), mode="full")
    by_label = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    x_mi, x_seq = by_label["MSEE-MI"].get_xdata(), by_label["MSEE-Seq"].get_xdata()
    assert np.all(np.abs(np.asarray(x_mi) - np.asarray(x_seq)) > 0.1)
    # Fig. 2: MSEE-FTrj, which shares its first iterations with MSEE-Seq, is hollow, on top
    lines = {ln.get_label(): ln for ln in F.figure_2(setup, mode="full").axes[0].get_lines()}
    ftrj, seq = lines["MSEE-FTrj"], lines["MSEE-Seq"]
    assert ftrj.get_zorder() > seq.get_zorder() > lines["MSEE-MI"].get_zorder()
    assert ftrj.get_markerfacecolor() == "none" and ftrj.get_markersize() > seq.get_markersize()


@pytest.mark.parametrize("name", ["fig2", "fig4", "fig5", "fig6", "fig10"])
def test_no_text_is_smaller_than_the_body_text(name, p, setup):
    entries = fig10_entries(p) if name == "fig10" else setup
    fig = F.FIGURE_FUNCTIONS[name](entries, mode="reduced")
    small = [(t.get_text(), t.get_fontsize()) for t in texts(fig) if t.get_fontsize() < FONT]
    assert not small
    assert fig.get_figwidth() <= 6.5  # shown at 672 px or more of its 768 in the book's column


def test_drop_figure_names_the_worst_served_user(p):
    fig = F.drop_figure(p, ("paper", 1))
    notes = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert len(notes) == 2 and all(n.startswith("UE") and n.endswith(" m") for n in notes)


# ---------------------------------------------------------------- explain
def test_turning_points_skip_moves_inside_the_noise():
    assert E.turning_points([143.4, 153.7, 149.2, 156.2]) == [
        (0, 143.4), (1, 153.7), (2, 149.2), (3, 156.2)]
    assert E.turning_points([1.0, 2.0, 1.999, 3.0]) == [(0, 1.0), (3, 3.0)]
    assert E.turning_points([5.0, 5.0, 5.0]) == [(0, 5.0), (2, 5.0)]


def test_serving_distance_of_the_initial_design(p):
    design = tl.initial_design(p)  # serves UE1, UE2, UE3 in turn along the circle
    ang = np.radians([240.0, 180.0, 300.0])  # UE2 and UE3 in the middle of their arcs
    ue = p.R_u * np.c_[np.cos(ang), np.sin(ang)]  # UE1 across the circle from its arc
    d = E.serving_distance(design, ue)
    assert d.shape == (3,) and np.argmax(d) == 0
    assert max(d[1], d[2]) < 0.5 * d[0] and d[0] <= 2 * p.R_u


def test_velocity_changes_and_loops_of_the_initial_circle(p):
    r = initial_run(p)
    v = E.velocity_changes(r)
    speed = 2 * np.pi * p.R_u / p.T
    turn = 2 * np.pi / (p.N - 1)  # the heading turns by one step of the circle per slot
    assert v["max_dv"] == pytest.approx(2 * speed * np.sin(turn / 2), rel=0.05)
    assert v["per_slot_bound"] == p.a_max and v["physical_bound"] == pytest.approx(p.a_max * p.dt)
    loops = E.path_loops(r)
    assert loops["mean_radius"] == pytest.approx(p.R_u, rel=1e-6)
    assert loops["turns"] == pytest.approx(1.0, abs=0.05)
    assert loops["length"] == pytest.approx(loops["circle"], rel=0.05)


def test_budget_steps_keep_the_smaller_budgets_design(p):
    runs = [(x, initial_run(p.with_network_power(x))) for x in (1.0, 2.0)]
    (step,) = E.budget_steps(runs)
    assert step["feasible"] and step["from"] == 1.0 and step["to"] == 2.0
    assert step["kept"] == pytest.approx(runs[0][1]["msee_mbit_per_joule"])
