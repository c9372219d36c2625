"""The TAMP search (``--planner tamp``): plans validate, agree with the exhaustive search,
the estimate is admissible, and it solves what the paper's heuristic cannot."""

from __future__ import annotations

import pickle
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from domain import load_plan, load_problem, validate_plan
from domain.graph import components
from domain.model import Problem
from domain.plan import ClampCable, GraspCable
from domain.shapes import Mechanics
from domain.state import initial_state
from domain.symbolic.operators import Primitive
from domain.validate import MOTION_SAMPLES
from tamp import PlannerConfig, plan
from tamp.decompose import component_problem
from tamp.planning import PlanStatus
from tamp.search import SearchOptions, plan_tamp
from tamp.search.beam import identities, set_signature
from tamp.search.context import Search
from tamp.search.estimate import (
    ReachGroup,
    blended,
    reach_groups,
    relaxed_sets,
    remaining_sets,
)
from tamp.search.exhaustive import plan_exhaustive
from tamp.search.index import GoalIndex
from tamp.search.macros import MACROS, Expansion
from tamp.search.node import Node
from tamp.search.options import search_options
from tamp.search.oracle import Oracle
from tamp.search.scoring import Scorer
from tamp.search.successors import expansion, priority, rank, symbolic_child

ROOT = Path(__file__).parents[1]
PROBLEMS = ROOT / "problems"
QUICK = PlannerConfig(time_limit_s=120)
SEARCH_ALONE = SearchOptions(portfolio=False)
"""The search without the heuristic planner's incumbent (tests of the search itself)."""


def problem(name: str) -> Problem:
    return load_problem(PROBLEMS / f"{name}.yaml")


@pytest.mark.parametrize(
    ("name", "samples"),
    [
        ("two_cables", 5),
        ("single_step", 5),
        ("ring3", 5),
        ("six_cables", 0),
        ("three_cables", 0),
    ],
)
def test_tamp_solves_shipped_problem_and_the_plan_validates(name: str, samples: int) -> None:
    prob = problem(name)
    result = plan(prob, "tamp", QUICK)
    assert result.status is PlanStatus.SOLVED, result.reason
    assert result.plan is not None
    assert validate_plan(prob, result.plan).valid
    if samples:
        assert validate_plan(prob, result.plan, motion_samples=samples).valid
    assert result.stats["action_sets"] == len(result.plan.action_sets)
    # the search ran, or the heuristic's plan was the incumbent nothing beat
    assert result.stats["oracle_calls"] >= 1 or result.stats["incumbent"] == "heuristic"


def test_the_first_plan_is_the_heuristics_once_it_replays_with_motion_samples() -> None:
    """With an incumbent, tamp holds a valid plan as soon as the heuristic's replays (issue
    19: the first plan comes in at the heuristic's time plus one replay); the search's own
    first plan, when it finds one, comes later."""
    prob = problem("six_cables")  # the heuristic's plan is valid with motion samples
    result = plan_tamp(prob, QUICK)
    stats = result.stats
    assert result.status is PlanStatus.SOLVED, result.reason
    assert stats["first_plan_ms"] == stats["incumbent_ms"] <= 1000 * stats["time_s"] + 1
    if "search_plan_ms" in stats:
        assert stats["first_plan_ms"] <= stats["search_plan_ms"]


def test_the_configs_motion_samples_override_the_search_options() -> None:
    assert search_options(None, PlannerConfig()).motion_samples == MOTION_SAMPLES
    assert search_options(SearchOptions(motion_samples=2), PlannerConfig()).motion_samples == 2
    config = PlannerConfig(motion_samples=0)
    assert search_options(SearchOptions(motion_samples=2), config).motion_samples == 0
    result = plan_tamp(problem("two_cables"), config, SEARCH_ALONE)
    assert result.stats["motion_samples"] == 0
    with pytest.raises(ValueError, match="motion_samples"):
        PlannerConfig(motion_samples=-1)
    with pytest.raises(TypeError, match="motion_samples"):
        PlannerConfig(motion_samples=True)


def test_without_an_incumbent_the_first_plan_is_the_searchs() -> None:
    result = plan_tamp(problem("two_cables"), QUICK, SEARCH_ALONE)
    stats = result.stats
    assert result.status is PlanStatus.SOLVED, result.reason
    assert "incumbent_ms" not in stats
    assert stats["first_plan_ms"] == stats["search_plan_ms"] <= 1000 * stats["time_s"] + 1


@pytest.mark.slow
def test_tamp_solves_paper_3x2_with_fewer_sets_than_the_heuristic() -> None:
    prob = problem("paper_3x2")
    result = plan(prob, "tamp", QUICK)
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(prob, result.plan, motion_samples=5).valid
    heuristic = plan(prob, "heuristic", QUICK)
    assert heuristic.plan is not None
    assert len(result.plan.action_sets) <= len(heuristic.plan.action_sets)


@pytest.mark.parametrize("name", ["single_step", "six_cables", "three_cables"])
def test_tamp_never_needs_more_sets_than_the_heuristic(name: str) -> None:
    prob = problem(name)
    tamp_plan = plan(prob, "tamp", QUICK).plan
    heuristic_plan = plan(prob, "heuristic", QUICK).plan
    assert tamp_plan is not None and heuristic_plan is not None
    assert len(tamp_plan.action_sets) <= len(heuristic_plan.action_sets)


def test_ring_of_three_needs_three_clamps_in_one_set() -> None:
    prob = problem("ring3")
    heuristic = plan(prob, "heuristic", QUICK)
    assert heuristic.status is PlanStatus.NO_PLAN
    result = plan(prob, "tamp", QUICK)
    assert result.plan is not None, result.reason
    clamps_per_set = [sum(isinstance(a, ClampCable) for a in s) for s in result.plan.action_sets]
    assert max(clamps_per_set) == 3


def test_two_on_one_holds_one_cable_with_two_manipulators() -> None:
    prob = problem("two_on_one")
    heuristic = plan(prob, "heuristic", QUICK)
    assert heuristic.status is PlanStatus.NO_PLAN
    result = plan(prob, "tamp", QUICK)
    assert result.plan is not None, result.reason
    report = validate_plan(prob, result.plan, motion_samples=5)
    assert report.valid
    on_c2 = [
        sum(1 for m in state.manipulators.values() if m.holding and m.holding[0] == "c2")
        for state in report.states
    ]
    assert max(on_c2) >= 2


def test_hold_part_way_holds_a_cable_between_rest_and_clamp_while_another_is_clamped() -> None:
    prob = problem("hold_part_way")
    heuristic = plan(prob, "heuristic", QUICK)
    assert heuristic.status is not PlanStatus.SOLVED
    result = plan(prob, "tamp", QUICK)
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    report = validate_plan(prob, result.plan, motion_samples=5)
    assert report.valid
    rest = report.states[0]
    held_part_way = []
    for k, actions in enumerate(result.plan.action_sets):
        after = report.states[k + 1]
        clampers = {a.manipulator for a in actions if isinstance(a, ClampCable)}
        for m in after.manipulators.values():
            if m.holding is None or not clampers - {m.id}:
                continue
            cable = prob.cable(m.holding[0])
            s = cable.grip(m.holding[1]).s
            at_rest = rest.shapes[cable.id].point(s)
            clamp = prob.clamp(next(r.clamp for r in cable.reference_points if r.s == s))
            away = [np.linalg.norm(m.pose.position - p) for p in (at_rest, clamp.pose.position)]
            if min(away) > 0.02:
                held_part_way.append((k, m.id, cable.id))
    assert held_part_way, "no set holds a cable part-way while another cable is clamped"


def test_the_beam_yields_distinct_sets_the_enumeration_also_yields() -> None:
    prob = problem("six_cables")
    mech = Mechanics(prob)
    config = PlannerConfig()
    exact, beam = SearchOptions(), SearchOptions(enumerate_limit=1, beam_width=5)
    search = Search.create(prob, config, exact, Oracle(prob, mech))
    root: Node = search.root(initial_state(prob, mech))
    ident = identities(prob, root.state)

    def sig(actions: tuple[object, ...]) -> tuple[object, ...]:
        return set_signature(tuple(("", a) for a in actions), ident)  # type: ignore[misc]

    every = [sig(c.actions) for c in expansion(prob, root, exact)[0]]
    few = [sig(c.actions) for c in expansion(prob, root, beam)[0]]
    assert len(every) == len(set(every))  # m1 and m2 are interchangeable: no swapped twins
    # 12 grips, two free interchangeable arms: 12 single grasps and C(12, 2) pairs
    assert len(every) == 12 + 66
    assert 0 < len(few) <= 5 and len(set(few)) == len(few) and set(few) <= set(every)


def test_the_beams_partial_score_is_the_frontiers_priority() -> None:
    prob = problem("six_cables")
    mech = Mechanics(prob)
    config, options = PlannerConfig(), SearchOptions()
    search = Search.create(prob, config, options, Oracle(prob, mech))
    root: Node = search.root(initial_state(prob, mech))
    first = min(expansion(prob, root, options)[0], key=lambda c: priority(c, 2.0, 3.0))
    assert first.actions is not None
    verdict = search.oracle.judge(root.id, root.state, first.actions, 0)
    assert verdict.state is not None
    child = search.node(verdict.state, root, first.actions, first.h, first.reps)
    assert any(m.holding for m in child.state.manipulators.values())
    for node in (root, child):
        scorer = Scorer(GoalIndex.of(prob), node.state, Expansion(prob, node, options).point)
        for cand in expansion(prob, node, options)[0]:
            assert cand.actions is not None and cand.key is not None
            clamped, holding = symbolic_child(prob, node.state, cand.actions)
            assert frozenset(clamped) == cand.key[0]
            assert relaxed_sets(prob, clamped, holding) == cand.relaxed
            assert rank(cand.relaxed, cand.order, 2.0, 3.0) == priority(cand, 2.0, 3.0)
            mixed = priority(cand, 2.0, 3.0, blend=0.5)
            assert mixed[1] == blended(cand.relaxed, cand.h, 0.5)
            assert cand.relaxed <= mixed[1] <= cand.h
            assert scorer.estimate(cand.actions, 0.5) == mixed[1]


def test_tamp_solves_with_the_beam_alone() -> None:
    prob = problem("six_cables")
    result = plan_tamp(prob, QUICK, SearchOptions(enumerate_limit=1, beam_width=8))
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    assert validate_plan(prob, result.plan).valid
    grasps = [sum(isinstance(a, GraspCable) for a in s) for s in result.plan.action_sets]
    assert max(grasps) == 2


def test_many_arms_on_a_small_component_go_straight_down_the_plateau() -> None:
    # c9-c11 of scale-102 planned alone: 3 cables, 6 references, 5 arms. By the relaxed
    # bound alone (blend 0) every state after the clamping set is about 1 set from the
    # goal, whatever the arms hold: 435 expansions for a 4-set plan. The blended estimate
    # falls by one per set along the plan, so the search expands about one node per set.
    whole = load_problem(PROBLEMS / "suites" / "families" / "scale-102.yaml")
    cables = next(c for c in components(whole) if {"c9", "c10", "c11"} <= set(c))
    prob = component_problem(whole, cables)
    assert len(prob.cables) == 3 and len(prob.manipulators) == 5
    result = plan_tamp(prob, QUICK)
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    assert validate_plan(prob, result.plan, motion_samples=5).valid
    assert result.stats["action_sets"] == 4
    assert result.stats["expansions"] <= 2 * result.stats["action_sets"]


def test_shipped_tamp_plans_validate_with_motion() -> None:
    for name in ("ring3", "two_on_one", "hold_part_way"):
        prob = problem(name)
        shipped = load_plan(PROBLEMS / f"{name}.plan.json")
        assert validate_plan(prob, shipped, motion_samples=5).valid, name


def test_infeasible_is_no_plan_within_the_strategy_set_naming_the_interlinks() -> None:
    result = plan(problem("infeasible"), "tamp", QUICK)
    assert result.status is PlanStatus.NO_PLAN and result.plan is None
    assert result.reason.startswith("no plan within the strategy set")
    for link in ("l12", "l23", "l13"):
        assert f"interlink {link}" in result.reason
    assert "references never clamped: c1r1, c2r1, c3r1" in result.reason


@pytest.mark.parametrize(
    "name", ["two_cables", pytest.param("ring3", marks=pytest.mark.slow), "infeasible"]
)
def test_exhaustive_search_agrees_with_tamp(name: str) -> None:
    prob = problem(name)
    tamp_result = plan_tamp(prob, QUICK)
    bfs = plan_exhaustive(prob, QUICK)
    assert bfs.status is tamp_result.status
    if bfs.plan is None:
        assert "interlink l12" in bfs.reason and "interlink l12" in tamp_result.reason
        return
    assert tamp_result.plan is not None
    assert validate_plan(prob, bfs.plan, motion_samples=5).valid
    assert validate_plan(prob, tamp_result.plan, motion_samples=5).valid
    # the exhaustive plan is optimal: no plan of the search is shorter
    assert len(bfs.plan.action_sets) <= len(tamp_result.plan.action_sets)


@pytest.mark.parametrize(
    "name", ["two_cables", pytest.param("ring3", marks=pytest.mark.slow), "single_step"]
)
def test_estimate_never_exceeds_the_sets_left_on_an_optimal_plan(name: str) -> None:
    prob = problem(name)
    bfs = plan_exhaustive(prob, QUICK)
    assert bfs.plan is not None, bfs.reason
    report = validate_plan(prob, bfs.plan)
    total = len(bfs.plan.action_sets)
    for k, state in enumerate(report.states):
        holding = {m.id: m.holding for m in state.manipulators.values() if m.holding}
        h = remaining_sets(prob, state.clamped, holding)
        assert relaxed_sets(prob, state.clamped, holding) <= h <= total - k
    assert remaining_sets(prob, report.states[-1].clamped, {}) == 0
    assert relaxed_sets(prob, report.states[-1].clamped, {}) == 0


@pytest.mark.slow
def test_reach_makes_the_estimate_tight_where_one_arm_clamps_everything() -> None:
    """In two_on_one only m1 reaches a clamp: its three references take a grasp and a clamp
    each by m1, six sets, which is what the exhaustive search finds; without reach the
    bound spreads them over three arms (three sets)."""
    prob = problem("two_on_one")
    assert reach_groups(prob) == (ReachGroup(("m1",), frozenset({"c1r1", "c2r1", "c2r2"})),)
    assert reach_groups(problem("paper_3x2")) == ()  # unlimited reach: the bound as before
    bfs = plan_exhaustive(prob, QUICK)
    assert bfs.plan is not None, bfs.reason
    report = validate_plan(prob, bfs.plan)
    total = len(bfs.plan.action_sets)
    assert remaining_sets(prob, {}, {}) == total == 6
    for k, state in enumerate(report.states):
        holding = {m.id: m.holding for m in state.manipulators.values() if m.holding}
        h = remaining_sets(prob, state.clamped, holding)
        assert relaxed_sets(prob, state.clamped, holding) <= h <= total - k
    first = plan_tamp(prob, QUICK)
    best = plan_tamp(prob, PlannerConfig(time_limit_s=60), SearchOptions(optimize=True))
    assert first.plan is not None and best.plan is not None
    assert total <= len(best.plan.action_sets) <= len(first.plan.action_sets)
    assert validate_plan(prob, best.plan, motion_samples=5).valid


def test_optimize_keeps_a_valid_plan_no_longer_than_the_first() -> None:
    prob = problem("single_step")
    first = plan_tamp(prob, QUICK)
    best = plan_tamp(prob, PlannerConfig(time_limit_s=20), SearchOptions(optimize=True))
    assert first.plan is not None and best.plan is not None
    assert validate_plan(prob, best.plan, motion_samples=5).valid
    assert len(best.plan.action_sets) <= len(first.plan.action_sets)


def test_initial_state_breaking_a_rule_is_infeasible() -> None:
    prob = problem("two_cables")
    short = replace(prob.interlinks[0], length=0.2)
    result = plan_tamp(replace(prob, interlinks=(short,)), QUICK)
    assert result.status is PlanStatus.INFEASIBLE
    assert "l1" in result.reason


def test_reference_without_a_grip_is_no_plan_before_searching() -> None:
    prob = problem("two_cables")
    cable = prob.cables[0]
    far = tuple(replace(g, s=0.3) for g in cable.grip_points)
    result = plan_tamp(
        replace(prob, cables=(replace(cable, grip_points=far), prob.cables[1])), QUICK
    )
    assert result.status is PlanStatus.NO_PLAN
    assert "no grip point serves c1r1" in result.reason
    assert result.stats["expansions"] == 0


def test_time_limit_gives_timeout() -> None:
    result = plan_tamp(problem("paper_3x2"), PlannerConfig(time_limit_s=0.05))
    assert result.status is PlanStatus.TIMEOUT and result.plan is None
    assert "time limit" in result.reason


def test_trace_only_when_asked_and_result_pickles() -> None:
    prob = problem("two_cables")
    quiet = plan_tamp(prob, QUICK, SEARCH_ALONE)
    traced = plan_tamp(prob, PlannerConfig(trace=True), SEARCH_ALONE)
    assert quiet.trace == () and any(line.startswith("accept") for line in traced.trace)
    back = pickle.loads(pickle.dumps(traced))
    assert back.status is traced.status and back.plan == traced.plan
    assert back.stats == traced.stats


def test_macro_table_declares_each_macro_once() -> None:
    names = [m.name for m in MACROS]
    assert len(names) == len(set(names))
    assert {m.emits for m in MACROS} == set(Primitive)
    assert all(m.when in ("free", "holding") and m.doc for m in MACROS)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"weight": 0.5},
        {"motion_samples": -1},
        {"line_fractions": (1.0,)},
        {"enumerate_limit": 0},
        {"beam_width": 0},
        {"blend": 1.5},
        {"blend_from": -1},
    ],
)
def test_bad_options_raise(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        SearchOptions(**kwargs)  # type: ignore[arg-type]


def test_the_preview_keeps_the_parallel_bay_straight() -> None:
    """bench/limits.py's bay of 6 parallel cables, 4 arms and 10 links
    (tests/data/parallel_bay6.yaml, its ``twenty_cables(6)`` written out): the preview's
    penalty steers the first search (guide 1.5: 8 sets in 38 expansions here; with guide 1
    it wandered past 450 expansions and a 30 s limit). Bounds, not the exact outcome, which
    another machine's last bits may change: at most 10 sets (the heuristic planner takes
    20), within 80 expansions. The search runs alone, capped in expansions, not in time:
    with the heuristic's plan as incumbent its time is a multiple of the heuristic's, and
    on a loaded machine the incumbent came back instead."""
    prob = load_problem(ROOT / "tests" / "data" / "parallel_bay6.yaml")
    result = plan_tamp(prob, QUICK, SearchOptions(portfolio=False, max_expansions=80))
    assert result.status is PlanStatus.SOLVED and result.plan is not None, result.reason
    assert len(result.plan.action_sets) <= 10
    assert result.stats["expansions"] <= 80
    assert validate_plan(prob, result.plan, motion_samples=5).valid
