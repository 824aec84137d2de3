"""How long each Dask fault takes to be answered, on a real cluster on loopback.

    python benchmarks/dask_faults.py [--timeout 3] [--runs 8]

Starts a ``dask scheduler`` and two ``dask worker`` processes (in an empty working directory of
their own) and a second scheduler without workers, writes a tiny recipe (a kinematic controller
on a 3 s hover, its plant's model.yaml and a reference CSV read from files) and prints, per case,
the exit code and wall time of the CLI (a fresh Python: imports included) and, for the address
faults, the time :class:`quadsyn.sim.sweep.DrawPool` takes to refuse in this process:

- no workers, a silent port (accepts, never answers), a refused port, no address: exit 2;
- the stale-recipe case: a sweep, an edit of the recipe, a sweep on the same workers: the second
  equals a serial run of the edited recipe;
- the recipe's folder deleted before the sweep is submitted: the table equals a serial run;
- a worker SIGKILLed after the first draw: the table equals a serial run;
- SIGTERM and Ctrl-C (SIGINT to the process group) during a sweep: the time to exit.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
RECIPE = """
name: dask-faults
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
      plant: {type: model, path: model.yaml, period_jitter: 0.05, mismatch: {drag: [0.8, 1.2]}}
      controllers: [kin]
"""


def project(d: Path) -> Path:
    from quadsyn.models.velocity import VelocityModel, diagonal_params
    model = VelocityModel(diagonal_params([0.24, 0.23, 0.34, 0.19], [0.90, 0.94, 0.94, 1.05]),
                          np.array([0.2, 0.2, 0.15, 0.1]))
    (d / "model.yaml").write_text(yaml.safe_dump(model.to_dict()))
    t = np.linspace(0, 4, 41)
    pd.DataFrame({"t": t, "x": np.minimum(t, 1.0), "y": 0.5 * np.sin(t), "z": 1.0 + 0 * t,
                  "psi": 0 * t}).to_csv(d / "ref.csv", index=False)
    (d / "r.yaml").write_text(RECIPE)
    cli("synthesize", d / "r.yaml", "--out", d / "synthesize", check=True)
    return d


def cli(*args, check=False):
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", *map(str, args)], env=ENV,
                       capture_output=True, text=True)
    if check and p.returncode:
        raise SystemExit(p.stderr)
    return p.returncode, p.stderr.strip(), time.perf_counter() - t0


def dask(args, cwd, log):
    return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd, env=ENV, stdout=log,
                            stderr=subprocess.STDOUT)


def scheduler(d: Path, log):
    file = d / f"scheduler-{time.monotonic_ns()}.json"
    proc = dask(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                 "--scheduler-file", str(file)], d, log)
    while not (file.is_file() and file.stat().st_size):
        time.sleep(0.1)
    return proc, json.loads(file.read_text())["address"]


def silent_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    held = []

    def accept():
        while True:
            try:
                held.append(s.accept()[0])
            except OSError:
                return
    threading.Thread(target=accept, daemon=True).start()
    return s, s.getsockname()[1]


def refused_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def address_faults(d, bare, timeout):
    from quadsyn.errors import ClusterError
    from quadsyn.sim.sweep import DrawPool
    sock, port = silent_port()
    cases = {"no workers": bare, "silent port": f"tcp://127.0.0.1:{port}",
             "refused port": f"tcp://127.0.0.1:{refused_port()}",
             "no address": "tcp://127.0.0.1:port"}
    print(f"\naddress faults (--connect-timeout {timeout:g} s)")
    print(f"{'case':<14}{'exit':>5}{'CLI s':>8}{'in-process s':>14}  message")
    for case, address in cases.items():
        code, err, wall = cli("validate", d / "r.yaml", "--controllers", d / "synthesize",
                              "--out", d / "never", "--backend", "dask", "--scheduler", address,
                              "--connect-timeout", timeout)
        t0 = time.perf_counter()
        try:
            DrawPool("dask", scheduler=address, connect_timeout=timeout).__enter__()
        except ClusterError:
            pass
        inside = time.perf_counter() - t0
        print(f"{case:<14}{code:>5}{wall:>8.2f}{inside:>14.2f}  {err[:110]}")
    sock.close()


def sweeps(d, address, runs):
    from quadsyn.recipe import load_recipe
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.fly import flights, fly_task
    from quadsyn.stages.validate import load_controllers, run_sweep, sweep_tasks
    print("\nsweeps on the two-worker cluster")
    args = ("--controllers", d / "synthesize", "--backend", "dask", "--scheduler", address)
    _, _, t1 = cli("validate", d / "r.yaml", "--out", d / "before", *args, check=True)
    text = (d / "r.yaml").read_text()
    (d / "r.yaml").write_text(text.replace("drag: [0.8, 1.2]", "drag: [0.3, 0.4]"))
    _, _, t2 = cli("validate", d / "r.yaml", "--out", d / "after", *args, check=True)
    cli("validate", d / "r.yaml", "--controllers", d / "synthesize", "--out", d / "serial",
        "--backend", "serial", check=True)
    before, after, serial = (pd.read_csv(d / n / "draws.csv") for n in
                             ("before", "after", "serial"))
    (d / "r.yaml").write_text(text)
    print(f"stale recipe: sweeps {t1:.1f} s and {t2:.1f} s (CLI); after the edit equal to the "
          f"serial run: {after.equals(serial)}; differs from before: {not after.equals(before)}")

    copy = d / "copy"
    shutil.copytree(d, copy, ignore=shutil.ignore_patterns("before", "after", "serial"))
    recipe = load_recipe(copy / "r.yaml")
    arts = load_controllers(recipe, copy / "synthesize", None)
    content = flights(recipe, arts)
    ref, _ = run_sweep(recipe, arts, 3, 4, "serial", content)
    shutil.rmtree(copy)
    t0 = time.perf_counter()
    with DrawPool("dask", scheduler=address, connect_timeout=60) as pool:
        table, _ = run_sweep(recipe, arts, 3, 4, pool, content)
    print(f"recipe folder deleted before submission: {time.perf_counter() - t0:.1f} s, "
          f"{int(table['ok'].sum())}/3 ok, equal to the serial run: {table.equals(ref)}")

    recipe = load_recipe(d / "r.yaml")
    arts = load_controllers(recipe, d / "synthesize", None)
    content, tasks = flights(recipe, arts), sweep_tasks(recipe, runs, 4)
    t0 = time.perf_counter()
    with DrawPool("serial") as pool:
        ref = pool.run(fly_task, tasks, content)
    t_serial = time.perf_counter() - t0
    with DrawPool("dask", scheduler=address, connect_timeout=60) as pool:
        pids = pool.client.run(os.getpid)
        killed = []

        def kill(done, total):
            if done == 1:
                busy = pool.client.processing()
                victim = max(busy, key=lambda w: len(busy[w]))
                os.kill(pids[victim], signal.SIGKILL)
                killed.append(len(busy[victim]))
        t0 = time.perf_counter()
        draws = pool.run(fly_task, tasks, content, progress=kill)
        t_kill = time.perf_counter() - t0
    print(f"worker SIGKILLed after draw 1 (holding {killed[0]} draws): {runs} draws in "
          f"{t_kill:.1f} s (serial {t_serial:.1f} s), identical to serial: {draws == ref}")


def interrupts(d, address):
    print("\ninterrupts during a 2,000-draw sweep (time from the signal to the exit)")
    for backend, sig, group in (("local", signal.SIGINT, True), ("local", signal.SIGTERM, False),
                                ("dask", signal.SIGINT, True), ("dask", signal.SIGTERM, False)):
        args = ["--progress", "validate", str(d / "r.yaml"), "--controllers",
                str(d / "synthesize"), "--out", str(d / "int"), "--runs", "2000", "--backend",
                backend] + (["--scheduler", address] if backend == "dask" else [])
        p = subprocess.Popen([sys.executable, "-m", "quadsyn.cli", *args], env=ENV,
                             stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
                             start_new_session=True)
        for line in p.stderr:
            if line.startswith("validate: hover"):
                break
        time.sleep(4)
        t0 = time.perf_counter()
        (os.killpg if group else os.kill)(p.pid, sig)
        p.stderr.read()
        code = p.wait()
        how = "Ctrl-C (group)" if group else "kill"
        print(f"{backend:<6}{signal.Signals(sig).name:<8}{how:<15} exit {code} after "
              f"{time.perf_counter() - t0:.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=float, default=3.0)
    ap.add_argument("--runs", type=int, default=8)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "workers").mkdir()
        (d / "proj").mkdir()
        with open(d / "cluster.log", "w") as log:
            procs = []
            try:
                sched, address = scheduler(d, log)
                bare_proc, bare = scheduler(d, log)
                procs = [sched, bare_proc] + [
                    dask(["worker", address, "--nthreads", "1", "--no-dashboard"],
                         d / "workers", log) for _ in range(2)]
                proj = project(d / "proj")
                from distributed import Client
                with Client(address, timeout=60, set_as_default=False) as c:
                    c.wait_for_workers(2, timeout=120)
                address_faults(proj, bare, a.timeout)
                sweeps(proj, address, a.runs)
                interrupts(proj, address)
            finally:
                for p in procs[::-1]:
                    p.terminate()
                for p in procs:
                    p.wait(timeout=30)


if __name__ == "__main__":
    main()
