"""Connecting a sweep to a Dask scheduler, refused early and in one line.

:func:`connect` opens a :class:`distributed.Client` on an address within one deadline, or raises
:class:`quadsyn.errors.ClusterError` naming the address and what is wrong with it: not an
address, a refused port, a host not found, a port that accepts and never answers (a plain TCP
connect and an ``identity`` round trip, each bounded, go first: the Client's own handshake
waits forever on such a port), a scheduler without workers. :func:`check_versions` then
compares :func:`environment` (python, numpy, scipy, casadi, ... and a digest of quadsyn's own
source) on the client, the scheduler and every worker, and refuses any difference: a worker on
other code or other numerics would return other numbers under the same seed, and the scheduler
unpickles the tasks (which name quadsyn's functions), so it needs the same quadsyn too.
"""

from __future__ import annotations

import asyncio
import hashlib
import importlib
import socket
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache
from pathlib import Path

from .. import __version__
from ..errors import ClusterError

PACKAGES = ("numpy", "scipy", "pandas", "casadi", "distributed", "dask", "cloudpickle")
CLUSTER_DOC = "docs/cluster.md"
BATCH_STEP = "batched plant step"      # a worker without a C compiler flies batches in numpy


def _code_digest() -> str:
    """sha256 (16 hex) over quadsyn's source files (path and bytes), the package this module
    belongs to: two installs of one version with other code differ here."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.is_file() and p.suffix in (".py", ".c", ".h") and "__pycache__" not in p.parts:
            h.update(str(p.relative_to(root)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:16]


@lru_cache(maxsize=1)
def environment() -> dict:
    """What decides a draw's numbers besides its task: ``{python, numpy, ..., quadsyn,
    quadsyn code}`` of this process (computed once per process)."""
    out = {"python": sys.version.split()[0]}
    for name in PACKAGES:
        try:
            out[name] = str(importlib.import_module(name).__version__)
        except ImportError:
            out[name] = "not installed"
    out["quadsyn"] = __version__
    out["quadsyn code"] = _code_digest()
    from .batch_native import native_rk4  # compiled or numpy: equal only to rounding
    out[BATCH_STEP] = "compiled" if native_rk4() is not None else "numpy"
    return out


def mismatch(mine: dict, theirs: dict, keys=None, who: str = "this client") -> str | None:
    """The first difference of ``theirs`` from ``mine`` (``who`` runs it), as a phrase such as
    ``numpy 1.26.4 where this client runs 2.4.6``; None when they agree."""
    for k in keys or mine:
        if theirs.get(k) != mine.get(k):
            return f"{k} {theirs.get(k, 'unknown')} where {who} runs {mine.get(k)}"
    return None


def check_address(address: str) -> tuple[str, str]:
    """(scheme, host:port) of a scheduler address, or ClusterError naming it."""
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port
    text = address.strip()
    try:
        scheme, loc = parse_address(text)
        if scheme in ("tcp", "tls", "ws", "wss"):
            _, port = parse_host_port(loc)
            if not 0 < int(port) < 65536:
                raise ValueError(f"port {port} is out of range 1-65535")
    except (ValueError, TypeError) as exc:
        raise ClusterError(f"--scheduler {address!r}: is not a Dask scheduler address "
                           f"({exc}); expected tcp://HOST:PORT") from None
    return scheme, loc


def _tcp_reachable(address: str, loc: str, timeout: float) -> None:
    from distributed.comm.addressing import parse_host_port
    host, port = parse_host_port(loc)
    try:
        with socket.create_connection((host, int(port)), timeout=max(timeout, 0.05)):
            pass
    except socket.gaierror as exc:
        raise ClusterError(f"--scheduler {address}: host {host!r} not found "
                           f"({exc.strerror})") from None
    except ConnectionRefusedError:
        raise ClusterError(f"--scheduler {address}: connection refused (no Dask scheduler "
                           "listens there; start one with `dask scheduler`)") from None
    except TimeoutError:
        raise ClusterError(f"--scheduler {address}: no connection within {timeout:.3g} s "
                           "(a firewall, or the wrong host)") from None
    except OSError as exc:
        raise ClusterError(f"--scheduler {address}: cannot connect "
                           f"({exc.strerror or exc})") from None


def _identity(address: str, timeout: float) -> dict:
    """The scheduler's ``identity`` reply, within ``timeout`` (a fresh event loop in a thread:
    the caller may be inside a running loop, a notebook)."""
    from distributed.comm import connect

    async def ask():
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        try:
            await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
            return await asyncio.wait_for(comm.read(), timeout)
        finally:
            comm.abort()
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, ask()).result()


def connect(address: str, timeout: float, workers: int = 1):
    """A :class:`distributed.Client` on the scheduler at ``address`` with at least ``workers``
    workers, all within ``timeout`` seconds, else :class:`ClusterError` naming the address."""
    from distributed import Client
    deadline = time.monotonic() + timeout

    def left() -> float:
        return max(deadline - time.monotonic(), 0.05)
    scheme, loc = check_address(address)
    address = address.strip()
    if scheme == "tcp":
        _tcp_reachable(address, loc, left())
    try:
        reply = _identity(address, left())
    except TimeoutError:
        raise ClusterError(f"--scheduler {address}: accepts connections but did not answer as a "
                           f"Dask scheduler within {timeout:.3g} s") from None
    except Exception as exc:        # OSError, or a scheme this machine cannot speak
        raise ClusterError(f"--scheduler {address}: cannot connect ({type(exc).__name__}: "
                           f"{exc})") from None
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        kind = reply.get("type") if isinstance(reply, dict) else type(reply).__name__
        raise ClusterError(f"--scheduler {address}: answers, but as a {kind}, not a Dask "
                           "scheduler (give the scheduler's address)")
    try:
        client = Client(address, timeout=left(), set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ClusterError(f"--scheduler {address}: cannot connect a client ({exc})") from None
    try:
        try:
            client.wait_for_workers(workers, timeout=left())
        except TimeoutError:
            raise ClusterError(f"--scheduler {address}: the scheduler has no workers after "
                               f"{timeout:.3g} s (start one with `dask worker {address}`, or "
                               "raise --connect-timeout)") from None
        check_versions(client, address)
    except BaseException:
        client.close(timeout=2)
        raise
    return client


def check_versions(client, address: str) -> None:
    """Refuse (ClusterError) a scheduler or worker whose :func:`environment` differs from this
    client's, naming the machine, the package and both versions."""
    mine = environment()
    try:                    # the scheduler too: it unpickles the tasks, naming quadsyn's code
        theirs = {"scheduler": client.run_on_scheduler(environment),
                  **{f"worker {w}": env for w, env in client.run(environment).items()}}
    except Exception as exc:         # a machine that cannot even import this quadsyn
        raise ClusterError(f"--scheduler {address}: the scheduler or a worker cannot run "
                           f"quadsyn's code ({type(exc).__name__}: {exc}); install quadsyn "
                           f"{__version__} with the client's packages on the scheduler and "
                           f"every worker ({CLUSTER_DOC})") from None
    for machine, env in theirs.items():     # the scheduler flies nothing: its compiler is its own
        diff = mismatch(mine, env, [k for k in mine if k != BATCH_STEP]
                        if machine == "scheduler" else None)
        if diff:
            raise ClusterError(f"--scheduler {address}: the Dask {machine} runs {diff}; "
                               "install the same versions on the scheduler and every worker "
                               f"({CLUSTER_DOC})")
