"""The planner entry point: registry, config, result, and the heuristic planner end to end."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from domain import load_problem, validate_plan
from tamp import PLANNERS, PlannerConfig, PlanResult, PlanStatus, plan
from tamp.planner import get_planner

PROBLEMS = Path(__file__).parents[1] / "problems"


def test_registry_names_the_three_planners_lazily() -> None:
    assert PLANNERS["heuristic"] == ("tamp.heuristic", "plan_heuristic")
    assert PLANNERS["fd"] == ("tamp.symbolic.planner", "plan_fd")
    assert PLANNERS["pyperplan"] == ("tamp.symbolic.planner", "plan_pyperplan")
    assert callable(get_planner("heuristic"))


def test_unknown_planner_raises_value_error_listing_names() -> None:
    problem = load_problem(PROBLEMS / "two_cables.yaml")
    with pytest.raises(ValueError, match="unknown planner 'astar'.*fd, heuristic, pyperplan"):
        plan(problem, "astar")


@pytest.mark.parametrize(
    "kwargs", [{"time_limit_s": 0.0}, {"time_limit_s": float("nan")}, {"max_iterations": 0}]
)
def test_bad_config_raises(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        PlannerConfig(**kwargs)  # type: ignore[arg-type]


def test_an_infinite_time_limit_is_no_limit() -> None:
    assert PlannerConfig(time_limit_s=float("inf")).deadline().timeout() is None


def test_importing_tamp_does_not_import_the_cli() -> None:
    code = "import sys, tamp; print('tamp.cli' in sys.modules, 'tamp.heuristic' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_heuristic_plan_on_two_cables_is_valid_with_stats() -> None:
    problem = load_problem(PROBLEMS / "two_cables.yaml")
    result = plan(problem)
    assert isinstance(result, PlanResult)
    assert result.success and result.plan is not None and result.reason == ""
    assert validate_plan(problem, result.plan).valid
    for key in (
        "time_s",
        "shape_solves",
        "shape_memo_hits",
        "action_sets",
        "actions",
        "resolutions",
    ):
        assert key in result.stats
    assert result.stats["action_sets"] == len(result.plan.action_sets) == 2
    assert result.plan.stats["planner"] == "heuristic"
    assert result.trace == ()


def test_trace_is_collected_only_when_asked() -> None:
    problem = load_problem(PROBLEMS / "two_cables.yaml")
    result = plan(problem, config=PlannerConfig(trace=True))
    assert any("makes l1 taut" in line for line in result.trace)
    assert any("single-step" in line for line in result.trace)


def test_too_few_manipulators_is_a_result_with_a_reason() -> None:
    problem = load_problem(PROBLEMS / "two_cables.yaml")
    alone = replace(problem, manipulators=problem.manipulators[:1])
    result = plan(alone)
    assert not result.success and result.plan is None
    assert result.status is PlanStatus.NO_PLAN
    assert "aligning c1r1 makes l1 taut" in result.reason
    assert "needs 1 more manipulator(s) for c2, 0 free" in result.reason


def test_time_limit_returns_failure_not_hang() -> None:
    problem = load_problem(PROBLEMS / "paper_3x2.yaml")
    result = plan(problem, config=PlannerConfig(time_limit_s=1e-6))
    assert not result.success and result.status is PlanStatus.TIMEOUT
    assert "time limit" in result.reason


@pytest.mark.parametrize("name", ["two_cables", "single_step", "six_cables"])
def test_shipped_scenarios_plan_validly(name: str) -> None:
    problem = load_problem(PROBLEMS / f"{name}.yaml")
    result = plan(problem)
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(problem, result.plan).valid
    assert result.stats["resolutions"]["reposition"] == 0


def test_infeasible_scenario_is_reported_with_its_reason() -> None:
    problem = load_problem(PROBLEMS / "infeasible.yaml")
    result = plan(problem)
    assert not result.success and result.plan is None
    assert "resolving needs 2 more manipulator(s)" in result.reason
