"""The search asks the symbolic operator table what it may do (issue 22, "the two
vocabularies"): the facts a geometric state determines are the symbolic model's, the
operators' effects on them are what the search's actions do, and a change to an operator
changes what the search offers."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from domain import load_plan, load_problem, validate_plan
from domain.model import Problem
from domain.plan import GraspCable, Plan
from domain.state import State
from domain.symbolic.facts import (
    STATE_PREDICATES,
    effects_on,
    ground,
    initial_facts,
    primitive_args,
    progress,
    state_facts,
)
from domain.symbolic.model import build_up_problem
from domain.symbolic.operators import OPERATORS, PREDICATES, Atom, Step
from tamp.search import SearchOptions
from tamp.search.macros import ACTION_OF, MACROS, Expansion, manipulator_options
from tamp.search.node import Node

PROBLEMS = Path(__file__).parents[1] / "problems"


def _states(name: str) -> tuple[Problem, list[State]]:
    problem = load_problem(PROBLEMS / f"{name}.yaml")
    report = validate_plan(problem, load_plan(PROBLEMS / f"{name}.plan.json"))
    assert report.valid
    return problem, list(report.states)


def _options(problem: Problem, state: State) -> list[tuple[str, object]]:
    node = Node(0, state, None, None, 0, 0, 0, (frozenset(), ()))
    exp = Expansion(problem, node, SearchOptions())
    return [o for m in problem.manipulators for o in manipulator_options(exp, m.id)]


def test_initial_facts_are_the_models_initial_state() -> None:
    problem = load_problem(PROBLEMS / "paper_3x2.yaml")
    up = build_up_problem(problem, ())
    true = {
        (f.fluent().name, *(str(a.object().name) for a in f.args))
        for f, v in up.initial_values.items()
        if v.bool_constant_value()
    }
    assert true == set(initial_facts(problem))
    assert set(PREDICATES) >= STATE_PREDICATES


def test_state_facts_of_the_initial_state_are_the_models() -> None:
    for name in ("paper_3x2", "two_on_one", "ring3"):
        problem = load_problem(PROBLEMS / f"{name}.yaml")
        shared = {f for f in initial_facts(problem) if f[0] in STATE_PREDICATES}
        root = validate_plan(problem, Plan(problem.name, ())).states[0]
        assert set(state_facts(problem, root)) == shared


def test_state_facts_answer_what_they_list() -> None:
    problem, states = _states("two_on_one")
    refs = {r.id for c in problem.cables for r in c.reference_points}
    for state in states:
        facts = state_facts(problem, state)
        listed = set(facts)
        assert len(listed) == len(facts) and all(f in facts for f in listed)
        for m in problem.manipulators:
            held = state.manipulators[m.id].holding
            assert (("free", m.id) in facts) == (held is None)
            assert ("holding", m.id, "no-such-grip") not in facts
        assert {f[1] for f in listed if f[0] == "clamped"} == set(state.clamped)
        assert {f[1] for f in listed if f[0] == "unclamped"} == refs - set(state.clamped)
        assert ("unclamped", "no-such-reference") not in facts


def test_operator_effects_are_what_the_search_actions_do() -> None:
    # along two_on_one's plan (every macro offers something there), each action of each
    # set, by every operator of its macro, moves the state facts as the replay does
    problem, states = _states("two_on_one")
    plan = load_plan(PROBLEMS / "two_on_one.plan.json")
    kinds = {cls: p for p, cls in ACTION_OF.items()}
    checked = 0
    pairs = zip(states, states[1:], strict=False)
    for (before, after), actions in zip(pairs, plan.action_sets, strict=True):
        add: set[tuple[str, ...]] = set()
        delete: set[tuple[str, ...]] = set()
        for a in actions:
            args = primitive_args(before, a, lambda k: problem.clamp_owner(k)[1].id)
            effects = {
                effects_on(op.name, STATE_PREDICATES - {"steady"}, args)
                for op in OPERATORS.values()
                if op.emits is kinds[type(a)]
            }
            assert len(effects) == 1, (a, effects)  # every operator of a primitive agrees
            ((plus, minus),) = effects
            add |= plus
            delete |= minus
            checked += 1
        assert (set(state_facts(problem, before)) - delete) | add == set(
            state_facts(problem, after)
        )
    assert checked == plan.n_actions


def test_ground_and_progress_follow_the_table() -> None:
    step = Step.of("grasp", ["m1", "c1", "c1g1"])
    g = ground(step)
    assert ("free", "m1") in g.pre and ("reach_grip", "m1", "c1g1") in g.pre
    after = progress(g.pre, g)
    assert ("holding", "m1", "c1g1") in after and ("free", "m1") not in after


def _without(op: str, predicate: str) -> object:
    o = OPERATORS[op]
    return replace(o, preconditions=tuple(a for a in o.preconditions if a.predicate != predicate))


def test_removing_a_precondition_lets_the_search_do_more(monkeypatch: pytest.MonkeyPatch) -> None:
    # a grasp without "free m": holding manipulators are offered grasps too
    problem, states = _states("two_on_one")
    held = next(s for s in states if any(m.holding for m in s.manipulators.values()))
    holders = {m.id for m in held.manipulators.values() if m.holding}

    def grasps_by_holders() -> int:
        return sum(
            isinstance(a, GraspCable) and a.manipulator in holders
            for _, a in _options(problem, held)
        )

    assert grasps_by_holders() == 0
    for op in ("grasp", "grasp_held"):
        monkeypatch.setitem(OPERATORS, op, _without(op, "free"))
    assert grasps_by_holders() > 0


def test_adding_a_precondition_lets_the_search_do_less(monkeypatch: pytest.MonkeyPatch) -> None:
    # a clamp that needs its reference clamped already: no clamp is offered any more
    problem, states = _states("two_on_one")
    labels = {label for s in states for label, _ in _options(problem, s)}
    assert "align-clamp" in labels
    clamps = next(m for m in MACROS if m.name == "align-clamp").realises
    for op in clamps:
        o = OPERATORS[op]
        extra = (*o.preconditions, Atom("clamped", ("r",)))
        monkeypatch.setitem(OPERATORS, op, replace(o, preconditions=extra))
    labels = {label for s in states for label, _ in _options(problem, s)}
    assert "align-clamp" not in labels and "align-grasp" in labels
