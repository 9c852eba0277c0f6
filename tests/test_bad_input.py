"""Bad input gets one line and exit status 2, before anything is computed.

Every parameter with NaN, infinities and huge values; the memory cap on N
and K; a derived name; user files that are folders, unreadable, binary,
with a key twice or with strings and booleans for numbers; output paths and
the run cache's folder checked first; a result file that cannot be written
after all.  The README's bad-input table (``tests/test_stress.py``) shows
the messages.
"""
from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

import thzuur_lib as tl
from setups import ROOT
from thzuur_lib import cli
from thzuur_lib import schemes as S

NUMERIC = [f.name for f in dataclasses.fields(tl.Params)
           if isinstance(getattr(tl.Params(), f.name), (int, float))
           and not isinstance(getattr(tl.Params(), f.name), bool)]
POINTS = ["q_I", "q_b"]
VALUES = ["nan", "inf", "-inf", "1e300", "-1e300"]


@pytest.fixture
def no_runs(monkeypatch):
    """Fail loudly if anything is run: every check must come first."""
    calls = []
    monkeypatch.setattr(S, "run_scheme", lambda *a, **k: calls.append(a))
    from thzuur_lib.reproduce import runner, stress
    monkeypatch.setattr(runner, "run_cached", lambda *a, **k: calls.append(a))
    monkeypatch.setattr(stress, "run_one", lambda *a, **k: calls.append(a))
    return calls


def _main(args, capsys):
    t0 = time.perf_counter()
    rc = cli.main(args)
    wall = time.perf_counter() - t0
    out, err = capsys.readouterr()
    return rc, out, err, wall


def test_every_numeric_parameter_is_listed():
    assert set(NUMERIC) == set(tl.params.RANGES) | {"K"}


@pytest.mark.parametrize("value", VALUES)
@pytest.mark.parametrize("name", NUMERIC + POINTS)
def test_nan_inf_and_huge_values_of_every_parameter_exit_2_at_once(name, value, no_runs, capsys):
    setting = f"{name}={value},0" if name in POINTS else f"{name}={value}"
    rc, out, err, wall = _main(["run", "--scheme", "msee-mi", "--set", setting], capsys)
    assert rc == 2 and err.count("\n") == 1 and "error:" in err, (setting, rc, err)
    assert name in err and not no_runs and out == ""
    assert wall < 1.0, (setting, wall)


def _timed(args):
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "thzuur_lib", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=60)
    return proc, time.perf_counter() - t0


@pytest.fixture(scope="module")
def start_s():
    """The interpreter's start and the command line's imports here: ``params`` computes nothing."""
    return min(_timed(["params"])[1] for _ in range(2))


@pytest.mark.parametrize("setting", ["sigma2_dbm_hz=nan", "K=1e400", "T=1e9", "Omega=1e300"])
def test_bad_values_exit_2_fast_from_the_shell(setting, start_s):
    """Some of the issue's cases as a user types them: under a second beyond the start.

    (The test above tries every parameter in this process.)
    """
    proc, wall = _timed(["run", "--scheme", "msee-mi", "--set", setting])
    assert proc.returncode == 2, (setting, proc.returncode, proc.stderr[-2000:])
    assert proc.stderr.count("\n") == 1 and proc.stdout == ""
    assert wall < start_s + 1.0, (setting, wall, start_s)


def test_the_memory_cap_names_the_numbers():
    mem = tl.params.machine_memory_bytes()
    n_max = int(0.5 * mem) // ((256 + 64 * 5) * 1024)
    with pytest.raises(ValueError, match=rf"more than half of this machine's "
                                         rf"{mem / 2 ** 30:.1f} GiB of memory: at most "
                                         rf"N = {n_max} slots with K = 5 \(lower T or raise dt\)"):
        tl.Params().replace(T=1e9)
    with pytest.raises(ValueError, match=r"K = 100000000 users need about .* at most K = \d+ "
                                         r"users with N = 100"):
        tl.Params().replace(K=100_000_000)
    tl.Params().replace(T=200.0)                 # 2000 slots fit on any machine of 4 GiB
    assert tl.params.run_memory_bytes(100, 5) < 60 * 2 ** 20


def test_a_derived_name_says_what_to_change(capsys):
    rc, _, err, _ = _main(["run", "--scheme", "initial", "--set", "N=20"], capsys)
    assert rc == 2 and "N is derived: N = T / dt" in err and "e.g. T=2 for N = 20" in err
    with pytest.raises(ValueError, match="P0 is derived from delta, rho, s, A, Omega and r_rotor"):
        tl.Params().replace(P0=3.0)


@pytest.mark.parametrize("value", ["25", True, None, [25]])
def test_parameters_must_be_numbers_not_strings_or_booleans(value):
    with pytest.raises(ValueError, match="H must be a finite number"):
        tl.Params().replace(H=value)
    with pytest.raises(ValueError, match="q_I must be two finite numbers"):
        tl.Params().replace(q_I=(value, 0.0))


# ----------------------------------------------------------------- user files
def _write(tmp_path, name, text):
    f = tmp_path / name
    f.write_bytes(text if isinstance(text, bytes) else text.encode())
    return f


@pytest.mark.parametrize("name, content, words", [
    ("twice.json", '{"ue": [[25, 0]], "ue": [[0, 25]]}', "the key 'ue' appears twice"),
    ("strings.json", '{"ue": [["25", "0"], [0, 25]]}', 'user 1 has "25" (str)'),
    ("booleans.json", '{"ue": [[25, 0], [true, 25]]}', "user 2 has true (bool)"),
    ("nan.json", '{"ue": [[NaN, 0]]}', "NaN is not a number"),
    ("image.png", b"\x89PNG\r\n\x1a\n\x00\x00", "not a text file (byte 0x89 at position 0"),
    ("huge.json", '{"ue": [[1e400, 0]]}', "coordinates must be finite"),
])
def test_a_bad_user_file_is_one_line_naming_it(name, content, words, tmp_path, no_runs, capsys):
    f = _write(tmp_path, name, content)
    rc, _, err, _ = _main(["run", "--scheme", "initial", "--ue-file", str(f)], capsys)
    assert rc == 2 and err.count("\n") == 1 and not no_runs, err
    assert f"--ue-file {f}" in err and words in err, err


def test_a_folder_or_an_unreadable_user_file_is_one_line(tmp_path, no_runs, capsys, monkeypatch):
    rc, _, err, _ = _main(["run", "--scheme", "initial", "--ue-file", str(tmp_path)], capsys)
    assert rc == 2 and err.count("\n") == 1 and f"--ue-file {tmp_path} is a folder" in err
    f = _write(tmp_path, "locked.json", '{"ue": [[25, 0]]}')

    def denied(self):
        raise PermissionError(13, "Permission denied", str(self))
    monkeypatch.setattr(Path, "read_bytes", denied)   # root reads any file, so simulate it
    rc, _, err, _ = _main(["run", "--scheme", "initial", "--ue-file", str(f)], capsys)
    assert rc == 2 and err.count("\n") == 1 and not no_runs
    assert f"--ue-file {f}: cannot be read (Permission denied)" in err


@pytest.mark.parametrize("ue", [[["25", "0"]], [[True, 0.0]], [[25.0, False]]])
def test_check_users_refuses_strings_and_booleans(ue):
    with pytest.raises(ValueError, match="must be numbers"):
        tl.check_users(tl.Params().replace(K=1), ue)


# ------------------------------------------------------------------ outputs
def test_a_broken_symlink_for_json_is_refused_before_any_run(tmp_path, no_runs, capsys):
    link = tmp_path / "out.json"
    link.symlink_to(tmp_path / "no" / "such" / "target.json")
    rc, _, err, _ = _main(["run", "--scheme", "initial", "--json", str(link)], capsys)
    assert rc == 2 and err.count("\n") == 1 and "is a broken symbolic link" in err
    assert not no_runs


def _saved_file(err: str) -> Path:
    assert "the results are saved in " in err, err
    return Path(err.split("the results are saved in ")[1].split(" instead")[0])


def test_a_full_disk_is_one_line_and_the_results_are_saved_elsewhere(capsys):
    """/dev/full: every write fails with ENOSPC, as on a full disk (after the run)."""
    rc, out, err, _ = _main(["run", "--scheme", "initial", "--no-progress", "--json",
                             "/dev/full"], capsys)
    assert rc == 2 and err.count("\n") == 1, err
    assert "--json /dev/full: cannot write the file (No space left on device)" in err
    saved = _saved_file(err)
    try:
        assert json.loads(saved.read_text())["scheme"] == "initial"
        assert "scheme initial: MSEE" in out         # and printed before the write
    finally:
        saved.unlink()


def test_a_failed_write_keeps_the_old_file_whole(tmp_path, capsys, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text('{"old": true}')
    real = os.fsync

    def full(fd):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "fsync", full)
    rc, _, err, _ = _main(["run", "--scheme", "initial", "--no-progress", "--json",
                           str(target)], capsys)
    monkeypatch.setattr(os, "fsync", real)
    assert rc == 2 and err.count("\n") == 1
    assert json.loads(target.read_text()) == {"old": True}          # never half a file
    assert not list(tmp_path.glob(".out.json.*"))                    # no temporary file left
    _saved_file(err).unlink()


def test_run_json_is_written_atomically_with_the_old_permissions(tmp_path, capsys):
    target = tmp_path / "out.json"
    target.write_text("{}")
    target.chmod(0o640)
    assert cli.main(["run", "--scheme", "initial", "--no-progress", "--json", str(target)]) == 0
    assert json.loads(target.read_text())["scheme"] == "initial"
    assert target.stat().st_mode & 0o777 == 0o640


def test_thzuur_cache_naming_a_file_is_refused_before_any_run(tmp_path, no_runs, capsys,
                                                              monkeypatch):
    notes = _write(tmp_path, "notes.txt", "x")
    monkeypatch.setenv("THZUUR_CACHE", str(notes))
    rc, _, err, wall = _main(["reproduce", "--mode", "tiny", "--out", str(tmp_path / "figs"),
                              "--no-progress"], capsys)
    assert rc == 2 and err.count("\n") == 1 and not no_runs
    assert f"THZUUR_CACHE {notes} exists and is not a directory" in err
    assert wall < 1.0


def test_thzuur_mi_jobs_that_is_not_a_number_is_refused_before_any_run(no_runs, capsys,
                                                                        monkeypatch):
    monkeypatch.setenv("THZUUR_MI_JOBS", "abc")
    rc, _, err, _ = _main(["run", "--scheme", "msee-mi"], capsys)
    assert rc == 2 and err.count("\n") == 1 and not no_runs
    assert "THZUUR_MI_JOBS must be a positive integer" in err and "'abc'" in err


def test_figures_naming_nothing_is_refused(tmp_path, no_runs, capsys):
    rc, _, err, _ = _main(["reproduce", "--mode", "tiny", "--out", str(tmp_path / "figs"),
                           "--figures", ","], capsys)
    assert rc == 2 and "--figures ',' names no figure" in err and not no_runs


def test_more_jobs_than_cores_is_a_warning(tmp_path, capsys, monkeypatch):
    from thzuur_lib.cli import experiments as E
    cores = os.cpu_count() or 1
    seen = {}
    monkeypatch.setattr(E._stress, "stress", lambda draws, **k: seen.update(k) or {
        "summary": {"total": {"infeasible": 0, "crashes": 0, "falls": 0}}})
    monkeypatch.setattr(E._stress, "format_summary", lambda res: "table")
    rc, _, err, _ = _main(["stress", "--draws", "1", "--jobs", str(cores + 1)], capsys)
    assert rc == 0 and seen["n_jobs"] == cores + 1
    assert err.count("\n") == 1 and (f"warning: --jobs {cores + 1} is more than the {cores} "
                                     "core(s) of this machine") in err
    rc, _, err, _ = _main(["stress", "--draws", "1", "--jobs", str(cores)], capsys)
    assert rc == 0 and err == ""
