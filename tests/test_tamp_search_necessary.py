"""The necessary conditions checked before the search prove NO_PLAN only where the search
itself finds none, and prove nothing on solvable problems."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from domain import load_problem
from domain.model import Manipulator, Problem
from domain.problem_io import problem_from_data
from domain.shapes import Mechanics
from domain.state import initial_state
from tamp import PlannerConfig, plan
from tamp.planning import Answer, PlanStatus, Proof
from tamp.search import SearchOptions, plan_tamp
from tamp.search.exhaustive import plan_exhaustive
from tamp.search.necessary import first_clamp_need, no_plan_reason, pins, taut_goal_segment

PROBLEMS = Path(__file__).parents[1] / "problems"
QUICK = PlannerConfig(time_limit_s=120)
SEARCH_ONLY = SearchOptions(prove_no_plan=False)


def reason_of(prob: Problem) -> str:
    return no_plan_reason(prob, initial_state(prob, Mechanics(prob)))


@pytest.mark.slow  # the full search of infeasible.yaml without the check: ~10 s
def test_infeasible_is_proved_before_searching_and_the_search_agrees() -> None:
    prob = load_problem(PROBLEMS / "infeasible.yaml")
    proved = plan_tamp(prob, QUICK)
    assert proved.status is PlanStatus.NO_PLAN
    assert proved.stats["expansions"] == 0 and proved.stats["proved_before_search"] == 1
    assert "the first clamp needs at least 3 manipulators, there are 2" in proved.reason
    for link in ("l12", "l23", "l13"):
        assert f"interlink {link}" in proved.reason
    searched = plan_tamp(prob, QUICK, SEARCH_ONLY)
    assert searched.status is PlanStatus.NO_PLAN and searched.stats["expansions"] > 0
    assert plan_exhaustive(prob, QUICK).status is PlanStatus.NO_PLAN


def test_a_third_manipulator_lifts_the_first_clamp_bound() -> None:
    prob = load_problem(PROBLEMS / "infeasible.yaml")
    m3 = Manipulator("m3", prob.manipulators[0].pose)
    three = replace(prob, manipulators=(*prob.manipulators, m3))
    found = pins(three, initial_state(three, Mechanics(three)))
    assert {(p.reference, p.partner) for p in found} == {
        ("c1r1", "c2"),
        ("c1r1", "c3"),
        ("c2r1", "c1"),
        ("c2r1", "c3"),
        ("c3r1", "c1"),
        ("c3r1", "c2"),
    }
    assert first_clamp_need(three, found) == 3
    assert reason_of(three) == ""


def test_a_goal_that_tears_a_link_is_proved_and_the_search_agrees() -> None:
    prob = load_problem(PROBLEMS / "suites" / "smoke" / "infeasible-0.yaml")
    assert reason_of(prob).startswith("interlink l1 is taut once")
    assert plan_tamp(prob, QUICK, SEARCH_ONLY).status is PlanStatus.NO_PLAN


def test_a_goal_clamp_too_far_from_a_support_is_a_taut_goal_and_the_search_agrees() -> None:
    """two_cables with both clamps raised to 2.1 m: from c1's support at s = 0 (at z = 1 m)
    the clamp of c1r1 (s = 1.5 m) is 1.487 m away, at least 0.98 x 1.5 m: taut at the goal,
    whatever the plan (the interlink stays 0.3 m long there)."""
    data = yaml.safe_load((PROBLEMS / "two_cables.yaml").read_text())
    data["clamps"][0]["pose"]["position"] = [1.0, 0.0, 2.1]
    data["clamps"][1]["pose"]["position"] = [1.0, 0.3, 2.1]
    prob = problem_from_data(data, "<raised k1>")
    assert taut_goal_segment(prob) == (
        "cable c1 is taut at the goal between support at s=0 and c1r1's clamp k1: "
        "chord 1.487 m >= 0.98 x arc 1.500 m"
    )
    assert reason_of(prob) == taut_goal_segment(prob)
    proved = plan_tamp(prob, QUICK)
    assert proved.status is PlanStatus.NO_PLAN and proved.stats["expansions"] == 0
    assert plan_tamp(prob, QUICK, SEARCH_ONLY).status is PlanStatus.NO_PLAN
    assert plan_exhaustive(prob, QUICK).status is PlanStatus.NO_PLAN
    assert taut_goal_segment(load_problem(PROBLEMS / "two_cables.yaml")) == ""


@pytest.mark.parametrize(
    "name",
    [
        "hold_part_way",
        "paper_3x2",
        "ring3",
        "single_step",
        "six_cables",
        "three_cables",
        "tutorial",
        "two_cables",
        "two_on_one",
    ],
)
def test_the_check_proves_nothing_on_a_solvable_problem(name: str) -> None:
    assert reason_of(load_problem(PROBLEMS / f"{name}.yaml")) == ""


def test_the_check_proves_nothing_on_the_needs_two_suite() -> None:
    paths = sorted((PROBLEMS / "suites" / "needs-two").glob("needs-two-*.yaml"))
    assert len(paths) == 9
    for path in paths:
        assert reason_of(load_problem(path)) == "", path.name


def _far_apart(link_s: float) -> Problem:
    """two_cables with c2's clamp 0.8 m from c1's in y and the 0.4 m interlink at
    ``link_s`` on both cables: torn at the goal whatever the plan."""
    data = yaml.safe_load((PROBLEMS / "two_cables.yaml").read_text())
    data["clamps"][0]["pose"]["position"] = [1.0, 0.0, 1.2]
    data["clamps"][1]["pose"]["position"] = [1.0, 0.8, 1.2]
    data["interlinks"][0]["between"] = [{"cable": "c1", "s": link_s}, {"cable": "c2", "s": link_s}]
    return problem_from_data(data, "<clamps 0.8 m apart>")


@pytest.mark.parametrize("link_s", [1.5, 1.2])
def test_a_goal_state_that_tears_a_link_anywhere_is_proved_at_once(link_s: float) -> None:
    """The goal state, solved once, tears the link wherever it sits (at the references, as
    the clamp-distance check sees, or 0.3 m from them, which only the solved goal shows);
    the heuristic planner finds no plan either."""
    prob = _far_apart(link_s)
    proved = plan_tamp(prob, QUICK)
    assert proved.status is PlanStatus.NO_PLAN and proved.stats["expansions"] == 0
    assert proved.answer is Answer.UNSOLVABLE_PROVEN
    want = Proof.GOAL_CLAMPS if link_s == 1.5 else Proof.GOAL_STATE
    assert proved.proof is want and "interlink l1" in proved.reason
    assert plan(prob, "heuristic").status is not PlanStatus.SOLVED
    # without the proof the search only runs out of time (issue: 120 s)
    searched = plan_tamp(prob, PlannerConfig(time_limit_s=2), SEARCH_ONLY)
    assert searched.status is not PlanStatus.SOLVED and searched.proof is None


def test_answers_say_what_kind_they_are() -> None:
    solvable = plan_tamp(load_problem(PROBLEMS / "two_cables.yaml"), QUICK)
    assert solvable.answer in (Answer.SOLVED_OPTIMALLY, Answer.SOLVED_SATISFICING)
    assert 0 <= solvable.stats["lower_bound"] <= solvable.stats["action_sets"]
    assert solvable.stats["gap"] == solvable.stats["action_sets"] - solvable.stats["lower_bound"]
    lost = plan_tamp(load_problem(PROBLEMS / "infeasible.yaml"), QUICK)
    assert lost.answer is Answer.UNSOLVABLE_PROVEN and lost.proof is Proof.FIRST_CLAMP
    searched = plan_tamp(load_problem(PROBLEMS / "infeasible.yaml"), QUICK, SEARCH_ONLY)
    assert searched.answer is Answer.UNSOLVABLE_INCOMPLETELY and searched.proof is None
    timed = plan_tamp(load_problem(PROBLEMS / "paper_3x2.yaml"), PlannerConfig(time_limit_s=0.05))
    assert timed.answer is Answer.TIMEOUT


@pytest.mark.parametrize(
    "name",
    [
        "two_cables",
        pytest.param("ring3", marks=pytest.mark.slow),
        pytest.param("two_on_one", marks=pytest.mark.slow),
    ],
)
def test_optimize_closes_the_gap_where_the_exhaustive_search_finishes(name: str) -> None:
    prob = load_problem(PROBLEMS / f"{name}.yaml")
    best = plan_tamp(prob, PlannerConfig(time_limit_s=120), SearchOptions(optimize=True))
    optimum = plan_exhaustive(prob, QUICK)
    assert best.plan is not None and optimum.plan is not None
    assert best.stats["gap"] == 0 and best.answer is Answer.SOLVED_OPTIMALLY
    assert len(best.plan.action_sets) == len(optimum.plan.action_sets)
