"""The search's macro table is derived from the symbolic operator table: every operator is
realised by a macro, and what the macros' generators yield on a real problem is the
primitive, for the manipulator status, that the realised operators declare."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

from domain import load_plan, load_problem, validate_plan
from domain.actions import preconditions
from domain.shapes import Mechanics
from domain.symbolic.operators import OPERATORS, Primitive
from tamp import PlannerConfig
from tamp.search import SearchOptions
from tamp.search.context import Search
from tamp.search.macros import (
    ACTION_OF,
    MACROS,
    Expansion,
    align_grasp,
    macro,
    manipulator_options,
    manipulator_status,
)
from tamp.search.oracle import Oracle

PROBLEMS = Path(__file__).parents[1] / "problems"


def test_every_operator_is_realised_by_some_macro() -> None:
    realised = {op for m in MACROS for op in m.realises}
    assert realised == set(OPERATORS)


def test_each_macro_emits_what_its_operators_emit() -> None:
    for m in MACROS:
        for op in m.realises:
            assert OPERATORS[op].emits is m.emits, (m.name, op)
            assert manipulator_status(OPERATORS[op]) == m.when, (m.name, op)
    by_name = {m.name: (m.emits, m.when) for m in MACROS}
    assert by_name == {
        "align-clamp": (Primitive.CLAMP, "holding"),
        "align-grasp": (Primitive.GRASP, "free"),
        "support-grasp": (Primitive.GRASP, "free"),
        "hold-part-way": (Primitive.REPOSITION, "holding"),
        "lift": (Primitive.REPOSITION, "holding"),
        "release": (Primitive.RELEASE, "holding"),
    }


@pytest.mark.parametrize(
    "realises",
    [("grasp", "clamp"), ("grasp", "release"), ("no_such_operator",), ()],
)
def test_a_macro_of_disagreeing_or_unknown_operators_raises(realises: tuple[str, ...]) -> None:
    with pytest.raises(ValueError):
        macro("bad", realises, align_grasp)


def test_generators_yield_the_derived_primitive_for_the_derived_status() -> None:
    # two_on_one's shipped plan passes through states where every macro offers something
    prob = load_problem(PROBLEMS / "two_on_one.yaml")
    report = validate_plan(prob, load_plan(PROBLEMS / "two_on_one.plan.json"))
    assert report.valid
    mech, config, options = Mechanics(prob), PlannerConfig(), SearchOptions()
    search = Search.create(prob, config, options, Oracle(prob, mech))
    when = {m.name: m.when for m in MACROS}
    emits = {m.name: m.emits for m in MACROS}
    offered: Counter[str] = Counter()
    for state in report.states:
        exp = Expansion(prob, search.root(state), options)
        for man in prob.manipulators:
            status = "free" if state.manipulators[man.id].holding is None else "holding"
            for name, action in manipulator_options(exp, man.id):
                offered[name] += 1
                assert when[name] == status, (name, action)
                assert isinstance(action, ACTION_OF[emits[name]]), (name, action)
                # applicable on its own: a grasp needs a free manipulator, a clamp or a
                # release a holding one
                assert not preconditions(prob, state, (action,), 0), (name, action)
    assert set(offered) == {m.name for m in MACROS}


def test_every_sampler_is_declared_once_and_documented() -> None:
    from tamp.search import samplers
    from tamp.search.streams import SAMPLERS

    names = [s.name for s in SAMPLERS]
    assert len(set(names)) == len(names)
    # every public function of the samplers module that proposes poses or sets is declared
    proposing = {"line_poses", "lift_poses", "partner_pose", "control_law_set"}
    assert {s.function.__name__ for s in SAMPLERS} == proposing
    assert all(getattr(samplers, f) in {s.function for s in SAMPLERS} for f in proposing)
    for s in SAMPLERS:
        assert s.when in ("static", "repair") and s.inputs and s.outputs and s.fact
        for option in s.options:
            assert option in SearchOptions.__dataclass_fields__
    docs = (Path(__file__).parents[1] / "docs" / "tamp-search.md").read_text()
    section = docs.split("## Samplers", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^\* `([a-z-]+)`", section, flags=re.MULTILINE)
    assert listed == names
