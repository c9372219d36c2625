"""The planners behind one entry point: ``plan(problem, planner="heuristic", config=None)``.

Every planner is a plain function ``(problem, config) -> PlanResult`` named in
:data:`PLANNERS` by module path and function name, imported only when it is asked for, so a
planner with optional dependencies costs nothing to the others.
"""

from __future__ import annotations

import importlib

from domain.model import Problem
from tamp.decompose import plan_by_components
from tamp.planning import (
    NO_LIMIT_S,
    Answer,
    Deadline,
    Planner,
    PlannerConfig,
    PlanResult,
    PlanStatus,
    Proof,
)

__all__ = [
    "NO_LIMIT_S",
    "PLANNERS",
    "PLANNER_PATTERNS",
    "Answer",
    "Deadline",
    "PlanResult",
    "PlanStatus",
    "Planner",
    "PlannerConfig",
    "Proof",
    "get_planner",
    "plan",
]


PLANNERS: dict[str, tuple[str, str]] = {
    "heuristic": ("tamp.heuristic", "plan_heuristic"),
    "fd": ("tamp.symbolic.planner", "plan_fd"),
    "pyperplan": ("tamp.symbolic.planner", "plan_pyperplan"),
    "tamp": ("tamp.search", "plan_tamp"),
}
"""Planner name → (module path, function name), imported lazily by :func:`plan`."""

PLANNER_PATTERNS: dict[str, tuple[str, str]] = {
    "up:": ("tamp.symbolic.planner", "up_planner"),
}
"""Planner name prefix → (module path, factory name): ``PREFIX + REST`` is the planner the
factory returns for ``REST`` (``up:NAME``: the unified-planning engine NAME with geometric
refinement); the factory raises ValueError listing what ``REST`` may be."""


def get_planner(name: str) -> Planner:
    """The planner function registered as ``name``, or made by a :data:`PLANNER_PATTERNS`
    factory for a name with its prefix.

    Raises TypeError when ``name`` is not a string and ValueError listing the known names
    when it is neither registered nor of a pattern (or the pattern's factory refuses the
    rest of it, e.g. an engine that is not installed).
    """
    if not isinstance(name, str):
        raise TypeError(f"planner must be a planner name (str), got {type(name).__name__}")
    if name in PLANNERS:
        module_path, func_name = PLANNERS[name]
        func: Planner = getattr(importlib.import_module(module_path), func_name)
        return func
    for prefix, (module_path, factory_name) in PLANNER_PATTERNS.items():
        if name.startswith(prefix):
            factory = getattr(importlib.import_module(module_path), factory_name)
            made: Planner = factory(name[len(prefix) :])
            return made
    known = ", ".join([*sorted(PLANNERS), *(f"{p}NAME" for p in PLANNER_PATTERNS)])
    raise ValueError(f"unknown planner {name!r}; known planners: {known}")


def plan(
    problem: Problem,
    planner: str = "heuristic",
    config: PlannerConfig | None = None,
    *,
    deadline: Deadline | None = None,
) -> PlanResult:
    """Plan ``problem`` with the planner registered as ``planner``.

    With ``config.decompose`` (the default) a problem whose cables form several interlink
    components is planned one component at a time and the plans merged
    (:func:`tamp.decompose.plan_by_components`).

    ``deadline``: the run's clock (default: ``config.time_limit_s`` from now), handed to
    the planner (:class:`~tamp.planning.Planner`).

    Returns a :class:`PlanResult`; when no plan is found its ``plan`` is None, ``status``
    says how the run ended and ``reason`` why. Raises TypeError when ``problem`` is not a
    :class:`~domain.model.Problem`, ``planner`` not a name or ``config`` not a
    :class:`PlannerConfig` (or None), and ValueError for an unknown planner name (the
    message lists the names).
    """
    if not isinstance(problem, Problem):
        raise TypeError(
            f"problem must be a domain.Problem (see load_problem), got {type(problem).__name__}"
        )
    if config is not None and not isinstance(config, PlannerConfig):
        raise TypeError(f"config must be a PlannerConfig or None, got {type(config).__name__}")
    func = get_planner(planner)
    config = config if config is not None else PlannerConfig()
    deadline = config.deadline() if deadline is None else deadline
    if not config.decompose:
        return func(problem, config, deadline=deadline)
    return plan_by_components(problem, func, config, deadline)
