"""The one loop over problem × planner: make the tasks, skip those already done, run the
rest on an executor and yield each row as it finishes.

The run is a progress stage (:func:`domain.progress.stage` named ``bench``, one unit per
task). Rows come in completion order; :func:`in_task_order` sorts them back.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from domain.model import Problem
from domain.progress import stage
from tamp.planning import PlannerConfig
from tamp.suite.executors import Executor, ExecutorOptions, get_executor
from tamp.suite.results import task_key
from tamp.suite.rows import Row, RowStatus
from tamp.suite.task import Task, make_task


def make_tasks(
    files: Sequence[str | Path],
    problems: Sequence[Problem],
    planners: Sequence[str],
    config: PlannerConfig,
) -> list[Task]:
    """One task per problem × planner, problem-major, in the given orders.

    Raises ValueError for an unknown planner name or when ``files`` and ``problems``
    differ in length.
    """
    if len(files) != len(problems):
        raise ValueError(f"{len(files)} files for {len(problems)} problems")
    return [
        make_task(str(f), p, name, config)
        for f, p in zip(files, problems, strict=True)
        for name in planners
    ]


def rows_of_tasks(
    tasks: Sequence[Task], rows: Iterable[Row], base: str | None = None
) -> dict[int, Row]:
    """Task index → the last row of ``rows`` with that task's (problem file, planner,
    seed), row files resolved against ``base`` (:func:`~tamp.suite.results.task_key`);
    rows of other tasks are left out."""
    rank = {task_key(t.file, t.planner, t.config.seed): i for i, t in enumerate(tasks)}
    found: dict[int, Row] = {}
    for row in rows:
        i = rank.get(task_key(row.file, row.planner, row.seed, base))
        if i is not None:
            found[i] = row
    return found


def pending_tasks(
    tasks: Sequence[Task], done: Iterable[Row], base: str | None = None
) -> list[Task]:
    """The tasks without a row in ``done`` (files resolved against ``base``), or whose last
    row is an ``error`` (a crashed or killed worker: it runs again)."""
    found = rows_of_tasks(tasks, done, base)
    return [t for i, t in enumerate(tasks) if i not in found or found[i].status is RowStatus.ERROR]


def run_tasks(
    tasks: Sequence[Task],
    executor: str | Executor = "serial",
    options: ExecutorOptions | None = None,
) -> Iterator[Row]:
    """Run ``tasks`` on ``executor`` (a name of the registry, made with ``options``, or an
    executor not yet entered); yields each row as it finishes.

    Before the first task, the compiled shape functions are loaded or built here
    (:func:`geometry.warm.build_cache`; not for a remote cluster), so that no task is timed
    while its worker compiles them and rows do not depend on the cache's state.

    Raises what :func:`~tamp.suite.executors.get_executor` raises for a bad executor or
    option; a task's own failure is a row, never an exception.
    """
    if isinstance(executor, str):
        ex = get_executor(executor, options if options is not None else ExecutorOptions())
    else:
        ex = executor
    if tasks and not getattr(ex, "remote", False):
        import geometry.warm

        geometry.warm.build_cache()
    with stage("bench", total=len(tasks)) as advance, ex:
        for row in ex.run(tasks):
            advance()
            yield row


def run_suites(
    problems: Sequence[Problem],
    planners: Sequence[str],
    config: PlannerConfig,
    executor: str = "serial",
    options: ExecutorOptions | None = None,
) -> Iterator[Row]:
    """Plan every problem with every planner (problems named by ``problem.source``); yields
    a :class:`Row` each, in completion order.

    A problem whose initial state is infeasible gives an ``infeasible`` row per planner.
    Raises ValueError for an unknown planner name.
    """
    tasks = make_tasks([p.source for p in problems], problems, planners, config)
    yield from run_tasks(tasks, executor, options)


def in_task_order(rows: Iterable[Row], tasks: Sequence[Task], base: str | None = None) -> list[Row]:
    """The rows of ``tasks`` in task order, one per task (the last row of each (problem
    file, planner, seed), files resolved against ``base``); rows of other tasks are left
    out."""
    found = rows_of_tasks(tasks, rows, base)
    return [found[i] for i in sorted(found)]
