"""Monte Carlo sweeps: seeded draws run on a process pool or a Dask cluster (summarised by
:mod:`quadsyn.evaluate.sweep_stats`).

Draw ``i`` of a scenario is reproducible from (recipe name, scenario name, i, seed) alone:
:func:`draw_seed` hashes them into a :class:`numpy.random.SeedSequence`, so the same draw gives
the same numbers on any backend, in any order, on any number of workers. :func:`run_draws`
sends the same task function and tasks to ``backend="local"`` (a
:class:`concurrent.futures.ProcessPoolExecutor`), ``"dask"`` (a dask.distributed
``LocalCluster``, or the cluster at ``scheduler``), or ``"serial"`` (in this process, for
debugging and for timing the one-after-another baseline). A task that raises is recorded with its
error and does not stop the sweep.
"""

from __future__ import annotations

import hashlib
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

BACKENDS = ("local", "dask", "serial")


def draw_seed(recipe: str, scenario: str, index: int, seed: int) -> np.random.SeedSequence:
    """The seed sequence of draw ``index`` (stable across runs, machines and Python versions)."""
    digest = hashlib.sha256(f"{recipe}\x00{scenario}".encode()).digest()
    words = [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]
    return np.random.SeedSequence([int(seed), *words, int(index)])


def _guarded(fn: Callable, task) -> dict:
    """Run one task; an exception becomes a record instead of stopping the sweep."""
    try:
        return {"ok": True, "value": fn(task)}
    except Exception as exc:  # a failed draw is data: it is reported with its seed
        last = traceback.extract_tb(exc.__traceback__)[-1]
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"[:300],
                "where": f"{last.filename.rsplit('/', 1)[-1]}:{last.lineno}"}


def run_draws(fn: Callable, tasks: Sequence, backend: str = "local", *,
              scheduler: str | None = None, workers: int | None = None,
              progress: Callable[[int, int], None] | None = None) -> list[dict]:
    """``[_guarded(fn, t) for t in tasks]``, in task order, computed on ``backend``.

    ``fn`` must be importable by name (a module-level function) so worker processes can load
    it; ``progress(done, total)`` is called as results arrive.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend should be one of {', '.join(BACKENDS)} but is {backend!r}")
    n = len(tasks)
    results: list[dict | None] = [None] * n
    tick = progress or (lambda done, total: None)
    if backend == "serial" or n == 0:
        for i, task in enumerate(tasks):
            results[i] = _guarded(fn, task)
            tick(i + 1, n)
        return results
    if backend == "local":
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_guarded, fn, t): i for i, t in enumerate(tasks)}
            try:
                for done, fut in enumerate(as_completed(futures), 1):
                    results[futures[fut]] = fut.result()
                    tick(done, n)
            except BaseException:            # interrupted: the draws not started never run
                pool.shutdown(wait=True, cancel_futures=True)
                raise
        return results
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_completed
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
    client = Client(scheduler if scheduler is not None else cluster)
    try:
        futures = client.map(_guarded, [fn] * n, list(tasks), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for done, fut in enumerate(dask_completed(futures), 1):
            results[index[fut.key]] = fut.result()
            tick(done, n)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return results
