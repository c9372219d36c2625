"""The plan validator (docs/format.md, paper §III-D): replay a plan and report every violation."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

from domain.actions import apply_set
from domain.checks import INITIAL, Violation, ViolationKind, state_violations
from domain.errors import InputError
from domain.margins import Margins, state_margins
from domain.model import Problem
from domain.plan import ClampCable, GraspCable, Plan, ReleaseManipulator, RepositionManipulator
from domain.shapes import Mechanics
from domain.state import State, initial_state
from geometry import Pose
from geometry.arguments import ArgumentTypeError, integer, require

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class Report:
    """What :func:`validate_plan` found.

    ``valid`` is True iff there are no violations. ``states`` holds the initial state and the
    state after each action set (a set whose preconditions fail leaves the state unchanged).
    ``margins`` holds the :class:`~domain.margins.Margins` of each of those states (the
    smallest interlink slack, the largest chord / arc), in the same order, at the set ends.
    Two reports are equal when their verdict, violations and stats are (the states, whose
    shapes compare by identity, and the margins, floats of the solver, are not compared).
    A report pickles.
    """

    valid: bool
    violations: tuple[Violation, ...]
    states: tuple[State, ...] = field(repr=False, compare=False)
    stats: dict[str, Any] = field(default_factory=dict)
    margins: tuple[Margins, ...] = field(default=(), repr=False, compare=False)

    @property
    def valid_at_set_ends(self) -> bool:
        """The verdict of a replay without motion samples: True iff every violation was
        found at a sample (its ``values`` has the motion fraction ``t``). Samples never
        change the state a set ends in, so one replay with samples gives both verdicts."""
        return all("t" in v.values for v in self.violations)

    def to_data(self) -> dict[str, Any]:
        return {
            "valid": self.valid,
            "violations": [v.to_data() for v in self.violations],
            "stats": self.stats,
            "margins": [m.to_data() for m in self.margins],
        }


MOTION_SAMPLES = 5
"""The motion samples plans are checked with wherever a planner or a benchmark checks them
inside their motions (tamp's oracle and replays, the suite rows' ``motion_valid``, the
generators' witnesses, the benchmarks): 4 states inside every set's motion and its end.
``validate_plan`` itself defaults to 0, the set ends only, as the paper checks plans."""

MAX_MOTION_SAMPLES = 1000
"""Largest ``motion_samples`` of :func:`validate_plan`: a state every 0.1 % of each motion."""

_ACTIONS = (GraspCable, ClampCable, RepositionManipulator, ReleaseManipulator)


def check_plan_ids(problem: Problem, plan: Plan, source: str = "<plan>") -> None:
    """Raise :class:`InputError` if ``plan`` names an id the problem does not have, or is for
    another problem. Such a plan is bad input, not an invalid plan.

    A ``problem`` that is not a :class:`Problem`, a ``plan`` that is not a :class:`Plan`, or
    a plan built in code whose action sets are not sequences of the four actions (or whose
    reposition pose is not a :class:`~geometry.Pose`) raise
    :class:`~geometry.arguments.ArgumentTypeError` (a ``TypeError``) naming the argument.
    """
    require(problem, Problem, "problem")
    require(plan, Plan, "plan")
    _check_structure(plan)
    if plan.problem != problem.name:
        raise InputError(
            source, "problem", f"plan is for problem {plan.problem!r}, not {problem.name!r}"
        )
    mans = {m.id for m in problem.manipulators}
    cables = {c.id for c in problem.cables}
    grips = {g.id for c in problem.cables for g in c.grip_points}
    clamps = {k.id for k in problem.clamps}
    for k, actions in enumerate(plan.action_sets):
        for j, a in enumerate(actions):
            where = f"action_sets[{k}][{j}]"
            if a.manipulator not in mans:
                raise InputError(
                    source, f"{where}.manipulator", f"unknown manipulator {a.manipulator!r}"
                )
            if isinstance(a, GraspCable | ClampCable) and a.cable not in cables:
                raise InputError(source, f"{where}.cable", f"unknown cable {a.cable!r}")
            if isinstance(a, GraspCable) and a.grip not in grips:
                raise InputError(source, f"{where}.grip", f"unknown grip point {a.grip!r}")
            if isinstance(a, ClampCable) and a.clamp not in clamps:
                raise InputError(source, f"{where}.clamp", f"unknown clamp {a.clamp!r}")


def _check_structure(plan: Plan) -> None:
    sets = plan.action_sets
    if not isinstance(sets, tuple | list):
        raise ArgumentTypeError(
            f"plan.action_sets must be a tuple of action sets, got {type(sets).__name__}"
        )
    for k, actions in enumerate(sets):
        if not isinstance(actions, tuple | list):
            raise ArgumentTypeError(
                f"plan.action_sets[{k}] must be a tuple of actions, got {type(actions).__name__}"
            )
        for j, a in enumerate(actions):
            where = f"plan.action_sets[{k}][{j}]"
            if not isinstance(a, _ACTIONS):
                raise ArgumentTypeError(
                    f"{where} must be a GraspCable, ClampCable, RepositionManipulator or "
                    f"ReleaseManipulator, got {type(a).__name__}"
                )
            if isinstance(a, RepositionManipulator):
                require(a.pose, Pose, f"{where}.pose")


def validate_plan(
    problem: Problem,
    plan: Plan,
    *,
    motion_samples: int = 0,
    mechanics: Mechanics | None = None,
    source: str = "<plan>",
) -> Report:
    """Replay ``plan`` on ``problem`` and check docs/format.md after every action set.

    With ``motion_samples`` N > 0 (an int, at most :data:`MAX_MOTION_SAMPLES`), states at
    N − 1 intermediate points of every set's motion are checked too (the paper checks only
    the end of each set). ``mechanics`` (a :class:`~domain.shapes.Mechanics` of this
    problem) shares solved shapes between runs; ``source`` names the plan in errors.

    Returns a :class:`Report`; raises :class:`InputError` if the plan names ids the problem
    does not have or is for another problem. Bad arguments raise before any work: a wrong
    type :class:`~geometry.arguments.ArgumentTypeError` (a ``TypeError``), a value out of
    range (``motion_samples`` < 0 or too large, ``mechanics`` of another problem)
    ``ValueError``; each message names the argument.
    """
    require(source, str, "source", "a str")
    motion_samples = integer(motion_samples, "motion_samples", 0, MAX_MOTION_SAMPLES)
    check_plan_ids(problem, plan, source)
    if mechanics is not None:
        require(mechanics, Mechanics, "mechanics", "a Mechanics or None")
        if mechanics.problem is not problem and mechanics.problem != problem:
            raise ValueError(f"mechanics is for problem {mechanics.problem.name!r}, not this one")
    mech = mechanics if mechanics is not None else Mechanics(problem)
    t0 = time.perf_counter()
    solves0 = mech.solves
    state = initial_state(problem, mech)
    states = [state]
    margins = [state_margins(problem, state, INITIAL)]
    violations = state_violations(problem, state, INITIAL)
    substeps = 0
    for k, actions in enumerate(plan.action_sets):
        out = apply_set(problem, mech, state, actions, k, motion_samples)
        violations += out.violations
        if out.state is None:
            log.debug("set %d: preconditions failed", k)
        else:
            state = out.state
            substeps += out.substeps
            violations += state_violations(problem, state, k)
        states.append(state)
        margins.append(state_margins(problem, state, k))
    violations += end_violations(problem, state)
    stats = {
        "action_sets": len(plan.action_sets),
        "actions": plan.n_actions,
        "substeps": substeps,
        "shape_solves": mech.solves - solves0,
        "time_s": round(time.perf_counter() - t0, 4),
    }
    return Report(not violations, tuple(violations), tuple(states), stats, tuple(margins))


def end_violations(problem: Problem, state: State) -> list[Violation]:
    """Goal references not clamped and manipulators still holding, after the last set."""
    out = []
    for g in problem.goal:
        if g.reference not in state.clamped:
            out.append(
                Violation(
                    ViolationKind.GOAL,
                    f"goal reference {g.reference} of {g.cable} is not clamped",
                    None,
                    (g.cable, g.reference),
                )
            )
    for m in state.manipulators.values():
        if m.holding is not None:
            out.append(
                Violation(
                    ViolationKind.HOLDING,
                    f"manipulator {m.id} still holds {m.holding[1]} of {m.holding[0]}",
                    None,
                    (m.id, m.holding[1]),
                )
            )
    return out
