"""Issue 24: an inexact (P1) must not decide which block MSEE-MI picks.

(P1) stops a visit early (``patience``).  With a rule that looked at the rounded
iterates only, a visit from a good point ended while its relaxation still led
every rounding, the block reported almost no gain, and MSEE-MI's greedy choice
never picked it again (the paper's drop at p_ave = 4 W: (P1) never chosen,
53.46 Mbit/J against 60.70 with the full continuation).  These tests run the real
solvers on the setups where that happened.
"""
import pytest

import thzuur_lib as tl
from thzuur_lib.bcd import LOOSE_OPTIONS
from thzuur_lib.subproblems import solve_p1

P4W = tl.Params().with_network_power(4.0)


def test_inexact_p1_ends_near_the_full_continuation():
    """From the initial design at 4 W, the early-stopped block is within 1 % of the full one.

    The old rule stopped after three solves without a better rounding at 97.8 % of the
    full continuation (46.29 against 47.32 Mbit/J).
    """
    ue = tl.paper_drop(P4W)
    d0 = tl.initial_design(P4W)
    quick = solve_p1(d0, P4W, ue, **LOOSE_OPTIONS["p1"])
    full = solve_p1(d0, P4W, ue, patience=None)
    assert quick.info["iterations"] < full.info["iterations"]
    assert quick.info["best_value"] >= 0.99 * full.info["best_value"]
    assert tl.check_constraints(quick.design, P4W).feasible


@pytest.mark.integration
def test_msee_mi_returns_to_p1_at_4w():
    """MSEE-MI picks (P1) after its first round and ends within 2 % of the full (P1)."""
    ue = tl.paper_drop(P4W)
    mi = tl.run_scheme("msee-mi", P4W, ue)
    full = tl.run_scheme("msee-mi", P4W, ue, block_options={"p1": {"patience": None}})
    chosen = [rec["block"] for rec in mi.records]
    assert "p1" in chosen[1:], chosen
    assert mi.report.feasible and full.report.feasible
    assert mi.metrics.msee >= 0.98 * full.metrics.msee


@pytest.mark.integration
@pytest.mark.parametrize("drop, p_ave", [("paper", 1.0), ("paper", 4.0), (12, 1.0), (14, 1.0)])
def test_msee_mi_beats_the_rate_maximising_benchmark(drop, p_ave):
    """MSEE-MI's MSEE is above MASR-Seq's (random drop 12 was 38.01 against 39.70)."""
    params = tl.Params().with_network_power(p_ave)
    ue = tl.user_positions(params, drop=drop)
    mi = tl.run_scheme("msee-mi", params, ue)
    masr = tl.run_scheme("masr-seq", params, ue)
    assert mi.report.feasible
    assert mi.metrics.msee > masr.metrics.msee
