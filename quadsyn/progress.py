"""Progress of the long steps (compiling solvers, flying runs, sweeping), reported to stderr.

Library code announces what it does through :func:`task`, :func:`counter` and :func:`compiling`
(this module is the one path of progress); by default
nothing is shown (tests, scripts, a notebook). The command line installs a :class:`Reporter`
(rich progress bars on a terminal, one plain line per event otherwise) unless ``--quiet``.
Progress never reaches an artifact: it is written to stderr only. A reader that goes away (a
closed pipe) never stops the work: the stream becomes a :class:`SafeStream` that drops what is
written once the pipe is closed.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager

LINE_EVERY_S = 10.0     # plain progress: a sweep prints at least this often while draws arrive

_reporter = None


class SafeStream:
    """A text stream (stdout, stderr) whose reader may go away. Once a write or a flush fails
    (a closed pipe, ``BrokenPipeError``; a descriptor that is not writable) every later write is
    dropped and ``error`` holds the first failure; for a closed pipe with ``fd`` given, that
    descriptor is pointed at ``os.devnull`` too (the Python documentation's advice for
    SIGPIPE), so what is still buffered, or written by C code, goes nowhere instead of failing
    again at exit. Everything else is the wrapped stream's."""

    def __init__(self, stream, fd: int | None = None):
        self._stream = stream
        self._fd = fd
        self.error: OSError | None = None

    @property
    def broken(self) -> bool:
        return self.error is not None

    def write(self, text):
        if self.error is None:
            try:
                return self._stream.write(text)
            except OSError as exc:
                self._failed(exc)
        return len(text)

    def writelines(self, lines):
        for line in lines:
            self.write(line)

    def flush(self):
        if self.error is None:
            try:
                self._stream.flush()
            except OSError as exc:
                self._failed(exc)

    def _failed(self, exc: OSError):
        self.error = exc
        if isinstance(exc, BrokenPipeError) and self._fd is not None:
            try:
                null = os.open(os.devnull, os.O_WRONLY)
                os.dup2(null, self._fd)
                os.close(null)
            except OSError:
                pass

    def __getattr__(self, name):
        return getattr(self._stream, name)


class Reporter:
    """Shows tasks and compiles on stderr: rich bars on a terminal, plain lines otherwise."""

    def __init__(self, stream=None):
        from rich.console import Console
        stream = stream or sys.stderr
        if not isinstance(stream, SafeStream):       # progress never aborts a stage
            stream = SafeStream(stream)
        self.console = Console(file=stream, highlight=False)
        self.live = self.console.is_terminal
        self._progress = None

    def _bar(self):
        """A rich progress bar on this reporter's console (description, bar, n/N, time)."""
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )
        return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                        TimeElapsedColumn(), console=self.console, transient=False)

    @contextmanager
    def task(self, description: str, total: int):
        if self.live:
            with self._bar() as prog:
                tid = prog.add_task(description, total=total)
                self._progress = prog

                def advance(label: str, done: bool = False):
                    prog.update(tid, description=f"{description}: {label}",
                                advance=1 if done else 0)
                try:
                    yield advance
                finally:
                    prog.update(tid, description=description)
                    self._progress = None
        else:
            count = [0]

            def advance(label: str, done: bool = False):
                if done:
                    count[0] += 1
                else:
                    self.console.print(f"{description}: {label} ({count[0] + 1}/{total})")
            yield advance

    @contextmanager
    def counter(self, description: str, total: int):
        if self.live:
            with self._bar() as prog:
                tid = prog.add_task(description, total=total)
                yield lambda done, total: prog.update(tid, completed=done)
        else:
            shown, t0 = [0, time.perf_counter()], time.perf_counter()

            def tick(done: int, total: int):
                # a line per tenth, the last, and one at least every LINE_EVERY_S while draws
                # arrive (a slow sweep is never silent for long); elapsed and time left
                now = time.perf_counter()
                tenth = done * 10 // max(total, 1)
                if tenth > shown[0] or done == total or now - shown[1] >= LINE_EVERY_S:
                    shown[0], shown[1] = tenth, now
                    took = now - t0
                    left = took / done * (total - done) if done else None
                    self.console.print(f"{description}: {done}/{total} draws, {took:.0f} s"
                                       + (f", about {left:.0f} s left" if left and done < total
                                          else ""))
            yield tick

    @contextmanager
    def compiling(self, name: str):
        t0 = time.perf_counter()
        self.console.print(f"compiling {name} (generated C, cached for later runs) ...")
        yield
        self.console.print(f"compiled {name} in {time.perf_counter() - t0:.1f} s")


def note(message: str) -> None:
    """One line of progress (a step without a count), e.g. the start of an identification."""
    if _reporter is not None:
        _reporter.console.print(message)


def install(reporter: Reporter | None) -> None:
    """Use ``reporter`` from now on (None: silent)."""
    global _reporter
    _reporter = reporter


@contextmanager
def task(description: str, total: int):
    """``with task("validate", n) as step: step("label"); ...; step("label", done=True)``."""
    if _reporter is None:
        yield lambda label, done=False: None
    else:
        with _reporter.task(description, total) as advance:
            yield advance


@contextmanager
def counter(description: str, total: int):
    """``with counter("sweep", n) as tick: tick(done, total)``: for work whose results arrive
    in any order (a sweep's draws), the count of those done."""
    if _reporter is None:
        yield lambda done, total: None
    else:
        with _reporter.counter(description, total) as tick:
            yield tick


@contextmanager
def compiling(name: str):
    """Around a compile that may take tens of seconds."""
    if _reporter is None:
        yield
    else:
        with _reporter.compiling(name):
            yield
