"""The beam's finishing set: the one-set end of a plan the beam's estimate cannot see."""

from __future__ import annotations

from pathlib import Path

from domain import load_problem, validate_plan
from domain.graph import components
from domain.plan import ClampCable, ReleaseManipulator
from tamp import PlannerConfig
from tamp.decompose import component_problem
from tamp.planner import PlanStatus
from tamp.search import SearchOptions, plan_tamp

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"


def test_the_beam_offers_the_set_that_ends_the_plan() -> None:
    # Component 0 of scale-3-k40: 9 cables, 8 arms. After five sets six arms hold grips of
    # unclamped references and two hold supports; every partial set of the beam keeps
    # something held, so its estimate is 1 whatever it clamps, and the beam kept sets of
    # one or two clamps. Without the finishing set the search expanded 1 790 siblings of
    # that plateau in 60 s and found no goal; with it the plan takes one node per set.
    whole = load_problem(PROBLEMS / "suites" / "scale" / "scale-3-k40.yaml")
    prob = component_problem(whole, components(whole)[0])
    assert len(prob.cables) == 9 and len(prob.manipulators) == 8
    result = plan_tamp(prob, PlannerConfig(time_limit_s=120), SearchOptions(max_expansions=20))
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    assert validate_plan(prob, result.plan, motion_samples=5).valid
    # one node per set here (6 sets in 6 expansions); the cap of 20 is the machine-proof
    # form of "no plateau": without the finishing set 20 expansions find no goal
    assert result.stats["expansions"] <= 20
    last = result.plan.action_sets[-1]
    assert {a.manipulator for a in last} == {m.id for m in prob.manipulators}
    assert all(isinstance(a, ClampCable | ReleaseManipulator) for a in last)
