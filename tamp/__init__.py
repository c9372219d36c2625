"""Planners for interlinked cables: ``plan(problem, planner="heuristic") -> PlanResult``."""

from tamp.planner import PLANNERS, Deadline, PlannerConfig, PlanResult, PlanStatus, plan

__version__ = "0.1.0"
"""The version of the dlotamp distribution (pyproject.toml reads it from here)."""

__all__ = [
    "PLANNERS",
    "Deadline",
    "PlanResult",
    "PlanStatus",
    "PlannerConfig",
    "__version__",
    "plan",
]
