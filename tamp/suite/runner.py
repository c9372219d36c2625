"""The one loop over problem × planner: make the tasks, skip those already done, run the
rest on an executor and yield each row as it finishes.

The run is a progress stage (:func:`domain.progress.stage` named ``bench``, one unit per
task). Rows come in completion order; :func:`in_task_order` sorts them back.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from domain.model import Problem
from domain.progress import stage
from tamp.planner import PlannerConfig
from tamp.suite.executors import Executor, ExecutorOptions, get_executor
from tamp.suite.rows import Row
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


def pending_tasks(tasks: Sequence[Task], done: Iterable[Row]) -> list[Task]:
    """The tasks whose (problem file, planner, seed) no row of ``done`` has."""
    keys = {_key(r.file, r.planner, r.seed) for r in done}
    return [t for t in tasks if _key(t.file, t.planner, t.config.seed) not in keys]


def run_tasks(
    tasks: Sequence[Task],
    executor: str | Executor = "serial",
    options: ExecutorOptions | None = None,
) -> Iterator[Row]:
    """Run ``tasks`` on ``executor`` (a name of the registry, made with ``options``, or an
    executor not yet entered); yields each row as it finishes.

    Raises what :func:`~tamp.suite.executors.get_executor` raises for a bad executor or
    option; a task's own failure is a row, never an exception.
    """
    if isinstance(executor, str):
        ex = get_executor(executor, options if options is not None else ExecutorOptions())
    else:
        ex = executor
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


def in_task_order(rows: Iterable[Row], tasks: Sequence[Task]) -> list[Row]:
    """The rows of ``tasks`` in task order, one per task (the first row of each (problem
    file, planner, seed)); rows of other tasks are left out."""
    rank = {_key(t.file, t.planner, t.config.seed): i for i, t in enumerate(tasks)}
    first: dict[int, Row] = {}
    for row in rows:
        i = rank.get(_key(row.file, row.planner, row.seed))
        if i is not None:
            first.setdefault(i, row)
    return [first[i] for i in sorted(first)]


def _key(file: str, planner: str, seed: int) -> tuple[str, str, int]:
    return (os.path.realpath(file), planner, seed)
