"""The four primitive actions of docs/format.md as transitions (state, action set) → new state.

An action set is applied at once: every precondition is checked against the state before
the set, then the effects are applied. Grasps and releases take effect at the start of the
set; repositions and clamps move their boundary conditions along the straight-line
interpolation of the pose (:func:`interpolate_pose`) in small steps, each solved warm from
the previous one, so the shapes follow one branch of equilibria instead of jumping.

Motion samples (``motion_samples`` N) are looks aside from that path: at t = i/N each moving
cable is solved from its last tracked sub-step, with no similarity cache, and checked; the
tracked path, and so the state a set ends in, is the same whatever N is.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from domain.checks import Violation, ViolationKind, state_violations
from domain.effects import Motion, effects
from domain.model import Problem
from domain.plan import (
    Action,
    ActionSet,
    ClampCable,
    GraspCable,
    ReleaseManipulator,
    RepositionManipulator,
)
from domain.shapes import BC, BCKind, Mechanics
from domain.state import ManipulatorState, State, with_shapes
from geometry import Pose

STEP_LENGTH = 0.1
"""Largest BC displacement between two tracked sub-steps of a motion [m]."""
STEP_ANGLE = 0.2
"""Largest BC rotation between two tracked sub-steps of a motion [rad]."""
MAX_SUBSTEPS = 400
"""Cap on the sub-steps of one set's motion (40 m at STEP_LENGTH: longer than any cable, so a
motion that hits the cap has made something taut anyway)."""


@dataclass(frozen=True, slots=True)
class Outcome:
    """The result of one action set: the new state, or None when a precondition failed.

    ``violations`` lists the precondition failures (state None) or, with motion samples,
    the geometric violations found along the motion (state set).
    """

    state: State | None
    violations: tuple[Violation, ...] = ()
    substeps: int = 0


def preconditions(problem: Problem, state: State, actions: ActionSet, step: int) -> list[Violation]:
    """Every precondition of docs/format.md that ``actions`` break in ``state``; empty if none."""
    out: list[Violation] = []

    def fail(action: Action, ids: tuple[str, ...], msg: str) -> None:
        out.append(
            Violation(
                ViolationKind.PRECONDITION,
                f"{action.action}({action.manipulator}): {msg}",
                step,
                (action.manipulator, *ids),
            )
        )

    counts = Counter(a.manipulator for a in actions)
    for m_id, n in counts.items():
        if n > 1:
            out.append(
                Violation(
                    ViolationKind.PRECONDITION,
                    f"manipulator {m_id} appears {n} times in one set",
                    step,
                    (m_id,),
                )
            )
    grips_taken = Counter((a.cable, a.grip) for a in actions if isinstance(a, GraspCable))
    clamps_taken = Counter(a.clamp for a in actions if isinstance(a, ClampCable))
    for a in actions:
        man = problem.manipulator(a.manipulator)
        ms = state.manipulators[a.manipulator]
        if isinstance(a, GraspCable):
            cable = problem.cable(a.cable)
            if ms.holding is not None:
                fail(a, (), f"is not free: it holds {ms.holding[1]}")
            try:
                grip = cable.grip(a.grip)
            except KeyError:
                fail(a, (a.grip,), f"{a.grip} is not a grip point of {a.cable}")
                continue
            holder = state.holder_of(a.cable, a.grip)
            if holder is not None:
                fail(a, (a.grip,), f"{a.grip} is already held by {holder}")
            elif grips_taken[(a.cable, a.grip)] > 1:
                fail(a, (a.grip,), f"{a.grip} is grasped by two manipulators in one set")
            bc = state.bc_at(a.cable, grip.s)
            if bc is not None and bc.kind is not BCKind.GRASP:
                fail(a, (a.grip,), f"{a.cable} is already fixed at s={grip.s:g} by a {bc.kind}")
            pos = state.shapes[a.cable].point(grip.s)
            if not man.can_reach(pos):
                fail(a, (a.grip,), f"{a.grip} at {np.round(pos, 3).tolist()} is out of reach")
        elif isinstance(a, RepositionManipulator):
            if not man.can_reach(a.pose.position):
                fail(a, (), f"target {np.round(a.pose.position, 3).tolist()} is out of reach")
        elif isinstance(a, ClampCable):
            if ms.holding is None or ms.holding[0] != a.cable:
                fail(a, (a.cable,), f"does not hold cable {a.cable}")
                continue
            try:
                owner_cable, ref = problem.clamp_owner(a.clamp)
            except KeyError:
                fail(a, (a.clamp,), f"clamp {a.clamp} belongs to no reference point")
                continue
            if owner_cable.id != a.cable:
                fail(
                    a,
                    (a.clamp,),
                    f"clamp {a.clamp} is for {ref.id} of {owner_cable.id}, not {a.cable}",
                )
                continue
            grip = problem.cable(a.cable).grip(ms.holding[1])
            gap = abs(grip.s - ref.s)
            if gap > problem.tolerances.grip_to_reference + 1e-12:
                fail(
                    a,
                    (grip.id, ref.id),
                    f"grip {grip.id} is {gap:.3f} m from {ref.id} "
                    f"> grip_to_reference {problem.tolerances.grip_to_reference} m",
                )
            if ref.id in state.clamped:
                fail(a, (a.clamp,), f"clamp {a.clamp} is already used")
            elif clamps_taken[a.clamp] > 1:
                fail(a, (a.clamp,), f"clamp {a.clamp} is used twice in one set")
            k_pos = problem.clamp(a.clamp).pose.position
            if not man.can_reach(k_pos):
                fail(a, (a.clamp,), f"clamp {a.clamp} is out of reach")
        elif isinstance(a, ReleaseManipulator) and ms.holding is None:
            fail(a, (), "holds nothing")
    return out


def apply_set(
    problem: Problem,
    mech: Mechanics,
    state: State,
    actions: ActionSet,
    step: int = 0,
    motion_samples: int = 0,
) -> Outcome:
    """Apply one action set. Returns the :class:`Outcome`; its state is None if a
    precondition fails. With ``motion_samples`` N > 0 the geometry is also checked at N − 1
    evenly spaced points of the motion (the end state is the caller's to check)."""
    failed = preconditions(problem, state, actions, step)
    if failed:
        return Outcome(None, tuple(failed))
    bcs = {c: list(b) for c, b in state.bcs.items()}
    mans = dict(state.manipulators)
    clamped = dict(state.clamped)
    motions: list[Motion] = []
    for e in effects(problem, state, actions):
        a = e.action
        if e.drops is not None:
            bcs[e.cable] = [b for b in bcs[e.cable] if b is not e.drops]
        if e.adds is not None and isinstance(a, GraspCable):
            pose = state.shapes[e.cable].pose(e.adds)
            bcs[e.cable].append(BC(e.adds, pose, BCKind.GRASP, a.manipulator))
            mans[a.manipulator] = ManipulatorState(a.manipulator, pose, (a.cable, a.grip))
        if e.moves is not None:
            mv = e.moves
            start = mv.start if mv.start is not None else state.shapes[e.cable].pose(mv.s)
            motions.append(Motion(e.cable, mv.s, start, mv.end, mv.kind, mv.owner))
        if isinstance(a, ClampCable):
            assert e.moves is not None
            clamped[problem.clamp_owner(a.clamp)[1].id] = a.clamp
            mans[a.manipulator] = ManipulatorState(a.manipulator, e.moves.end)
    for a in actions:
        ms = mans[a.manipulator]
        if isinstance(a, ReleaseManipulator):
            mans[a.manipulator] = ManipulatorState(a.manipulator, ms.pose)
        elif isinstance(a, RepositionManipulator):
            mans[a.manipulator] = ManipulatorState(a.manipulator, a.pose, ms.holding)
    # each interlink network moves on its own grid of sub-steps: a cable's continuation path
    # (hence which equilibrium it ends in) never depends on another network's motions, nor on
    # the motion samples, which look aside from the path without changing it
    grids = _network_grids(mech, bcs, motions)
    sample_times = (
        {Fraction(i, motion_samples) for i in range(1, motion_samples)}
        if motion_samples > 1 and motions
        else set()
    )
    tracked = {Fraction(j, n) for n in set(grids.values()) for j in range(1, n + 1)}
    steps_of = {c: grids[mech.network_of(c)] for c in bcs}
    motions_of: dict[str, list[Motion]] = {}
    for m in motions:
        motions_of.setdefault(m.cable, []).append(m)

    def held_at(c: str, t: Fraction) -> tuple[BC, ...]:
        moving = [
            BC(m.s, interpolate_pose(m.start, m.end, float(t)), m.kind, m.owner)
            for m in motions_of.get(c, ())
        ]
        return tuple(sorted([*bcs[c], *moving], key=lambda x: x.s))

    found: list[Violation] = []
    current = state
    held = dict(state.bcs)
    for t in sorted(tracked | sample_times):
        if t in tracked:
            for c in bcs:
                if (t * steps_of[c]).denominator == 1:  # else between two of its sub-steps
                    held[c] = held_at(c, t)
            last = t == 1
            current = with_shapes(
                problem,
                mech,
                dict(held),
                mans if last else _moving(mans, state, float(t)),
                clamped,
                current,
            )
        if t in sample_times:
            # the sample: every moving cable at exactly t, continued from its last tracked
            # sub-step, off the record (the path and the similarity caches stay as they were)
            look = {c: held_at(c, t) if c in motions_of else b for c, b in held.items()}
            sample = with_shapes(
                problem, mech, look, _moving(mans, state, float(t)), clamped, current, cache=False
            )
            found += [
                replace(
                    v,
                    message=f"{v.message} (at t={float(t):.2f} of the motion)",
                    values={**v.values, "t": float(t)},
                )
                for v in state_violations(problem, sample, step)
            ]
    n = max(grids.values(), default=1)
    return Outcome(current, tuple(found), n)


def _network_grids(
    mech: Mechanics, bcs: dict[str, list[BC]], motions: list[Motion]
) -> dict[int, int]:
    """Sub-steps of each interlink network (``Mechanics.network_of``) of the cables in
    ``bcs``: the most any of its ``motions`` needs (:func:`substeps_for`), 1 without one."""
    grids = {mech.network_of(c): 1 for c in bcs}
    for m in motions:
        k = mech.network_of(m.cable)
        grids[k] = max(grids[k], substeps_for(m.start, m.end))
    return grids


def _moving(
    end: dict[str, ManipulatorState], before: State, t: float
) -> dict[str, ManipulatorState]:
    """Manipulator states part-way (t in [0, 1]) from ``before`` to ``end``."""
    out = {}
    for m_id, ms in end.items():
        start = before.manipulators[m_id].pose
        out[m_id] = replace(ms, pose=interpolate_pose(start, ms.pose, t))
    return out


def substeps_for(start: Pose, end: Pose) -> int:
    """How many tracked sub-steps a BC motion from ``start`` to ``end`` needs."""
    dist = float(np.linalg.norm(end.position - start.position))
    angle = math.acos(float(np.clip(np.dot(start.tangent, end.tangent), -1.0, 1.0)))
    roll = abs(roll_change(start.roll, end.roll))
    steps = max(1, math.ceil(dist / STEP_LENGTH), math.ceil(max(angle, roll) / STEP_ANGLE))
    return min(steps, MAX_SUBSTEPS)


def roll_change(start: float, end: float) -> float:
    """The roll rotation from ``start`` to ``end`` [rad], wrapped to (−π, π]: a roll and the
    same roll plus 2π are one material frame, so the motion takes the short way round."""
    return math.pi - (math.pi - (end - start)) % (2 * math.pi)


def interpolate_pose(start: Pose, end: Pose, t: float) -> Pose:
    """The pose a fraction ``t`` ∈ [0, 1] along the straight line from ``start`` to ``end``:
    linear in position and roll, great-circle (slerp) in tangent."""
    if t <= 0.0:
        return start
    if t >= 1.0:
        return end
    position = (1 - t) * start.position + t * end.position
    a, b = start.tangent, end.tangent
    angle = math.acos(float(np.clip(np.dot(a, b), -1.0, 1.0)))
    axis = np.cross(a, b)
    if np.linalg.norm(axis) < 1e-9:
        if angle < 1e-9:
            return Pose(position, a, start.roll + t * roll_change(start.roll, end.roll))
        axis = np.cross(a, [0.0, 0.0, 1.0])
        if np.linalg.norm(axis) < 1e-9:
            axis = np.cross(a, [1.0, 0.0, 0.0])
    axis = axis / np.linalg.norm(axis)
    phi = t * angle
    # Rodrigues' rotation of a about axis (a is perpendicular to axis)
    tangent = math.cos(phi) * a + math.sin(phi) * np.cross(axis, a)
    return Pose(position, tangent, start.roll + t * roll_change(start.roll, end.roll))
