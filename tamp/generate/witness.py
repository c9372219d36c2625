"""The witness of a planner-checked scenario kind (``needs-two``'s two-on-one and
hold-part-way): the heuristic planner fails, the TAMP search's plan validates."""

from __future__ import annotations

from domain.model import Problem
from domain.plan import Plan
from domain.validate import MOTION_SAMPLES, validate_plan
from tamp.generate.builder import Reject
from tamp.planner import PlannerConfig, PlanStatus, plan

WITNESS_TIME_LIMIT_S = 20.0
"""Time budget [s] of the TAMP search that finds the witness of a planner-checked kind."""


def planner_witness(problem: Problem) -> Plan:
    """Check that the paper's heuristic planner does not solve ``problem`` and that the TAMP
    search (:data:`WITNESS_TIME_LIMIT_S`) finds a plan that validates with
    :data:`MOTION_SAMPLES` motion samples; returns that plan. Its length is a search outcome
    that another machine's last bits may change, so the generator does not write it into the
    problem file. Raises Reject naming the check that fails."""
    heuristic = plan(problem, "heuristic")
    if heuristic.status is PlanStatus.SOLVED:
        raise Reject("the heuristic planner solves it")
    found = plan(problem, "tamp", PlannerConfig(time_limit_s=WITNESS_TIME_LIMIT_S))
    if found.status is not PlanStatus.SOLVED or found.plan is None:
        raise Reject(f"the TAMP search finds no witness ({found.status.name}: {found.reason})")
    report = validate_plan(problem, found.plan, motion_samples=MOTION_SAMPLES)
    if not report.valid:
        raise Reject(f"the TAMP witness fails: {report.violations[0].message}")
    return found.plan
