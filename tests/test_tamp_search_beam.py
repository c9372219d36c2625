"""The beam: its finishing set (the one-set end of a plan the beam's estimate cannot see),
its refill when every set it kept failed, and the dense networks it plans."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from domain import load_problem, validate_plan
from domain.graph import components
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator
from domain.problem_io import problem_from_data
from domain.shapes import Mechanics
from domain.state import initial_state
from tamp import PlannerConfig
from tamp.decompose import component_problem
from tamp.generate import Options, generate_problem
from tamp.planning import PlanStatus
from tamp.search import SearchOptions, plan_tamp
from tamp.search.context import Search, SearchCounts
from tamp.search.oracle import Oracle
from tamp.search.successors import expansion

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


def test_a_refilled_beam_passes_over_the_sets_known_to_fail() -> None:
    prob = load_problem(PROBLEMS / "six_cables.yaml")
    mech = Mechanics(prob)
    options = SearchOptions(enumerate_limit=1, beam_width=8)  # the beam, always
    search = Search.create(prob, PlannerConfig(), options, Oracle(prob, mech))
    root = search.root(initial_state(prob, mech))
    kept, by_beam = expansion(prob, root, options)
    assert by_beam and kept
    grips = Counter(
        (a.cable, a.grip) for c in kept for a in c.actions or () if isinstance(a, GraspCable)
    )
    banned = grips.most_common(1)[0][0]

    def doomed(actions: tuple[Action, ...]) -> bool:
        return any(isinstance(a, GraspCable) and (a.cable, a.grip) == banned for a in actions)

    refilled, _ = expansion(prob, root, options, doomed=doomed)
    assert refilled and len(refilled) <= 8 + 1
    assert not any(doomed(c.actions or ()) for c in refilled)


DENSE = [
    ("chain-0-k5-b1-l2-m4", 20),
    # 16 expansions before shapes were checked out of their plane, 76 since (33.7 s CPU)
    ("scale-0-k10-b3-i40-m4", 120),
    ("chain-0-k4-b2-l4-m3", 30),
]


@pytest.mark.slow
@pytest.mark.parametrize(("name", "cap"), DENSE)
def test_the_search_alone_plans_the_dense_networks(name: str, cap: int) -> None:
    # issue 19's dense shapes (problems/suites/families): the search without the
    # heuristic's incumbent, capped in expansions (not in time, which depends on the machine)
    prob = load_problem(PROBLEMS / "suites" / "families" / f"{name}.yaml")
    result = plan_tamp(
        prob, PlannerConfig(time_limit_s=600), SearchOptions(portfolio=False, max_expansions=cap)
    )
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    assert validate_plan(prob, result.plan, motion_samples=5).valid
    assert result.stats["lower_bound"] <= len(result.plan.action_sets)


@pytest.mark.slow
def test_the_search_refills_a_beam_whose_sets_all_failed() -> None:
    # on this chain the beam's sets from one node all fail alike; expanded again with the
    # sets the conflict memo rejects passed over, the search goes on from that node (it
    # needed 33 expansions without the refill)
    options = Options(cables=5, bays=1, links_per_pair=2, manipulators=4)
    prob = problem_from_data(generate_problem("chain", 4, options).data)
    result = plan_tamp(
        prob, PlannerConfig(time_limit_s=600), SearchOptions(portfolio=False, max_expansions=15)
    )
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    assert validate_plan(prob, result.plan, motion_samples=5).valid
    assert result.stats["beam_refills"] >= 1


def test_a_pass_that_used_the_beam_raises_no_lower_bound() -> None:
    # the beam keeps a few sets of many: a pass that used it and found nothing better than
    # the incumbent has not exhausted the strategy set, so it proves no bound
    from tamp.search.run import _exhausted

    prob = load_problem(PROBLEMS / "two_cables.yaml")
    mech = Mechanics(prob)
    search = Search.create(prob, PlannerConfig(), SearchOptions(), Oracle(prob, mech))
    assert _exhausted(search)
    search.counters.beam_expansions += 1
    assert not _exhausted(search)
    search.counters = SearchCounts()
    search.counters.timed_out = 1
    assert not _exhausted(search)
