"""Planners for interlinked cables: ``plan(problem, planner="heuristic") -> PlanResult``."""

from tamp.planner import PLANNERS, PlannerConfig, PlanResult, PlanStatus, plan

__all__ = ["PLANNERS", "PlanResult", "PlanStatus", "PlannerConfig", "plan"]
