"""Monte Carlo sweeps: seeded draws run on a process pool or a Dask cluster (summarised by
:mod:`quadsyn.evaluate.sweep_stats`).

Draw ``i`` of a scenario is reproducible from (recipe name, scenario name, i, seed) alone:
:func:`draw_seed` hashes them into a :class:`numpy.random.SeedSequence`, so the same draw gives
the same numbers on any backend, in any order, on any number of workers.

A :class:`DrawPool` is where the draws run: ``"local"`` (a
:class:`concurrent.futures.ProcessPoolExecutor`), ``"dask"`` (a dask.distributed
``LocalCluster``, or the cluster at ``scheduler``) or ``"serial"`` (this process, for debugging
and for timing the one-after-another baseline). Opening it connects (and, on a cluster, waits
for a worker and checks every machine's versions, :mod:`quadsyn.sim.cluster`), so a stage opens
it before its first flight. A task carries no path: what every draw needs (``content``: the
parsed recipe, the controllers, the models and references already read) is pickled once, named
by its sha256 and sent with the sweep; a worker keeps it by that digest only, so an edited
recipe is new content under a new name, and a worker needs no file of the client's. A task that
raises is recorded with its error and does not stop the sweep; an interrupt (Ctrl-C, SIGTERM)
cancels what has not finished and stops the local workers at once.
"""

from __future__ import annotations

import hashlib
import pickle
import signal
import threading
import traceback
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

BACKENDS = ("local", "dask", "serial")
CONNECT_TIMEOUT_S = 10.0
CONTENT_KEPT = 4          # sweeps' contents a worker keeps (by digest) for the next tasks


def draw_seed(recipe: str, scenario: str, index: int, seed: int) -> np.random.SeedSequence:
    """The seed sequence of draw ``index`` (stable across runs, machines and Python versions)."""
    digest = hashlib.sha256(f"{recipe}\x00{scenario}".encode()).digest()
    words = [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]
    return np.random.SeedSequence([int(seed), *words, int(index)])


# -- what a worker holds: contents by digest ---------------------------------------------------
_CONTENT: dict[str, object] = {}
_CONTENT_LOCK = threading.Lock()      # a worker with several threads unpacks once


def pack(content) -> tuple[str, bytes]:
    """(sha256, bytes) of ``content`` with the client's environment, as sent to workers."""
    from .cluster import environment
    blob = pickle.dumps({"environment": environment(), "content": content},
                        protocol=pickle.HIGHEST_PROTOCOL)
    return hashlib.sha256(blob).hexdigest(), blob


def _unpacked(digest: str, blob: bytes | None):
    """The content named ``digest``: kept from an earlier task, else ``blob`` checked against
    the digest and the client's environment, and kept."""
    with _CONTENT_LOCK:
        return _unpacked_locked(digest, blob)


def _unpacked_locked(digest: str, blob: bytes | None):
    if digest not in _CONTENT:
        if blob is None or hashlib.sha256(blob).hexdigest() != digest:
            raise RuntimeError(f"sweep content {digest[:12]} did not arrive intact")
        doc = pickle.loads(blob)
        from .cluster import environment, mismatch
        diff = mismatch(doc["environment"], environment(), who="the client")
        if diff:                         # a worker that joined after the client's check
            raise RuntimeError(f"this worker runs {diff}; install the client's versions")
        while len(_CONTENT) >= CONTENT_KEPT:
            _CONTENT.pop(next(iter(_CONTENT)))
        _CONTENT[digest] = doc["content"]
    return _CONTENT[digest]


def _install(digest: str | None, blob: bytes | None) -> None:
    """A local pool worker's initializer: the sweep's content (if any), Ctrl-C left to the
    parent (which stops the workers itself; a terminal sends SIGINT to the whole process
    group), and SIGTERM back to its default (a forked worker inherits the parent's handlers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if digest is not None:
        _unpacked(digest, blob)


def _identity(blob: bytes) -> bytes:
    return blob


def _guarded(fn: Callable, task, digest: str | None = None, blob: bytes | None = None) -> dict:
    """Run one task (``fn(content, task)`` with content, else ``fn(task)``); an exception
    becomes a record instead of stopping the sweep."""
    try:
        if digest is None:
            return {"ok": True, "value": fn(task)}
        return {"ok": True, "value": fn(_unpacked(digest, blob), task)}
    except Exception as exc:  # a failed draw is data: it is reported with its seed
        last = traceback.extract_tb(exc.__traceback__)[-1]
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"[:300],
                "where": f"{last.filename.rsplit('/', 1)[-1]}:{last.lineno}"}


class _Counter:
    """``progress(done, total)`` in draws: task i finished adds ``sizes[i]``."""

    def __init__(self, progress, sizes, n: int):
        self.progress = progress or (lambda done, total: None)
        self.sizes = [1] * n if sizes is None else [int(s) for s in sizes]
        self.total, self.done = sum(self.sizes), 0

    def __call__(self, i: int) -> None:
        self.done += self.sizes[i]
        self.progress(self.done, self.total)


class DrawPool:
    """Where a sweep's draws run; a context manager opened before the first flight.

    Parameters
    ----------
    backend : {'local', 'dask', 'serial'}
        A process pool, Dask, or this process.
    scheduler : str, optional
        Address of a running Dask scheduler (``backend='dask'``); without it a
        ``LocalCluster`` is started.
    workers : int, optional
        Processes of the local pool or the LocalCluster (default: the cores; 2 for Dask).
    connect_timeout : float
        Seconds to connect to ``scheduler`` and see a worker there; past it (or at once, for
        a refused port or a bad address) :class:`quadsyn.errors.ClusterError`.
    """

    def __init__(self, backend: str = "local", *, scheduler: str | None = None,
                 workers: int | None = None, connect_timeout: float = CONNECT_TIMEOUT_S):
        if backend not in BACKENDS:
            raise ValueError(f"backend should be one of {', '.join(BACKENDS)} but is "
                             f"{backend!r}")
        self.backend, self.scheduler, self.workers = backend, scheduler, workers
        self.connect_timeout = float(connect_timeout)
        self.client = self.cluster = None

    def __enter__(self) -> DrawPool:
        if self.backend == "dask" and self.client is None:
            if self.scheduler is not None:
                from .cluster import connect
                self.client = connect(self.scheduler, self.connect_timeout)
            else:
                from distributed import Client, LocalCluster
                self.cluster = LocalCluster(n_workers=self.workers or 2, threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            silence_logs=50)
                self.client = Client(self.cluster, set_as_default=False)
        return self

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close(timeout=3)
        if self.cluster is not None:
            self.cluster.close(timeout=3)
        self.client = self.cluster = None

    def run(self, fn: Callable, tasks: Sequence, content=None,
            progress: Callable[[int, int], None] | None = None,
            sizes: Sequence[int] | None = None) -> list[dict]:
        """``[_guarded(fn, t) for t in tasks]``, in task order: ``fn(content, task)`` (``fn``
        a module-level function, so workers import it by name; ``content`` sent once, see the
        module) or ``fn(task)`` without content; ``progress(done, total)`` as results
        arrive, counted in ``sizes`` (the draws each task holds; default one each)."""
        n = len(tasks)
        tick = _Counter(progress, sizes, n)
        digest, blob = pack(content) if content is not None else (None, None)
        if self.backend == "serial" or n == 0:
            results = []
            for i, task in enumerate(tasks):
                results.append(_guarded(fn, task, digest, blob))
                tick(i)
            return results
        if self.backend == "local":
            return self._local(fn, tasks, digest, blob, tick)
        if self.client is None:
            raise RuntimeError("DrawPool('dask') is used outside its with block")
        return self._dask(fn, tasks, digest, blob, tick)

    def _local(self, fn, tasks, digest, blob, tick) -> list[dict]:
        n = len(tasks)
        results: list[dict | None] = [None] * n
        pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_install,
                                   initargs=(digest, blob))
        try:
            futures = {pool.submit(_guarded, fn, t, digest): i for i, t in enumerate(tasks)}
            for fut in as_completed(futures):
                results[futures[fut]] = fut.result()
                tick(futures[fut])
        except BaseException:        # interrupted: stop the workers now, not after their draws
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                proc.kill()              # SIGKILL: no handler can keep a worker alive; the
                #   pool then fails what is left (none runs)
            pool.shutdown(wait=True)
            raise
        pool.shutdown(wait=True)
        return results

    def _dask(self, fn, tasks, digest, blob, tick) -> list[dict]:
        from distributed import as_completed as dask_completed
        client, n = self.client, len(tasks)
        results: list[dict | None] = [None] * n
        extra = []
        with warnings.catch_warnings():     # the content is one task's argument, on purpose
            warnings.filterwarnings("ignore", message=r".*[Ll]arge (object|graph)")
            if digest is not None:
                # a task (not scattered data), so a worker lost with it is recomputed from it
                extra = [client.submit(_identity, blob, key=f"quadsyn-content-{digest}")]
            futures = client.map(_guarded, [fn] * n, list(tasks), pure=False,
                                 digest=digest, blob=extra[0] if extra else None)
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for fut in dask_completed(futures, loop=client.loop):
                try:
                    results[index[fut.key]] = fut.result()
                except Exception as exc:    # the cluster lost it: KilledWorker (it crashed
                    results[index[fut.key]] = {      # its workers), cancelled, ...
                        "ok": False, "error": f"{type(exc).__name__}: {exc}"[:300],
                        "where": "dask"}
                tick(index[fut.key])
        except BaseException:
            client.cancel(futures + extra, force=True)
            raise
        client.cancel(extra)
        return results


def run_draws(fn: Callable, tasks: Sequence, backend: str = "local", *, content=None,
              scheduler: str | None = None, workers: int | None = None,
              connect_timeout: float = CONNECT_TIMEOUT_S,
              progress: Callable[[int, int], None] | None = None,
              sizes: Sequence[int] | None = None) -> list[dict]:
    """:meth:`DrawPool.run` on a pool opened for these draws only (parameters as there)."""
    with DrawPool(backend, scheduler=scheduler, workers=workers,
                  connect_timeout=connect_timeout) as pool:
        return pool.run(fn, tasks, content, progress, sizes)
