"""Replaying one plan on the members of an ensemble, here or in worker processes.

:func:`replay_member` is a pure function of picklable data (a member, a plan, the motion
samples) that returns a :class:`MemberResult`, small and picklable too: the states stay in
the worker. :func:`replay_all` runs it over many members, in this process or in a
:func:`member_pool` of spawned worker processes that share nothing mutable: each builds its
own :class:`~domain.shapes.Mechanics` per member; the workers end with the pool and die
with the parent, as the suite's ``process`` executor's do.
"""

from __future__ import annotations

import logging
import multiprocessing
import signal
from collections.abc import Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass

from domain.checks import Violation
from domain.ensemble import Member
from domain.margins import Margins
from domain.plan import Plan
from domain.validate import validate_plan
from tamp.workers import die_with_parent

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class MemberResult:
    """The replay of a plan on one member: its name, the verdict, the violations and the
    margins of every state (as :class:`~domain.validate.Report` has them)."""

    member: str
    valid: bool
    violations: tuple[Violation, ...]
    margins: tuple[Margins, ...]
    time_s: float

    def failing_steps(self) -> tuple[int | None, ...]:
        """The steps (sets, −1 initial, None end of plan) with a violation, in order."""
        return tuple(dict.fromkeys(v.step for v in self.violations))


def replay_member(job: tuple[Member, Plan, int]) -> MemberResult:
    """Replay ``plan`` on ``member.problem`` with ``motion_samples`` (the job's three
    items). Never raises for geometry: failures are violations."""
    member, plan, motion_samples = job
    report = validate_plan(member.problem, plan, motion_samples=motion_samples)
    return MemberResult(
        member.name,
        report.valid,
        report.violations,
        report.margins,
        float(report.stats.get("time_s", 0.0)),
    )


def _init_worker() -> None:
    """A worker ignores SIGINT (the parent handles it) and dies with its parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()
    logging.basicConfig(level=logging.ERROR)


def member_pool(jobs: int) -> ProcessPoolExecutor:
    """A pool of ``jobs`` spawned worker processes for :func:`replay_all` (a context
    manager: leaving it ends the workers). ValueError for ``jobs`` < 1."""
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    ctx = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker)


def replay_all(
    members: Sequence[Member],
    plan: Plan,
    *,
    pool: Executor | None = None,
    motion_samples: int = 0,
) -> list[MemberResult]:
    """:func:`replay_member` of every member, in the members' order: in ``pool`` (e.g.
    :func:`member_pool`) when one is given and there are several members, else here."""
    work = [(m, plan, motion_samples) for m in members]
    if pool is None or len(work) < 2:
        return [replay_member(job) for job in work]
    return list(pool.map(replay_member, work))
