"""The book's conceptual diagrams draw what the parameters and the design say.

Each test reads the drawn artists back (by their ``gid``) and checks their
place against the model: the users where the drop puts them, the UAV at
height H over its slot's position, the links between the right nodes, the
two phases in the two halves of the slot, the blocks of MSEE-Seq in a row
and those of MSEE-MI side by side; and that no text is smaller than the
book's body text or falls off the figure.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib.presentation import diagrams as D


@pytest.fixture(scope="module")
def setup():
    p = tl.Params()
    return p, tl.paper_drop(p), tl.initial_design(p)


def one(fig, gid):
    found = D.find(fig, gid)
    assert len(found) == 1, (gid, found)
    return found[0]


def centre(patch):
    return np.array([patch.get_x() + patch.get_width() / 2, patch.get_y() + patch.get_height() / 2])


def texts(fig):
    return [t for t in fig.findobj(matplotlib.text.Text) if t.get_text().strip()]


# ------------------------------------------------------------------ scenario
def test_project_is_a_turn_then_a_tilt():
    # a point on the x axis, turned by 90 degrees, lies on the y axis: it moves up by sin(elev)
    assert np.allclose(D.project([10.0, 0.0], 0.0, elev=30.0, azim=90.0), [0.0, 5.0])
    # height adds cos(elev) per metre
    assert np.allclose(D.project([0.0, 0.0], 4.0, elev=60.0, azim=0.0), [0.0, 2.0])


def test_scenario_places_users_bs_and_uav_from_the_model(setup):
    p, ue, d = setup
    slot = 13
    fig = D.scenario_figure(p, ue, d.q, d.zeta, slot=slot, elev=25.0, azim=-10.0)
    view = dict(elev=25.0, azim=-10.0)
    users = one(fig, "users").get_offsets()
    assert np.allclose(users, D.project(ue, 0.0, **view))
    assert np.allclose(one(fig, "bs").get_xydata()[0], D.project(p.q_b, 0.0, **view))
    assert np.allclose(one(fig, "uav").get_xydata()[0], D.project(d.q[slot], p.H, **view))
    # the served user is the one the schedule names in this slot
    k = int(np.argmax(d.zeta[slot]))
    assert np.allclose(one(fig, "served-user").get_offsets()[0], D.project(ue[k], 0.0, **view))
    # the path is drawn at height H, slot by slot
    assert np.allclose(one(fig, "path").get_xydata(), D.project(d.q, p.H, **view))


def test_scenario_links_join_the_right_nodes(setup):
    p, ue, d = setup
    slot = 40                                   # in the third user's block
    k = int(np.argmax(d.zeta[slot]))
    assert k == 2
    fig = D.scenario_figure(p, ue, d.q, d.zeta, slot=slot)
    uav = D.project(d.q[slot], p.H)
    bs = D.project(p.q_b, 0.0)
    user = D.project(ue[k], 0.0)
    for gid, start, end in (("link-phase1", user, uav), ("link-jam", bs, uav),
                            ("link-phase2", uav, bs)):
        a = one(fig, gid)
        assert np.allclose(a.xyann, start) and np.allclose(a.xy, end), gid


def test_scenario_follows_the_parameters(setup):
    _, ue, _ = setup
    lo, hi = tl.Params(), tl.Params(H=20.0, R1=15.0, R2=35.0)
    f_lo = D.scenario_figure(lo, ue, azim=0.0)
    f_hi = D.scenario_figure(hi, ue, azim=0.0)
    # a higher UAV (no path: it sits at q_I) is drawn higher by dH cos(elev)
    dy = one(f_hi, "uav").get_xydata()[0, 1] - one(f_lo, "uav").get_xydata()[0, 1]
    assert dy == pytest.approx(10.0 * np.cos(np.radians(28.0)))
    # the rings' half-widths on the page are the radii
    for fig, par in ((f_lo, lo), (f_hi, hi)):
        for gid, r in (("ring-R1", par.R1), ("ring-R2", par.R2)):
            x = one(fig, gid).get_xdata()
            assert np.ptp(x) / 2 == pytest.approx(r, rel=1e-3), gid
        words = " ".join(t.get_text() for t in texts(fig))
        assert f"= {par.H:.0f} m" in words and f"= {par.R2:.0f} m" in words
    # without a schedule, the user nearest to the UAV is the one served
    near = int(np.argmin(np.linalg.norm(ue - np.asarray(lo.q_I), axis=1)))
    assert np.allclose(one(f_lo, "served-user").get_offsets()[0], D.project(ue[near], 0.0, azim=0.0))


# ------------------------------------------------------------------ timeline
@pytest.mark.parametrize("dt", [0.1, 0.2])
def test_timeline_puts_each_transmission_in_its_phase(dt):
    p = tl.Params(dt=dt)
    fig = D.slot_timeline_figure(p, user=3)
    half = dt / 2
    for gid, (t0, t1) in (("tx-user", (0, half)), ("tx-jam", (0, half)),
                          ("rx-relay", (0, half)), ("tx-relay", (half, dt)),
                          ("rx-bs", (half, dt))):
        box = one(fig, gid)
        assert t0 <= box.get_x() and box.get_x() + box.get_width() <= t1 + 1e-12, gid
    lane = {g: centre(one(fig, g))[1] for g in ("tx-user", "tx-relay", "tx-jam")}
    # user above UAV above BS; phase-1 arrows end at the UAV, the phase-2 arrow at the BS
    assert lane["tx-user"] > lane["tx-relay"] > lane["tx-jam"]
    a1, aj, a2 = one(fig, "link-phase1"), one(fig, "link-jam"), one(fig, "link-phase2")
    assert a1.xyann[1] > a1.xy[1] > lane["tx-relay"] > aj.xy[1] > aj.xyann[1]
    assert a1.xy[0] < half and aj.xy[0] < half and a2.xy[0] > half
    assert a2.xyann[1] > a2.xy[1] > lane["tx-jam"]
    words = " ".join(t.get_text() for t in texts(fig))
    assert f"{1e3 * half:.0f} ms" in words and "s_{3}" in words


def test_timeline_prints_the_slots_secrecy_rate():
    p = tl.Params()
    fig = D.slot_timeline_figure(p, R_b=3.0, R_u=1.2)
    assert "$R_{sec}$ = 0.90" in one(fig, "rates-text").get_text()
    fig = D.slot_timeline_figure(p, R_b=1.0, R_u=1.5)    # the relay hears better: no secrecy
    assert "$R_{sec}$ = 0.00" in one(fig, "rates-text").get_text()
    assert not D.find(D.slot_timeline_figure(p), "rates-text")


# ---------------------------------------------------------------- block loop
def test_block_loop_seq_is_a_chain_and_mi_a_fan():
    fig = D.block_loop_figure()
    seq = [centre(one(fig, f"seq-P{i}")) for i in range(1, 5)]
    gates = [centre(one(fig, f"seq-accept-{i}")) for i in range(1, 5)]
    assert all(a[0] < b[0] for a, b in zip(seq, seq[1:]))           # one after the other
    assert len({round(c[1], 9) for c in seq}) == 1
    for b, g in zip(seq, gates):                                     # each gate under its block
        assert g[0] == pytest.approx(b[0]) and g[1] < b[1]
    for i in range(1, 4):                  # the next block starts from the gate's verdict
        a = one(fig, f"seq-next-{i}")
        assert a.xyann[0] > gates[i - 1][0] and a.xy[0] < seq[i][0]
    mi = [centre(one(fig, f"mi-P{i}")) for i in range(1, 5)]
    mgates = [centre(one(fig, f"mi-accept-{i}")) for i in range(1, 5)]
    cur, best = centre(one(fig, "mi-current")), centre(one(fig, "mi-best"))
    assert len({round(c[0], 9) for c in mi}) == 1                    # side by side, in parallel
    assert len({round(c[1], 9) for c in mi}) == 4
    for b, g in zip(mi, mgates):                                     # every proposal is judged
        assert g[1] == pytest.approx(b[1]) and cur[0] < b[0] < g[0] < best[0]
    for i in range(1, 5):                  # all fan out of one design and into the choice
        assert np.allclose(one(fig, f"mi-fan-{i}").xyann, one(fig, "mi-fan-1").xyann)
        assert np.allclose(one(fig, f"mi-in-{i}").xy, one(fig, "mi-in-1").xy)
    assert "apply_block" in one(fig, "accept-note").get_text()


def test_block_loop_names_the_stopping_tolerance():
    words = lambda fig: " ".join(t.get_text() for t in texts(fig))
    assert "10^{-3}" in words(D.block_loop_figure(tl.Params()))
    assert "10^{-4}" in words(D.block_loop_figure(tl.Params(eps1=1e-4)))


# ------------------------------------------------------------- readability
@pytest.mark.parametrize("draw", ["scenario", "timeline", "loop"])
def test_text_is_body_size_and_stays_on_the_figure(setup, draw):
    p, ue, d = setup
    fig = {"scenario": lambda: D.scenario_figure(p, ue, d.q, d.zeta, slot=13),
           "timeline": lambda: D.slot_timeline_figure(p, R_b=3.1, R_u=1.2),
           "loop": lambda: D.block_loop_figure(p)}[draw]()
    assert fig.get_figwidth() <= D.COLUMN_IN + 1e-9
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    W, Hh = fig.bbox.width, fig.bbox.height
    shown = texts(fig)
    assert len(shown) >= 5
    for t in shown:
        assert t.get_fontsize() >= D.TEXT_PT, (t.get_text(), t.get_fontsize())
        bb = t.get_window_extent(renderer)
        assert bb.x0 >= -0.5 and bb.y0 >= -0.5 and bb.x1 <= W + 0.5 and bb.y1 <= Hh + 0.5, \
            (t.get_text(), bb.bounds, (W, Hh))
    # text inside a box stays inside it
    for patch in fig.findobj(lambda a: isinstance(a, matplotlib.patches.FancyBboxPatch)
                             and a.get_gid()):
        label = D.find(fig, f"{patch.get_gid()}-text")
        if label:
            pb = patch.get_window_extent(renderer)
            tb = label[0].get_window_extent(renderer)
            assert pb.x0 - 1 <= tb.x0 and tb.x1 <= pb.x1 + 1, (patch.get_gid(), tb.bounds, pb.bounds)


def test_scenario_symbols_name_the_served_user_and_the_two_distances(setup):
    p, ue, d = setup
    slot = 32
    k = int(np.argmax(d.zeta[slot]))
    fig = D.scenario_figure(p, ue, d.q, d.zeta, slot=slot, symbols=True)
    words = [t.get_text() for t in texts(fig)]
    assert f"UE{k + 1} $q_{{{k + 1}}}$" in words and "UAV at $q[n]$" in words
    # d_ku sits beside the user-UAV link (within a few metres of its midpoint)
    mid = 0.5 * (D.project(ue[k], 0.0) + D.project(d.q[slot], p.H))
    assert np.linalg.norm(np.asarray(one(fig, "symbol-dku").get_position()) - mid) < 3.0
    assert one(fig, "symbol-dbu").get_text() == "$d_{bu}[n]$"
    assert not D.find(D.scenario_figure(p, ue, d.q, d.zeta, slot=slot), "symbol-dku")


def test_a_diagram_shows_itself_as_a_png_without_pyplot(setup):
    # the book's cells end with a diagram; IPython shows it through _repr_png_
    p, ue, d = setup
    for fig in (D.scenario_figure(p, ue, d.q, d.zeta), D.slot_timeline_figure(p),
                D.block_loop_figure(p)):
        png = fig._repr_png_()
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        width = int.from_bytes(png[16:20], "big")           # the IHDR chunk's width, px
        assert 0.8 * 100 * D.COLUMN_IN <= width <= 100 * D.COLUMN_IN + 5
