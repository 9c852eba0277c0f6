"""Faults in ``reproduce``'s disk cache: kills, two processes, damaged files.

The runs are stubs (the initial design after a short sleep, registered under
every scheme name), so a whole ``reproduce`` takes seconds; the cache, the
command line and the process handling are the real ones.  This file is also
the stub's entry point: ``python tests/test_faults.py reproduce ...`` runs the
command line with the stubs installed (``THZUUR_STUB_SLEEP`` seconds per run;
``THZUUR_STUB_DIE_AT=n`` kills the process with SIGKILL in the middle of the
n-th cache write, after half the file is on disk and before it is renamed).
"""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from setups import TINY, default_sigint
from thzuur_lib import reproduce as R
from thzuur_lib.reproduce import cache as RC
from thzuur_lib import schemes as S

HERE = Path(__file__).resolve()
ROOT = HERE.parent.parent
# montecarlo + the default setup: 18 distinct runs in tiny mode, no PNG to draw
ARGS = ["reproduce", "--mode", "tiny", "--figures", "montecarlo", "--no-progress"]
N_RUNS = len(R.all_jobs("tiny", ["montecarlo", "fig4"]))


def _stub(name):
    def run(params, ue, progress=False, **options):
        time.sleep(float(os.environ.get("THZUUR_STUB_SLEEP", "0")))
        r = S.run_initial(params, ue)
        r.scheme = name
        r.msee_history = [r.metrics.msee, r.metrics.msee]  # one "iteration"
        return r
    return run


def install_stubs(schemes=S.SCHEMES):
    for n in R.ALL_SCHEMES:
        schemes[n] = _stub(n)


def _die_in_the_middle_of_a_write(n_target: int):
    count = {"n": 0}
    real = os.fsync

    def fsync(fd):
        count["n"] += 1
        if count["n"] == n_target:
            size = os.fstat(fd).st_size
            os.ftruncate(fd, size // 2)          # half a file on disk ...
            os.kill(os.getpid(), signal.SIGKILL)  # ... and the process dies before the rename
        return real(fd)
    os.fsync = fsync


def _start(out, cache, sleep=0.25, die_at=None, extra=()):
    env = dict(os.environ, THZUUR_STUB_SLEEP=str(sleep), PYTHONUNBUFFERED="1")
    env.pop("THZUUR_STUB_DIE_AT", None)
    if die_at is not None:
        env["THZUUR_STUB_DIE_AT"] = str(die_at)
    # SIGINT back to its default in the child: pytest may run with it ignored (a background
    # job of a non-interactive shell), and the child would inherit the ignore
    return subprocess.Popen([sys.executable, str(HERE), *ARGS, "--out", str(out),
                             "--cache", str(cache), *extra], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)


def _run(out, cache, **kw):
    p = _start(out, cache, **kw)
    o, e = p.communicate(timeout=120)
    return p.returncode, o, e


def _entries(cache: Path) -> list:
    return sorted(cache.rglob("*.json"))


def _wait_for_entries(cache: Path, n: int, proc, timeout=60.0):
    t0 = time.time()
    while len(_entries(cache)) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < timeout, "no cache entries appeared"
        time.sleep(0.02)


def _outputs(out: Path) -> dict:
    """Everything reproduce wrote, minus what legitimately differs (wall times)."""
    res = {}
    for f in ("montecarlo.csv", "montecarlo_drops.csv"):
        with open(out / f) as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
        drop = [i for i, h in enumerate(rows[0]) if h == "wall_s"]
        res[f] = [[c for i, c in enumerate(r) if i not in drop] for r in rows]
    s = json.loads((out / "summary.json").read_text())
    res["default_setup"] = {k: {kk: vv for kk, vv in v.items() if kk != "wall_s"}
                            for k, v in s["default_setup"].items()}
    res["montecarlo"] = s["montecarlo"]
    return res


def _check_cache_is_whole(cache: Path) -> None:
    """Every visible entry reads back intact (no warning); no temporary file is visible as an entry."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", R.CacheCorruptionWarning)
        for f in _entries(cache):
            data = json.loads(f.read_text())
            assert RC._read_entry(f, f.stem) is not None and data["cache_key"] == f.stem
    assert not list(cache.rglob("*.corrupt"))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """One uninterrupted run into a fresh cache."""
    d = tmp_path_factory.mktemp("ref")
    rc, out, err = _run(d / "out", d / "cache", sleep=0.0)
    assert rc == 0, err
    assert f"{N_RUNS} runs (0 from the cache)" in out
    return _outputs(d / "out")


# ------------------------------------------------------------------- kills
def test_sigkill_mid_run_loses_no_finished_run(tmp_path, reference):
    cache = tmp_path / "cache"
    p = _start(tmp_path / "out", cache)
    _wait_for_entries(cache, 5, p)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    assert p.returncode == -signal.SIGKILL
    done = _entries(cache)
    assert 5 <= len(done) < N_RUNS
    _check_cache_is_whole(cache)
    rc, out, err = _run(tmp_path / "out", cache, sleep=0.0)
    assert rc == 0, err
    hits = int(out.split("(")[1].split(" from the cache")[0])
    assert hits >= len(done)                 # every run finished before the kill is reused
    assert "CacheCorruptionWarning" not in err and "warning" not in err
    assert _outputs(tmp_path / "out") == reference
    _check_cache_is_whole(cache)


def test_sigkill_in_the_middle_of_a_cache_write(tmp_path, reference):
    cache = tmp_path / "cache"
    rc, _, _ = _run(tmp_path / "out", cache, sleep=0.0, die_at=4)
    assert rc == -signal.SIGKILL
    entries = _entries(cache)
    assert len(entries) == 3                 # the 4th died half-written: not visible as an entry
    halves = [f for f in cache.rglob("*.tmp")]
    assert len(halves) == 1 and halves[0].stat().st_size > 0
    _check_cache_is_whole(cache)
    rc, out, err = _run(tmp_path / "out", cache, sleep=0.0)
    assert rc == 0 and f"{N_RUNS} runs (3 from the cache)" in out, (out, err)
    assert "warning" not in err
    assert _outputs(tmp_path / "out") == reference


def test_sigint_mid_run_stops_cleanly_and_resumes(tmp_path, reference):
    cache = tmp_path / "cache"
    p = _start(tmp_path / "out", cache)
    _wait_for_entries(cache, 4, p)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 130, err
    assert err.strip().splitlines()[-1].endswith("interrupted; finished runs are kept in the "
                                                 "cache, run it again to resume")
    assert "Traceback" not in err
    done = _entries(cache)
    assert 4 <= len(done) < N_RUNS
    assert not list(cache.rglob("*.tmp"))    # an interrupted write removes its temporary file
    _check_cache_is_whole(cache)
    rc, out, err = _run(tmp_path / "out", cache, sleep=0.0)
    assert rc == 0 and int(out.split("(")[1].split(" from")[0]) >= len(done)
    assert _outputs(tmp_path / "out") == reference


def test_interrupted_write_leaves_no_entry(stubbed, tmp_path, monkeypatch):
    p = TINY

    def interrupted(src, dst):  # Ctrl-C between writing the file and renaming it
        raise KeyboardInterrupt
    with monkeypatch.context() as m:
        m.setattr(RC.os, "replace", interrupted)
        with pytest.raises(KeyboardInterrupt):
            R.run_cached("initial", p, cache_dir=tmp_path)
    assert not _entries(tmp_path) and not list(tmp_path.rglob("*.tmp"))
    assert R.run_cached("initial", p, cache_dir=tmp_path)["cache_hit"] is False


# ------------------------------------------------------- two processes
def test_two_processes_sharing_a_cache_agree_with_one(tmp_path, reference):
    cache = tmp_path / "cache"
    a = _start(tmp_path / "a", cache, sleep=0.05)
    b = _start(tmp_path / "b", cache, sleep=0.05)
    (_, ea), (_, eb) = a.communicate(timeout=120), b.communicate(timeout=120)
    assert a.returncode == 0 and b.returncode == 0, (ea, eb)
    assert "warning" not in ea + eb
    assert _outputs(tmp_path / "a") == reference
    assert _outputs(tmp_path / "b") == reference
    assert len(_entries(cache)) == N_RUNS
    assert not list(cache.rglob("*.tmp"))
    _check_cache_is_whole(cache)


# ------------------------------------------------------ damaged files
@pytest.fixture
def stubbed(monkeypatch):
    calls = []
    for n in R.ALL_SCHEMES:
        fn = _stub(n)
        monkeypatch.setitem(S.SCHEMES, n, lambda params, ue, progress=False, _f=fn, **k:
                            (calls.append(1), _f(params, ue))[1])
    return calls


def _damage(kind: str, path: Path) -> None:
    text = path.read_text()
    if kind == "truncated":
        path.write_text(text[: len(text) // 2])
    elif kind == "empty":
        path.write_text("")
    elif kind == "binary":
        path.write_bytes(b"\x89\xff\x00garbage\xfe")
    elif kind == "flipped":                     # still valid JSON, one number changed
        d = json.loads(text)
        d["msee_mbit_per_joule"] = d["msee_mbit_per_joule"] * 1.001
        path.write_text(json.dumps(d))
    elif kind == "other-run":                   # another run's file under this name
        d = json.loads(text)
        d["cache_key"] = "0" * 32
        path.write_text(json.dumps(d))
    elif kind == "not-a-run":
        path.write_text("[1, 2, 3]")
    elif kind == "no-checksum":                 # a whole run, but nothing vouches for it
        d = json.loads(text)
        assert d.pop(RC._CHECKSUM)
        path.write_text(json.dumps(d))


@pytest.mark.parametrize("kind", ["truncated", "empty", "binary", "flipped", "other-run",
                                  "not-a-run", "no-checksum"])
def test_damaged_file_is_detected_reported_and_recomputed(kind, stubbed, tmp_path):
    p = TINY
    a = R.run_cached("msee-mi", p, cache_dir=tmp_path)
    path = tmp_path / "msee-mi" / f"{a['cache_key']}.json"
    _damage(kind, path)
    with pytest.warns(R.CacheCorruptionWarning, match="recomputing that run") as rec:
        b = R.run_cached("msee-mi", p, cache_dir=tmp_path)
    assert str(path) in str(rec[0].message)
    assert len(stubbed) == 2 and b["cache_hit"] is False
    assert path.with_name(path.name + ".corrupt").exists()      # kept as evidence
    with warnings.catch_warnings():
        warnings.simplefilter("error", R.CacheCorruptionWarning)
        c = R.run_cached("msee-mi", p, cache_dir=tmp_path)      # whole again
    assert c["cache_hit"] is True and len(stubbed) == 2
    assert c["msee_mbit_per_joule"] == a["msee_mbit_per_joule"]


def test_an_entry_without_a_checksum_is_never_used(stubbed, tmp_path):
    """One edited to double its MSEE, its checksum removed, was once reported as a gain."""
    p = TINY
    a = R.run_cached("msee-mi", p, cache_dir=tmp_path)
    path = tmp_path / "msee-mi" / f"{a['cache_key']}.json"
    d = json.loads(path.read_text())
    d.pop(RC._CHECKSUM)
    d["msee_mbit_per_joule"] *= 2
    path.write_text(json.dumps(d))
    with pytest.warns(R.CacheCorruptionWarning, match="has no checksum; moved to"):
        b = R.run_cached("msee-mi", p, cache_dir=tmp_path)
    assert b["cache_hit"] is False and len(stubbed) == 2
    assert b["msee_mbit_per_joule"] == a["msee_mbit_per_joule"]


@pytest.mark.parametrize("field, factor", [("msee_mbit_per_joule", 2.0), ("afpc_w", 0.5),
                                           ("masr_bps_per_hz", 1.5), ("feasible", None)])
def test_an_entry_edited_with_its_checksum_recomputed_is_not_believed(field, factor, stubbed,
                                                                       tmp_path):
    """The figures a reader uses are evaluated again from the entry's own design."""
    p = TINY
    a = R.run_cached("msee-mi", p, cache_dir=tmp_path)
    path = tmp_path / "msee-mi" / f"{a['cache_key']}.json"
    d = json.loads(path.read_text())
    d.pop(RC._CHECKSUM)
    d[field] = (not d[field]) if factor is None else d[field] * factor
    d[RC._CHECKSUM] = RC._digest(d)                 # as an editor who knows the rule would
    path.write_text(json.dumps(d))
    with pytest.warns(R.CacheCorruptionWarning, match=f"says {field} = .*but its design gives"):
        b = R.run_cached("msee-mi", p, cache_dir=tmp_path)
    assert b["cache_hit"] is False and len(stubbed) == 2
    assert b[field] == a[field]


def test_damaged_file_is_reported_once_by_run_many_and_the_cli(stubbed, tmp_path, capsys):
    jobs = R.all_jobs("tiny", ["fig4"])
    R.run_many(jobs, progress=False, cache_dir=tmp_path)
    key = R.cache_key(jobs[1].scheme, jobs[1].params, jobs[1].ue())
    _damage("truncated", tmp_path / jobs[1].scheme / f"{key}.json")
    with pytest.warns(R.CacheCorruptionWarning) as rec:
        out = R.run_many(jobs, progress=False, cache_dir=tmp_path)
    assert len(rec) == 1 and sum(not r["cache_hit"] for r in out) == 1
    _damage("flipped", tmp_path / jobs[1].scheme / f"{key}.json")
    from thzuur_lib import cli
    rc = cli.main(["reproduce", "--mode", "tiny", "--figures", "fig4", "--no-progress",
                   "--out", str(tmp_path / "o"), "--cache", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 0
    lines = [ln for ln in err.splitlines() if "warning" in ln]
    assert len(lines) == 1 and "fails its checksum" in lines[0] and "recomputing" in lines[0]


# ------------------------------------------------- reproduce's output folder
def _folder(out: Path) -> dict:
    return {f.name: f.read_bytes() for f in sorted(out.iterdir())}


@pytest.mark.parametrize("when", ["writing", "moving"])
def test_an_interrupted_reproduce_leaves_no_mix_that_looks_complete(when, stubbed, tmp_path,
                                                                      monkeypatch):
    """A finished tiny run, then a reduced one interrupted while it writes its files."""
    from thzuur_lib.reproduce import pipeline
    out, cache = tmp_path / "out", tmp_path / "cache"
    R.reproduce(out, mode="tiny", figures=["montecarlo"], progress=False, cache_dir=cache)
    before = _folder(out)
    assert json.loads(before["summary.json"])["mode"] == "tiny"
    if when == "writing":       # Ctrl-C once montecarlo.csv is written, before summary.json
        real = pipeline.montecarlo_table

        def table(*a, **k):
            real(*a, **k)
            raise KeyboardInterrupt
        monkeypatch.setattr(pipeline, "montecarlo_table", table)
    else:                       # Ctrl-C after the first file is moved into place
        real_replace, moved = os.replace, []

        def replace(src, dst):
            if Path(dst).parent == out:       # the output folder's files, not the cache's
                if moved:
                    raise KeyboardInterrupt
                moved.append(dst)
            return real_replace(src, dst)
        monkeypatch.setattr(pipeline.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        R.reproduce(out, mode="reduced", figures=["montecarlo"], progress=False, cache_dir=cache)
    after = _folder(out)
    assert not [n for n in after if n.startswith(".reproduce-")]   # no temporary folder left
    if when == "writing":       # nothing of the interrupted run reached the folder
        assert after == before
    else:                       # a mix, but without summary.json: it does not look finished
        assert "summary.json" not in after
    monkeypatch.undo()
    R.reproduce(out, mode="reduced", figures=["montecarlo"], progress=False, cache_dir=cache)
    assert json.loads((out / "summary.json").read_text())["mode"] == "reduced"


def test_a_full_disk_while_reproduce_writes_is_one_line_and_keeps_the_runs(stubbed, tmp_path,
                                                                          monkeypatch, capsys):
    from thzuur_lib import cli
    from thzuur_lib.reproduce import pipeline

    def full(*a, **k):
        raise OSError(28, "No space left on device", str(tmp_path / "out" / "montecarlo.csv"))
    monkeypatch.setattr(pipeline, "montecarlo_table", full)
    rc = cli.main(["reproduce", *ARGS[1:], "--out", str(tmp_path / "out"),
                   "--cache", str(tmp_path / "cache")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1, err
    assert "No space left on device" in err and "every finished run is kept in the run cache" in err
    assert len(_entries(tmp_path / "cache")) == N_RUNS
    assert not (tmp_path / "out" / "summary.json").exists()


if __name__ == "__main__":  # the stub entry point used by the subprocess tests
    install_stubs()
    if os.environ.get("THZUUR_STUB_DIE_AT"):
        _die_in_the_middle_of_a_write(int(os.environ["THZUUR_STUB_DIE_AT"]))
    from thzuur_lib.cli import main
    sys.exit(main(sys.argv[1:]))
