"""A geometric plan as the symbolic steps its action sets realise: every planner's plan
speaks PDDL.

Symbolic plans are sequential, action sets parallel. A set becomes steps of the operator
table (:data:`~domain.symbolic.operators.OPERATORS`) in this order: the step that
``STARTS`` it (a clamp, a reposition, a release of a held grip), then the step that
``JOINS`` it when the first one opens a set for a partner (``clamp_first`` →
``clamp_second``, ``reposition_start`` → ``clamp_lifting``), then its ``NEUTRAL`` grasps and
releases, in the order of the set; a set of grasps and releases only is its neutral steps.
Each step must be applicable after the ones before it — every precondition, the
certificates included (``holds``) — the set must end ``steady``, and a reposition must go
where its operator's pose rule puts it (``pose_of``). Among the operators that fit, the
table's order decides, with backtracking over the whole plan.

The symbolic reading of steps (:func:`tamp.symbolic.action_sets.to_action_sets`) folds a
neutral step into the set before it when that set neither involves its manipulator nor
moves its cable, so a plan read back from its steps can have its grasps one set earlier
(a grasp keeps the pose its cable had, so the geometry is the same) — ``dlotamp validate``
judges the read-back plan.

A set outside the abstraction (docs/symbolic-domain.md: three clamps at once, a second
holder of a cable not held at its target, a reposition to a sampled pose no rule gives, a
fact the oracle does not certify from rest) has no steps: :func:`plan_steps` says which.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from domain.model import Problem
from domain.plan import (
    Action,
    ClampCable,
    GraspCable,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
)
from domain.symbolic.facts import Fact, bindings, by_predicate, ground, initial_facts, progress
from domain.symbolic.operators import OPENERS, OPERATORS, Atom, Place, Primitive, Step
from domain.symbolic.streams import STREAMS, Certificate
from geometry import Pose

PoseOf = Callable[[Step, Step | None], Pose | None]
"""(a reposition step, the step that closes its set or None) → the target its operator's
pose rule gives, or None when there is none."""

POSE_TOLERANCE = 1e-4
"""Largest difference [m, and unitless for the tangent and roll] between a reposition's
pose and its rule's target for the two to be one (the plan files' 0.1 mm)."""

BUDGET = 100_000
"""Most steps tried in one :func:`plan_steps` (the backtracking is over a few choices per
set; the budget bounds a pathological plan)."""


def primitive_of(action: Action) -> Primitive:
    """The :class:`Primitive` of a primitive action (its ``action`` name)."""
    return Primitive(action.action)


def _fixed(action: Action) -> dict[str, str]:
    """The parameters ``action`` names itself (its manipulator, cable, grip, clamp)."""
    args = {"m": action.manipulator}
    if isinstance(action, GraspCable):
        args |= {"c": action.cable, "g": action.grip}
    elif isinstance(action, ClampCable):
        args |= {"c": action.cable, "k": action.clamp}
    return args


def _ordered(atoms: Sequence[Atom]) -> tuple[Atom, ...]:
    """Fluents and static facts first (they bind the parameters), those on the manipulator
    first among them (``holding m g`` binds the grip), streams last."""
    return tuple(sorted(atoms, key=lambda a: (a.predicate in STREAMS, "m" not in a.args)))


def same_pose(a: Pose, b: Pose) -> bool:
    """``a`` and ``b`` agree within :data:`POSE_TOLERANCE`."""
    x = np.array([*a.position, *a.tangent, a.roll], dtype=float)
    y = np.array([*b.position, *b.tangent, b.roll], dtype=float)
    return bool(np.all(np.abs(x - y) <= POSE_TOLERANCE))


@dataclass
class _Search:
    problem: Problem
    holds: Callable[[Certificate], bool]
    pose_of: PoseOf
    tried: int = 0
    deepest: int = 0
    dead: set[tuple[int, frozenset[Fact]]] = field(default_factory=set)

    def steps(self, action: Action, facts: frozenset[Fact], place: Place) -> Iterator[Step]:
        """The steps of operators of ``place`` that emit ``action`` and are applicable."""
        kind = primitive_of(action)
        of = by_predicate(facts)
        for op in OPERATORS.values():
            if op.emits is not kind or op.place is not place:
                continue
            atoms = _ordered(op.preconditions)
            for args in bindings(atoms, facts, _fixed(action), self.holds, of):
                self.tried += 1
                if self.tried > BUDGET:
                    return
                yield Step.of(op.name, [args[p] for p, _ in op.parameters])

    def pose_fits(self, step: Step, closer: Step | None, action: Action) -> bool:
        if not isinstance(action, RepositionManipulator):
            return True
        target = self.pose_of(step, closer)
        return target is not None and same_pose(action.pose, target)

    def sets(
        self, sets: Sequence[Sequence[Action]], i: int, facts: frozenset[Fact]
    ) -> Iterator[tuple[Step, ...]]:
        """Every step sequence realising ``sets[i:]`` from ``facts``."""
        self.deepest = max(self.deepest, i)
        if i == len(sets):
            yield ()
            return
        if (i, facts) in self.dead:
            return  # another choice of operators reached these facts and failed
        for head, after in self.one_set(sets[i], facts):
            for tail in self.sets(sets, i + 1, after):
                yield (*head, *tail)
        self.dead.add((i, facts))

    def one_set(
        self, actions: Sequence[Action], facts: frozenset[Fact]
    ) -> Iterator[tuple[tuple[Step, ...], frozenset[Fact]]]:
        neutral = [a for a in actions if primitive_of(a) in (Primitive.GRASP, Primitive.RELEASE)]
        others = [a for a in actions if a not in neutral]
        if not others:
            yield from self.neutrals(neutral, (), facts)
        # a release of a held grip (release_held, release_listed) starts its set
        firsts = others or [a for a in neutral if isinstance(a, ReleaseManipulator)]
        for first in firsts if len(others) <= 2 else ():
            rest = [a for a in others if a is not first]
            for step in self.steps(first, facts, Place.STARTS):
                after = progress(facts, ground(step))
                partners = OPENERS.get(step.operator, ())
                if not partners:
                    if rest or not self.pose_fits(step, None, first):
                        continue
                    yield from self.neutrals([a for a in neutral if a is not first], (step,), after)
                    continue
                for second in rest:
                    for closer in self.steps(second, after, Place.JOINS):
                        if closer.operator not in partners:
                            continue
                        if not self.pose_fits(step, closer, first):
                            continue
                        if not self.pose_fits(closer, None, second):
                            continue
                        closed = progress(after, ground(closer))
                        yield from self.neutrals(neutral, (step, closer), closed)

    def neutrals(
        self, actions: Sequence[Action], done: tuple[Step, ...], facts: frozenset[Fact]
    ) -> Iterator[tuple[tuple[Step, ...], frozenset[Fact]]]:
        if not actions:
            if ("steady",) in facts:
                yield done, facts
            return
        for step in self.steps(actions[0], facts, Place.NEUTRAL):
            yield from self.neutrals(actions[1:], (*done, step), progress(facts, ground(step)))


def plan_steps(
    problem: Problem,
    plan: Plan,
    holds: Callable[[Certificate], bool],
    pose_of: PoseOf,
) -> tuple[Step, ...] | str:
    """The symbolic steps ``plan``'s action sets realise (in the order of the module's
    docstring), from the model's initial state with the certificates ``holds`` certifies
    and the reposition targets ``pose_of`` gives; or why there are none, naming the first
    set no sequence of steps realises."""
    search = _Search(problem, holds, pose_of)
    start = frozenset(initial_facts(problem))
    found = next(search.sets(plan.action_sets, 0, start), None)
    if found is not None:
        return found
    if search.tried > BUDGET:
        return f"no steps found within {BUDGET} tries"
    k = search.deepest
    shown = "; ".join(" ".join([a.action, *_fixed(a).values()]) for a in plan.action_sets[k])
    return f"set {k + 1} ({shown}) is no sequence of operators: {why(plan.action_sets[k])}"


def why(actions: Sequence[Action]) -> str:
    """The abstraction limit (docs/symbolic-domain.md) an unrealised set most likely meets."""
    kinds = [primitive_of(a) for a in actions]
    shaping = kinds.count(Primitive.CLAMP) + kinds.count(Primitive.REPOSITION)
    grasped = [a.cable for a in actions if isinstance(a, GraspCable)]
    if shaping > 2:
        return "the symbolic domain's sets align at most two references, or one beside a move"
    if len(set(grasped)) < len(grasped):
        return "the symbolic domain has one holder per cable (two while it is held at a target)"
    if Primitive.REPOSITION in kinds:
        return (
            "no operator's pose rule (the grip's lift pose, the control-law target) gives the "
            "reposition's pose, or its certificate does not hold"
        )
    return (
        "a certificate it needs does not hold as the oracle judges it (from the initial state "
        "and at most one premise), or a grip or holder the symbolic domain does not allow"
    )
