"""Planners for interlinked cables: ``plan(problem, planner="heuristic") -> PlanResult``."""

from tamp.planner import PLANNERS, PlannerConfig, PlanResult, plan

__all__ = ["PLANNERS", "PlanResult", "PlannerConfig", "plan"]
