"""Sweeps on a real Dask cluster on loopback (a ``dask scheduler`` and two ``dask worker``
processes started here, in another working directory): an edited recipe gives the new results on
the same long-lived workers; draws need no file of the client's; a scheduler without workers, a
port that accepts and never answers, a refused port and an address that is none exit 2 within
the connect timeout, before any flight; a worker on other code is refused; a worker killed
mid-sweep leaves the draws table as it was; SIGTERM and Ctrl-C end a sweep within seconds."""

import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers import ROOT, run_cli
from helpers import SWEEP_DISTURBANCE as DISTURBANCE
from helpers import SWEEP_MODEL as MODEL

from quadsyn.recipe import load_recipe

pytest.importorskip("distributed")

# every draw reads three files on the client: the plant's model.yaml, the reference CSV and the
# controller's artifact; none of them is on the workers' path
RECIPE = """
name: dask-tiny
model: model.yaml
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.02
  sweep: {runs: 3, seed: 4}
  scenarios:
    - name: hover
      duration_s: 3
      reference: {type: csv, path: ref.csv}
      initial: {eta: [0, 0, 1, 0]}
      plant: {type: model, path: model.yaml, disturbance: identified, period_jitter: 0.05,
              mismatch: {drag: [0.8, 1.2]}}
      controllers: [kin]
"""
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _cli(*args, **kw):
    t0 = time.perf_counter()
    code, out, err = run_cli(*args, **kw)
    return code, out, err, time.perf_counter() - t0


@pytest.fixture(scope="module")
def proj(tmp_path_factory):
    d = tmp_path_factory.mktemp("dask-proj")
    (d / "model.yaml").write_text(yaml.safe_dump({**MODEL.to_dict(), "disturbance": DISTURBANCE}))
    t = np.linspace(0, 4, 41)
    pd.DataFrame({"t": t, "x": np.minimum(t, 1.0), "y": 0.5 * np.sin(t), "z": 1.0 + 0 * t,
                  "psi": 0 * t}).to_csv(d / "ref.csv", index=False)
    (d / "r.yaml").write_text(RECIPE)
    code, _, err = run_cli("synthesize", d / "r.yaml", "--out", d / "synthesize")
    assert code == 0, err
    return d


def _start(args, cwd, log):
    return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd, env=ENV,
                            stdout=log, stderr=subprocess.STDOUT)


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


def _scheduler(d: Path, log):
    """A ``dask scheduler`` process on loopback and its address."""
    file = d / "scheduler.json"
    proc = _start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                   "--scheduler-file", str(file)], d, log)
    for _ in range(600):
        if file.is_file() and file.stat().st_size:
            return proc, json.loads(file.read_text())["address"]
        time.sleep(0.1)
    _stop([proc])
    raise RuntimeError("the scheduler did not start")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two single-threaded workers, each its own process, the workers in an
    empty working directory of their own; yields the scheduler's address."""
    from distributed import Client
    d = tmp_path_factory.mktemp("dask-cluster")
    (d / "workers").mkdir()
    with open(d / "cluster.log", "w") as log:
        sched, address = _scheduler(d, log)
        procs = [sched]
        try:
            for _ in range(2):
                procs.append(_start(["worker", address, "--nthreads", "1", "--nworkers", "1",
                                     "--no-dashboard", "--death-timeout", "60"],
                                    d / "workers", log))
            with Client(address, timeout=60, set_as_default=False) as c:
                c.wait_for_workers(2, timeout=120)
            yield address
        finally:
            _stop(procs[1:] + procs[:1])


@pytest.fixture(scope="module")
def bare(tmp_path_factory):
    """A real scheduler on loopback with no worker."""
    d = tmp_path_factory.mktemp("dask-bare")
    with open(d / "scheduler.log", "w") as log:
        sched, address = _scheduler(d, log)
        try:
            yield address
        finally:
            _stop([sched])


def _draws(folder: Path) -> pd.DataFrame:
    return pd.read_csv(folder / "draws.csv")


def _validate(proj, out, *args):
    code, _, err, dt = _cli("validate", proj / "r.yaml", "--controllers", proj / "synthesize",
                            "--out", out, *args)
    assert code == 0, err
    return _draws(out), dt


def test_an_edited_recipe_gives_the_new_results_on_the_same_workers(proj, cluster, tmp_path):
    from quadsyn.stages.validate import load_controllers, run_sweep
    dask = ("--backend", "dask", "--scheduler", cluster)
    before, t1 = _validate(proj, tmp_path / "before", *dask)
    text = (proj / "r.yaml").read_text()
    try:
        (proj / "r.yaml").write_text(text.replace("drag: [0.8, 1.2]", "drag: [0.3, 0.4]"))
        after, t2 = _validate(proj, tmp_path / "after", *dask)
        edited = load_recipe(proj / "r.yaml")          # the edited recipe flown here, serially
        local, _ = run_sweep(edited, load_controllers(edited, proj / "synthesize", None), 3, 4)
        # as validate writes draws.csv
        local = pd.read_csv(io.StringIO(local.to_csv(index=False, float_format="%.6g")))
    finally:
        (proj / "r.yaml").write_text(text)
    print(f"dask sweeps: {t1:.1f} s, then {t2:.1f} s after the edit")
    assert before["ok"].all() and after["ok"].all()
    pd.testing.assert_frame_equal(after, local)          # the edited recipe, not the cached one
    assert not np.allclose(after["steady_rmse_x"], before["steady_rmse_x"])


def test_draws_need_no_file_of_the_client(proj, cluster, tmp_path):
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.fly import flights
    from quadsyn.stages.validate import load_controllers, run_sweep
    copy = tmp_path / "copy"
    shutil.copytree(proj, copy)
    recipe = load_recipe(copy / "r.yaml")
    arts = load_controllers(recipe, copy / "synthesize", None)
    content = flights(recipe, arts)
    serial, _ = run_sweep(recipe, arts, 3, 4, "serial", content)
    shutil.rmtree(copy)             # the recipe, model, reference and controllers: all gone
    with DrawPool("dask", scheduler=cluster, connect_timeout=30) as pool:
        table, summary = run_sweep(recipe, arts, 3, 4, pool, content)
    assert table["ok"].all(), table["error"].tolist()
    pd.testing.assert_frame_equal(table, serial)
    assert summary["hover"]["kin"]["failed"] == 0


class SilentPort:
    """A TCP port that accepts connections and never answers."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.held = []
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                self.held.append(self.sock.accept()[0])
            except OSError:
                return

    def close(self):
        self.sock.close()
        for c in self.held:
            c.close()


def _refused_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


TIMEOUT_S = 3.0


@pytest.mark.parametrize("case", ["no workers", "silent port", "refused port", "no address"])
def test_a_cluster_that_cannot_run_the_sweep_exits_2_before_any_flight(proj, bare, case,
                                                                       tmp_path):
    silent = SilentPort() if case == "silent port" else None
    address = {"no workers": bare,
               "silent port": f"tcp://127.0.0.1:{silent.port}" if silent else "",
               "refused port": f"tcp://127.0.0.1:{_refused_port()}",
               "no address": "tcp://127.0.0.1:port"}[case]
    from quadsyn.errors import ClusterError
    from quadsyn.sim.sweep import DrawPool
    try:
        code, out, err, dt = _cli("--progress", "validate", proj / "r.yaml", "--controllers",
                                  proj / "synthesize", "--out", tmp_path / "v", "--backend",
                                  "dask", "--scheduler", address, "--connect-timeout",
                                  TIMEOUT_S)
        t0 = time.perf_counter()                 # the same, without starting Python
        with pytest.raises(ClusterError, match=r"^--scheduler "):
            DrawPool("dask", scheduler=address, connect_timeout=TIMEOUT_S).__enter__()
        inside = time.perf_counter() - t0
    finally:
        if silent:
            silent.close()
    print(f"{case}: exit {code} after {dt:.2f} s, refused in {inside:.2f} s in-process "
          f"(timeout {TIMEOUT_S:g} s): {err.strip()}")
    assert code == 2
    assert inside < TIMEOUT_S + 5
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --scheduler ") and address in lines[0]
    assert {"no workers": "has no workers", "silent port": "did not answer",
            "refused port": "connection refused",
            "no address": "is not a Dask scheduler address"}[case] in lines[0]
    assert "hover" not in err and not (tmp_path / "v").exists()     # no flight, nothing written
    assert dt < TIMEOUT_S + 60                       # generous: a busy machine starts Python slowly


def test_a_worker_on_other_code_is_refused_naming_the_package(proj, bare, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(ROOT / "quadsyn", other / "quadsyn",
                    ignore=shutil.ignore_patterns("__pycache__"))
    with open(other / "quadsyn" / "sim" / "rk4.py", "a") as f:
        f.write("\n# a worker with an edited copy of quadsyn\n")
    worker = subprocess.Popen([sys.executable, "-m", "dask", "worker", bare, "--nthreads", "1",
                               "--no-dashboard"], cwd=tmp_path, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL,
                              env={**os.environ, "PYTHONPATH": str(other)})
    try:
        code, _, err, dt = _cli("validate", proj / "r.yaml", "--controllers",
                                proj / "synthesize", "--out", tmp_path / "v", "--backend",
                                "dask", "--scheduler", bare, "--connect-timeout", 60)
    finally:
        _stop([worker])
    print(f"version mismatch: exit {code} after {dt:.2f} s: {err.strip()}")
    assert code == 2
    assert "runs quadsyn code " in err and "where this client runs " in err and bare in err
    from quadsyn.sim.cluster import environment
    assert environment()["quadsyn code"] in err


def test_sigterm_and_ctrl_c_end_a_sweep_within_seconds(proj, cluster, tmp_path):
    cases = [("local", signal.SIGINT, True), ("dask", signal.SIGTERM, False)]
    for backend, sig, group in cases:
        args = ["--progress", "validate", str(proj / "r.yaml"), "--controllers",
                str(proj / "synthesize"), "--out", str(tmp_path / backend), "--runs", "2000",
                "--backend", backend]
        if backend == "dask":
            args += ["--scheduler", cluster]
        p = subprocess.Popen([sys.executable, "-m", "quadsyn.cli", *args], env=ENV,
                             stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
                             start_new_session=True)
        lines = []
        for line in p.stderr:                       # the nominal flight is done ...
            lines.append(line)
            if line.startswith("validate: hover"):
                break
        time.sleep(4)                               # ... and the sweep under way
        t0 = time.perf_counter()
        (os.killpg if group else os.kill)(p.pid, sig)   # Ctrl-C reaches the whole group
        rest = p.stderr.read()
        code = p.wait(timeout=120)
        dt = time.perf_counter() - t0
        print(f"{backend}: {signal.Signals(sig).name} -> exit {code} after {dt:.2f} s")
        assert code == 128 + sig, "".join(lines) + rest
        assert ("interrupted" if sig == signal.SIGINT else "terminated") in rest
        assert "Traceback" not in rest and "2000/2000" not in rest
        assert dt < 20                                  # the issue asks for a few seconds
        assert not (tmp_path / backend).exists()


def test_a_worker_killed_mid_sweep_leaves_the_table_as_it_was(proj, cluster):
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.fly import fly_task
    from quadsyn.stages.validate import flights, load_controllers, sweep_tasks
    recipe = load_recipe(proj / "r.yaml")
    arts = load_controllers(recipe, proj / "synthesize", None)
    content, tasks = flights(recipe, arts), sweep_tasks(recipe, 8, 4)
    with DrawPool("serial") as pool:
        serial = pool.run(fly_task, tasks, content)
    killed = []
    with DrawPool("dask", scheduler=cluster, connect_timeout=60) as pool:
        pids = pool.client.run(os.getpid)

        def kill_one(done, total):
            if done == 1:
                busy = pool.client.processing()
                victim = max(busy, key=lambda w: len(busy[w]))
                os.kill(pids[victim], signal.SIGKILL)
                killed.append((victim, len(busy[victim])))
        t0 = time.perf_counter()
        draws = pool.run(fly_task, tasks, content, progress=kill_one)
        dt = time.perf_counter() - t0
    print(f"killed {killed} after the first draw; the sweep finished in {dt:.1f} s")
    assert killed and killed[0][1] >= 1               # it held draws when it died
    assert draws == serial


def test_run_connects_before_synthesize(proj, tmp_path):
    address = f"tcp://127.0.0.1:{_refused_port()}"
    code, out, err, dt = _cli("run", proj / "r.yaml", "--out", tmp_path / "run", "--backend",
                              "dask", "--scheduler", address)
    print(f"run, refused port: exit {code} after {dt:.2f} s")
    assert code == 2 and out == "", err
    assert err.startswith(f"error: --scheduler {address}: connection refused")
    assert not (tmp_path / "run" / "synthesize").exists()
