"""What a Monte Carlo sweep costs against the work in it: one-at-a-time draws (the baseline)
against batched draws, in one run.

    python benchmarks/sweep_cost.py [--duration 30] [--draws 1,10,100,1000] [--baseline-max 100]
                                    [--table7-runs 1000] [--dask-runs 100]

The scenario is ``bench_sweep.py``'s: the paper's Table 7 trajectory on the M100-class rigid body
behind its velocity loop, 6 m/s wind with Dryden gusts, noisy pose and velocity through the
Kalman filter, 10 % loop jitter, dt = 0.01 s; the kinematic (kin) and dynamic-compensation
(dyn) controllers synthesized on the model identified from the quickstart log. Printed:

0. which plant step wins: the batched path with the numpy step and with the compiled one, and
   the one-at-a-time loop with the plant step made free (what compiling that step alone, with
   the draws still one at a time, could give at best);
1. draws x controller, each in a fresh process on one core (serial pool): wall time, CPU time,
   simulated seconds per wall second, peak memory (the child's max RSS), for the one-at-a-time
   path (``fly_task`` per draw: the sweep before batching) and the batched path (``fly_draws``
   on the sweep's batch tasks); one-at-a-time above ``--baseline-max`` draws is extrapolated
   from the largest measured count (marked ``extrapolated``);
2. the 2-worker efficiency: the batched sweep of the largest draw count (kin and dyn) on a
   local pool of 1 worker and of 2;
3. a real Dask cluster (a scheduler and two workers started on loopback here): the draws table
   against the local pool's, and its wall time;
4. the ``paper_table7_wind`` recipe with kin and dyn (its NMPC left out: not batched) and
   ``--table7-runs`` draws through the real command line (``quadsyn validate --runs N
   --backend local``, identify and synthesize before, untimed): the wall time of the whole
   command (nominal flights, sweep, report) and of its sweep line.

The machine is shared: CPU time is printed beside wall time; ratios within the run are what to
compare.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
sys.path.insert(0, str(ROOT / "benchmarks"))


def bench_recipe(duration: float) -> str:
    from bench_sweep import RECIPE
    return RECIPE.format(log=ROOT / "data" / "quickstart_flight.csv", duration=duration)


def setup(d: Path, duration: float) -> Path:
    """Identify and synthesize the bench recipe in ``d``; the recipe's path."""
    path = d / "bench.yaml"
    path.write_text(bench_recipe(duration))
    cli("identify", path, "--out", d / "identify")
    cli("synthesize", path, "--model", d / "identify" / "model.yaml", "--out", d / "synthesize")
    return path


def cli(*args) -> float:
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", *map(str, args)], env=ENV,
                       capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"quadsyn {' '.join(map(str, args))}: {p.stderr.strip()[-500:]}")
    return time.perf_counter() - t0


def child(path: str, folder: str, mode: str, n: int, controller: str) -> None:
    """One measurement in this (fresh) process: JSON on stdout."""
    from quadsyn.recipe import load_recipe
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.fly import flights, fly_task
    from quadsyn.stages.fly_batch import fly_draws, sweep_batches
    from quadsyn.stages.validate import load_controllers, sweep_tasks
    recipe = load_recipe(Path(path))
    arts = load_controllers(recipe, Path(folder), None)
    content = flights(recipe, arts)
    if mode == "one-free":                # the plant's step free: the loop's own cost
        import numpy as np

        from quadsyn.models.velocity_loop import VelocityLoopPlant
        VelocityLoopPlant.f = lambda self, x, u, d=None: np.zeros_like(x)
    t0, c0 = time.perf_counter(), time.process_time()
    with DrawPool("serial") as pool:
        if mode.startswith("one"):
            tasks = [t for t in sweep_tasks(recipe, n, 1) if t[1] == controller]
            out = pool.run(fly_task, tasks, content)
            ok = sum(r["ok"] for r in out)
        else:
            tasks = [t for t in sweep_batches(content, recipe, n, 1) if t[1] == controller]
            out = pool.run(fly_draws, tasks, content)
            ok = sum(d["ok"] for r in out for d in r["value"])
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"wall": wall, "cpu": cpu, "rss_mb": rss, "ok": ok}))


def measure(path: Path, folder: Path, mode: str, n: int, controller: str) -> dict:
    env = {**ENV, "QUADSYN_BATCH_NATIVE": "0"} if mode == "batch-numpy" else ENV
    p = subprocess.run([sys.executable, __file__, "--child", str(path), str(folder), mode,
                        str(n), controller], env=env, capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(p.stderr[-2000:])
    return json.loads(p.stdout.strip().splitlines()[-1])


def cost_table(path: Path, folder: Path, duration: float, counts, baseline_max: int) -> list:
    rows = []
    print(f"\n1. draws x controller on one core, {duration:g} s flights "
          "(sim-s/s = simulated seconds per wall second)")
    print(f"{'path':10s} {'ctrl':4s} {'draws':>6s} {'wall [s]':>10s} {'cpu [s]':>9s} "
          f"{'sim-s/s':>8s} {'peak MB':>8s}  note")
    for ctrl in ("kin", "dyn"):
        base = None
        for n in counts:
            for mode in ("one", "batch"):
                if mode == "one" and n > baseline_max:
                    r = {k: base[k] * n / base["n"] for k in ("wall", "cpu")}
                    r.update(rss_mb=float("nan"), ok=n, note=f"extrapolated from {base['n']}")
                else:
                    r = measure(path, folder, mode, n, ctrl)
                    r["note"] = "" if r["ok"] == n else f"{n - r['ok']} failed"
                    if mode == "one":
                        base = {**r, "n": n}
                r.update(path=mode, ctrl=ctrl, n=n, rate=n * duration / r["wall"])
                rows.append(r)
                print(f"{'one-by-one' if mode == 'one' else 'batched':10s} {ctrl:4s} {n:6d} "
                      f"{r['wall']:10.2f} {r['cpu']:9.2f} {r['rate']:8.0f} "
                      f"{r['rss_mb']:8.0f}  {r['note']}", flush=True)
    by = {(r["path"], r["ctrl"], r["n"]): r for r in rows}
    print("\nbatched against one-by-one (sim-s/s ratio):")
    for ctrl in ("kin", "dyn"):
        print(f"  {ctrl}: " + ", ".join(
            f"{n} draws {by[('batch', ctrl, n)]['rate'] / by[('one', ctrl, n)]['rate']:.0f}x"
            for n in counts))
    return rows


def plant_step(path: Path, folder: Path, duration: float, n: int) -> None:
    """Which plant step wins: numpy vectorized over draws or compiled, and what compiling the
    step alone would give the one-at-a-time loop (its cost with a free plant)."""
    print(f"\n0. the plant step, dyn, one core, {duration:g} s flights")
    rows = [("one-by-one (the sweep before)", "one", 10),
            ("one-by-one, plant step free (bound of a compiled step)", "one-free", 10),
            ("batched, numpy plant step", "batch-numpy", n),
            ("batched, compiled plant step", "batch", n)]
    for label, mode, k in rows:
        r = measure(path, folder, mode, k, "dyn")
        print(f"  {label:56s} {k:5d} draws {r['wall']:8.2f} s  "
              f"{k * duration / r['wall']:6.0f} sim-s/s  cpu {r['cpu']:7.2f} s", flush=True)


def two_workers(path: Path, folder: Path, n: int, duration: float) -> dict:
    from quadsyn.recipe import load_recipe
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.fly import flights
    from quadsyn.stages.validate import load_controllers, run_sweep
    recipe = load_recipe(path)
    arts = load_controllers(recipe, folder, None)
    content = flights(recipe, arts)
    out, cpu, load, tables = {}, {}, {}, {}
    for w in (1, 2):
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        with DrawPool("local", workers=w) as pool:
            t0 = time.perf_counter()
            tables[w], _ = run_sweep(recipe, arts, n, 1, pool, content)
            out[w] = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)      # the workers, reaped
        cpu[w] = (c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime)
        load[w] = os.getloadavg()[0]
    work = 2 * n * duration
    eff = out[1] / (2 * out[2])
    print(f"\n2. batched sweep, {n} draws x (kin, dyn) on a local pool: 1 worker "
          f"{out[1]:.1f} s ({work / out[1]:.0f} sim-s/s; workers' cpu {cpu[1]:.1f} s, load "
          f"{load[1]:.1f}), 2 workers {out[2]:.1f} s ({work / out[2] / 2:.0f} sim-s/s per core; "
          f"workers' cpu {cpu[2]:.1f} s = {cpu[2] / out[2]:.2f} cores busy on average, load "
          f"{load[2]:.1f}); 2-worker efficiency {eff:.2f} (t1 / (2 t2)), "
          f"{work / cpu[2]:.0f} sim-s per cpu-s with 2 against {work / cpu[1]:.0f} with 1; "
          f"tables identical: {tables[1].equals(tables[2])}")
    return {"t1": out[1], "t2": out[2], "eff": eff, "table": tables[2]}


def dask_cluster(path: Path, folder: Path, n: int) -> None:
    import pandas as pd

    from quadsyn.recipe import load_recipe
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.fly import flights
    from quadsyn.stages.validate import load_controllers, run_sweep
    recipe = load_recipe(path)
    arts = load_controllers(recipe, folder, None)
    content = flights(recipe, arts)
    with tempfile.TemporaryDirectory() as tmp, open(Path(tmp) / "cluster.log", "w") as log:
        d = Path(tmp)
        file = d / "scheduler.json"
        run = (lambda args: subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=d,
                                             env=ENV, stdout=log, stderr=subprocess.STDOUT))
        procs = [run(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                      "--scheduler-file", str(file)])]
        try:
            while not (file.is_file() and file.stat().st_size):
                time.sleep(0.1)
            address = json.loads(file.read_text())["address"]
            procs += [run(["worker", address, "--nthreads", "1", "--no-dashboard"])
                      for _ in range(2)]
            with DrawPool("dask", scheduler=address, connect_timeout=120) as pool:
                t0 = time.perf_counter()
                table, _ = run_sweep(recipe, arts, n, 1, pool, content)
                wall = time.perf_counter() - t0
            with DrawPool("local", workers=2) as pool:
                local, _ = run_sweep(recipe, arts, n, 1, pool, content)
        finally:
            for p in procs[::-1]:
                p.terminate()
            for p in procs:
                p.wait(timeout=30)
    pd.testing.assert_frame_equal(table, local)
    print(f"\n3. real Dask cluster (scheduler + 2 workers on loopback): {n} draws x (kin, dyn) "
          f"in {wall:.1f} s; draws table identical to the local pool's: True")


def table7(d: Path, runs: int, per_draw_60s: float | None) -> None:
    import yaml
    doc = yaml.safe_load((ROOT / "recipes" / "paper_table7_wind.yaml").read_text())
    doc["identify"]["logs"] = [str(ROOT / "data" / "quickstart_flight.csv")]
    doc["synthesize"]["controllers"] = [c for c in doc["synthesize"]["controllers"]
                                        if c["name"] in ("kin", "dyn")]
    for s in doc["validate"]["scenarios"]:
        s["controllers"] = ["kin", "dyn"]
    path = d / "table7.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    cli("identify", path, "--out", d / "t7" / "identify")
    cli("synthesize", path, "--model", d / "t7" / "identify" / "model.yaml",
        "--out", d / "t7" / "synthesize")
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", "--progress", "validate", str(path),
                        "--controllers", str(d / "t7" / "synthesize"), "--out",
                        str(d / "t7" / "validate"), "--runs", str(runs), "--backend", "local"],
                       env=ENV, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode:
        raise SystemExit(p.stderr[-1000:])
    import pandas as pd
    draws = pd.read_csv(d / "t7" / "validate" / "draws.csv")
    work = 2 * runs * 60.0
    print(f"\n4. paper_table7_wind (kin, dyn), {runs} draws of 60 s through `quadsyn validate "
          f"--runs {runs} --backend local` (2 workers): {wall:.1f} s for the whole command "
          f"({work / wall / 2:.0f} sim-s/s per core over it); {int(draws['ok'].sum())} of "
          f"{len(draws)} draws ok" + ("" if per_draw_60s is None else
                                       f"; one-by-one estimate {per_draw_60s * runs / 60:.0f} "
                                       "min on 2 workers (section 1's per-draw cost, 60 s)"))


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        child(*sys.argv[2:5], int(sys.argv[5]), sys.argv[6])
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--draws", default="1,10,100,1000")
    ap.add_argument("--baseline-max", type=int, default=100)
    ap.add_argument("--table7-runs", type=int, default=1000)
    ap.add_argument("--dask-runs", type=int, default=100)
    ap.add_argument("--sections", default="01234", help="which sections to run")
    a = ap.parse_args()
    counts = [int(v) for v in a.draws.split(",")]
    print(f"sweep cost: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f} at start")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        path, folder = setup(d, a.duration), d / "synthesize"
        if "0" in a.sections:
            plant_step(path, folder, a.duration, 100)
        per_draw = None
        if "1" in a.sections:
            rows = cost_table(path, folder, a.duration, counts, a.baseline_max)
            one = [r for r in rows if r["path"] == "one" and "extrapolated" not in r["note"]]
            best = max(one, key=lambda r: r["n"])
            per_draw = best["wall"] / best["n"] * 60.0 / a.duration    # one 60 s draw
        if "2" in a.sections:
            two_workers(path, folder, max(counts), a.duration)
        if "3" in a.sections:
            dask_cluster(path, folder, a.dask_runs)
        if "4" in a.sections:
            table7(d, a.table7_runs, per_draw)
    print(f"\nload {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
