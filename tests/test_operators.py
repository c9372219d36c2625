"""The operator table is the one declaration of the symbolic vocabulary: the model, the
certificates, the action sets and the oracle's streams are derived from it and agree."""

from __future__ import annotations

from pathlib import Path

import pytest

from domain import load_problem
from domain.model import Problem
from domain.plan import ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.symbolic import (
    GEOMETRIC,
    OPERATORS,
    PREDICATES,
    STREAMS,
    Certificate,
    Step,
    build_up_problem,
)
from domain.symbolic.operators import OPENERS, PARAMETER_TYPES, Place, PoseRule, Primitive
from tamp.symbolic.action_sets import to_action_sets
from tamp.symbolic.oracle import STREAM_FUNCTIONS, GeometricOracle

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(ROOT / "problems" / "two_cables.yaml")


def _signature(name: str) -> tuple[str, ...]:
    if name in STREAMS:
        return STREAMS[name].inputs
    return tuple(ty for _, ty in PREDICATES[name])


def test_every_atom_is_a_declared_predicate_with_well_typed_arguments() -> None:
    for op in OPERATORS.values():
        types = dict(op.parameters)
        assert all(PARAMETER_TYPES[p] == ty for p, ty in op.parameters), op.name
        atoms = [*op.preconditions, *(a for a, _ in op.effects)]
        for atom in atoms:
            assert tuple(types[x] for x in atom.args) == _signature(atom.predicate), (op, atom)
        # certified facts are static: no operator changes them
        assert not {a.predicate for a, _ in op.effects} & set(STREAMS), op.name
        assert not op.add_effects & op.del_effects, op.name


def test_the_model_is_the_table(two_cables: Problem) -> None:
    up = build_up_problem(two_cables, ())
    assert [a.name for a in up.actions] == list(OPERATORS)
    for action in up.actions:
        op = OPERATORS[action.name]
        assert [(p.name, p.type.name) for p in action.parameters] == list(op.parameters)
        pre = [str(c).replace(" ", "") for c in action.preconditions]
        assert pre == [
            f"{a.predicate}({','.join(a.args)})".replace("()", "") for a in op.preconditions
        ]
        effects = [
            (str(e.fluent).replace(" ", ""), e.value.bool_constant_value()) for e in action.effects
        ]
        expected = [
            (f"{a.predicate}({','.join(a.args)})".replace("()", ""), v) for a, v in op.effects
        ]
        assert effects == expected
    assert {f.name for f in up.fluents} == set(PREDICATES) | set(STREAMS)


def test_every_stream_has_one_evaluation_in_the_oracle() -> None:
    assert set(STREAM_FUNCTIONS) == set(STREAMS)
    used = {a.predicate for op in OPERATORS.values() for a in op.certificates}
    assert used == set(STREAMS)  # no stream is declared without an operator needing it


def test_places_pose_rules_and_primitives_agree() -> None:
    for op in OPERATORS.values():
        assert (op.place is Place.JOINS) == (op.partner is not None), op.name
        if op.partner is not None:
            assert OPERATORS[op.partner].place is Place.STARTS
        assert (op.emits is Primitive.REPOSITION) == (op.pose is not None), op.name
        if op.place is Place.NEUTRAL:  # a neutral step changes no shape
            assert op.emits in (Primitive.GRASP, Primitive.RELEASE)
            assert not {a.predicate for a in op.certificates} & GEOMETRIC, op.name
    assert OPENERS == {
        "clamp_first": ("clamp_second", "clamp_second_after"),
        "reposition_start": ("clamp_lifting",),
    }
    assert OPERATORS["reposition_start"].pose is PoseRule.LIFTING_TARGET


def test_certificates_are_the_stream_preconditions_in_canonical_order() -> None:
    step = Step.of("clamp_second_after", ("m2", "c2", "c2g1", "c1r1", "k2", "c2r1", "c9r9"))
    assert step.certificates == (
        Certificate("reach_clamp", ("m2", "k2")),
        Certificate("safe_pair_after", ("c1r1", "c2r1", "c9r9")),  # first two sorted
    )
    assert Step.of("release", ("m1", "c1", "c1g1")).certificates == ()
    with pytest.raises(ValueError):
        Step.of("grasp", ("m1", "c1"))
    with pytest.raises(KeyError):
        Step.of("fly", ("m1",))


def test_each_operator_emits_its_primitive(two_cables: Problem) -> None:
    oracle = GeometricOracle(two_cables)
    steps = (
        Step.of("grasp", ("m1", "c1", "c1g2")),
        Step.of("reposition", ("m1", "c1", "c1g2")),
        Step.of("grasp", ("m2", "c2", "c2g1")),
        Step.of("clamp_beside", ("m2", "c2", "c2g1", "c2r1", "k2", "c1g2")),
        Step.of("release", ("m1", "c1", "c1g2")),
    )
    converted = to_action_sets(steps, oracle)
    assert not isinstance(converted, str)
    lift = oracle.lift_pose("c1g2")
    assert lift is not None
    assert converted.sets == (
        (GraspCable("m1", "c1", "c1g2"),),
        # the grasp of m2 joins the reposition's set: it involves neither m1 nor c2
        (RepositionManipulator("m1", lift), GraspCable("m2", "c2", "c2g1")),
        # so does the release of m1 the clamp's set, which moves c2 only
        (ClampCable("m2", "c2", "k2"), ReleaseManipulator("m1")),
    )
    assert [len(o) for o in converted.origin] == [1, 2, 2]


def test_an_open_set_must_be_closed_by_its_partner(two_cables: Problem) -> None:
    oracle = GeometricOracle(two_cables)
    first = Step.of("clamp_first", ("m1", "c1", "c1g1", "c1r1", "k1"))
    second = Step.of("clamp_second", ("m2", "c2", "c2g1", "c2r1", "k2", "c1r1"))
    grasp = Step.of("grasp", ("m2", "c2", "c2g1"))
    unclosed = to_action_sets((first, grasp), oracle)
    assert isinstance(unclosed, str) and "clamp_first" in unclosed and "clamp_second" in unclosed
    orphan = to_action_sets((grasp, second), oracle)
    assert isinstance(orphan, str) and "does not follow its clamp_first" in orphan
    lonely = to_action_sets((Step.of("reposition_start", ("m1", "c1", "c1g2")),), oracle)
    assert isinstance(lonely, str) and "clamp_lifting" in lonely
