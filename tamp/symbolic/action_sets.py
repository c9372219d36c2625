"""A sequential symbolic plan as the action sets of a plan file, by the operator table.

Each step emits the primitive action its :class:`~domain.symbolic.operators.Operator`
names, in the set its :class:`~domain.symbolic.operators.Place` says; a reposition's target
comes from the oracle by the operator's :class:`~domain.symbolic.operators.PoseRule`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from domain.errors import InputError
from domain.model import Problem
from domain.plan import (
    Action,
    ClampCable,
    GraspCable,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
)
from domain.symbolic.candidates import candidate_certificates
from domain.symbolic.operators import OPENERS, OPERATORS, Place, PoseRule, Primitive, Step
from domain.symbolic.plan_text import read_pddl_plan
from domain.symbolic.realise import plan_steps
from domain.symbolic.streams import Certificate
from geometry import Pose
from tamp.symbolic.oracle import GeometricOracle

CHAIN_STREAMS = frozenset(("safe_next", "safe_done"))
"""The streams of the reference chains, whose candidates only the oracle can order
(:func:`tamp.symbolic.certify.all_candidates`)."""


@dataclass(frozen=True, slots=True)
class ActionSets:
    """A plan's action sets and, for each set, the symbolic steps it came from."""

    sets: tuple[tuple[Action, ...], ...]
    origin: tuple[tuple[Step, ...], ...]


def _lift(step: Step, closer: Step | None, oracle: GeometricOracle) -> Pose | str:
    pose = oracle.lift_pose(step["g"])
    return pose if pose is not None else f"grip {step['g']} has no lift pose"


def _lifting_target(step: Step, closer: Step | None, oracle: GeometricOracle) -> Pose | str:
    assert closer is not None  # an opener's closer is checked first
    pose = oracle.lifting_pose(closer["r"], step["g"])
    if pose is None:
        return f"grip {step['g']} has no reposition target beside {closer['r']}"
    return pose


POSE_RULES: dict[PoseRule, Callable[[Step, Step | None, GeometricOracle], Pose | str]] = {
    PoseRule.LIFT: _lift,
    PoseRule.LIFTING_TARGET: _lifting_target,
}
"""Pose rule → (the reposition step, the step that closes its set or None, oracle) → the
target pose, or why there is none."""


def to_action_sets(steps: tuple[Step, ...], oracle: GeometricOracle) -> ActionSets | str:
    """Turn a sequential symbolic plan into action sets, or say why it cannot be done.

    A ``STARTS`` step starts a set; a ``JOINS`` step joins the set its partner, the step just
    before it, opened; a ``NEUTRAL`` step (a grasp or a release of a resting cable changes no
    shape) joins the previous set when that set neither involves its manipulator nor moves
    its cable (a grasp then takes the pose the cable had before that set, which is the pose
    it keeps). Fails (a reason naming the step) when an opener is not followed by one of its
    closers, a closer does not follow its opener, or a reposition has no target.
    """
    sets: list[list[Action]] = []
    origin: list[list[Step]] = []
    moved: list[set[str]] = []
    for i, step in enumerate(steps):
        op = OPERATORS[step.operator]
        following = steps[i + 1] if i + 1 < len(steps) else None
        if op.name in OPENERS and (following is None or following.operator not in OPENERS[op.name]):
            return f"{step} is not followed by its {' or '.join(OPENERS[op.name])}"
        if op.place is Place.JOINS and (i == 0 or steps[i - 1].operator != op.partner):
            return f"{step} does not follow its {op.partner}"
        action = _primitive(step, following, oracle)
        if isinstance(action, str):
            return action
        neutral = op.place is Place.NEUTRAL
        if sets and (
            op.place is Place.JOINS or (neutral and _independent(sets[-1], moved[-1], step))
        ):
            sets[-1].append(action)
            origin[-1].append(step)
        else:
            sets.append([action])
            origin.append([step])
            moved.append(set())
        if not neutral:
            moved[-1].add(step["c"])
    return ActionSets(tuple(map(tuple, sets)), tuple(map(tuple, origin)))


def _independent(actions: list[Action], moved: set[str], step: Step) -> bool:
    return step["c"] not in moved and all(a.manipulator != step["m"] for a in actions)


def _primitive(step: Step, following: Step | None, oracle: GeometricOracle) -> Action | str:
    op = OPERATORS[step.operator]
    if op.emits is Primitive.GRASP:
        return GraspCable(step["m"], step["c"], step["g"])
    if op.emits is Primitive.RELEASE:
        return ReleaseManipulator(step["m"])
    if op.emits is Primitive.CLAMP:
        return ClampCable(step["m"], step["c"], step["k"])
    assert op.pose is not None, op.name  # every reposition operator names its pose rule
    pose = POSE_RULES[op.pose](step, following, oracle)
    return pose if isinstance(pose, str) else RepositionManipulator(step["m"], pose)


def load_pddl_plan(
    problem: Problem, path: str | Path, oracle: GeometricOracle | None = None
) -> Plan:
    """The plan of the PDDL plan file at ``path`` (the ``(operator args)`` form VAL reads and
    Fast Downward writes, :mod:`domain.symbolic.plan_text`): its steps as action sets
    (:func:`to_action_sets`), reposition targets from ``oracle`` (default: the oracle of
    ``--planner fd``, :func:`tamp.symbolic.rules.heuristic_oracle`, with the default
    configuration, which chooses the targets the planner chose).

    Raises :class:`~domain.errors.InputError` naming the file (and the line) when it cannot be
    read, a line is not a step of the domain (unknown operator, wrong arity, unknown object or
    of the wrong type) or the steps do not form action sets (an open set left open, a
    reposition without a target).
    """
    from tamp.planning import PlannerConfig
    from tamp.symbolic.rules import heuristic_oracle

    steps, lines = read_pddl_plan(problem, path)
    chosen = oracle if oracle is not None else heuristic_oracle(problem, PlannerConfig())
    converted = to_action_sets(steps, chosen)
    if isinstance(converted, str):
        raise InputError(str(path), "", f"the steps do not form action sets: {converted}")
    return Plan(problem.name, converted.sets, {"source": str(path), "steps": len(steps)})


def plan_steps_of(
    problem: Problem, plan: Plan, oracle: GeometricOracle | None = None
) -> tuple[Step, ...] | str:
    """The symbolic steps ``plan`` realises (:func:`domain.symbolic.realise.plan_steps`), or
    why there are none: a certificate holds when it is a candidate of ``dlotamp pddl``'s
    files and ``oracle`` certifies it (so the steps are a plan of the files ``dlotamp pddl``
    writes), a reposition goes where ``oracle`` puts its operator's target (so
    :func:`load_pddl_plan` reads the steps back to the plan's poses). ``oracle``: default
    the oracle of ``--planner fd`` with the default configuration, as for
    :func:`load_pddl_plan` and ``dlotamp pddl``."""
    from tamp.planning import PlannerConfig
    from tamp.symbolic.rules import heuristic_oracle

    chosen = oracle if oracle is not None else heuristic_oracle(problem, PlannerConfig())
    base = set(candidate_certificates(problem))
    lifted = {c.args[1] for c in base if c.stream == "safe_lifting"}
    chains: dict[str, frozenset[Certificate]] = {}

    def candidate(cert: Certificate) -> bool:
        # tamp.symbolic.certify.all_candidates, a grip's chain computed when first asked
        if cert.stream not in CHAIN_STREAMS:
            return cert in base
        g = cert.args[0]
        if g not in lifted:
            return False
        if g not in chains:
            chains[g] = frozenset(chosen.chain_certificates(g))
        return cert in chains[g]

    def holds(cert: Certificate) -> bool:
        return candidate(cert) and chosen.certify(cert).holds

    def pose_of(step: Step, closer: Step | None) -> Pose | None:
        rule = OPERATORS[step.operator].pose
        if rule is None:
            return None
        pose = POSE_RULES[rule](step, closer, chosen)
        return None if isinstance(pose, str) else pose

    return plan_steps(problem, plan, holds, pose_of)
