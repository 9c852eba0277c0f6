"""``reproduce --backend dask`` on a real cluster started from the command line.

A ``dask scheduler`` and two ``dask worker`` processes (no nanny, one thread
each) listen on 127.0.0.1 at free ports; ``python -m thzuur_lib reproduce
--mode tiny --figures fig2 --backend dask --scheduler ADDR`` (the six runs of
the default setup, real optimisers) runs into a temporary cache, one worker is
killed with SIGKILL while it computes a run, and the run must still complete,
with results equal to a local run.
"""
from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DASK = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")

pytestmark = [pytest.mark.skipif(DASK is None, reason="the dask command line is not installed"),
              pytest.mark.integration]

FIGS = ["--mode", "tiny", "--figures", "fig2", "--no-progress"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _outputs(out: Path) -> dict:
    """CSV rows and the summary's numbers, without wall times."""
    res = {}
    for f in sorted(out.glob("*.csv")):
        with open(f) as fh:
            rows = list(csv.reader(fh))
        keep = [i for i, h in enumerate(rows[0]) if "wall" not in h and "elapsed" not in h]
        res[f.name] = [[r[i] for i in keep] for r in rows]
    s = json.loads((out / "summary.json").read_text())
    res["default_setup"] = {k: {kk: vv for kk, vv in v.items() if kk != "wall_s"}
                            for k, v in s["default_setup"].items()}
    return res


def _stop(proc):
    if proc.poll() is None:
        proc.kill()
    proc.wait(timeout=30)


def test_reproduce_on_a_dask_cluster_survives_a_worker_kill(tmp_path):
    from distributed import Client
    env = dict(os.environ, PYTHONUNBUFFERED="1", OMP_NUM_THREADS="1")
    sport = _free_port()
    addr = f"tcp://127.0.0.1:{sport}"
    logs = tmp_path / "logs"
    logs.mkdir()
    procs = {}

    def start(name, args):
        fh = open(logs / f"{name}.log", "w")
        procs[name] = subprocess.Popen([DASK, *args], stdout=fh, stderr=subprocess.STDOUT,
                                       env=env, cwd=tmp_path)

    t0 = time.time()
    start("scheduler", ["scheduler", "--host", "127.0.0.1", "--port", str(sport),
                        "--no-dashboard"])
    ports = {}
    for w in ("w1", "w2"):
        ports[w] = _free_port()
        start(w, ["worker", addr, "--host", "127.0.0.1", "--worker-port", str(ports[w]),
                  "--nthreads", "1", "--no-nanny", "--no-dashboard", "--death-timeout", "60"])
    client = None
    try:
        client = Client(addr, timeout="30s")
        client.wait_for_workers(2, timeout=60)
        cmd = [sys.executable, "-m", "thzuur_lib", "reproduce", *FIGS, "--backend", "dask",
               "--scheduler", addr, "--out", str(tmp_path / "dask"),
               "--cache", str(tmp_path / "cache_dask")]
        run = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        # kill a worker while it is computing a run
        victim = None
        deadline = time.time() + 60
        while victim is None:
            assert run.poll() is None, run.communicate()
            assert time.time() < deadline, "no worker ever started a run"
            busy = [a for a, keys in client.processing().items() if keys]
            if busy:
                time.sleep(0.5)  # well inside the run (each takes seconds)
                busy = [a for a, keys in client.processing().items() if keys]
                for w, port in ports.items():
                    if any(a.endswith(f":{port}") for a in busy):
                        victim = w
                        break
            time.sleep(0.1)
        procs[victim].send_signal(signal.SIGKILL)
        procs[victim].wait(timeout=30)
        t_kill = time.time()
        out, err = run.communicate(timeout=150)
        assert run.returncode == 0, err
        assert len(client.scheduler_info()["workers"]) == 1   # the other worker did the rest
        n_runs = 12  # fig2 needs fig4's default setup; both under each reading of C3
        assert f"{n_runs} runs (0 from the cache)" in out
        assert t_kill < time.time()
    finally:
        if client is not None:
            client.close()
        for p in procs.values():
            _stop(p)
    wall_dask = time.time() - t0
    local = subprocess.run([sys.executable, "-m", "thzuur_lib", "reproduce", *FIGS,
                            "--out", str(tmp_path / "local"), "--cache", str(tmp_path / "cache_local")],
                           cwd=ROOT, env=env, capture_output=True, text=True, timeout=150)
    assert local.returncode == 0, local.stderr
    src = [json.loads((tmp_path / d / "summary.json").read_text())["library"]["source_hash"]
           for d in ("dask", "local")]
    assert src[0] == src[1], "the library's sources changed between the two runs (edited meanwhile?)"
    assert _outputs(tmp_path / "dask") == _outputs(tmp_path / "local")
    cached = sorted(p.name for p in (tmp_path / "cache_dask").rglob("*.json"))
    assert cached == sorted(p.name for p in (tmp_path / "cache_local").rglob("*.json"))
    print(f"dask part {wall_dask:.1f} s, killed {victim}")
