"""Every public result type pickles and round-trips equal (STYLE habit 8): suites run in
worker processes, which receive problems and plans and return results, reports and shapes."""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tamp
from domain import Problem, Violation, load_plan, load_problem, validate_plan
from domain.validate import Report
from geometry import Pose, RodParams, Shape, ShapeCache, SolverOptions, solve_hanging, solve_segment
from tamp.planning import PlanResult, PlanStatus

PROBLEMS = Path(__file__).parents[1] / "problems"
ROD = RodParams(2.0, 0.2, 0.15, 1.0)
START = Pose([0.0, 0.0, 1.0], [1, 0, 0])


def round_trip(obj: Any) -> Any:
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(PROBLEMS / "two_cables.yaml")


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_problem_round_trips_equal(path: Path) -> None:
    problem = load_problem(path)
    back = round_trip(problem)
    assert back == problem and back is not problem
    assert back.source == problem.source  # not compared by ==, kept all the same
    pose = back.cables[0].supports[0].pose
    assert hash(pose) == hash(problem.cables[0].supports[0].pose)
    with pytest.raises(ValueError):  # the arrays are read-only again after unpickling
        pose.position[0] = 1.0


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.plan.json")), ids=lambda p: p.name)
def test_loaded_plans_round_trip_equal(path: Path) -> None:
    plan = load_plan(path)
    back = round_trip(plan)
    assert back == plan and back.stats == plan.stats and back.n_actions == plan.n_actions


def test_a_planner_result_round_trips_equal(two_cables: Problem) -> None:
    result = tamp.plan(two_cables)
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    back = round_trip(result)
    assert isinstance(back, PlanResult) and back == result
    assert back.status is PlanStatus.SOLVED and back.success  # enum members stay singletons
    assert round_trip(result.plan) == result.plan
    assert validate_plan(two_cables, back.plan).valid


def test_a_failed_planner_result_round_trips_equal() -> None:
    result = PlanResult(None, PlanStatus.TIMEOUT, "time limit 1 s reached", {"time_s": 1.0})
    back = round_trip(result)
    assert back == result and back.status is PlanStatus.TIMEOUT and not back.success


def test_a_report_with_violations_round_trips_equal(two_cables: Problem) -> None:
    report = validate_plan(two_cables, load_plan(PROBLEMS / "two_cables.invalid.plan.json"))
    assert not report.valid and report.violations
    back = round_trip(report)
    assert isinstance(back, Report) and back == report
    assert back.violations == report.violations and back.to_data() == report.to_data()
    assert all(isinstance(v, Violation) for v in back.violations)
    # the states come along: the shapes answer the same queries
    assert len(back.states) == len(report.states)
    s = np.linspace(0.0, 3.0, 7)
    for old, new in zip(report.states, back.states, strict=True):
        for cable in old.shapes:
            assert np.array_equal(new.shapes[cable].points(s), old.shapes[cable].points(s))


def test_a_violation_round_trips_equal() -> None:
    v = Violation("interlink", "interlink l1 is taut", 2, ("l1", "c1", "c2"), {"distance": 0.5})
    assert round_trip(v) == v


def assert_same_shape(back: Shape, shape: Shape) -> None:
    for name in ("success", "reason", "message", "stable", "iterations", "planar", "hanging"):
        assert getattr(back, name) == getattr(shape, name), name
    assert back.energy == shape.energy or (np.isnan(back.energy) and np.isnan(shape.energy))
    assert back.rod == shape.rod and back.start == shape.start and back.end == shape.end
    for name in ("nodes", "node_positions", "node_quaternions", "node_tangents", "end_force"):
        arr = getattr(back, name)
        assert np.array_equal(arr, getattr(shape, name)), name
        assert not arr.flags.writeable, name
    s = np.linspace(0.0, shape.rod.length, 11)
    assert np.array_equal(back.points(s), shape.points(s))
    assert np.array_equal(back.frames(s), shape.frames(s))


SHAPES = {
    "planar segment": lambda: solve_segment(START, Pose([1.2, 0, 0.8], [1, 0, 0]), ROD),
    "3D segment": lambda: solve_segment(
        START, Pose([1.0, 0.6, 0.7], [0, 1, 0.2], 0.4), ROD, options=SolverOptions(planar=False)
    ),
    "hanging": lambda: solve_hanging(START, ROD),
    "cached": lambda: solve_segment(START, Pose([1.1, 0, 0.9], [1, 0, 0]), ROD, cache=ShapeCache()),
    "taut": lambda: solve_segment(START, Pose([2.5, 0, 1.0], [1, 0, 0]), ROD),
    "no equilibrium": lambda: solve_hanging(START, RodParams(2.0, 5e-324, 0.15, 1.0)),
}


@pytest.mark.parametrize("make", SHAPES.values(), ids=SHAPES.keys())
def test_shapes_round_trip_with_their_values(make: Any) -> None:
    shape = make()
    back = round_trip(shape)
    assert isinstance(back, Shape)
    assert_same_shape(back, shape)
    with pytest.raises(AttributeError):
        back.energy = 0.0  # type: ignore[misc]


def test_an_unpickled_shape_warm_starts_like_the_original() -> None:
    end = Pose([1.0, 0.6, 0.7], [0, 1, 0.2], 0.4)
    opts = SolverOptions(planar=False)
    shape = solve_segment(START, end, ROD, options=opts)
    moved = Pose([1.02, 0.58, 0.71], [0, 1, 0.25], 0.42)
    warm = solve_segment(START, moved, ROD, shape, options=opts)
    again = solve_segment(START, moved, ROD, round_trip(shape), options=opts)
    assert warm.success and again.success and again.warm
    assert np.array_equal(again.node_positions, warm.node_positions)
