"""The Python API at its public boundary (issue 9): bad arguments raise TypeError/ValueError
naming the argument (never AttributeError), degenerate physics is a reported failure
(never solver noise, never "taut"), and a failure is told apart from a taut segment."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings
from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from domain import (
    GraspCable,
    InputError,
    Plan,
    Problem,
    RepositionManipulator,
    load_plan,
    load_problem,
    validate_plan,
)
from domain.shapes import Mechanics
from domain.validate import MAX_MOTION_SAMPLES
from geometry import Pose, RodParams, ShapeCache, SolverOptions, solve_hanging, solve_segment
from geometry.arguments import ArgumentTypeError
from geometry.pose import MAX_COORDINATE, MAX_PARAMETER
from geometry.solve import MAX_GRAVITY_NUMBER, MAX_TORSION_RATIO, MIN_LENGTH

PROBLEMS = Path(__file__).parents[1] / "problems"
A = Pose([0.0, 0.0, 1.0], [1, 0, 0])
B = Pose([1.2, 0.0, 0.8], [1, 0, 0])
ROD = RodParams(2.0, 0.2, 0.15, 1.0)
LIMITS = (MAX_GRAVITY_NUMBER, MAX_TORSION_RATIO, 1 / MIN_LENGTH)


@pytest.fixture(scope="module")
def problem() -> Problem:
    return load_problem(PROBLEMS / "two_cables.yaml")


@pytest.fixture(scope="module")
def plan() -> Plan:
    return load_plan(PROBLEMS / "two_cables.plan.json")


@pytest.fixture
def no_warnings() -> Iterator[None]:
    """Any warning (numpy RuntimeWarning, scipy, CasADi through Python) fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def raises_naming(exc: type[Exception], name: str, call: Callable[[], object]) -> Exception:
    """``call()`` raises ``exc`` whose message names ``name``; returns the error."""
    with pytest.raises(exc, match=name) as info:
        call()
    return info.value


# --- validate_plan ------------------------------------------------------------------------


def test_validate_plan_rejects_non_problems_and_non_plans(problem: Problem, plan: Plan) -> None:
    raises_naming(TypeError, "problem", lambda: validate_plan(None, None))  # type: ignore[arg-type]
    raises_naming(TypeError, "problem", lambda: validate_plan("x", plan))  # type: ignore[arg-type]
    raises_naming(TypeError, "plan", lambda: validate_plan(problem, "x"))  # type: ignore[arg-type]
    raises_naming(TypeError, "plan", lambda: validate_plan(problem, None))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("samples", "exc"),
    [(-5, ValueError), (MAX_MOTION_SAMPLES + 1, ValueError), (10**9, ValueError),
     (1.5, TypeError), ("3", TypeError), (True, TypeError), (None, TypeError)],
)  # fmt: skip
def test_validate_plan_motion_samples_must_be_a_bounded_int(
    problem: Problem, plan: Plan, samples: object, exc: type[Exception]
) -> None:
    raises_naming(
        exc,
        "motion_samples",
        lambda: validate_plan(problem, plan, motion_samples=samples),  # type: ignore[arg-type]
    )


def test_validate_plan_accepts_numpy_integers(problem: Problem, plan: Plan) -> None:
    assert validate_plan(problem, plan, motion_samples=np.int64(2)).valid  # type: ignore[arg-type]


def test_validate_plan_checks_mechanics_and_source(problem: Problem, plan: Plan) -> None:
    raises_naming(
        TypeError,
        "mechanics",
        lambda: validate_plan(problem, plan, mechanics="x"),  # type: ignore[arg-type]
    )
    other = load_problem(PROBLEMS / "three_cables.yaml")
    raises_naming(
        ValueError, "mechanics", lambda: validate_plan(problem, plan, mechanics=Mechanics(other))
    )
    raises_naming(TypeError, "source", lambda: validate_plan(problem, plan, source=None))  # type: ignore[arg-type]


def test_validate_plan_rejects_plans_built_wrong_in_code(problem: Problem) -> None:
    def check(sets: Any) -> Callable[[], object]:
        return lambda: validate_plan(problem, Plan(problem.name, sets))

    raises_naming(TypeError, "plan.action_sets", check(None))
    raises_naming(TypeError, r"plan.action_sets\[0\] ", check((GraspCable("m1", "c1", "c1g1"),)))
    raises_naming(
        TypeError, r"plan.action_sets\[0\]\[1\]", check(((GraspCable("m2", "c2", "c2g1"), 3),))
    )
    bad_pose = RepositionManipulator("m1", [1.0, 0.0, 1.0])  # type: ignore[arg-type]
    raises_naming(TypeError, r"action_sets\[0\]\[0\].pose", check(((bad_pose,),)))
    # ids that do not exist stay bad input of the plan file kind
    with pytest.raises(InputError, match="unknown manipulator"):
        check(((GraspCable(None, "c1", "c1g1"),),))()  # type: ignore[arg-type]


def test_type_errors_are_also_value_errors_for_older_callers() -> None:
    err = raises_naming(TypeError, "start", lambda: solve_segment(None, B, ROD))  # type: ignore[arg-type]
    assert isinstance(err, ArgumentTypeError) and isinstance(err, ValueError)


# --- RodParams ----------------------------------------------------------------------------

FIELDS = ("length", "bending_stiffness", "torsional_stiffness", "weight")


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize(
    ("value", "exc"),
    [(1e308, ValueError), (MAX_PARAMETER * 1.01, ValueError), (-1.0, ValueError),
     (math.nan, ValueError), (math.inf, ValueError), (-math.inf, ValueError),
     (None, TypeError), ("3", TypeError), (True, TypeError), ([1.0], TypeError)],
)  # fmt: skip
def test_rod_params_reject_bad_values_naming_the_field(
    field: str, value: object, exc: type[Exception]
) -> None:
    args = dict(length=2.0, bending_stiffness=0.2, torsional_stiffness=0.15, weight=1.0)
    args[field] = value  # type: ignore[assignment]
    raises_naming(exc, field, lambda: RodParams(**args))


@pytest.mark.parametrize("field", ["length", "bending_stiffness", "torsional_stiffness"])
def test_rod_params_zero_is_rejected_except_for_weight(field: str) -> None:
    args = dict(length=2.0, bending_stiffness=0.2, torsional_stiffness=0.15, weight=1.0)
    raises_naming(ValueError, field, lambda: RodParams(**{**args, field: 0.0}))
    assert RodParams(**{**args, "weight": 0.0}).weight == 0.0


def test_rod_params_accept_the_bounds_and_numpy_numbers() -> None:
    rod = RodParams(np.float32(2.0), np.int64(1), MAX_PARAMETER, 5e-324)  # type: ignore[arg-type]
    assert (rod.length, rod.bending_stiffness, rod.torsional_stiffness) == (2.0, 1.0, 1e6)
    assert type(rod.length) is float
    tiny = RodParams(3.0, 5e-324, 0.15, 1.0)  # positive, as the loader accepts it
    assert tiny.gravity_number == math.inf and tiny.torsion_ratio == math.inf


# --- Pose ---------------------------------------------------------------------------------


def test_pose_normalises_huge_tangents_without_overflow(no_warnings: None) -> None:
    assert np.array_equal(Pose([0, 0, 0], [1e200, 0, 0]).tangent, [1.0, 0.0, 0.0])
    big = Pose([0, 0, 0], [1.7e308, 1.7e308, -1.7e308]).tangent
    assert np.allclose(big, np.array([1, 1, -1]) / math.sqrt(3), rtol=0, atol=1e-15)
    assert np.array_equal(Pose([0, 0, 0], [0, 0, -3]).tangent, [0.0, 0.0, -1.0])


@pytest.mark.parametrize(
    ("position", "tangent", "roll", "exc", "name"),
    [
        ([0, math.nan, 0], [1, 0, 0], 0.0, ValueError, "position"),
        ([0, math.inf, 0], [1, 0, 0], 0.0, ValueError, "position"),
        ([0, 2 * MAX_COORDINATE, 0], [1, 0, 0], 0.0, ValueError, "position"),
        ([0, 0], [1, 0, 0], 0.0, ValueError, "position"),
        ([[0, 0, 0]], [1, 0, 0], 0.0, ValueError, "position"),
        (np.zeros((2, 2)), [1, 0, 0], 0.0, ValueError, "position"),
        (None, [1, 0, 0], 0.0, TypeError, "position"),
        ("abc", [1, 0, 0], 0.0, TypeError, "position"),
        (["1", "2", "3"], [1, 0, 0], 0.0, TypeError, "position"),
        ([0, [1, 2], 0], [1, 0, 0], 0.0, TypeError, "position"),
        ([0, 0, 0], [0, 0, 0], 0.0, ValueError, "tangent"),
        ([0, 0, 0], [1e-200, 0, 0], 0.0, ValueError, "tangent"),
        ([0, 0, 0], [math.inf, 0, 0], 0.0, ValueError, "tangent"),
        ([0, 0, 0], [1, 0, 0, 0], 0.0, ValueError, "tangent"),
        ([0, 0, 0], [True, False, False], 0.0, TypeError, "tangent"),
        ([0, 0, 0], [1, 0, 0], None, TypeError, "roll"),
        ([0, 0, 0], [1, 0, 0], "0.5", TypeError, "roll"),
        ([0, 0, 0], [1, 0, 0], math.nan, ValueError, "roll"),
    ],
)
def test_pose_rejects_bad_input_at_construction(
    position: object, tangent: object, roll: object, exc: type[Exception], name: str
) -> None:
    raises_naming(exc, name, lambda: Pose(position, tangent, roll))  # type: ignore[arg-type]


def test_pose_arrays_are_read_only_copies() -> None:
    source = np.array([1.0, 2.0, 3.0])
    pose = Pose(source, [0, 1, 0])
    source[0] = 9.0
    assert pose.position[0] == 1.0
    with pytest.raises(ValueError):
        pose.position[0] = 5.0


# --- the solvers and their options --------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: solve_segment(A, B, ROD, cache="x"), "cache"),
        (lambda: solve_segment(A, B, ROD, options={}), "options"),
        (lambda: solve_segment(A, None, ROD), "end"),
        (lambda: solve_segment(A, B, (2.0, 0.2, 0.15, 1.0)), "rod"),
        (lambda: solve_hanging(None, ROD), "start"),
        (lambda: solve_hanging(A, ROD, guess="x"), "guess"),
        (lambda: solve_hanging(A, ROD, cache=1), "cache"),
        (lambda: solve_hanging(A, ROD, options=SolverOptions), "options"),
    ],
)
def test_solvers_name_the_argument_of_the_wrong_type(call: Callable[[], object], name: str) -> None:
    raises_naming(TypeError, name, call)


@pytest.mark.parametrize(
    ("kwargs", "exc", "name"),
    [({"segments": "x"}, TypeError, "segments"), ({"segments": 2.5}, TypeError, "segments"),
     ({"segments": 10**7}, ValueError, "segments"), ({"planar_segments": 1}, ValueError,
     "planar_segments"), ({"max_iter": None}, TypeError, "max_iter"),
     ({"tolerance": None}, TypeError, "tolerance"), ({"tolerance": math.nan}, ValueError,
     "tolerance"), ({"tolerance": 0.0}, ValueError, "tolerance"), ({"grading": 1.0},
     ValueError, "grading"), ({"grading": "0.5"}, TypeError, "grading"),
     ({"planar": "no"}, TypeError, "planar"), ({"ipopt_fallback": 1}, TypeError,
     "ipopt_fallback"), ({"retry_unstable": None}, TypeError, "retry_unstable")],
)  # fmt: skip
def test_solver_options_reject_bad_fields(
    kwargs: dict[str, object], exc: type[Exception], name: str
) -> None:
    raises_naming(exc, name, lambda: SolverOptions(**kwargs))  # type: ignore[arg-type]


def test_shape_cache_and_shape_queries_reject_bad_arguments() -> None:
    raises_naming(TypeError, "max_entries", lambda: ShapeCache(max_entries="x"))  # type: ignore[arg-type]
    raises_naming(ValueError, "max_entries", lambda: ShapeCache(max_entries=0))
    raises_naming(ValueError, "resolution", lambda: ShapeCache(resolution=-1.0))
    shape = solve_segment(A, B, ROD)
    raises_naming(TypeError, "s must be", lambda: shape.points(None))
    raises_naming(TypeError, "s must be", lambda: shape.points("a"))
    raises_naming(TypeError, "s must be", lambda: shape.pose([0.1, 0.2]))  # type: ignore[arg-type]
    raises_naming(ValueError, "s must", lambda: shape.points([[0.1]]))


# --- degenerate physics: a quiet, quick, named failure -------------------------------------


@pytest.mark.parametrize(
    ("rod", "words"),
    [
        (RodParams(2.0, 5e-324, 0.15, 1.0), "w·L³/EI = inf"),
        (RodParams(2.0, 1e-12, 1e-13, 1.0), "w·L³/EI = 8e+12"),
        (RodParams(2.0, 1e-6, 1e6, 0.0), "GJ/EI = 1e+12"),
        (RodParams(1e-300, 1.0, 1.0, 1.0), "below the solver's range"),
    ],
)
def test_beyond_range_is_a_failure_not_taut(no_warnings: None, rod: RodParams, words: str) -> None:
    end = Pose(A.position + 0.5 * rod.length * np.array([1.0, 0, 0]), [1, 0, 0])
    for shape in (solve_segment(A, end, rod, cache=ShapeCache()), solve_hanging(A, rod)):
        assert not shape.success and shape.reason == "no equilibrium"
        assert words in shape.message
        assert shape.iterations == 0  # decided before any iteration
        s = np.linspace(0.0, rod.length, 5)
        assert np.all(np.isfinite(shape.points(s))) and np.all(np.isfinite(shape.tangents(s)))
    beyond = (rod.gravity_number, rod.torsion_ratio, 1 / rod.length)
    assert any(v > lim for v, lim in zip(beyond, LIMITS, strict=True))


def test_just_inside_the_range_still_solves(no_warnings: None) -> None:
    # Π = 2.7e10: a heavy chain, but the solver's job
    rod = RodParams(3.0, 1e-9, 0.15, 1.0)
    shape = solve_segment(Pose([0, 0, 1], [1, 0, 0]), Pose([2, 0, 1], [1, 0, 0]), rod)
    assert shape.success and rod.gravity_number < MAX_GRAVITY_NUMBER
    assert shape.points(1.5)[0, 2] < 0.6  # it sags like a chain: the midpoint hangs low


def test_a_short_segment_is_still_taut_when_its_chord_is_too_long(no_warnings: None) -> None:
    rod = RodParams(1e-12, 1.0, 1.0, 1.0)
    shape = solve_segment(A, Pose(A.position + [1e-3, 0, 0], [1, 0, 0]), rod)
    assert shape.reason == "taut"


def test_non_convergence_is_reported_as_such(no_warnings: None) -> None:
    opts = SolverOptions(max_iter=2, ipopt_fallback=False, planar=False)
    start, end = Pose([0, 0, 0], [0, 1, 0], 1.0), Pose([0.3, 0.2, -0.4], [1, 0, 0.3], -1.0)
    shape = solve_segment(start, end, ROD, options=opts)
    assert not shape.success and shape.reason == "did not converge"


def _degenerate(problem: Problem) -> Problem:
    cables = tuple(replace(c, bending_stiffness=5e-324) for c in problem.cables)
    return replace(problem, cables=cables)


def test_validation_names_a_solver_failure_no_equilibrium(
    problem: Problem, plan: Plan, no_warnings: None
) -> None:
    report = validate_plan(_degenerate(problem), plan)
    kinds = {v.kind for v in report.violations if v.step == -1}
    assert kinds == {"no_equilibrium"}
    first = next(v for v in report.violations if v.kind == "no_equilibrium")
    assert "no equilibrium found for cable c1" in first.message and "taut" not in first.message
    assert first.values["arc"] == pytest.approx(3.0)


def test_a_degenerate_problem_file_is_infeasible_with_a_failure_message(
    tmp_path: Path, no_warnings: None
) -> None:
    text = (PROBLEMS / "two_cables.yaml").read_text()
    path = tmp_path / "degenerate.yaml"
    path.write_text(text.replace("bending_stiffness: 0.2", "bending_stiffness: 5.0e-324"))
    with pytest.raises(InputError, match="no equilibrium found") as info:
        load_problem(path)
    assert "taut" not in str(info.value) and info.value.field == "cables[0].supports"


def test_check_of_a_degenerate_problem_is_quiet_and_says_failure(tmp_path: Path) -> None:
    text = (PROBLEMS / "two_cables.yaml").read_text()
    path = tmp_path / "degenerate.yaml"
    path.write_text(text.replace("bending_stiffness: 0.2", "bending_stiffness: 5.0e-324"))
    out = subprocess.run(
        [sys.executable, "-m", "tamp", "check", str(path)],
        capture_output=True,
        text=True,
        timeout=20,  # it used to iterate IPOPT on NaN: a hang is a failure too
        cwd=PROBLEMS.parent,
        check=False,
    )
    both = out.stdout + out.stderr
    assert out.returncode == 2, both
    for noise in ("Ipopt", "IPOPT", "EXIT:", "RuntimeWarning", "Warning", "CasADi", "Traceback"):
        assert noise not in both
    assert "no equilibrium" in both and "taut" not in both
