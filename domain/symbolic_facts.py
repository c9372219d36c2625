"""The geometric oracle of the symbolic domain, declared as PDDLStream-style streams.

Each stream maps symbolic inputs to one certified fact (a :class:`Certificate`), for example
``safe_pair(r1, r2)``: "aligning references r1 and r2 in one action set leaves every
interlink slack and every segment slack". A certificate is evaluated by replaying a short
representative action-set sequence with :func:`domain.actions.apply_set` from the initial
state and checking the final state with :func:`domain.checks.state_violations`; the
representative state of a certificate is the initial state plus the certificate's own
premises (other cables at rest). Evaluations are pure in their inputs, memoised and counted.

The planner sees only certified facts; the geometry knows nothing of the planner.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

from domain.actions import apply_set
from domain.checks import state_violations
from domain.model import Cable, Problem, ReferencePoint
from domain.plan import (
    ActionSet,
    ClampCable,
    GraspCable,
    ReleaseManipulator,
    RepositionManipulator,
)
from domain.shapes import BC, Mechanics
from domain.state import State, initial_state, with_shapes
from geometry import Pose

log = logging.getLogger(__name__)

STREAMS: dict[str, str] = {
    "reach_grip": "(m, g): manipulator m reaches grip g where it rests in the initial state",
    "reach_clamp": "(m, k): manipulator m reaches clamp k",
    "reach_lift": "(m, g): manipulator m reaches the lift pose of grip g",
    "safe": "(r): aligning r alone from rest leaves the system valid",
    "safe_pair": "(r1, r2): aligning r1 and r2 in one action set leaves the system valid",
    "safe_after": "(r, r0): aligning r once r0 is clamped leaves the system valid",
    "safe_lift": "(g): lifting grip g to its goal pose leaves the system valid",
    "safe_pair_after": "(r1, r2, r0): aligning r1 and r2 in one set once r0 is clamped is valid",
    "safe_beside": "(r, g): aligning r while grip g of a neighbour is at its lift pose is valid",
    "safe_lifting": "(r, g): aligning r while repositioning grip g of a neighbour in the same "
    "set to the reposition rule's target is valid",
    "safe_held": "(r, g, r0): aligning r while g is held at its target beside r0 is valid",
    "safe_release": "(g, r0): releasing g, held at its target beside r0, once the references "
    "flanking g are clamped is valid",
}
"""Stream name → what its certified fact states (the docs and the PDDL comments use this)."""

GEOMETRIC = frozenset(
    {
        "safe",
        "safe_pair",
        "safe_after",
        "safe_pair_after",
        "safe_lift",
        "safe_beside",
        "safe_lifting",
        "safe_held",
        "safe_release",
    }
)
"""Streams that need shape solves (the others are cheap reach checks)."""


RepositionRule = Callable[[Mechanics, State, tuple[ActionSet, ActionSet], str], Pose | None]
"""How a step picks a reposition target: (shape oracle, the state before the step, its grasp
set and its move set, the manipulator that lifts its grip during the move set) → the target
pose of that manipulator, or None when the rule finds none. The planners supply one (the
paper's control law, Algorithm 5); without it the target is the grip's lift pose."""


@dataclass(frozen=True, slots=True, order=True)
class Certificate:
    """A fact of stream ``stream`` on the problem ids ``args`` (e.g. ``safe_pair(c1r1, c2r1)``)."""

    stream: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.stream}({', '.join(self.args)})"


@dataclass(frozen=True, slots=True)
class Verdict:
    """The oracle's answer: ``holds``, and when it does not, the first reason why."""

    holds: bool
    reason: str = ""


def near_grips(problem: Problem, cable: Cable, ref: ReferencePoint) -> tuple[str, ...]:
    """Ids of the grips of ``cable`` that may clamp ``ref`` (|s_g − s_r| ≤ grip_to_reference).

    A grip that coincides with the reference is the only one kept: once the reference is
    clamped such a grip is fixed by the clamp, and making it the only clamping grip lets the
    symbolic domain forbid grasping it again without conditional effects.
    """
    tol = problem.tolerances.grip_to_reference + 1e-12
    near = [g for g in cable.grip_points if abs(g.s - ref.s) <= tol]
    at = [g for g in near if abs(g.s - ref.s) < 1e-9]
    return tuple(g.id for g in (at[:1] if at else near))


def graspable_grips(cable: Cable) -> tuple[str, ...]:
    """Ids of the grips of ``cable`` that no support fixes (the others can never be grasped)."""
    return tuple(
        g.id for g in cable.grip_points if all(abs(sp.s - g.s) >= 1e-9 for sp in cable.supports)
    )


def flank_refs(problem: Problem, cable: Cable, grip_id: str) -> tuple[str, str] | None:
    """The goal references of ``cable`` nearest to grip ``grip_id`` on its left and right
    without a support in between (once both are clamped, releasing the grip moves only the
    cable between them): (left, right), one of them twice when the other side has none, or
    None when neither side has one."""
    s_g = cable.grip(grip_id).s
    goal = {g.reference for g in problem.goal if g.cable == cable.id}
    fixed = [sp.s for sp in cable.supports]
    lo = max((s for s in fixed if s < s_g), default=-1.0)
    hi = min((s for s in fixed if s > s_g), default=cable.length + 1.0)
    refs = [r for r in cable.reference_points if r.id in goal and lo < r.s < hi]
    left = max((r for r in refs if r.s < s_g), key=lambda r: r.s, default=None)
    right = min((r for r in refs if r.s > s_g), key=lambda r: r.s, default=None)
    if left is None and right is None:
        return None
    a = left if left is not None else right
    b = right if right is not None else left
    assert a is not None and b is not None
    return a.id, b.id


def neighbours(problem: Problem, cable_id: str) -> tuple[str, ...]:
    """Ids of the other cables that share an interlink with ``cable_id``, in problem order."""
    linked = {e.cable for link in problem.interlinks_of(cable_id) for e in link.ends}
    return tuple(c.id for c in problem.cables if c.id in linked and c.id != cable_id)


@dataclass
class GeometricOracle:
    """Evaluates certificates for one problem; memoised on the certificate, counted.

    Mutable on purpose (it is the cache of a planning run), like :class:`Mechanics`.
    ``calls`` counts evaluations, ``hits`` answers served from the memo; ``mech`` holds the
    shape solver's own counters. ``reposition`` is the :data:`RepositionRule` of
    ``safe_lifting`` (default: the lift pose).
    """

    problem: Problem
    reposition: RepositionRule | None = None
    mech: Mechanics = field(init=False)
    calls: int = 0
    hits: int = 0
    _memo: dict[Certificate, Verdict] = field(default_factory=dict)
    _states: dict[tuple[str, ...], State | str] = field(default_factory=dict)
    _lift: dict[str, Pose | None] = field(default_factory=dict)
    _lifting: dict[tuple[str, str], Pose | None] = field(default_factory=dict)
    _initial: State | None = None

    def __post_init__(self) -> None:
        self.mech = Mechanics(self.problem)

    @property
    def initial(self) -> State:
        """The solved initial state (solved once)."""
        if self._initial is None:
            self._initial = initial_state(self.problem, self.mech)
        return self._initial

    def certify(self, cert: Certificate) -> Verdict:
        """The verdict on ``cert``; never raises for a known stream (failures are verdicts).

        Raises KeyError for an unknown stream name (a programming error, not bad input).
        """
        if cert.stream not in STREAMS:
            raise KeyError(cert.stream)
        hit = self._memo.get(cert)
        if hit is not None:
            self.hits += 1
            return hit
        self.calls += 1
        verdict = self._evaluate(cert)
        log.debug("oracle %s: %s %s", cert, verdict.holds, verdict.reason)
        self._memo[cert] = verdict
        return verdict

    def lift_pose(self, grip_id: str) -> Pose | None:
        """The reposition target of a lift of ``grip_id``: the pose of its cable at the grip
        in the cable's goal configuration (every goal reference of the cable clamped), or None
        when that configuration has a taut or unsolved piece."""
        if grip_id not in self._lift:
            self._lift[grip_id] = self._goal_pose(grip_id)
        return self._lift[grip_id]

    def lifting_pose(self, ref_id: str, grip_id: str) -> Pose | None:
        """The reposition target of ``grip_id`` in the set that aligns ``ref_id`` (the target
        ``safe_lifting(ref_id, grip_id)`` was judged with), or None when there is none."""
        self._replay((("lifting", ref_id, grip_id),))
        return self._lifting.get((ref_id, grip_id))

    def _goal_pose(self, grip_id: str) -> Pose | None:
        cable = self._cable_of_grip(grip_id)
        goal_refs = {g.reference for g in self.problem.goal if g.cable == cable.id}
        bcs = list(self.initial.bcs[cable.id])
        for r in cable.reference_points:
            if r.id in goal_refs:
                bcs.append(BC(r.s, self.problem.clamp(r.clamp).pose, "clamp", r.clamp))
        bcs.sort(key=lambda b: b.s)
        all_bcs = {**self.initial.bcs, cable.id: tuple(bcs)}
        state = with_shapes(
            self.problem, self.mech, all_bcs, self.initial.manipulators, {}, self.initial
        )
        if any(p.taut for p in state.shapes[cable.id].pieces):
            return None
        return state.shapes[cable.id].pose(cable.grip(grip_id).s)

    def _cable_of_grip(self, grip_id: str) -> Cable:
        for c in self.problem.cables:
            if any(g.id == grip_id for g in c.grip_points):
                return c
        raise KeyError(grip_id)

    def _evaluate(self, cert: Certificate) -> Verdict:
        a = cert.args
        if cert.stream == "reach_grip":
            cable = self._cable_of_grip(a[1])
            pos = self.initial.shapes[cable.id].point(cable.grip(a[1]).s)
            ok = self.problem.manipulator(a[0]).can_reach(pos)
            return Verdict(ok, "" if ok else f"{a[1]} is out of reach of {a[0]}")
        if cert.stream == "reach_clamp":
            ok = self.problem.manipulator(a[0]).can_reach(self.problem.clamp(a[1]).pose.position)
            return Verdict(ok, "" if ok else f"{a[1]} is out of reach of {a[0]}")
        if cert.stream == "reach_lift":
            pose = self.lift_pose(a[1])
            ok = pose is not None and self.problem.manipulator(a[0]).can_reach(pose.position)
            return Verdict(ok, "" if ok else f"the lift pose of {a[1]} is out of reach of {a[0]}")
        if cert.stream == "safe":
            return self._final(("align", a[0]))
        if cert.stream == "safe_pair":
            return self._final(("pair", *sorted(a)))
        if cert.stream == "safe_after":
            return self._final(("align", a[1]), ("align", a[0]))
        if cert.stream == "safe_pair_after":
            return self._final(("align", a[2]), ("pair", *sorted(a[:2])))
        if cert.stream == "safe_lift":
            return self._final(("reposition", a[0]))
        if cert.stream == "safe_lifting":
            return self._final(("lifting", a[0], a[1]))
        if cert.stream == "safe_held":
            return self._final(("lifting", a[2], a[1]), ("align", a[0]))
        if cert.stream == "safe_release":
            flanks = flank_refs(self.problem, self._cable_of_grip(a[0]), a[0])
            if flanks is None:
                return Verdict(False, f"no reference flanks {a[0]}")
            aligned = tuple(("align", r) for r in dict.fromkeys(flanks))
            return self._final(("lifting", a[1], a[0]), *aligned, ("release", a[0]))
        return self._final(("beside", a[0], a[1]))

    def _final(self, *path: tuple[str, ...]) -> Verdict:
        """Replay the representative ``path`` from the initial state; judge its last state."""
        state = self._replay(tuple(path))
        if isinstance(state, str):
            return Verdict(False, state)
        bad = state_violations(self.problem, state)
        return Verdict(not bad, str(bad[0].message) if bad else "")

    def _replay(self, path: tuple[tuple[str, ...], ...]) -> State | str:
        """The state after the representative macro steps ``path``, or why it cannot be had."""
        key = tuple("/".join(step) for step in path)
        if key in self._states:
            return self._states[key]
        if not path:
            return self.initial
        before = self._replay(path[:-1])
        result: State | str
        if isinstance(before, str):
            result = before
        else:
            sets = self._sets(before, path[-1])
            result = sets if isinstance(sets, str) else self._apply(before, sets)
        self._states[key] = result
        return result

    def _apply(self, state: State, sets: tuple[ActionSet, ...]) -> State | str:
        for actions in sets:
            out = apply_set(self.problem, self.mech, state, actions)
            if out.state is None:
                return out.violations[0].message if out.violations else "precondition failed"
            state = out.state
        return state

    def _sets(self, state: State, step: tuple[str, ...]) -> tuple[ActionSet, ...] | str:
        """The representative action sets of one macro step in ``state``, or why none."""
        kind, *ids = step
        if kind == "release":
            holders = [
                m for m, ms in state.manipulators.items() if ms.holding and ms.holding[1] == ids[0]
            ]
            if not holders:
                return f"nobody holds {ids[0]}"
            return ((ReleaseManipulator(holders[0]),),)
        lifts = kind in ("beside", "lifting")
        refs = [i for i in ids if kind != "reposition" and not (lifts and i == ids[1])]
        grips = [ids[0]] if kind == "reposition" else [ids[1]] if lifts else []
        free = [m for m in state.free_manipulators()]
        if len(free) < len(refs) + len(grips):
            return f"{kind} needs {len(refs) + len(grips)} free manipulators"
        grasps: list[GraspCable] = []
        second: list[ClampCable | RepositionManipulator] = []
        for ref_id in refs:
            cable, ref = self.problem.reference_owner(ref_id)
            choice = self._pick(state, free, cable, near_grips(self.problem, cable, ref), ref)
            if choice is None:
                return f"no free manipulator can align {ref_id}"
            m, g = choice
            free.remove(m)
            grasps.append(GraspCable(m, cable.id, g))
            second.append(ClampCable(m, cable.id, ref.clamp))
        for grip_id in grips:
            cable = self._cable_of_grip(grip_id)
            pose = self.lift_pose(grip_id)
            if pose is None and kind != "lifting":
                return f"{cable.id} has no valid goal configuration to lift {grip_id} towards"
            choice = self._pick(state, free, cable, (grip_id,), None, pose)
            if choice is None:
                return f"no free manipulator can lift {grip_id}"
            free.remove(choice[0])
            grasps.append(GraspCable(choice[0], cable.id, grip_id))
            if kind == "lifting":
                pose = self._lifting_target(state, (tuple(grasps), tuple(second)), choice[0])
                self._lifting[(ids[0], grip_id)] = pose
                if pose is None:
                    return f"the reposition rule finds no target for {grip_id} beside {ids[0]}"
            assert pose is not None
            second.append(RepositionManipulator(choice[0], pose))
        return (tuple(grasps), tuple(second))

    def _lifting_target(
        self, state: State, step: tuple[ActionSet, ActionSet], manipulator: str
    ) -> Pose | None:
        if self.reposition is None:
            held = next(a for a in step[0] if a.manipulator == manipulator)
            assert isinstance(held, GraspCable)
            return self.lift_pose(held.grip)
        return self.reposition(self.mech, state, step, manipulator)

    def _pick(
        self,
        state: State,
        free: list[str],
        cable: Cable,
        grips: tuple[str, ...],
        ref: ReferencePoint | None,
        target: Pose | None = None,
    ) -> tuple[str, str] | None:
        """A free manipulator and a grip of ``grips`` it reaches, with its target, or None."""
        goal = target if ref is None else self.problem.clamp(ref.clamp).pose
        for m_id in free:
            man = self.problem.manipulator(m_id)
            if goal is not None and not man.can_reach(goal.position):
                continue
            for g in grips:
                if state.holder_of(cable.id, g) is None and man.can_reach(
                    state.shapes[cable.id].point(cable.grip(g).s)
                ):
                    return m_id, g
        return None
