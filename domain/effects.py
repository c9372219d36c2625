"""What an action set does to the boundary conditions (docs/format.md's effects), once for
every reader: the transition (:func:`domain.actions.apply_set`), the search's conflict keys
(``tamp.search.conflicts.boundary_motion``) and its preview of displacements
(``tamp.search.preview.displacements``).

A grasp adds a condition at its grip where the cable is now; a release drops the
manipulator's grasp; a reposition drops the grasp and moves it from where it is to the new
pose; a clamp drops the grasp and moves the cable's reference point from where it is to its
clamp. Nothing else changes a condition.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.shapes import BC, BCKind
from domain.state import State
from geometry import Pose


@dataclass(frozen=True, slots=True)
class Motion:
    """A boundary condition of ``cable`` at arc length ``s`` moving from ``start`` to ``end``."""

    cable: str
    s: float
    start: Pose
    end: Pose
    kind: BCKind
    owner: str


@dataclass(frozen=True, slots=True)
class Move:
    """A condition an action moves: at arc length ``s``, of ``kind`` (a grasp or a clamp)
    and ``owner`` (manipulator or clamp), from ``start`` (None: from where the cable is now
    at ``s``, a clamp's reference) to ``end``."""

    s: float
    kind: BCKind
    owner: str
    start: Pose | None
    end: Pose


@dataclass(frozen=True, slots=True)
class Effect:
    """What one action does to the conditions of ``cable``: the grasp condition it ``drops``
    (the manipulator's, as it is before the set), the arc length of the grasp it ``adds``
    (held where the cable is now) and the condition it ``moves``; None for what it does not
    do. No pose is evaluated here: each reader takes the cable's pose (or point) at ``s``
    from the shapes it trusts."""

    action: Action
    cable: str
    drops: BC | None = None
    adds: float | None = None
    moves: Move | None = None


def effects(
    problem: Problem, state: State, actions: Iterable[Action], previewed: bool = False
) -> list[Effect]:
    """The :class:`Effect` of each action of ``actions`` on ``state``, in order. An action of
    a manipulator that holds nothing has none, except a grasp, and with ``previewed`` a clamp
    (a clamp looked at as if the grasp of the same set had happened: it moves its reference,
    and drops no grasp of the state)."""
    out = []
    for a in actions:
        held = state.manipulators[a.manipulator].holding
        if isinstance(a, GraspCable):
            out.append(Effect(a, a.cable, adds=problem.cable(a.cable).grip(a.grip).s))
            continue
        if held is None and not (previewed and isinstance(a, ClampCable)):
            continue
        drops = None if held is None else _grasp_of(state.bcs[held[0]], a.manipulator)
        if isinstance(a, ReleaseManipulator):
            assert held is not None
            out.append(Effect(a, held[0], drops=drops))
        elif isinstance(a, RepositionManipulator):
            assert held is not None
            moves = None
            if drops is not None:
                moves = Move(drops.s, BCKind.GRASP, a.manipulator, drops.pose, a.pose)
            out.append(Effect(a, held[0], drops=drops, moves=moves))
        elif isinstance(a, ClampCable):
            _, ref = problem.clamp_owner(a.clamp)
            moves = Move(ref.s, BCKind.CLAMP, a.clamp, None, problem.clamp(a.clamp).pose)
            out.append(Effect(a, a.cable, drops=drops, moves=moves))
    return out


def _grasp_of(bcs: Iterable[BC], manipulator: str) -> BC | None:
    return next((b for b in bcs if b.kind is BCKind.GRASP and b.owner == manipulator), None)
