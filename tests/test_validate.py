"""The validator (SPEC §4): the acceptance case, and a broken plan for every precondition."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from domain import (
    ClampCable,
    GraspCable,
    InputError,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
    load_plan,
    load_problem,
    validate_plan,
)
from domain.actions import apply_set, interpolate_pose, substeps_for
from domain.checks import state_violations
from domain.plan import Action
from domain.problem_io import problem_from_data
from domain.shapes import BC, BCKind, Mechanics
from domain.state import initial_state, with_shapes
from domain.validate import Report
from geometry import Pose

PROBLEMS = Path(__file__).parents[1] / "problems"
EXAMPLE = PROBLEMS / "two_cables.yaml"


@pytest.fixture(scope="module")
def problem() -> Any:
    return load_problem(EXAMPLE)


def check(problem: Any, *sets: tuple[Action, ...]) -> Report:
    return validate_plan(problem, Plan(problem.name, tuple(sets)))


def kinds(report: Report) -> list[str]:
    return [v.kind for v in report.violations]


def non_goal(report: Report) -> list[str]:
    """The violations other than unmet goals (for plans that only do part of the job)."""
    return [str(v) for v in report.violations if v.kind != "goal"]


def test_aligning_both_midpoints_together_is_valid(problem: Any) -> None:
    report = validate_plan(problem, load_plan(PROBLEMS / "two_cables.plan.json"))
    assert report.valid, [str(v) for v in report.violations]
    final = report.states[-1]
    assert final.clamped == {"c1r1": "k1", "c2r1": "k2"}
    assert np.allclose(final.shapes["c1"].point(1.5), [1.0, 0.0, 1.2], atol=1e-6)
    assert final.free_manipulators() == ["m1", "m2"]


def test_aligning_one_midpoint_alone_tears_the_interlink(problem: Any) -> None:
    report = validate_plan(problem, load_plan(PROBLEMS / "two_cables.invalid.plan.json"))
    assert not report.valid
    first = report.violations[0]
    assert (first.kind, first.step, first.ids[0]) == ("interlink", 1, "l1")
    # c1's midpoint is at the clamp, c2's still sags: the distance is the height difference-ish
    c2_mid = report.states[2].shapes["c2"].point(1.5)
    expected = float(np.linalg.norm(np.array([1.0, 0.0, 1.2]) - c2_mid))
    assert first.values["distance"] == pytest.approx(expected, abs=1e-9)
    assert first.values["distance"] > 0.4
    assert "l1" in str(first) and "0.400 m" in str(first)


def test_grasp_does_not_change_the_shape(problem: Any) -> None:
    report = check(problem, (GraspCable("m1", "c1", "c1g2"),), (ReleaseManipulator("m1"),))
    assert non_goal(report) == []
    s = np.linspace(0, 3, 31)
    before, held = report.states[0].shapes["c1"], report.states[1].shapes["c1"]
    assert np.allclose(before.points(s), held.points(s), atol=1e-12, rtol=0)
    assert [(p.a, p.b) for p in held.pieces] == [(0.0, 0.8), (0.8, 3.0)]
    assert np.allclose(report.states[1].manipulators["m1"].pose.position, before.point(0.8))


def test_grasp_costs_no_shape_solve(problem: Any) -> None:
    mech = Mechanics(problem)
    state = initial_state(problem, mech)
    solves = mech.solves
    out = apply_set(problem, mech, state, (GraspCable("m1", "c1", "c1g2"),))
    assert out.state is not None and mech.solves == solves


def test_reposition_moves_the_held_point(problem: Any) -> None:
    grip = GraspCable("m1", "c1", "c1g2")
    start = validate_plan(problem, Plan(problem.name, ((grip,),))).states[1]
    target = Pose(
        start.shapes["c1"].point(0.8) + [0, 0, 0.05], start.shapes["c1"].pose(0.8).tangent
    )
    report = check(
        problem, (grip,), (RepositionManipulator("m1", target),), (ReleaseManipulator("m1"),)
    )
    assert non_goal(report) == []
    assert np.allclose(report.states[2].shapes["c1"].point(0.8), target.position, atol=1e-9)


def expect_precondition(report: Report, step: int, words: str) -> None:
    pre = [v for v in report.violations if v.kind == "precondition"]
    assert pre, [str(v) for v in report.violations]
    assert pre[0].step == step
    assert words in pre[0].message, pre[0].message


def test_grasp_needs_a_free_manipulator(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g1"),), (GraspCable("m1", "c2", "c2g1"),))
    expect_precondition(r, 1, "is not free: it holds c1g1")


def test_grasp_needs_a_grip_of_that_cable(problem: Any) -> None:
    expect_precondition(
        check(problem, (GraspCable("m1", "c1", "c2g1"),)), 0, "c2g1 is not a grip point of c1"
    )


def test_grasp_needs_an_unheld_grip(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g1"),), (GraspCable("m2", "c1", "c1g1"),))
    expect_precondition(r, 1, "already held by m1")
    r = check(problem, (GraspCable("m1", "c1", "c1g1"), GraspCable("m2", "c1", "c1g1")))
    expect_precondition(r, 0, "grasped by two manipulators in one set")


def test_grasp_not_where_a_clamp_fixes_the_cable(problem: Any) -> None:
    both = load_plan(PROBLEMS / "two_cables.plan.json").action_sets
    r = check(problem, *both, (GraspCable("m1", "c1", "c1g1"),))
    expect_precondition(r, 2, "already fixed at s=1.5 by a clamp")


def reach_problem(center: list[float], radius: float, start: list[float]) -> Any:
    data = yaml.safe_load(EXAMPLE.read_text())
    data["manipulators"][0]["reach"] = {"center": center, "radius": radius}
    data["manipulators"][0]["pose"]["position"] = start
    return problem_from_data(data, "reach.yaml")


def test_grasp_needs_reach() -> None:
    small = reach_problem([1.0, -0.6, 1.5], 0.3, [1.0, -0.6, 1.5])
    expect_precondition(check(small, (GraspCable("m1", "c1", "c1g1"),)), 0, "out of reach")


def test_reposition_needs_reach() -> None:
    small = reach_problem([1.0, -0.6, 1.5], 0.3, [1.0, -0.6, 1.5])
    far = Pose([3.0, 0.0, 0.0], [1, 0, 0])
    expect_precondition(
        check(small, (RepositionManipulator("m1", far),)),
        0,
        "target [3.0, 0.0, 0.0] is out of reach",
    )


def test_clamp_needs_reach() -> None:
    low = reach_problem([1.0, -0.6, 0.0], 1.0, [1.0, -0.6, 0.5])  # reaches the sag, not k1
    r = check(low, (GraspCable("m1", "c1", "c1g1"),), (ClampCable("m1", "c1", "k1"),))
    expect_precondition(r, 1, "clamp k1 is out of reach")


def test_clamp_needs_a_clamp_of_that_cable(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g1"),), (ClampCable("m1", "c1", "k2"),))
    expect_precondition(r, 1, "clamp k2 is for c2r1 of c2, not c1")


def test_clamp_needs_the_manipulator_to_hold_the_cable(problem: Any) -> None:
    expect_precondition(
        check(problem, (ClampCable("m1", "c1", "k1"),)), 0, "does not hold cable c1"
    )


def test_clamp_needs_the_grip_near_the_reference(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g2"),), (ClampCable("m1", "c1", "k1"),))
    expect_precondition(r, 1, "grip c1g2 is 0.700 m from c1r1 > grip_to_reference 0.05 m")


def test_clamp_needs_an_unused_clamp() -> None:
    data = yaml.safe_load(EXAMPLE.read_text())
    data["cables"][0]["grip_points"].append({"id": "c1g3", "s": 1.53})
    problem = problem_from_data(data, "extra-grip.yaml")
    both = load_plan(PROBLEMS / "two_cables.plan.json").action_sets
    r = check(problem, *both, (GraspCable("m1", "c1", "c1g3"),), (ClampCable("m1", "c1", "k1"),))
    expect_precondition(r, 3, "clamp k1 is already used")
    r = check(
        problem,
        (GraspCable("m1", "c1", "c1g1"), GraspCable("m2", "c1", "c1g3")),
        (ClampCable("m1", "c1", "k1"), ClampCable("m2", "c1", "k1")),
    )
    expect_precondition(r, 1, "clamp k1 is used twice in one set")


def test_release_needs_something_held(problem: Any) -> None:
    expect_precondition(check(problem, (ReleaseManipulator("m2"),)), 0, "holds nothing")


def test_a_manipulator_appears_once_per_set(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g1"), ReleaseManipulator("m1")))
    expect_precondition(r, 0, "manipulator m1 appears 2 times in one set")


def test_end_of_plan_goal_and_holding(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g2"),))
    assert kinds(r).count("goal") == 2
    assert "holding" in kinds(r)


def test_taut_segment_is_reported_with_chord_and_arc(problem: Any) -> None:
    grip = GraspCable("m1", "c1", "c1g2")
    near = Pose([0.3, 0.0, 0.5], [1, 0, 0])  # chord 0.583 m to the s=0 support, arc 0.8 m
    r = check(problem, (grip,), (RepositionManipulator("m1", near),))
    assert "taut" not in kinds(r)
    farther = Pose([0.3, 0.0, 0.27], [1, 0, 0])  # chord 0.789 m >= 0.98 * 0.8 m
    r = check(problem, (grip,), (RepositionManipulator("m1", farther),))
    taut = [v for v in r.violations if v.kind == "taut"]
    assert taut and taut[0].step == 1
    assert taut[0].values["chord"] == pytest.approx(np.hypot(0.3, 0.73))
    assert taut[0].values["arc"] == pytest.approx(0.8)


def test_motion_samples_check_states_along_the_motion(problem: Any) -> None:
    sets = load_plan(PROBLEMS / "two_cables.invalid.plan.json").action_sets[:2]
    end_only = validate_plan(problem, Plan(problem.name, sets))
    sampled = validate_plan(problem, Plan(problem.name, sets), motion_samples=4)
    at_end = [v for v in end_only.violations if v.kind == "interlink"]
    along = [v for v in sampled.violations if v.kind == "interlink" and "t" in v.values]
    assert len(at_end) == 1 and "t" not in at_end[0].values
    assert along, "lifting c1 alone stretches l1 before the clamp is reached"
    assert all(0 < v.values["t"] < 1 and v.step == 1 for v in along)
    assert sorted(v.values["t"] for v in along) == sorted(set(v.values["t"] for v in along))


def test_unknown_ids_are_bad_input(problem: Any) -> None:
    with pytest.raises(InputError, match=r"action_sets\[0\]\[0\].manipulator: unknown manipulator"):
        check(problem, (GraspCable("m9", "c1", "c1g1"),))
    with pytest.raises(InputError, match="plan is for problem 'other'"):
        validate_plan(problem, Plan("other", ()))


def test_interpolate_pose_ends_and_midpoint() -> None:
    a = Pose([0, 0, 0], [1, 0, 0])
    b = Pose([2, 0, 0], [0, 0, 1], 0.4)
    mid = interpolate_pose(a, b, 0.5)
    assert np.allclose(mid.position, [1, 0, 0])
    assert np.allclose(mid.tangent, [np.sqrt(0.5), 0, np.sqrt(0.5)])
    assert mid.roll == pytest.approx(0.2)
    back = interpolate_pose(a, Pose([0, 0, 0], [-1, 0, 0]), 0.5)
    assert abs(float(np.dot(back.tangent, [1, 0, 0]))) < 1e-9


def one_support(s: float) -> Any:
    """c1 of the example held only at arc length ``s`` (the rest hangs), c2 as shipped."""
    data = yaml.safe_load(EXAMPLE.read_text())
    cable = data["cables"][0]
    cable["supports"] = [{"s": s, "pose": {"position": [0.0, 0.0, 1.0], "tangent": [1, 0, 0]}}]
    cable["grip_points"].append({"id": "c1g9", "s": 3.0 - s})
    data["interlinks"] = []
    return problem_from_data(data, "hanging.yaml")


@pytest.mark.parametrize(("support", "grip"), [(0.0, "c1g9"), (3.0, "c1g9"), (3.0, "c1g2")])
def test_grasp_on_hanging_pieces_keeps_the_shape(support: float, grip: str) -> None:
    """Grasps at the free end and inside a backwards-solved hanging piece split it into
    restrictions of the same shape: no solve, positions identical."""
    problem = one_support(support)
    mech = Mechanics(problem)
    state = initial_state(problem, mech)
    solves = mech.solves
    out = apply_set(problem, mech, state, (GraspCable("m1", "c1", grip),))
    assert out.state is not None and mech.solves == solves
    s = np.linspace(0.0, 3.0, 61)
    before, after = state.shapes["c1"].points(s), out.state.shapes["c1"].points(s)
    assert np.allclose(before, after, atol=1e-12, rtol=0)
    grip_s = problem.cable("c1").grip(grip).s
    pose = out.state.manipulators["m1"].pose
    assert np.allclose(pose.position, state.shapes["c1"].point(grip_s), atol=1e-12)


def test_release_returns_to_the_shape_before_the_grasp(problem: Any) -> None:
    r = check(problem, (GraspCable("m1", "c1", "c1g2"),), (ReleaseManipulator("m1"),))
    s = np.linspace(0.0, 3.0, 31)
    assert np.allclose(
        r.states[0].shapes["c1"].points(s), r.states[2].shapes["c1"].points(s), atol=1e-6
    )


def test_a_full_turn_of_roll_is_no_motion(problem: Any) -> None:
    grip = GraspCable("m1", "c1", "c1g2")
    held = validate_plan(problem, Plan(problem.name, ((grip,),))).states[1]
    pose = held.manipulators["m1"].pose
    turned = Pose(pose.position, pose.tangent, pose.roll + 2 * np.pi)
    r = check(problem, (grip,), (RepositionManipulator("m1", turned),))
    assert r.stats["substeps"] == 2  # one for the grasp set, one for the no-op motion
    s = np.linspace(0.0, 3.0, 31)
    assert np.allclose(held.shapes["c1"].points(s), r.states[2].shapes["c1"].points(s), atol=1e-6)


def _end_points(report: Report) -> list[dict[str, np.ndarray]]:
    s = np.linspace(0.0, 1.0, 21)
    return [
        {c: shape.points(s * shape.length) for c, shape in state.shapes.items()}
        for state in report.states
    ]


@pytest.mark.parametrize("name", ["paper_3x2", "two_on_one"])
def test_motion_samples_do_not_change_the_states(name: str) -> None:
    """Samples look aside from the tracked path: every set ends in the same state, bit for
    bit, whatever the number of samples (they once refined the path, and a finer path
    could end on another branch of equilibria)."""
    problem = load_problem(PROBLEMS / f"{name}.yaml")
    plan = load_plan(PROBLEMS / f"{name}.plan.json")
    reference = _end_points(validate_plan(problem, plan))
    for samples in (3, 5, 7):
        report = validate_plan(problem, plan, motion_samples=samples)
        assert report.valid, [str(v) for v in report.violations]
        for ref, got in zip(reference, _end_points(report), strict=True):
            for c in ref:
                assert np.array_equal(ref[c], got[c]), (samples, c)


def test_a_motion_sample_is_solved_from_the_last_tracked_substep(problem: Any) -> None:
    """The violation reported at t = 1/2 of lifting c1 alone is the one of the state an
    independent walk gives: c1's reference moved along the line in tracked sub-steps up to
    the last one before 1/2, then to the midpoint."""
    sets = load_plan(PROBLEMS / "two_cables.invalid.plan.json").action_sets[:2]
    sampled = validate_plan(problem, Plan(problem.name, sets), motion_samples=2)
    reported = sorted(
        (v.ids, v.values["distance"])
        for v in sampled.violations
        if v.kind == "interlink" and v.values.get("t") == 0.5
    )
    assert reported, "half-way through the lift, l1 is stretched"

    mech = Mechanics(problem)
    held = apply_set(problem, mech, initial_state(problem, mech), sets[0]).state
    assert held is not None
    _, ref = problem.clamp_owner("k1")
    start, target = held.shapes["c1"].pose(ref.s), problem.clamp("k1").pose
    n = substeps_for(start, target)
    fixed = tuple(b for b in held.bcs["c1"] if b.kind != "grasp")

    def at(t: float, previous: Any, cache: bool = True) -> Any:
        bc = BC(ref.s, interpolate_pose(start, target, t), BCKind.CLAMP, "k1")
        bcs = {**held.bcs, "c1": tuple(sorted([*fixed, bc], key=lambda b: b.s))}
        return with_shapes(
            problem, mech, bcs, held.manipulators, {"c1r1": "k1"}, previous, cache=cache
        )

    state = held
    for j in range(1, n // 2 + 1):  # the tracked sub-steps j/n <= 1/2
        state = at(j / n, state)
    look = at(0.5, state, cache=False)
    expected = sorted(
        (v.ids, v.values["distance"])
        for v in state_violations(problem, look, 1)
        if v.kind == "interlink"
    )
    got = [(ids, d) for ids, d in reported]
    assert [i for i, _ in got] == [i for i, _ in expected]
    assert [d for _, d in got] == pytest.approx([d for _, d in expected], abs=1e-9)


@pytest.mark.slow
def test_a_plan_valid_at_its_set_ends_stays_valid_with_motion_samples_on_scale_0_k10() -> None:
    """The case that showed samples refining the path: the heuristic's plan of scale-0-k10
    was valid at its set ends and broke interlinks at those same set ends (411 violations)
    when replayed with 5 samples, because the refined path put c3 on another branch. Now
    both replays end every set in the same state; tamp, judging with samples, solves it.
    Since shapes are checked for stability out of their plane (docs/shape-model.md) the
    heuristic finds no plan there (its alignments make l53 taut); the replay check then
    runs on tamp's plan, which is valid at its set ends too."""
    from tamp import PlannerConfig, PlanStatus, plan

    prob = load_problem(PROBLEMS / "suites" / "scale" / "scale-0-k10.yaml")
    heuristic = plan(prob, planner="heuristic")
    # what is asserted is the plan and its replays, not the machine's speed: tamp takes
    # 40-60 s of CPU here on 2 idle cores, at the default 60 s limit on a busy CI machine
    tamp_result = plan(prob, planner="tamp", config=PlannerConfig(time_limit_s=300))
    assert tamp_result.plan is not None, tamp_result.reason
    assert heuristic.plan is not None or heuristic.status is PlanStatus.NO_PLAN
    checked = heuristic.plan if heuristic.plan is not None else tamp_result.plan
    ends = validate_plan(prob, checked)
    sampled = validate_plan(prob, checked, motion_samples=5)
    assert ends.valid, [str(v) for v in ends.violations[:3]]
    assert sampled.valid, [str(v) for v in sampled.violations[:3]]
    for a, b in zip(_end_points(ends), _end_points(sampled), strict=True):
        assert all(np.array_equal(a[c], b[c]) for c in a)
    assert validate_plan(prob, tamp_result.plan, motion_samples=5).valid


@pytest.mark.parametrize("name", ["two_cables.invalid", "two_cables", "hold_part_way"])
def test_one_replay_with_samples_gives_the_set_end_verdict(name: str) -> None:
    """``Report.valid_at_set_ends`` of a replay with samples is the verdict of a replay
    without them, for whole plans and for every prefix (unmet goals, held grips)."""
    problem = load_problem(PROBLEMS / f"{name.split('.')[0]}.yaml")
    plan = load_plan(PROBLEMS / f"{name}.plan.json")
    verdicts = set()
    for k in range(1, len(plan.action_sets) + 1):
        part = Plan(problem.name, plan.action_sets[:k])
        ends = validate_plan(problem, part)
        sampled = validate_plan(problem, part, motion_samples=4)
        assert sampled.valid_at_set_ends == ends.valid
        assert [v for v in sampled.violations if "t" not in v.values] == list(ends.violations)
        verdicts.add(ends.valid)
    assert len(verdicts) == 2 or name == "two_cables.invalid"
