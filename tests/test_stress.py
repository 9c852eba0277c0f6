"""The stress command (thzuur_lib.reproduce.stress) and the command line's bad-input handling.

The real runs here are tiny (one short setting, MSEE-FPow or the initial
design); the verdicts are also checked on fake schemes that fall, crash or
return an infeasible design, so the stress test is shown able to fail.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

import thzuur_lib as tl
from setups import TINY
from thzuur_lib import cli
from thzuur_lib import schemes as S
from thzuur_lib.reproduce import stress as ST
from thzuur_lib.geometry import UsersOutsideRingWarning

ROOT = Path(__file__).resolve().parent.parent


# ------------------------------------------------------------------ settings
def test_settings_are_reproducible_and_cover_the_ranges():
    sets = [ST.draw_setting(3, i) for i in range(120)]
    assert ST.draw_setting(3, 17) == sets[17]            # independent of how many are drawn
    assert ST.draw_setting(4, 17) != sets[17]
    ks, kinds, c3, c13, outside = set(), set(), set(), set(), 0
    for st in sets:
        p = ST.setting_params(st)                         # every draw is a valid Params
        assert 1 <= p.K <= 10 and ST.N_RANGE[0] <= p.N <= ST.N_RANGE[1] and p.N >= p.K
        assert ST.T_RANGE[0] - 1e-9 <= p.T <= ST.T_RANGE[1] + 1e-9
        assert ST.A_F_RANGE[0] <= p.a_f <= ST.A_F_RANGE[1]
        assert ST.P_LIM_RANGE[0] <= p.P_lim <= ST.P_LIM_RANGE[1]
        assert math.isclose(p.pk_ave, 0.1 * st["p_ave"])
        ks.add(p.K), kinds.add(st["users"]["kind"]), c3.add(p.c3_mode), c13.add(p.c13_mode)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            ue = ST.setting_users(st, p)
        assert ue.shape == (p.K, 2)
        outside += any(issubclass(x.category, UsersOutsideRingWarning) for x in w)
        json.dumps(st)                                    # JSON-ready
    assert ks == set(range(1, 11))
    assert kinds == {"paper", "seed", "coords"}
    assert c3 == set(tl.C3_MODES) and c13 == set(tl.C13_MODES)
    assert outside > 0
    long_physical = [st for st in sets if st["changes"]["c13_mode"] == "physical"
                     and st["changes"]["T"] >= ST.T_LONG]
    assert long_physical                                   # physical C13 gets real runs too


# ------------------------------------------------------------- real tiny run
def _find(seed, pred, n=60):
    return next(st for st in (ST.draw_setting(seed, i) for i in range(n)) if pred(st))


def test_stress_tiny_real_run():
    # one setting with an initial path and one without (physical C13, short T)
    ok = _find(2, lambda st: st["changes"]["c13_mode"] == "per-slot" and st["changes"]["K"] <= 4)
    nopath = _find(2, lambda st: st["changes"]["c13_mode"] == "physical"
                   and st["changes"]["T"] < 7.5)
    res = ST.stress(max(ok["index"], nopath["index"]) + 1, seed=2,
                    schemes=["msee-fpow", "initial"], progress=False,
                    only=[ok["index"], nopath["index"]])
    runs = {(r["draw"], r["scheme"]): r for r in res["runs"]}
    assert len(runs) == 4
    for s in ("msee-fpow", "initial"):
        r = runs[(ok["index"], s)]
        assert r["status"] == "ok" and r["feasible"] is True and r["falls"] == 0
        assert r["msee"] > 0 and r["wall_s"] > 0
        n = runs[(nopath["index"], s)]
        assert n["status"] == "no-initial-path" and "no cyclic path" in n["reason"]
    assert runs[(ok["index"], "msee-fpow")]["msee"] >= runs[(ok["index"], "initial")]["msee"]
    assert runs[(ok["index"], "msee-fpow")]["attempts"]   # the solver attempts were collected
    t = res["summary"]["total"]
    assert (t["runs"], t["completed"], t["no_initial_path"]) == (4, 2, 2)
    assert t["infeasible"] == t["crashes"] == t["falls"] == 0
    text = ST.format_summary(res)
    assert "0 infeasible / 0 crashes / 0 falls; 2 without an initial path" in text
    assert "msee-fpow" in text and "NoCyclicPathError" in text


@pytest.mark.integration  # loky worker processes
def test_stress_cli_json_and_jobs(tmp_path, capsys):
    out = tmp_path / "stress.json"
    rc = cli.main(["stress", "--draws", "3", "--seed", "5", "--schemes", "initial",
                   "--json", str(out), "--no-progress", "--jobs", "2"])
    text = capsys.readouterr().out
    assert rc == 0 and "0 infeasible / 0 crashes / 0 falls" in text
    d = json.loads(out.read_text())
    assert [r["draw"] for r in d["runs"]] == [0, 1, 2]
    one = ST.stress(3, seed=5, schemes=["initial"], progress=False)
    strip = lambda rs: [{k: v for k, v in r.items() if k != "wall_s"} for r in rs]  # noqa: E731
    assert strip(d["runs"]) == json.loads(json.dumps(strip(one["runs"])))


# ----------------------------------------------- the verdicts can fail a run
def _fake(kind):
    def run(params, ue, progress=False, **options):
        r = S.run_initial(params, ue)
        m = r.metrics.msee
        if kind == "fall":
            r.msee_history = [m, 1.2 * m, 1.1 * m]
        elif kind == "crash":
            raise RuntimeError("solver blew up")
        elif kind == "infeasible":
            pk = r.design.pk.copy()
            pk[0] = 10 * params.pk_max
            r.design = r.design.with_(pk=pk)
            r.report = tl.check_constraints(r.design, params)
        elif kind == "masr-c9":  # MASR-Seq may exceed P_lim: not counted as infeasible
            r.report = tl.check_constraints(r.design, params.replace(P_lim=1.0))
            r.records = [{"masr": r.metrics.masr, "steps": [
                {"block": "p4", "status": "optimal", "info": {"attempts": ["clarabel", "scs"]}},
                {"block": "p1", "status": "exception", "reason": "ValueError: boom"}]}]
        return r
    return run


@pytest.fixture
def fakes(monkeypatch):
    for kind in ("fall", "crash", "infeasible"):
        monkeypatch.setitem(S.SCHEMES, f"fake-{kind}", _fake(kind))
    monkeypatch.setitem(S.SCHEMES, "masr-seq", _fake("masr-c9"))


def test_stress_counts_falls_crashes_and_infeasible_designs(fakes, capsys):
    st = _find(0, lambda st: st["changes"]["c13_mode"] == "per-slot")
    res = ST.stress(st["index"] + 1, seed=0, progress=False, only=[st["index"]],
                    schemes=["fake-fall", "fake-crash", "fake-infeasible", "masr-seq"])
    by = {r["scheme"]: r for r in res["runs"]}
    assert by["fake-fall"]["status"] == "fall" and by["fake-fall"]["falls"] == 1
    assert by["fake-fall"]["max_fall"] == pytest.approx(0.1 * by["fake-fall"]["start_msee"])
    assert by["fake-crash"]["status"] == "crash" and "solver blew up" in by["fake-crash"]["reason"]
    assert by["fake-infeasible"]["status"] == "infeasible"
    assert "C4" in by["fake-infeasible"]["failed"]
    m = by["masr-seq"]
    assert m["status"] == "ok" and m["feasible"] is True      # C9 exempt
    assert m["fallbacks"] == {"scs": 1} and m["block_exceptions"] == ["p1: ValueError: boom"]
    t = res["summary"]["total"]
    assert (t["falls"], t["crashes"], t["infeasible"], t["with_fallback"]) == (1, 1, 1, 1)
    rc = cli.main(["stress", "--draws", str(st["index"] + 1), "--only", str(st["index"]),
                   "--schemes", "fake-crash", "--no-progress"])
    out = capsys.readouterr().out
    assert rc == 1 and "0 infeasible / 1 crashes / 0 falls" in out
    assert "reproduce: python -m thzuur_lib stress --seed 0" in out


# ------------------------------------------------ (P1) idle-slot division
# Before the fix of issue 14, (P1)'s Term I divided by zero where the relay was
# off (bounds.z1_cvx with a = 0): a RuntimeWarning, and (P1) made no step.
def test_p1_steps_when_the_relay_is_off_in_some_slots():
    from thzuur_lib.blocks import apply_block
    from thzuur_lib.subproblems import solve_p1
    p = TINY
    ue = tl.user_positions(p, drop="paper")
    d = tl.initial_design(p)
    pu = d.pu.copy()
    pu[:5] = 0.0                       # (P2) switched the relay off in 5 slots
    pu *= p.N / (p.N - 5)              # same average relay power (C5 still holds)
    d = d.with_(pu=pu)
    assert tl.check_constraints(d, p).feasible
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        new, rec = apply_block("p1", solve_p1, d, p, ue)
    # without idle slots (P1) doubles the MSEE of this start; here it must at least move
    assert rec["accepted"] and rec["after"] > 1.05 * rec["before"], rec


# ----------------------------------------------------------------- bad input
def _ue(tmp_path, name, ue):
    f = tmp_path / name
    f.write_text(json.dumps({"ue": ue}))
    return f


def test_run_json_to_missing_folder_exits_2_fast():
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "thzuur_lib", "run", "--scheme", "msee-mi",
                           "--json", "/no/such/dir/out.json"], capture_output=True, text=True,
                          cwd=ROOT, timeout=30)
    wall = time.perf_counter() - t0
    assert proc.returncode == 2 and wall < 2.0, (proc.returncode, wall)
    assert proc.stderr.count("\n") == 1 and "/no/such/dir does not exist" in proc.stderr
    assert proc.stdout == ""


@pytest.mark.parametrize("args", [
    ["reproduce", "--mode", "tiny", "--out", "FILE"],
    ["reproduce", "--mode", "tiny", "--out", "/proc/no/such"],
    ["reproduce", "--mode", "tiny", "--out", "DIR", "--cache", "FILE"],
    ["stress", "--draws", "2", "--json", "/no/such/dir/s.json"],
    ["stress", "--draws", "2", "--json", "DIR"],
    ["run", "--scheme", "initial", "--json", "DIR"],
])
def test_output_paths_are_checked_before_any_run(args, tmp_path, capsys, monkeypatch):
    calls = []
    monkeypatch.setattr(S, "run_scheme", lambda *a, **k: calls.append(a))
    (tmp_path / "FILE").write_text("x")
    (tmp_path / "DIR").mkdir()
    args = [str(tmp_path / a) if a in ("FILE", "DIR") else a for a in args]
    rc = cli.main(args)
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and not calls, err


def test_k_is_taken_from_the_ue_file(tmp_path, capsys):
    f = _ue(tmp_path, "three.json", [[25, 0], [0, 25], [-25, 0]])
    out = tmp_path / "o.json"
    rc = cli.main(["run", "--scheme", "initial", "--ue-file", str(f), "--json", str(out),
                   "--no-progress"])
    assert rc == 0 and json.loads(out.read_text())["params"]["K"] == 3
    rc = cli.main(["run", "--scheme", "initial", "--ue-file", str(f), "--set", "K=5"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "has 3 user(s) but --set K=5" in err and "drop --set K" in err
    assert cli.main(["run", "--scheme", "initial", "--ue-file", str(f), "--set", "K=3",
                     "--no-progress"]) == 0


def test_users_outside_the_ring_are_accepted_with_a_warning(tmp_path, capsys):
    p = tl.Params().replace(K=2)
    with pytest.warns(UsersOutsideRingWarning, match="user 1 at 5.000 m"):
        ue = tl.check_users(p, [[5, 0], [0, 25]])
    assert ue.shape == (2, 2)
    with pytest.warns(UsersOutsideRingWarning, match="user 2 at 60.000 m"):
        tl.check_users(p, [[25, 0], [0, 60]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tl.check_users(p, [[25, 0], [0, 21]])     # inside: no warning
    with pytest.raises(ValueError, match="underflows"):
        tl.check_users(p, [[25, 0], [1e6, 0]])     # no rate exists that far away
    f = _ue(tmp_path, "in.json", [[5, 0], [0, 25], [-25, 0]])
    rc = cli.main(["run", "--scheme", "initial", "--ue-file", str(f), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 0 and err.count("\n") == 1 and "warning: 1 user(s) outside the drop ring" in err
    # and the optimisers run there: one MSEE-FPow step from the initial design
    p3 = tl.Params().replace(K=3, dt=0.25, T=8.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UsersOutsideRingWarning)
        ue3 = tl.check_users(p3, [[5, 0], [0, 25], [-40, 0]])
    r = tl.run_scheme("msee-fpow", p3, ue3)
    assert r.report.feasible and r.metrics.msee >= r.msee_history[0] > 0


# Each bad input tried, and what it gets.  The README's table is this list,
# generated by ``python tests/test_stress.py`` (run in an empty folder), and
# test_bad_input_table_matches_the_readme checks that it still says so.
BAD_INPUTS = [
    "run --scheme msee-mi --json /no/such/dir/out.json",
    "run --scheme msee-mi --json .",
    "reproduce --mode tiny --out notes.txt",
    "reproduce --mode tiny --out figs --jobs 0",
    "reproduce --mode tiny --out figs --scheduler tcp://127.0.0.1:1",
    "reproduce --mode tiny --out figs --figures fig99",
    "stress --draws 20 --json /no/such/dir/s.json",
    "stress --draws 0",
    "stress --draws 2 --schemes msee-mi,bogus",
    "run --scheme initial --ue-file three.json",
    "run --scheme initial --ue-file three.json --set K=5",
    "run --scheme initial --ue-file inner.json",
    "run --scheme initial --ue-file far.json",
    "run --scheme initial --ue-file missing.json",
    "run --scheme initial --ue-file notes.txt",
    "run --scheme bogus",
    "run --scheme initial --seed -1",
    "run --scheme initial --set T=2",
    "run --scheme initial --set T=10.05",
    "run --scheme initial --set T=7 --set c13_mode=physical",
    "run --scheme initial --set K=0",
    "run --scheme initial --set pk_max=0.05",
    "run --scheme initial --set c3_mode=shared",
    "run --scheme initial --set sigma2_dbm_hz=nan",
    "run --scheme initial --set beta0_db=inf",
    "run --scheme initial --set sigma2_dbm_hz=1e6",
    "run --scheme initial --set Omega=1e300",
    "run --scheme initial --set K=1e400",
    "run --scheme initial --set K=100000000",
    "run --scheme initial --set T=1e9",
    "run --scheme initial --set dt=1e-9",
    "run --scheme initial --set N=20",
    "run --scheme initial --ue-file users",
    "run --scheme initial --ue-file image.png",
    "run --scheme initial --ue-file twice.json",
    "run --scheme initial --ue-file strings.json",
    "run --scheme initial --ue-file booleans.json",
    "run --scheme initial --json broken-link.json",
    "run --scheme initial --json /dev/full",
    "THZUUR_MI_JOBS=abc run --scheme msee-mi",
    "THZUUR_CACHE=notes.txt reproduce --mode tiny --out figs",
    "reproduce --mode tiny --out figs --figures ,",
    "bound --cell 1e-4",
    "bound --no-path --schemes msee-seq,bogus",
    "bound --no-path --set T=nan",
]


def _bad_input_files(folder: Path) -> None:
    (folder / "notes.txt").write_text("not JSON\n")
    _ue(folder, "three.json", [[25, 0], [0, 25], [-25, 0]])
    _ue(folder, "inner.json", [[5, 0], [0, 25], [-25, 0], [0, -25], [21, 0]])
    _ue(folder, "far.json", [[25, 0], [0, 25], [-25, 0], [0, -25], [1e6, 0]])
    (folder / "users").mkdir()
    (folder / "image.png").write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    (folder / "twice.json").write_text('{"ue": [[25, 0], [0, 25]], "ue": [[-25, 0]]}')
    (folder / "strings.json").write_text('{"ue": [["25", "0"], [0, 25], [-25, 0]]}')
    (folder / "booleans.json").write_text('{"ue": [[25, 0], [true, 25], [-25, 0]]}')
    (folder / "broken-link.json").symlink_to(Path("gone") / "out.json")


def _normalised(msg: str) -> str:
    """A message without what differs between two runs (the name of a temporary file)."""
    import re
    import tempfile
    msg = re.sub(r"thzuur-results-\w+\.json", "thzuur-results-XXXX.json", msg)
    return msg.replace(tempfile.gettempdir() + "/", "$TMPDIR/")


def _saved_results(msg: str) -> None:
    """Remove the file that a failed write saved the results to."""
    import re
    m = re.search(r"saved in (\S+thzuur-results-\w+\.json)", msg)
    if m:
        Path(m.group(1)).unlink(missing_ok=True)


def bad_input_rows(folder: Path) -> list:
    """``[(command, exit status, message), ...]`` from running each bad input in ``folder``."""
    import contextlib
    import io
    import os
    import re
    _bad_input_files(folder)
    rows, here = [], os.getcwd()
    os.chdir(folder)
    try:
        for cmd in BAD_INPUTS:
            words = cmd.split()          # "THZUUR_CACHE=notes.txt reproduce ...": the shell's
            env = {}                     # way to set a variable for one command
            while words and re.match(r"[A-Z_]+=", words[0]):
                k, v = words.pop(0).split("=", 1)
                env[k] = v
            args = words
            saved = {k: os.environ.get(k) for k in env}
            os.environ.update(env)
            err, out = io.StringIO(), io.StringIO()
            try:
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                    rc = cli.main(args)
            finally:
                for k, v in saved.items():
                    if v is None:
                        os.environ.pop(k, None)
                    else:
                        os.environ[k] = v
            _saved_results(err.getvalue())
            lines = [_normalised(ln) for ln in err.getvalue().strip().splitlines()]
            if rc == 0:  # accepted: the warning (if any) and the K it ran with
                k = _k_of(out.getvalue())
                msg = (lines[0] + "; " if lines else "") + f"runs with K = {k}"
            else:
                assert len(lines) == 1, (cmd, lines)
                msg = lines[0]
            rows.append((cmd, rc, msg.replace("python -m thzuur_lib: ", "")))
    finally:
        os.chdir(here)
    return rows


def _k_of(text: str) -> int:
    line = next(ln for ln in text.splitlines() if "ASR per user" in ln)
    return line.count(",") + 1


def bad_input_table(folder: Path) -> str:
    rows = bad_input_rows(folder)
    out = ["| input (`python -m thzuur_lib ...`) | exit | what it prints |", "|---|---|---|"]
    for cmd, rc, msg in rows:
        out.append(f"| `{cmd}` | {rc} | {msg.replace('|', '/')} |")
    return "\n".join(out)


def _this_machine(text: str) -> str:
    """``text`` without the numbers of the memory cap, which are this machine's own."""
    import re
    text = re.sub(r"this machine's [\d.]+ GiB", "this machine's M GiB", text)
    return re.sub(r"at most (N|K) = \d+", r"at most \1 = n", text)


def test_bad_input_table_matches_the_readme(tmp_path, monkeypatch):
    readme = _this_machine((ROOT / "README.md").read_text())
    table = bad_input_table(tmp_path)
    accepted = {"run --scheme initial --ue-file three.json", "run --scheme initial --ue-file inner.json"}
    for line, cmd in zip(table.splitlines()[2:], BAD_INPUTS):
        rc = 0 if cmd in accepted else 2
        assert line.startswith(f"| `{cmd}` | {rc} | "), line
    for line in table.splitlines()[2:]:
        assert _this_machine(line) in readme, f"README's bad-input table is out of date: {line}"


if __name__ == "__main__":  # print the README's table
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        print(bad_input_table(Path(d)))
