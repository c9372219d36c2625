"""Executors: where the tasks of a run execute, behind one registry of lazily imported names.

Every executor is a context manager with ``run(tasks) -> Iterator[Row]`` that yields one
row per task as each finishes (in completion order, not task order). They differ in where
a task runs and in how its limits are enforced:

- ``serial`` runs each task in this process, one after the other. It relies on the
  planner's own deadline (``--time-limit``): a planner stuck in a C call is not stopped,
  and a memory bound is not available (it would bound the caller too).
- ``process`` (:mod:`tamp.suite.pool`) keeps ``jobs`` worker processes alive across tasks;
  a task past its hard wall limit is killed with its worker (a ``timeout`` row) and a worker
  that dies gives an ``error`` row; either way a fresh worker takes the next task. The
  memory bound is ``RLIMIT_AS`` in each worker, so an allocation beyond it raises
  MemoryError in the planner (an ``error`` row).
- ``dask`` (:mod:`tamp.suite.dask`) sends the tasks to Dask distributed: a ``LocalCluster``
  of ``jobs`` single-threaded worker processes, or an existing cluster at ``scheduler``.
  A task past its hard limit is cancelled and its worker restarted by its nanny.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from types import TracebackType
from typing import Protocol

from domain.progress import stage
from tamp.planning import NO_LIMIT_S
from tamp.suite.rows import Row
from tamp.suite.task import Task, run_task

DEFAULT_GRACE_S = 30.0
"""Seconds a task may run past its planner's time limit before it is killed."""


@dataclass(frozen=True, slots=True)
class ExecutorOptions:
    """How to execute a run.

    ``jobs``: worker processes (>= 1; ``serial`` ignores it). ``scheduler``: the address of
    an existing Dask scheduler (``tcp://HOST:PORT``), ``dask`` only. ``memory_mb``: the
    memory bound of each worker [MB] or None. ``grace_s``: the hard wall limit of a task is
    its time limit plus this (>= 0).

    Raises ValueError for a value out of range.
    """

    jobs: int = 1
    scheduler: str | None = None
    memory_mb: int | None = None
    grace_s: float = DEFAULT_GRACE_S

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise ValueError(f"jobs must be >= 1, got {self.jobs}")
        if self.memory_mb is not None and self.memory_mb < 1:
            raise ValueError(f"memory_mb must be >= 1, got {self.memory_mb}")
        if not self.grace_s >= 0:
            raise ValueError(f"grace_s must be >= 0, got {self.grace_s}")

    def hard_limit(self, task: Task) -> float | None:
        """The wall-clock limit [s] of ``task``: its time limit plus the grace (plus the
        simulation's budget under ``bench --simulate``); None when the task has no time
        limit."""
        limit = task.config.time_limit_s
        extra = 0.0 if task.simulate is None else task.simulate.budget_s
        return None if limit > NO_LIMIT_S else limit + self.grace_s + extra


class Executor(Protocol):
    """Runs tasks; a context manager that owns its workers between ``__enter__`` and
    ``__exit__``."""

    def __enter__(self) -> Executor: ...

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None: ...

    def run(self, tasks: Sequence[Task]) -> Iterator[Row]:
        """One row per task, as each finishes."""
        ...


EXECUTORS: dict[str, tuple[str, str]] = {
    "serial": ("tamp.suite.executors", "SerialExecutor"),
    "process": ("tamp.suite.pool", "ProcessExecutor"),
    "dask": ("tamp.suite.dask", "DaskExecutor"),
}
"""Executor name → (module path, class name), imported only when asked for."""


class ExecutorUnavailable(RuntimeError):
    """An executor whose optional dependency is not installed; the message says what to
    install."""


def get_executor(name: str, options: ExecutorOptions) -> Executor:
    """A new executor ``name`` with ``options`` (not yet entered).

    Raises ValueError for an unknown name or an option the executor does not support, and
    :class:`ExecutorUnavailable` when its optional dependency is missing.
    """
    try:
        module_path, class_name = EXECUTORS[name]
    except KeyError:
        known = ", ".join(EXECUTORS)
        raise ValueError(f"unknown executor {name!r}; known executors: {known}") from None
    if options.scheduler is not None and name != "dask":
        raise ValueError(f"a scheduler address needs the dask executor, not {name!r}")
    executor: Executor = getattr(importlib.import_module(module_path), class_name)(options)
    return executor


class SerialExecutor:
    """Each task in this process, in order (see the module docstring for its limits).

    Raises ValueError when asked for a memory bound.
    """

    def __init__(self, options: ExecutorOptions) -> None:
        if options.memory_mb is not None:
            raise ValueError("a memory limit needs the process or dask executor")
        self.options = options

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def run(self, tasks: Sequence[Task]) -> Iterator[Row]:
        for task in tasks:
            with stage(f"{task.problem.name} / {task.planner}"):
                row = run_task(task)
            yield row
