import numpy as np
import pytest

from quadsyn.evaluate.sweep_stats import percentiles, summarize
from quadsyn.sim.sweep import draw_seed, run_draws


def noisy_metric(task):
    """A draw: the RMS of 200 seeded normals (sigma = task's), failing on request."""
    name, index, sigma = task
    if sigma < 0:
        raise ValueError("negative sigma")
    rng = np.random.default_rng(draw_seed("r", name, index, 7))
    e = sigma * rng.standard_normal(200)
    return {"rmse": {"x": float(np.sqrt(np.mean(e ** 2)))}, "max_abs_error": {"x": float(
        np.abs(e).max())}}


TASKS = [("s", i, 1.0) for i in range(12)] + [("s", 12, -1.0)] + \
    [("s", i, 1.0) for i in range(13, 16)]


def test_draw_seeds_are_stable_and_distinct():
    a = draw_seed("recipe", "scen", 3, 11).generate_state(4)
    assert np.array_equal(a, draw_seed("recipe", "scen", 3, 11).generate_state(4))
    assert not np.array_equal(a, draw_seed("recipe", "scen", 4, 11).generate_state(4))
    assert not np.array_equal(a, draw_seed("recipe", "other", 3, 11).generate_state(4))
    # fixed by sha256, not by Python's per-process string hashing: the value of this commit
    # (a change here changes every sweep's draws, which must be a deliberate decision)
    assert int(draw_seed("recipe", "scen", 3, 11).generate_state(1)[0]) == 1522632390


def test_a_failing_draw_is_recorded_and_the_others_finish():
    out = run_draws(noisy_metric, TASKS, backend="serial")
    assert [d["ok"] for d in out].count(False) == 1
    assert out[12]["error"] == "ValueError: negative sigma"
    s = summarize(out, ["rmse", "max_abs_error"])
    assert s["runs"] == 16 and s["failed"] == 1
    vals = [d["value"]["rmse"]["x"] for d in out if d["ok"]]
    assert s["rmse"]["x"]["p50"] == pytest.approx(np.median(vals))
    assert s["rmse"]["x"]["mean"] == pytest.approx(np.mean(vals))


@pytest.mark.parametrize("backend", ["local", "dask"])
def test_backends_give_identical_results(backend):
    serial = run_draws(noisy_metric, TASKS, backend="serial")
    seen = []
    other = run_draws(noisy_metric, TASKS, backend=backend, workers=2,
                      progress=lambda done, total: seen.append((done, total)))
    assert other == serial
    assert seen[-1] == (16, 16)


def test_percentiles_ignore_missing_values():
    assert percentiles([1.0, None, float("nan"), 3.0]) == {"p5": 1.1, "p50": 2.0, "p95": 2.9,
                                                          "mean": 2.0}
    assert percentiles([]) == {"p5": None, "p50": None, "p95": None, "mean": None}


def slow_marker(task):
    """A draw that takes a while and leaves a file saying it ran."""
    import time
    folder, i = task
    time.sleep(1.0)           # long beside a busy parent's reaction, so the count below holds
    (folder / f"{i}.ran").write_text("")
    return i


def test_an_interrupted_local_sweep_starts_no_more_draws(tmp_path):
    def interrupt(done, total):                     # Ctrl-C once the first draw is back
        raise KeyboardInterrupt
    tasks = [(tmp_path, i) for i in range(40)]
    with pytest.raises(KeyboardInterrupt):
        run_draws(slow_marker, tasks, backend="local", workers=2, progress=interrupt)
    ran = len(list(tmp_path.glob("*.ran")))
    # the draws already handed to the two workers finish (at most a few queued), not all 40
    assert 1 <= ran < 20


def first_of(content, task):
    return content[task]


def test_content_is_kept_by_digest_and_checked_against_the_clients_versions(monkeypatch):
    from quadsyn.sim import cluster, sweep
    monkeypatch.setattr(sweep, "_CONTENT", {})
    digest, blob = sweep.pack({"k": 1})
    assert sweep.pack({"k": 2})[0] != digest              # other content, another name
    bad = sweep._guarded(first_of, "k", digest, blob[:-1] + b"x")
    assert not bad["ok"] and bad["error"].endswith(f"sweep content {digest[:12]} did not "
                                                   "arrive intact")
    client = cluster.environment()
    monkeypatch.setattr(cluster, "environment", lambda: {**client, "numpy": "0.0.1"})
    late = sweep._guarded(first_of, "k", digest, blob)    # a worker that joined late
    assert not late["ok"]
    assert f"this worker runs numpy 0.0.1 where the client runs {client['numpy']}" in \
        late["error"]
    monkeypatch.setattr(cluster, "environment", lambda: client)
    assert sweep._guarded(first_of, "k", digest, blob) == {"ok": True, "value": 1}
    assert sweep._guarded(first_of, "k", digest, None) == {"ok": True, "value": 1}  # kept


def test_environment_names_the_numerics_and_quadsyns_code():
    from quadsyn import __version__
    from quadsyn.sim.cluster import environment, mismatch
    env = environment()
    assert env["numpy"] == np.__version__ and env["quadsyn"] == __version__
    assert len(env["quadsyn code"]) == 16 and int(env["quadsyn code"], 16) >= 0
    assert mismatch(env, dict(env)) is None
    assert mismatch(env, {**env, "scipy": "1.0"}) == f"scipy 1.0 where this client runs " \
                                                     f"{env['scipy']}"


INHERITED = r"""
import signal, sys, pathlib
sys.path.insert(0, sys.argv[2])
from test_sweep import slow_marker
from quadsyn.sim.sweep import run_draws
signal.signal(signal.SIGTERM, lambda *a: None)     # what an in-process CLI run leaves behind
def interrupt(done, total):
    raise KeyboardInterrupt
try:
    run_draws(slow_marker, [(pathlib.Path(sys.argv[1]), i) for i in range(40)],
              backend="local", workers=2, progress=interrupt)
except KeyboardInterrupt:
    print("stopped")
"""


def test_an_interrupt_stops_workers_that_inherited_a_sigterm_handler(tmp_path):
    # forked workers inherit the parent's Python handlers: a SIGTERM the parent catches kept
    # them alive and the pool's shutdown waited for ever (found in the full suite)
    import subprocess
    import sys
    from pathlib import Path
    p = subprocess.run([sys.executable, "-c", INHERITED, str(tmp_path),
                        str(Path(__file__).parent)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and p.stdout.strip() == "stopped", p.stderr
    assert 1 <= len(list(tmp_path.glob("*.ran"))) < 20
