"""The symbolic domain, its geometric oracle and the FD / pyperplan planners with refinement."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from domain import load_problem, validate_plan
from domain.model import Problem, Tolerances
from domain.plan import ClampCable, GraspCable
from domain.symbolic import Step, build_up_problem, candidate_certificates
from domain.symbolic_facts import Certificate, GeometricOracle, near_grips
from tamp.planner import PlannerConfig, plan
from tamp.refinement import RefinementOptions, to_action_sets
from tamp.symbolic_planner import plan_symbolic

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(ROOT / "problems" / "two_cables.yaml")


def test_model_is_typed_strips_that_both_engines_accept(two_cables: Problem) -> None:
    up = build_up_problem(two_cables, candidate_certificates(two_cables))
    kind = up.kind
    assert not kind.has_negative_conditions()
    assert not kind.has_conditional_effects()
    assert not kind.has_existential_conditions() and not kind.has_universal_conditions()
    names = {a.name for a in up.actions}
    assert {"grasp", "clamp", "reposition", "release", "clamp_second", "clamp_lifting"} <= names
    assert {t.name for t in up.user_types} == {
        "cable",
        "manipulator",
        "grip",
        "reference",
        "clamp_site",
    }
    for engine in ("fast-downward", "pyperplan"):
        with up.environment.factory.OneshotPlanner(name=engine) as planner:
            assert planner.supports(kind)


def test_near_facts_follow_grip_to_reference(two_cables: Problem) -> None:
    c1 = two_cables.cable("c1")
    assert near_grips(two_cables, c1, c1.reference("c1r1")) == ("c1g1",)
    # c1g2 sits 0.7 m from c1r1; a wide tolerance makes it a clamping grip too, except that a
    # grip coinciding with the reference stays the only one
    wide = dataclasses.replace(two_cables, tolerances=Tolerances(grip_to_reference=1.0))
    assert near_grips(wide, c1, c1.reference("c1r1")) == ("c1g1",)
    shifted = dataclasses.replace(
        c1, reference_points=(dataclasses.replace(c1.reference("c1r1"), s=1.0),)
    )
    # grips come sorted by arc length
    assert near_grips(wide, shifted, shifted.reference_points[0]) == ("c1g2", "c1g1")


def test_oracle_certifies_the_paper_conflict_and_memoises(two_cables: Problem) -> None:
    oracle = GeometricOracle(two_cables)
    alone = oracle.certify(Certificate("safe", ("c1r1",)))
    assert not alone.holds and "interlink l1" in alone.reason
    assert oracle.certify(Certificate("safe_pair", ("c1r1", "c2r1"))).holds
    calls = oracle.calls
    assert not oracle.certify(Certificate("safe", ("c1r1",))).holds
    assert (oracle.calls, oracle.hits) == (calls, 1)


def test_lift_pose_is_the_goal_pose_of_the_grip(two_cables: Problem) -> None:
    pose = GeometricOracle(two_cables).lift_pose("c1g1")
    assert pose is not None
    # c1g1 coincides with c1r1, so its goal pose is the clamp's position
    assert pose.position == pytest.approx(two_cables.clamp("k1").pose.position, abs=1e-6)


def test_grasps_merge_and_the_pair_macro_shares_one_set(two_cables: Problem) -> None:
    def step(op: str, **args: str) -> Step:
        names = {"grasp": "mcg", "clamp_first": "mcgrk", "clamp_second": "mcgrk"}[op]
        order = [n for n in ("m", "c", "g", "r", "k") if n in names]
        pairs = tuple((n, args[n]) for n in order)
        if op == "clamp_second":
            pairs += (("r0", args["r0"]),)
        return Step(op, pairs)

    steps = (
        step("grasp", m="m1", c="c1", g="c1g1"),
        step("grasp", m="m2", c="c2", g="c2g1"),
        step("clamp_first", m="m1", c="c1", g="c1g1", r="c1r1", k="k1"),
        step("clamp_second", m="m2", c="c2", g="c2g1", r="c2r1", k="k2", r0="c1r1"),
    )
    converted = to_action_sets(steps, GeometricOracle(two_cables))
    assert not isinstance(converted, str)
    assert converted.sets == (
        (GraspCable("m1", "c1", "c1g1"), GraspCable("m2", "c2", "c2g1")),
        (ClampCable("m1", "c1", "k1"), ClampCable("m2", "c2", "k2")),
    )
    assert Certificate("safe_pair", ("c1r1", "c2r1")) in steps[3].certificates


@pytest.mark.parametrize("engine", ["fd", "pyperplan"])
def test_symbolic_planners_refine_to_a_valid_plan(two_cables: Problem, engine: str) -> None:
    result = plan(two_cables, engine, PlannerConfig(trace=True))
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(two_cables, result.plan).valid
    # aligning one midpoint alone tears l1: the first plan is refuted, the pair macro wins
    assert result.stats["rounds"] >= 2 and result.stats["refuted_facts"] >= 1
    assert result.stats["oracle_calls"] > 0
    assert any(
        len([a for a in s if isinstance(a, ClampCable)]) == 2 for s in result.plan.action_sets
    )
    assert any("refuted safe(" in line for line in result.trace)


def test_eager_certification_plans_in_one_round(two_cables: Problem) -> None:
    result = plan_symbolic(two_cables, "fd", None, RefinementOptions(eager=True))
    assert result.success and result.plan is not None
    assert result.stats["rounds"] == 1
    assert validate_plan(two_cables, result.plan).valid


def test_no_plan_is_a_result_with_reason_and_rounds(two_cables: Problem) -> None:
    # one manipulator cannot lift both midpoints at once: every alignment tears l1
    lonely = dataclasses.replace(two_cables, manipulators=two_cables.manipulators[:1])
    result = plan(lonely, "fd")
    assert not result.success and result.plan is None
    assert "no symbolic plan" in result.reason and "rounds" in result.reason
    assert result.stats["rounds"] >= 1


def test_round_bound_is_reported(two_cables: Problem) -> None:
    result = plan_symbolic(two_cables, "pyperplan", None, RefinementOptions(max_rounds=1))
    assert not result.success
    assert "1 refinement rounds" in result.reason and result.stats["rounds"] == 1


def test_domain_never_imports_tamp() -> None:
    for name in ("symbolic.py", "symbolic_facts.py", "pddl.py"):
        tree = ast.parse((ROOT / "domain" / name).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith("tamp"), name
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("tamp") for a in node.names), name


@pytest.mark.slow
def test_fd_solves_three_cables_through_the_context_phase() -> None:
    # every reference there tears an interlink when aligned from rest: only facts judged in
    # the plan's real context (after the context phase) give a plan
    problem = load_problem(ROOT / "problems" / "three_cables.yaml")
    result = plan(problem, "fd", PlannerConfig(time_limit_s=240, trace=True))
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(problem, result.plan).valid
    assert any(line.startswith("context phase") for line in result.trace)
