"""The planners behind one entry point: ``plan(problem, planner="heuristic", config=None)``.

Every planner is a plain function ``(problem, config) -> PlanResult`` named in
:data:`PLANNERS` by module path and function name, imported only when it is asked for, so a
planner with optional dependencies costs nothing to the others.
"""

from __future__ import annotations

import enum
import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from domain.model import Problem
from domain.plan import Plan


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Options of a planning run, shared by every planner (a planner ignores what it lacks).

    ``time_limit_s``: wall-clock budget [s]; a planner that runs out returns a failure.
    ``seed``: seed of every random choice (grip sampling), so runs are reproducible.
    ``trace``: collect a readable log of the planner's decisions in ``PlanResult.trace``.
    ``max_iterations``: iterations of the heuristic planner's control law (paper Alg. 5)
    per geometric resolution.
    ``rigidity``: the heuristic planner's k of paper eq. (18) [1/m].
    ``compact``: merge adjacent action sets that touch disjoint cables and manipulators.
    """

    time_limit_s: float = 60.0
    seed: int = 0
    trace: bool = False
    max_iterations: int = 40
    rigidity: float = 1.0
    compact: bool = True

    def __post_init__(self) -> None:
        if not (self.time_limit_s > 0 and math.isfinite(self.time_limit_s)):
            raise ValueError(f"time_limit_s must be a positive number, got {self.time_limit_s}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations}")
        if not self.rigidity >= 0:
            raise ValueError(f"rigidity must be >= 0, got {self.rigidity}")


class PlanStatus(enum.Enum):
    """How a planning run ended; code branches on this, never on ``PlanResult.reason``.

    ``SOLVED``: a plan was found. ``NO_PLAN``: the planner's search ended without one (its
    strategy set is exhausted, or an engine proved the symbolic model unsolvable).
    ``TIMEOUT``: the time limit was reached first. ``INFEASIBLE``: the problem cannot be
    solved by any plan (the initial state already breaks a rule). ``ERROR``: an engine or
    solver failed (a crash, an unsupported model), which says nothing about the problem.
    """

    SOLVED = "solved"
    NO_PLAN = "no-plan"
    TIMEOUT = "timeout"
    INFEASIBLE = "infeasible"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class PlanResult:
    """What a planner returns.

    ``plan`` is the plan (None unless ``status`` is ``SOLVED``); ``status`` says how the run
    ended and ``reason`` says why in words ('' on success); ``stats`` holds counters (time,
    shape solves, cache hits, action sets, actions, resolutions...); ``trace`` the planner's
    decisions, one line each, when ``PlannerConfig.trace`` is set.
    """

    plan: Plan | None
    status: PlanStatus
    reason: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    trace: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.status, PlanStatus):
            raise TypeError(f"status must be a PlanStatus, got {self.status!r}")
        if (self.plan is not None) != (self.status is PlanStatus.SOLVED):
            raise ValueError(f"a {self.status.value} result cannot carry plan={self.plan!r}")

    @property
    def success(self) -> bool:
        """True when a plan was found (``status is PlanStatus.SOLVED``)."""
        return self.status is PlanStatus.SOLVED


Planner = Callable[[Problem, PlannerConfig], PlanResult]

PLANNERS: dict[str, tuple[str, str]] = {
    "heuristic": ("tamp.heuristic", "plan_heuristic"),
    "fd": ("tamp.symbolic_planner", "plan_fd"),
    "pyperplan": ("tamp.symbolic_planner", "plan_pyperplan"),
}
"""Planner name → (module path, function name), imported lazily by :func:`plan`."""


def get_planner(name: str) -> Planner:
    """The planner function registered as ``name``; ValueError listing the names if unknown."""
    try:
        module_path, func_name = PLANNERS[name]
    except KeyError:
        known = ", ".join(sorted(PLANNERS))
        raise ValueError(f"unknown planner {name!r}; known planners: {known}") from None
    func: Planner = getattr(importlib.import_module(module_path), func_name)
    return func


def plan(
    problem: Problem, planner: str = "heuristic", config: PlannerConfig | None = None
) -> PlanResult:
    """Plan ``problem`` with the planner registered as ``planner``.

    Returns a :class:`PlanResult`; when no plan is found its ``plan`` is None and ``reason``
    says why. Raises ValueError for an unknown planner name (the message lists the names).
    """
    return get_planner(planner)(problem, config if config is not None else PlannerConfig())
