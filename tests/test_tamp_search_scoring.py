"""The search's tables and memoised scorer give the numbers of the reference functions:
the estimates of :mod:`tamp.search.estimate` and the preview of
:func:`tamp.search.successors.preview_order`, on every small set of every state of shipped
plans (so the beam ranks exactly as it did before it was memoised)."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from domain import load_plan, load_problem, validate_plan
from domain.shapes import Mechanics
from tamp import PlannerConfig
from tamp.search import SearchOptions
from tamp.search.context import Search
from tamp.search.estimate import relaxed_sets, remaining_sets, serving_refs
from tamp.search.index import GoalIndex
from tamp.search.macros import Expansion, manipulator_options
from tamp.search.oracle import Oracle
from tamp.search.scoring import Scorer
from tamp.search.successors import preview_order, symbolic_child

PROBLEMS = Path(__file__).parents[1] / "problems"


@pytest.mark.parametrize("name", ["two_on_one", "hold_part_way", "ring3"])
def test_scorer_and_tables_match_the_reference_functions(name: str) -> None:
    prob = load_problem(PROBLEMS / f"{name}.yaml")
    report = validate_plan(prob, load_plan(PROBLEMS / f"{name}.plan.json"))
    assert report.valid
    index = GoalIndex.of(prob)
    mech, config, options = Mechanics(prob), PlannerConfig(), SearchOptions()
    search = Search.create(prob, config, options, Oracle(prob, mech))
    compared = moved = 0
    for state in report.states:
        for cable in prob.cables:
            for g in cable.grip_points:
                want = serving_refs(prob, cable.id, g.id, state.clamped)
                assert index.serving_refs(cable.id, g.id, state.clamped) == want
        exp = Expansion(prob, search.root(state), options)
        scorer = Scorer(index, state, exp.point)
        per_m = [[a for _, a in manipulator_options(exp, m.id)] for m in prob.manipulators]
        for size in (1, 2, 3):
            for ms in itertools.combinations(range(len(per_m)), size):
                for actions in itertools.product(*(per_m[i] for i in ms)):
                    clamped, holding = symbolic_child(prob, state, actions)
                    assert scorer.symbolic_child(actions) == (clamped, holding)
                    assert scorer.relaxed(actions) == relaxed_sets(prob, clamped, holding)
                    assert index.relaxed_sets(clamped, holding) == scorer.relaxed(actions)
                    assert index.remaining_sets(clamped, holding) == remaining_sets(
                        prob, clamped, holding
                    )
                    rounded = scorer.estimate(actions, 1.0)  # blend 1: the rounded bound
                    assert rounded == pytest.approx(remaining_sets(prob, clamped, holding))
                    want = preview_order(prob, state, actions, exp.point)
                    assert scorer.preview_order(actions) == want, actions
                    compared += 1
                    moved += want[0] + want[1] > 0
    assert compared > 20 and moved > 0  # sets that tear something were compared too
