"""The ``process`` executor: a local pool of worker processes that stay alive across tasks.

Each worker is a spawned process fed one task at a time through its own pipe, so the
parent always knows which task a worker holds and since when. A task past its hard wall
limit (:meth:`~tamp.suite.executors.ExecutorOptions.hard_limit`) is killed with its worker
and becomes a ``timeout`` row; a worker that dies (a crash, ``os._exit``, the kernel's OOM
killer) gives an ``error`` row; a fresh worker then takes the next task. The CasADi
functions a worker builds (``lru_cache`` in :mod:`geometry`) serve all its later tasks.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import signal
import time
from collections import deque
from collections.abc import Iterator, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any

from geometry.warm import build_cache
from tamp.suite.executors import ExecutorOptions
from tamp.suite.rows import Row, RowStatus
from tamp.suite.task import Task, failed_row, run_task
from tamp.workers import die_with_parent

log = logging.getLogger(__name__)

_STOP_S = 5.0
"""Seconds a worker is given to exit after being asked to, before it is killed."""


def worker_main(conn: Connection, memory_mb: int | None) -> None:
    """A worker's loop: receive a task, send its row, until told to stop (None) or the
    parent is gone. Ignores SIGINT (the parent handles Ctrl-C and stops its workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()
    logging.basicConfig(level=logging.ERROR)
    if memory_mb is not None:
        import resource

        _map_blas_buffers()
        # load (or build) the solver's compiled functions while memory is free: below the
        # limit a failed load is reported as out of memory, and a graph built there can
        # end the process from C++ (std::bad_alloc escaping CasADi)
        build_cache()
        limit = memory_mb * 1024 * 1024
        _, hard = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        row = run_task(task)
        try:
            conn.send(row)
        except OSError:
            return


def _map_blas_buffers() -> None:
    """Have numpy's BLAS map its work buffers now, before the worker's memory limit: OpenBLAS
    maps them on its first matrix product in each of its threads, and where that fails it
    ends the process ("Memory allocation still failed after 10 retries", exit code 1)
    instead of raising, so the task would become an ``error`` row, not ``out-of-memory``."""
    import numpy as np

    square = np.ones((256, 256))
    square @ square


class _Worker:
    """One worker process, its pipe and the task it holds (None when idle)."""

    def __init__(self, ctx: Any, memory_mb: int | None) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(
            target=worker_main, args=(child, memory_mb), daemon=True, name="dlotamp-worker"
        )
        self.process.start()
        child.close()
        self.task: Task | None = None
        self.started = 0.0
        self.deadline: float | None = None

    def give(self, task: Task, hard_limit: float | None) -> None:
        self.conn.send(task)
        self.task, self.started = task, time.monotonic()
        self.deadline = None if hard_limit is None else self.started + hard_limit

    def stop(self, wait_s: float) -> None:
        """Ask the worker to exit; kill it if it does not within ``wait_s`` seconds."""
        with contextlib.suppress(OSError):
            if self.task is None:
                self.conn.send(None)
        self.process.join(wait_s if self.task is None else 0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


class ProcessExecutor:
    """``jobs`` local worker processes (spawned, so safe beside threads); see the module
    docstring for the limits."""

    def __init__(self, options: ExecutorOptions) -> None:
        self.options = options
        self.ctx = multiprocessing.get_context("spawn")
        self.workers: list[_Worker] = []

    def __enter__(self) -> ProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        workers, self.workers = self.workers, []
        for w in workers:
            w.stop(_STOP_S)

    def _spawn(self) -> _Worker:
        worker = _Worker(self.ctx, self.options.memory_mb)
        self.workers.append(worker)
        return worker

    def _replace(self, worker: _Worker) -> None:
        self.workers.remove(worker)
        worker.stop(0)

    def run(self, tasks: Sequence[Task]) -> Iterator[Row]:
        """One row per task as each finishes; a killed or dead worker's task is a row too."""
        pending = deque(tasks)
        while len(self.workers) < min(self.options.jobs, len(pending)):
            self._spawn()
        while pending or any(w.task is not None for w in self.workers):
            for w in [w for w in self.workers if w.task is None]:
                if pending:
                    task = pending.popleft()
                    w.give(task, self.options.hard_limit(task))
            busy = [w for w in self.workers if w.task is not None]
            deadlines = [w.deadline for w in busy if w.deadline is not None]
            timeout = max(min(deadlines) - time.monotonic(), 0.0) if deadlines else None
            wait([w.conn for w in busy] + [w.process.sentinel for w in busy], timeout)
            for w in busy:
                row = self._collect(w)
                if row is not None:
                    yield row

    def _collect(self, w: _Worker) -> Row | None:
        """The row of busy worker ``w`` if it is done, died or is past its deadline."""
        task = w.task
        assert task is not None
        elapsed = time.monotonic() - w.started
        if w.conn.poll():
            try:
                row: Row = w.conn.recv()
            except (EOFError, OSError):
                pass
            else:
                w.task = None
                return row
        if not w.process.is_alive():
            code = w.process.exitcode
            log.warning(
                "%s / %s: worker died (exit code %s)", task.problem.name, task.planner, code
            )
            self._replace(w)
            self._spawn()
            return failed_row(task, RowStatus.ERROR, elapsed, _death_reason(code))
        if w.deadline is not None and time.monotonic() >= w.deadline:
            limit = w.deadline - w.started
            log.warning("%s / %s: killed after %.0f s", task.problem.name, task.planner, limit)
            self._replace(w)
            self._spawn()
            reason = f"killed at the hard wall limit of {limit:g} s (time limit + grace)"
            return failed_row(task, RowStatus.TIMEOUT, elapsed, reason)
        return None


def _death_reason(code: int | None) -> str:
    """Why a worker that died without a row did, from its exit code."""
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"the worker process was killed by {name} (out of memory?)"
    return f"the worker process exited with code {code} before returning a row"
