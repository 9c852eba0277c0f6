"""Reproduction infrastructure: disk cache, parallel runs, figure specs, outputs.

Every test uses fake schemes (monkeypatched into the registry) or the fast
``initial`` scheme, so nothing here runs an optimiser.
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json

import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib import cli
from thzuur_lib import reproduce as R
from thzuur_lib.reproduce import cache as RC
from thzuur_lib import schemes as S
from thzuur_lib.initial import initial_design
from thzuur_lib.metrics import evaluate


def _fake(name, calls):
    """A scheme that returns the initial design with a made-up 2-step history."""
    def run(params, ue, progress=False):
        calls.append((name, params, np.asarray(ue).tolist()))
        r = S.run_initial(params, ue)
        r.scheme = name
        m = r.metrics
        if name != "initial":  # a fake 10 % gain
            r.metrics = dataclasses.replace(m, msee=1.1 * m.msee)
        r.msee_history = [m.msee, 1.05 * m.msee, r.metrics.msee]
        r.records = [{"iteration": i, "block": "p1", "msee": m.msee, "masr": m.masr,
                      "afpc": m.afpc, "elapsed_s": 0.0, "steps": [{"x": np.float64(1.0)}]}
                     for i in (1, 2)]
        return r
    return run


@pytest.fixture
def calls(monkeypatch):
    log = []
    for n in R.ALL_SCHEMES:
        monkeypatch.setitem(S.SCHEMES, n, _fake(n, log))
    # the fakes report a made-up MSEE that their design does not give; the cache
    # rightly refuses such an entry (tests/test_faults.py shows it), so here, where
    # only the cache's bookkeeping is under test, its design check is switched off
    monkeypatch.setattr(RC, "_figures_mismatch", lambda data: None)
    return log


def _strip(d):
    """A run dict without the fields that legitimately differ between runs."""
    d = dict(d)
    for k in ("wall_s", "cache_hit"):
        d.pop(k, None)
    d["records"] = [{k: v for k, v in rec.items() if k != "elapsed_s"} for rec in d["records"]]
    return d


# --------------------------------------------------------------------- cache
def test_second_call_is_a_cache_hit(calls, tmp_path):
    p = tl.Params()
    a = R.run_cached("msee-mi", p, "paper", cache_dir=tmp_path)
    b = R.run_cached("msee-mi", p, "paper", cache_dir=tmp_path)
    assert len(calls) == 1
    assert a["cache_hit"] is False and b["cache_hit"] is True
    assert _strip(a) == _strip(b) and a["wall_s"] == b["wall_s"]
    assert a["scheme"] == "msee-mi" and a["drop"] == "paper"
    assert a["msee_history"][-1] == pytest.approx(a["msee_mbit_per_joule"])
    json.dumps(a)  # JSON-able, numpy scalars included
    files = list((tmp_path / "msee-mi").glob("*.json"))
    assert len(files) == 1 and files[0].stem == a["cache_key"]


def test_cache_is_invalidated_by_params_drop_scheme_and_source(calls, tmp_path, monkeypatch):
    p = tl.Params()
    R.run_cached("initial", p, cache_dir=tmp_path)
    R.run_cached("initial", p.replace(a_f=0.01), cache_dir=tmp_path)
    assert len(calls) == 2
    R.run_cached("initial", p, drop=3, cache_dir=tmp_path)
    assert len(calls) == 3
    R.run_cached("msee-seq", p, cache_dir=tmp_path)
    assert len(calls) == 4
    R.run_cached(R.Job("initial", p.replace(a_f=0.01)), cache_dir=tmp_path)  # cached
    assert len(calls) == 4
    monkeypatch.setattr(RC, "source_hash", lambda: "a changed library")
    R.run_cached("initial", p, cache_dir=tmp_path)
    assert len(calls) == 5
    monkeypatch.setattr(tl, "__version__", "9.9.9")
    R.run_cached("initial", p, cache_dir=tmp_path)
    assert len(calls) == 6


def test_source_hash_and_default_cache_dir(monkeypatch, tmp_path):
    h = R.source_hash()
    assert len(h) == 64 and h == R.source_hash()
    monkeypatch.setenv("THZUUR_CACHE", str(tmp_path / "c"))
    assert R.default_cache_dir() == tmp_path / "c"
    monkeypatch.delenv("THZUUR_CACHE")
    assert R.default_cache_dir().parts[-2:] == (".cache", "thzuur")


def test_damaged_cache_entry_is_recomputed(calls, tmp_path):
    p = tl.Params()
    a = R.run_cached("initial", p, cache_dir=tmp_path)
    (tmp_path / "initial" / f"{a['cache_key']}.json").write_text("{not json")
    with pytest.warns(R.CacheCorruptionWarning):  # reported (more in test_faults.py)
        b = R.run_cached("initial", p, cache_dir=tmp_path)
    assert len(calls) == 2 and b["cache_hit"] is False


def test_run_many_dedupes_keeps_order_and_uses_cache(calls, tmp_path):
    p = tl.Params()
    jobs = [R.Job("initial", p), R.Job("msee-mi", p), R.Job("initial", p), R.Job("initial", p, 1)]
    out = R.run_many(jobs, n_jobs=1, progress=True, cache_dir=tmp_path)
    assert [r["scheme"] for r in out] == ["initial", "msee-mi", "initial", "initial"]
    assert out[0] is out[2] and out[3]["drop"] == 1
    assert len(calls) == 3
    again = R.run_many(jobs, n_jobs=1, progress=False, cache_dir=tmp_path)
    assert len(calls) == 3 and all(r["cache_hit"] for r in again)


def test_scheme_runs_rebuild_run_results_from_the_cache(calls, tmp_path):
    p = tl.Params()
    runs = R.scheme_runs(("initial", "msee-fpow"), p, "paper", n_jobs=1, cache_dir=tmp_path)
    assert list(runs) == ["initial", "msee-fpow"] and len(calls) == 2
    again = R.scheme_runs(("initial", "msee-fpow"), p, "paper", n_jobs=1, cache_dir=tmp_path)
    assert len(calls) == 2                       # both read from the cache
    ue = tl.paper_drop(p)
    for name, res in again.items():
        assert isinstance(res, S.RunResult) and res.scheme == name
        direct = S.run_initial(p, ue)            # the fakes return the initial design
        np.testing.assert_array_equal(res.design.q, direct.design.q)
        # metrics and report are evaluated again from the design, not copied: the fake
        # MSEE-FPow stored a made-up 10 % gain, the rebuilt run has the exact value
        assert res.metrics.msee == pytest.approx(direct.metrics.msee, rel=1e-12)
        assert res.report.feasible and res.design.meta.get("path") == "circle"
        assert res.msee_history == runs[name].msee_history
    assert again["msee-fpow"].msee_history[-1] == pytest.approx(1.1 * direct.metrics.msee)
    with pytest.raises(ValueError, match="no params or ue"):
        S.RunResult.from_json({"scheme": "initial", "design": {}, "msee_history": []})


# ------------------------------------------------------------------- specs
def test_figure_specs_cover_fig2_to_fig10():
    assert list(R.FIGURES) == [f"fig{i}" for i in range(2, 11)]
    fig2 = {lab["scheme"] for lab, _ in R.figure_runs("fig2", "full")}
    assert fig2 == {"msee-mi", "msee-seq", "msee-ftrj", "msee-fpow"}
    fig3 = R.figure_runs("fig3", "full")
    assert sorted({lab["T"] for lab, _ in fig3}) == [7.0, 10.0, 20.0]
    assert {lab["scheme"] for lab, _ in fig3} == set(R.ALL_SCHEMES)
    for lab, job in R.figure_runs("fig9", "full"):
        assert job.params == tl.Params().with_network_power(lab["p_ave"])
    for lab, job in R.figure_runs("fig10", "full"):
        assert job.params.P_lim == lab["P_lim"]
    mc = R.figure_runs("montecarlo", "full")
    assert sorted({lab["seed"] for lab, _ in mc}) == list(range(10))
    with pytest.raises(ValueError, match="unknown figure"):
        R.figure_runs("fig11", "full")


def test_reduced_mode_is_smaller_than_full():
    full, red = R.MODES["full"], R.MODES["reduced"]
    for name in ("fig3_T", "a_f", "T", "p_ave", "P_lim", "seeds"):
        assert 2 <= len(getattr(red, name)) <= 3 < len(getattr(full, name)) or name == "fig3_T"
        assert set(getattr(red, name)) <= set(getattr(full, name))
    assert len(full.seeds) >= 10 and full.seeds[:10] == tuple(range(10))
    assert {1.0, 8.0} <= set(red.p_ave) and {1.0, 8.0} <= set(full.p_ave)
    assert len(R.all_jobs("reduced")) < len(R.all_jobs("full"))
    assert red.base_params() == tl.Params() == full.base_params()


@pytest.mark.parametrize("mode", ["full", "reduced", "tiny"])
def test_every_sweep_point_has_a_feasible_initial_design(mode):
    """T a multiple of dt, and the initial design meets C1 to C14 (P_lim included)."""
    m = R.MODES[mode]
    base = m.base_params()
    checks = [base.replace(T=T) for T in set(m.T) | set(m.fig3_T)]
    checks += [base.replace(P_lim=x) for x in m.P_lim]
    checks += [base.with_network_power(x) for x in m.p_ave]
    checks += [base.replace(a_f=x) for x in m.a_f]
    for p in checks:
        d = initial_design(p)
        assert tl.check_constraints(d, p).feasible, p
    afpc = evaluate(initial_design(base), base, tl.paper_drop(base)).afpc
    assert min(m.P_lim) > afpc  # the initial design meets C9 at the lowest P_lim
    assert min(m.P_lim) > R.lowest_flight_power(base)  # below it no path is feasible


def test_default_mode_from_environment(monkeypatch):
    monkeypatch.delenv("THZUUR_BOOK_MODE", raising=False)
    assert R.default_mode() == "full"
    monkeypatch.setenv("THZUUR_BOOK_MODE", "reduced")
    assert R.default_mode() == "reduced"
    monkeypatch.setenv("THZUUR_BOOK_MODE", "bogus")
    with pytest.raises(ValueError, match="unknown mode 'bogus'"):
        R.figure_runs("fig2")


# ----------------------------------------------------------------- outputs
@pytest.mark.integration  # every figure of the tiny mode
def test_reproduce_tiny_writes_every_file(calls, tmp_path):
    out = tmp_path / "out"
    s = R.reproduce(out, mode="tiny", progress=False, cache_dir=tmp_path / "cache")
    n_runs = len(calls)
    assert n_runs == s["runs"]["distinct"] == s["runs"]["computed"] == len(R.all_jobs("tiny"))
    assert sorted(map(repr, R.reproduce_jobs("tiny"))) == sorted(map(repr, R.all_jobs("tiny")))
    for i in range(2, 11):
        assert (out / f"fig{i}.png").stat().st_size > 1000
        rows = list(csv.reader((out / f"fig{i}.csv").open()))
        assert rows[0][0] == "mode" and len(rows) > 1 and all(r[0] == "tiny" for r in rows[1:])
    mc = list(csv.DictReader((out / "montecarlo.csv").open()))
    assert {r["scheme"] for r in mc} == set(R.ALL_SCHEMES)
    assert all(r["mode"] == "tiny" and r["n_drops"] == "2" for r in mc)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mode"] == "tiny"
    assert set(summary["gain_pct_over_initial"]) == set(R.OPT_SCHEMES)
    assert summary["gain_pct_over_initial"]["msee-mi"] == pytest.approx(10.0)  # 1.1 x initial
    assert summary["iterations"] == {"msee-mi": 2, "msee-seq": 2, "masr-seq": 2}
    assert set(summary["msee_mi_minus_initial_mbit_per_joule"]) == {"1", "8"}
    assert "masr_seq_msee_mbit_per_joule" in summary and summary["paper"]["iterations"]["msee-seq"] == 29
    # both readings of C3: the default setup and Fig. 9 again with the shared budget
    assert set(summary["c3_readings"]) == {"per-user", "sum"}
    assert summary["c3_readings"]["sum"]["gain_pct_over_initial"]["msee-mi"] == pytest.approx(10.0)
    for name in R.C3_SUM_FIGURES:
        assert (out / f"{name}_sum.png").stat().st_size > 1000
    assert not (out / "fig7_sum.png").exists()
    claims = summary["claims"]
    for c3 in R.C3_READINGS:
        mine = [c for c in claims if c["c3_mode"] == c3]
        assert len(mine) >= 12 and len({c["figure"] for c in mine}) >= 5
    assert len({c["figure"] for c in claims}) >= 7
    assert {c["verdict"] for c in claims} <= {"holds", "partly", "does not hold"}
    for c in claims:
        assert c["claim"] and c["evidence"] and isinstance(c["numbers"], dict)
    # a second reproduction reads everything from the cache
    s2 = R.reproduce(out, mode="tiny", progress=False, cache_dir=tmp_path / "cache",
                     figures=["fig2"])
    assert len(calls) == n_runs and s2["runs"]["computed"] == 0


def test_cli_parser_and_errors(calls, tmp_path, capsys):
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    cli.add_reproduce_parser(sub)
    args = parser.parse_args(["reproduce", "--out", str(tmp_path / "o"), "--mode", "tiny",
                              "--no-progress", "--cache", str(tmp_path / "c"),
                              "--figures", "fig2,fig10"])
    assert args.func is cli.cmd_reproduce and args.jobs == 1 and args.backend == "loky"
    assert cli.cmd_reproduce(args) == 0
    assert "mode tiny" in capsys.readouterr().out
    assert (tmp_path / "o" / "fig10.png").exists() and not (tmp_path / "o" / "fig3.png").exists()
    bad = parser.parse_args(["reproduce", "--out", str(tmp_path / "o"), "--jobs", "0"])
    with pytest.raises(ValueError, match="--jobs"):
        cli.cmd_reproduce(bad)
    bad = parser.parse_args(["reproduce", "--out", str(tmp_path / "o"), "--scheduler", "tcp://x:1"])
    with pytest.raises(ValueError, match="only used with --backend dask"):
        cli.cmd_reproduce(bad)


def test_bad_arguments_raise_value_error(calls, tmp_path):
    p = tl.Params()
    job = R.Job("initial", p)
    with pytest.raises(ValueError, match="unknown backend"):
        R.run_many([job], backend="spark", cache_dir=tmp_path)
    with pytest.raises(ValueError, match="only used with --backend dask"):
        R.run_many([job], backend="loky", scheduler="tcp://127.0.0.1:8786", cache_dir=tmp_path)
    for n in (0, -2, 1.5, True):
        with pytest.raises(ValueError, match="n_jobs"):
            R.run_many([job], n_jobs=n, cache_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown scheme 'nope'"):
        R.run_many([R.Job("nope", p)], cache_dir=tmp_path)
    with pytest.raises(ValueError, match="drop must be"):
        R.run_cached("initial", p, drop=-1, cache_dir=tmp_path)
    with pytest.raises(ValueError, match="needs params"):
        R.run_cached("initial", cache_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown mode"):
        R.reproduce(tmp_path / "o", mode="huge", cache_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown figure"):
        R.reproduce(tmp_path / "o", mode="tiny", figures=["fig1"], cache_dir=tmp_path)
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ValueError, match="not a directory"):
        R.reproduce(tmp_path / "afile", mode="tiny", cache_dir=tmp_path)
    assert calls == []


# ---------------------------------------------------------------- backends
@pytest.mark.integration  # a Dask LocalCluster and loky worker processes
def test_dask_local_cluster_matches_loky(tmp_path):
    """The real 'initial' scheme on three drops: loky processes and a dask cluster agree."""
    distributed = pytest.importorskip("distributed")
    p = tl.Params().replace(K=3, dt=0.2)
    jobs = [R.Job("initial", p, d) for d in ("paper", 0, 1)]
    loky = R.run_many(jobs, n_jobs=2, backend="loky", progress=False, cache_dir=tmp_path / "l")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask = R.run_many(jobs, n_jobs=2, backend="dask", scheduler=cluster.scheduler_address,
                          progress=False, cache_dir=tmp_path / "d")
        again = R.run_many(jobs, backend="dask", scheduler=cluster, progress=False,
                           cache_dir=tmp_path / "d")
    assert [_strip(a) for a in loky] == [_strip(b) for b in dask]
    assert not any(r["cache_hit"] for r in dask) and all(r["cache_hit"] for r in again)
    assert [r["drop"] for r in dask] == ["paper", 0, 1]
    assert len(list((tmp_path / "d" / "initial").glob("*.json"))) == 3


def test_second_reading_of_c3_is_cheap_and_only_for_its_figures():
    """The shared-budget reading adds only the default setup and Fig. 9's sweep."""
    for mode in R.MODES:
        one = R.all_jobs(mode, readings=("per-user",))
        both = R.all_jobs(mode)
        extra = [j for j in both if j not in set(one)]
        assert all(j.params.c3_mode == "sum" for j in extra)
        m = R.MODES[mode]
        assert len(extra) == len(R.ALL_SCHEMES) * len(set(m.c3_sum_p_ave or m.p_ave) | {1.0})
        assert {1.0, 8.0} <= set(m.c3_sum_p_ave or m.p_ave)
    runs = R.figure_runs("fig9", "full", c3_mode="sum")
    assert {j.params.c3_mode for _, j in runs} == {"sum"}
    with pytest.raises(ValueError, match="not run under"):
        R.figure_runs("fig7", "full", c3_mode="sum")
    with pytest.raises(ValueError, match="c3_mode must be"):
        R.figure_runs("fig2", "full", c3_mode="bogus")


def test_failed_constraints_leave_out_what_a_scheme_drops_by_design():
    """MASR-Seq leaves C9 out by design: its C9 failure is reported apart, with the setting."""
    from thzuur_lib.reproduce import pipeline, results as rs
    viol = {f"C{i}": {"holds": True, "violation": 0.0, "unit": ""} for i in range(1, 15)}
    viol["C9"] = {"holds": False, "violation": 13.68, "unit": "W"}
    base = tl.Params()
    run = {"scheme": "masr-seq", "drop": "paper", "violations": viol,
           "params": base.replace(P_lim=145.0).to_dict(derived=False)}
    assert rs.failed(run) == {} and rs.failed(run, dropped=True) == {"C9": (13.68, "W")}
    assert pipeline._failure_label(run, base, dropped=True) == \
        "masr-seq drop=paper P_lim=145: C9 by 13.7 W"
    other = dict(run, scheme="msee-seq")
    assert rs.failed(other) == {"C9": (13.68, "W")} and rs.failed(other, dropped=True) == {}
    assert pipeline._failure_label(other, base) == "msee-seq drop=paper P_lim=145: C9 by 13.7 W"


def test_summary_lists_infeasible_runs_apart_from_dropped_constraints(tmp_path, monkeypatch):
    """In reproduce's summary a failed C9 is 'dropped by design' for MASR-Seq and
    'infeasible' for MSEE-Seq (fake schemes: the initial design, C9 marked failed)."""
    def run(name):
        def f(params, ue, progress=False):
            r = S.run_initial(params, ue)
            r.scheme = name
            if name in ("masr-seq", "msee-seq"):
                r.report.results["C9"] = dataclasses.replace(r.report.results["C9"], holds=False,
                                                             violation=2.5)
            return r
        return f
    for n in R.ALL_SCHEMES:
        monkeypatch.setitem(S.SCHEMES, n, run(n))
    s = R.reproduce(tmp_path / "out", mode="tiny", progress=False, cache_dir=tmp_path / "c",
                    figures=["fig2"], readings=("per-user",))
    assert s["runs"]["infeasible"] == ["msee-seq drop=paper: C9 by 2.5 W"]
    assert s["runs"]["dropped_by_design"] == ["masr-seq drop=paper: C9 by 2.5 W"]
