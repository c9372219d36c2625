"""The paper's Algorithms 1–5 on small hand-checked cases; every plan goes to the validator."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from domain import load_plan, load_problem, validate_plan
from domain.actions import STEP_ANGLE, STEP_LENGTH
from domain.plan import ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.state import initial_state
from geometry import Pose
from tamp import PlannerConfig, PlanResult, plan
from tamp.heuristic.align import align_reference_point
from tamp.heuristic.compact import compact_sets
from tamp.heuristic.corresponding import corresponding_cables, priority
from tamp.heuristic.geometric import (
    control_step,
    jacobian,
    lift_target,
    moved_pose,
    rigidity_weight,
)
from tamp.heuristic.memory import Context, Memory, simulate
from tamp.heuristic.ref_points import determine_ref_points_to_align

PROBLEMS = Path(__file__).parents[1] / "problems"


@pytest.fixture(scope="module")
def paper() -> tuple[object, PlanResult]:
    problem = load_problem(PROBLEMS / "paper_3x2.yaml")
    return problem, plan(problem, config=PlannerConfig(trace=True))


def context(name: str) -> tuple[Context, Memory]:
    problem = load_problem(PROBLEMS / f"{name}.yaml")
    ctx = Context.create(problem, PlannerConfig())
    return ctx, Memory(initial_state(problem, ctx.mech))


def after_alignment(ctx: Context, memory: Memory, cable: str, ref: str) -> Memory:
    al = align_reference_point(ctx, memory, memory.free(), cable, ref)
    assert al.step is not None
    trial = simulate(ctx, memory, al.step.sets())
    assert trial.memory is not None
    return trial.memory


def test_align_reference_point_grasps_closest_grip_then_clamps() -> None:
    ctx, memory = context("two_cables")
    al = align_reference_point(ctx, memory, ["m2", "m1"], "c1", "c1r1")
    assert al.step is not None
    # c1g1 (s=1.5) is on the reference, c1g2 (s=0.8) is beyond the 0.05 m tolerance
    assert al.step.sets() == ((GraspCable("m2", "c1", "c1g1"),), (ClampCable("m2", "c1", "k1"),))


def test_align_reference_point_without_grip_in_tolerance_says_why() -> None:
    problem = load_problem(PROBLEMS / "two_cables.yaml")
    c1 = problem.cable("c1")
    c1 = replace(c1, grip_points=tuple(g for g in c1.grip_points if g.id != "c1g1"))
    problem = replace(problem, cables=(c1, problem.cable("c2")))
    ctx = Context.create(problem, PlannerConfig())
    memory = Memory(initial_state(problem, ctx.mech))
    al = align_reference_point(ctx, memory, ["m1"], "c1", "c1r1")
    assert al.step is None and "no grip point of c1 within 0.05 m" in al.reason


def test_corresponding_cables_follow_fig3() -> None:
    ctx, memory = context("paper_3x2")
    state = after_alignment(ctx, memory, "c1", "c1r3").state
    (cc,) = corresponding_cables(ctx.problem, state, ["l3"], "c1")
    assert cc.cable == "c2" and cc.links == ("l3",)
    # {r}: from the first reference left of l3 (c2r3, s=4.9) to the first right (c2r4,
    # s=7.1); eq. (14) gives both |6.0 - r| = 1.1 m, ties by arc length
    assert cc.refs == ("c2r3", "c2r4")
    # {g}: strictly between the slack interlinks l4 (s=5.3) and l5 (s=6.7): only c2g4 on l3,
    # not the grips c2g3, c2g5 of the references
    assert cc.grips == ("c2g4",)


def test_priority_is_eq14_sum_of_distances() -> None:
    problem = load_problem(PROBLEMS / "paper_3x2.yaml")
    assert priority(problem, "c2", ["l3"], 4.9) == pytest.approx(1.1)
    assert priority(problem, "c2", ["l3", "l4"], 4.9) == pytest.approx(1.1 + 0.4)


def test_algorithm4_recurses_to_the_far_cable() -> None:
    ctx, memory = context("paper_3x2")
    state = after_alignment(ctx, memory, "c1", "c1r3")
    ccs = corresponding_cables(ctx.problem, state.state, ["l3"], "c1")
    found = determine_ref_points_to_align(ctx, state, ccs, ())
    # c2r3 alone leaves l3 taut and tears l4 to c3, which c3r2 frees (paper's recursion);
    # c2r4 then frees l3 but tears l5, which c3r3 frees
    assert found.refs == (("c2", "c2r3"), ("c3", "c3r2"), ("c2", "c2r4"), ("c3", "c3r3"))
    assert found.memory is not None
    assert not [v for v in simulate(ctx, found.memory, ()).last if v.kind == "interlink"]


def test_rigidity_weight_is_eq18() -> None:
    assert rigidity_weight(2.0, 1.0, 1.0) == 1.0
    assert rigidity_weight(2.0, 1.0, 1.5) == pytest.approx(math.exp(-1.0))
    assert rigidity_weight(2.0, 1.5, 1.0) == rigidity_weight(2.0, 1.0, 1.5)


def test_jacobian_with_unit_weight_is_the_rigid_body_jacobian() -> None:
    grip = Pose(np.array([1.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    point = np.array([[1.6, 0.0, 0.8]])
    jac = jacobian(grip, point, np.array([1.0]))
    assert jac.shape == (3, 5)
    delta = np.array([0.01, -0.02, 0.03, 0.02, -0.01])
    moved = moved_pose(grip, delta)
    # the point, rigidly attached to the grip frame, moves by R r - r + v
    r_local = grip.frame.T @ (point[0] - grip.position)
    expected = moved.position + moved.frame @ r_local - point[0]
    np.testing.assert_allclose(jac @ delta, expected, atol=5e-4)
    np.testing.assert_allclose(jacobian(grip, point, np.array([0.5])), 0.5 * jac)


def test_control_step_is_pseudo_inverse_clipped_to_one_substep() -> None:
    grip = Pose(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    jac = jacobian(grip, np.array([[0.0, 0.0, 1.0]]), np.array([1.0]))
    small = control_step(jac, np.array([0.0, 0.0, 0.01]))
    np.testing.assert_allclose(small[:3], [0.0, 0.0, 0.01], atol=1e-12)
    big = control_step(jac, np.array([0.0, 0.0, 5.0]))
    assert np.linalg.norm(big[:3]) <= STEP_LENGTH + 1e-12
    assert np.linalg.norm(big[3:]) <= STEP_ANGLE + 1e-12


def test_lift_target_lifts_straight_up_to_the_goal_distance() -> None:
    p, t = np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.3, 1.0])
    target = lift_target(p, t, 0.4)
    assert target[0] == 0.0 and target[1] == 0.0 and target[2] > 0
    assert np.linalg.norm(t - target) == pytest.approx(0.4)
    far = lift_target(p, np.array([0.0, 1.0, 1.0]), 0.4)
    assert far[2] == pytest.approx(1.0)
    assert np.linalg.norm(far - [0.0, 1.0, 1.0]) == pytest.approx(0.4)
    np.testing.assert_array_equal(lift_target(p, np.array([0.0, 0.1, 0.0]), 0.4), p)


def test_lift_target_lowers_to_a_partner_below() -> None:
    p, t = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.3, 0.0])
    target = lift_target(p, t, 0.4)
    assert target[2] > t[2] and target[2] < p[2]  # stops above the partner, on p's side
    assert np.linalg.norm(t - target) == pytest.approx(0.4)


def test_compact_merges_only_disjoint_sets() -> None:
    sets = (
        (GraspCable("m1", "c1", "g1"),),
        (ClampCable("m1", "c1", "k1"), GraspCable("m2", "c2", "g2")),
        (GraspCable("m1", "c3", "g3"),),
        (ReleaseManipulator("m2"),),
    )
    merged = compact_sets(sets)
    # set 2 shares m1 with set 1; set 3 (m1 on c3) shares m1 with 2; set 4 (m2 holds c2)
    # touches neither m1 nor c3 and merges into set 3
    assert merged == (sets[0], sets[1], sets[2] + sets[3])


def test_single_step_resolution_clamps_both_cables_together() -> None:
    problem = load_problem(PROBLEMS / "two_cables.yaml")
    result = plan(problem)
    assert result.plan is not None and validate_plan(problem, result.plan).valid
    grasps, clamps = result.plan.action_sets
    assert {a.manipulator for a in grasps} == {a.manipulator for a in clamps} == {"m1", "m2"}
    assert result.stats["resolutions"] == {"single_step": 1, "reposition": 0}


def test_algorithm1_backtracks_and_retries_later() -> None:
    problem = load_problem(PROBLEMS / "three_cables.yaml")
    result = plan(problem)
    assert result.plan is not None and validate_plan(problem, result.plan).valid
    assert result.stats["backtracks"] >= 1


def test_paper_scenario_shows_both_episodes(paper: tuple[object, PlanResult]) -> None:
    problem, result = paper
    assert result.plan is not None
    assert validate_plan(problem, result.plan).valid  # type: ignore[arg-type]
    assert result.stats["resolutions"] == {"single_step": 2, "reposition": 1}
    trace = "\n".join(result.trace)
    # episode 1: single-step alignment
    assert "align c1r1 with m1: makes l1 taut" in trace
    assert "single-step on c2: c2r1 resolves l1" in trace
    # episode 2: no single step, reposition c2, Algorithm 4's list, then release m2
    episode = trace[trace.index("align c1r3 with m1: makes l3 taut") :]
    order = [
        "single-step on c2: c2r3 leaves l3 taut",
        "single-step on c2: c2r4 leaves l3 taut",
        "reposition c2",
        "before releasing m2, align {c2r3, c3r2, c2r4, c3r3} (Algorithm 4)",
        "grasp c2 at c2g4 with m2",
        "repositioning c2: interlinks slack",
        "align c3r2 with m1 (grip c3g2): ok",
        "align c3r3 with m1 (grip c3g3): ok",
        "align c2r3 with m1 (grip c2g3): ok",
        "align c2r4 with m1 (grip c2g5): ok",
        "release m2: ok",
    ]
    positions = [episode.index(line) for line in order]
    assert positions == sorted(positions)
    assert "let go of c2 by clamping" not in trace
    # the plan: m2 grasps c2g4 and is repositioned, m1 clamps the whole list while m2 holds,
    # then m2 is released in a set of its own
    sets = result.plan.action_sets
    where = {
        (type(a).__name__, a.manipulator, getattr(a, "clamp", getattr(a, "grip", ""))): k
        for k, s in enumerate(sets)
        for a in s
    }
    grasp = where[("GraspCable", "m2", "c2g4")]
    moved = next(
        k
        for k, s in enumerate(sets)
        if any(isinstance(a, RepositionManipulator) and a.manipulator == "m2" for a in s)
    )
    listed = [where[("ClampCable", "m1", k)] for k in ("kc3r2", "kc3r3", "kc2r3", "kc2r4")]
    release = where[("ReleaseManipulator", "m2", "")]
    assert grasp < moved < min(listed) and max(listed) < release
    assert sets[release] == (ReleaseManipulator("m2"),)
    # in between, m2 only repositions: it holds c2 until the release
    between = [a for s in sets[grasp + 1 : release] for a in s if a.manipulator == "m2"]
    assert len(between) == 1 and isinstance(between[0], RepositionManipulator)


def test_shipped_paper_plan_file_is_valid() -> None:
    problem = load_problem(PROBLEMS / "paper_3x2.yaml")
    assert validate_plan(problem, load_plan(PROBLEMS / "paper_3x2.plan.json")).valid
