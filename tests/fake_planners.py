"""Planners that misbehave, for the runner's tests; registered in ``tamp.planner.PLANNERS``
by the tests (a task carries the entry, so worker processes import this module too)."""

from __future__ import annotations

import os
import time

from domain.model import Problem
from tamp.planning import Deadline, PlannerConfig, PlanResult, PlanStatus


def sleep_forever(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """Never returns (ignores its deadline, like a planner stuck in a C call)."""
    while True:
        time.sleep(3600)


def crash(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """Ends its process without a word."""
    os._exit(3)


def hog(problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None) -> PlanResult:
    """Asks for 64 GiB."""
    block = bytearray(64 * 1024**3)
    return PlanResult(None, PlanStatus.NO_PLAN, f"got {len(block)} bytes")


def slow(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """No plan, after a second."""
    time.sleep(1.0)
    return PlanResult(None, PlanStatus.NO_PLAN, "slow on purpose")


def instant(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """No plan, at once."""
    return PlanResult(None, PlanStatus.NO_PLAN, "instant on purpose")
