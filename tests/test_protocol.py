"""The block protocol of thzuur_lib.subproblems.common: one shape for the four blocks."""
from __future__ import annotations

import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib import bcd
from thzuur_lib.constraints import check_constraints
from thzuur_lib.subproblems import BLOCK_SPECS, BLOCKS, INFO_KEYS, block_options
from thzuur_lib.subproblems.common import project_power, rate_weight, report_value, scheduled_pairs

P = tl.Params().replace(K=2, T=8.0, dt=0.4)        # N = 20
UE = tl.paper_drop(P)
D0 = tl.initial_design(P)


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_every_block_reports_the_shared_info_keys(name):
    opts = {"p1": {"max_iter": 3}, "p3": {"max_iter": 2}, "p4": {"max_rounds": 2}}.get(name, {})
    prop = BLOCKS[name](D0, P, UE, **opts)
    missing = set(INFO_KEYS) - set(prop.info)
    assert not missing, f"{name} lacks {sorted(missing)}"
    info = prop.info
    assert info["iterations"] >= 1
    assert len(info["statuses"]) == len(info["attempts"]) == info["iterations"]
    assert len(info["exact_trace"]) == info["iterations"] + 1
    assert info["exact_trace"][0] == pytest.approx(tl.evaluate(D0, P, UE).msee, rel=1e-12)
    assert isinstance(info["stop"], str) and info["stop"]
    assert 0 <= info["best_iter"] <= info["iterations"]
    if info["best_iter"]:      # the returned design is the candidate of that solve
        assert tl.evaluate(prop.design, P, UE).msee == pytest.approx(
            info["exact_trace"][info["best_iter"]], rel=1e-12)


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_a_block_changes_only_its_own_variables(name):
    prop = BLOCKS[name](D0, P, UE, **({"max_iter": 2} if name in ("p1", "p3") else
                                      {"max_rounds": 2} if name == "p4" else {}))
    fields = ("zeta", "pk", "pu", "pb", "q", "v")
    moved = {f for f in fields if not np.array_equal(getattr(prop.design, f), getattr(D0, f))}
    assert moved and moved <= set(BLOCK_SPECS[name].changes)


def test_block_specs_cover_every_constraint_once():
    names = list(check_constraints(D0, P).results)
    assert names == [f"C{i}" for i in range(1, 15)]
    owned = [c for spec in BLOCK_SPECS.values() for c in spec.constraints]
    assert sorted(owned, key=lambda c: int(c[1:])) == names


def test_unknown_block_option_is_an_error_not_a_silent_rejection():
    with pytest.raises(ValueError, match="unknown option"):
        bcd.run_sequential(D0, P, UE, ["p2"], block_options={"p2": {"max_iters": 3}})
    with pytest.raises(ValueError, match="unknown block"):
        bcd.run_sequential(D0, P, UE, ["p5"])
    assert "patience" in block_options(BLOCKS["p1"]) and "max_rounds" in block_options(BLOCKS["p4"])
    with pytest.raises(TypeError):
        BLOCKS["p2"](D0, P, UE, max_iters=3)


def test_shared_helpers():
    assert rate_weight(50) == pytest.approx(1 / (100 * np.log(2)))
    pairs = scheduled_pairs(D0)
    assert pairs.M == int(((D0.zeta > 0) & (D0.pk > 0)).sum())
    np.testing.assert_allclose(np.asarray(pairs.A.sum(axis=1)).ravel(),
                               D0.zeta.sum(axis=0) * rate_weight(D0.N))
    x = project_power(np.array([3.0, -1.0, 0.5]), p_max=2.0, p_ave=0.5)
    assert x.max() <= 2.0 and x.min() >= 0.0 and x.mean() <= 0.5 + 1e-15
    assert report_value(0.5, 100.0, P, "masr") == 0.5
    assert report_value(0.5, 100.0, P, "msee") == pytest.approx(tl.metrics.mbit_per_joule(0.5, 100.0, P))
    assert report_value(None, 100.0, P, "msee") is None
