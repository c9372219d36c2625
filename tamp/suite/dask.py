"""The ``dask`` executor: the tasks of a run on Dask distributed (an optional extra).

Without a scheduler address it starts a ``LocalCluster`` of ``jobs`` worker processes with
one thread each; with ``scheduler`` (``tcp://HOST:PORT``) it sends the same tasks to an
existing cluster (``dask scheduler``, ``dask worker ADDR``), whose workers must have
dlotamp installed. Workers stay alive across tasks, so each builds its CasADi functions
once.

Limits: at most as many tasks are in flight as the cluster has threads, so a task starts
when it is submitted and its hard wall limit counts from then; a task past it is cancelled
and the worker holding it restarted by its nanny (a ``timeout`` row). A worker that dies
gives an ``error`` row (a local cluster retries no task: ``allowed-failures`` 0). The
memory bound is Dask's own: a local cluster's workers get ``memory_limit`` and are
restarted by their nanny beyond it; an existing cluster keeps the limits its workers were
started with.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
import uuid
from collections import deque
from collections.abc import Iterator, Sequence
from typing import Any

from tamp.suite.executors import ExecutorOptions, ExecutorUnavailable
from tamp.suite.rows import Row, RowStatus
from tamp.suite.task import Task, failed_row, run_task

log = logging.getLogger(__name__)

CONNECT_TIMEOUT_S = 30.0
"""Seconds to wait for a scheduler and its first worker."""

SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")
"""The address schemes of Dask distributed's comms."""

INSTALL_HINT = "install dlotamp[dask] (pip install 'dlotamp[dask]')"


class DaskExecutor:
    """Tasks on a Dask cluster; see the module docstring.

    Raises :class:`ExecutorUnavailable` when Dask distributed is not installed, ValueError
    for a scheduler address that is not ``SCHEME://HOST:PORT``, and (on entering; entering
    twice enters once) :class:`ExecutorUnavailable` when the scheduler does not answer as a
    Dask scheduler within :data:`CONNECT_TIMEOUT_S` (plus 5 s), a bounded wait even for a
    listener that never answers.
    """

    def __init__(self, options: ExecutorOptions) -> None:
        try:
            import distributed
        except ImportError:
            raise ExecutorUnavailable(
                f"the dask executor needs Dask distributed: {INSTALL_HINT}"
            ) from None
        self.distributed: Any = distributed
        if options.scheduler is not None:
            check_address(options.scheduler)
        self.options = options
        self.cluster: Any = None
        self.client: Any = None

    @property
    def remote(self) -> bool:
        """True for an existing cluster (its workers have caches of their own)."""
        return self.options.scheduler is not None

    def __enter__(self) -> DaskExecutor:
        import dask

        if self.client is not None:
            return self
        d = self.distributed
        if logging.getLogger().getEffectiveLevel() > logging.INFO:
            # Dask sets its loggers to INFO; keep its shutdown chatter out of a quiet run
            for name in list(logging.root.manager.loggerDict):
                if name.split(".")[0] == "distributed":
                    logging.getLogger(name).setLevel(logging.WARNING)
        if self.options.scheduler is not None:
            self.client = _connect(d, self.options.scheduler)
        else:
            extra: dict[str, Any] = {}
            if self.options.memory_mb is not None:
                extra["memory_limit"] = self.options.memory_mb * 1024 * 1024
            with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                self.cluster = d.LocalCluster(
                    n_workers=self.options.jobs,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                    **extra,
                )
                self.client = d.Client(self.cluster)
        try:
            self.client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
        except (TimeoutError, OSError) as exc:
            self.__exit__()
            raise ExecutorUnavailable(
                f"no Dask worker joined within {CONNECT_TIMEOUT_S:g} s"
            ) from exc
        return self

    def __exit__(self, *exc: object) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        self.client = self.cluster = None

    def run(self, tasks: Sequence[Task]) -> Iterator[Row]:
        """One row per task as each finishes; a cancelled or lost task is a row too."""
        client, d = self.client, self.distributed
        slots = max(sum(client.nthreads().values()), 1)
        pending = deque(tasks)
        running: dict[Any, tuple[Task, float, float | None]] = {}
        run_id = uuid.uuid4().hex[:8]
        n = 0
        while pending or running:
            while pending and len(running) < slots:
                task = pending.popleft()
                n += 1
                fut = client.submit(run_task, task, pure=False, key=f"dlotamp-{run_id}-{n}")
                limit = self.options.hard_limit(task)
                now = time.monotonic()
                running[fut] = (task, now, None if limit is None else now + limit)
            deadlines = [dl for _, _, dl in running.values() if dl is not None]
            timeout = max(min(deadlines) - time.monotonic(), 0.01) if deadlines else None
            with contextlib.suppress(TimeoutError):
                d.wait(list(running), timeout=timeout, return_when="FIRST_COMPLETED")
            for fut in list(running):
                row = self._collect(fut, running)
                if row is not None:
                    del running[fut]
                    yield row

    def _collect(
        self, fut: Any, running: dict[Any, tuple[Task, float, float | None]]
    ) -> Row | None:
        task, started, deadline = running[fut]
        elapsed = time.monotonic() - started
        if fut.status == "finished":
            row: Row = fut.result()
            return row
        if fut.status in ("error", "cancelled"):
            exc = fut.exception() if fut.status == "error" else None
            if isinstance(exc, self.distributed.KilledWorker):
                reason = "the worker process died before returning a row"
            else:
                reason = f"{type(exc).__name__}: {exc}" if exc is not None else "cancelled"
            log.warning("%s / %s: %s", task.problem.name, task.planner, reason)
            return failed_row(task, RowStatus.ERROR, elapsed, reason)
        if deadline is not None and time.monotonic() >= deadline:
            self._kill(fut)
            limit = deadline - started
            reason = f"killed at the hard wall limit of {limit:g} s (time limit + grace)"
            return failed_row(task, RowStatus.TIMEOUT, elapsed, reason)
        return None

    def _kill(self, fut: Any) -> None:
        """Cancel ``fut`` and restart the worker running it (a C call cannot be interrupted
        in a thread)."""
        holders = [w for w, keys in self.client.processing().items() if fut.key in keys]
        fut.cancel()
        if holders:
            self.client.restart_workers(holders, raise_for_error=False)


def check_address(address: str) -> None:
    """ValueError unless ``address`` is ``SCHEME://HOST[:PORT]`` with a Dask scheme."""
    scheme, sep, rest = address.partition("://")
    if not sep or scheme not in SCHEMES or not rest:
        known = ", ".join(f"{s}://" for s in SCHEMES)
        raise ValueError(f"not a Dask scheduler address: {address!r} (expected {known}HOST:PORT)")


def _connect(d: Any, address: str) -> Any:
    """A client of the scheduler at ``address``; :class:`ExecutorUnavailable` with the reason
    in one line when it cannot be made within :data:`CONNECT_TIMEOUT_S` + 5 s. The client is
    made in a daemon thread, so a listener that accepts and never answers (where Dask's own
    timeout does not end the handshake) cannot hang the run."""
    box: dict[str, Any] = {}

    def connect() -> None:
        try:
            box["client"] = d.Client(address, timeout=CONNECT_TIMEOUT_S)
        except BaseException as exc:  # noqa: BLE001 - reported below, in one line
            box["error"] = exc

    thread = threading.Thread(target=connect, daemon=True, name="dlotamp-dask-connect")
    thread.start()
    thread.join(CONNECT_TIMEOUT_S + 5.0)
    if "client" in box:
        return box["client"]
    exc = box.get("error")
    if exc is None:
        reason = f"no answer within {CONNECT_TIMEOUT_S + 5.0:g} s"
    elif isinstance(exc, MemoryError):
        reason = "it does not speak the Dask protocol (an HTTP server?)"
    else:
        reason = " ".join(str(exc).split()) or type(exc).__name__
    raise ExecutorUnavailable(f"cannot connect to the Dask scheduler at {address}: {reason}")
