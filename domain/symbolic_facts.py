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
from domain.symbolic_topology import flank_refs, near_grips, neighbours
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
    "safe_next": "(g, r0, r): aligning r right after r0 in the reference chain of g, held at "
    "its target, with every earlier step of the chain clamped, is valid",
    "safe_done": "(g, r): releasing g once its reference chain up to r is clamped is valid",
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
        "safe_next",
        "safe_done",
    }
)
"""Streams that need shape solves (the others are cheap reach checks)."""


RepositionRule = Callable[[Mechanics, State, tuple[ActionSet, ActionSet], str], Pose | None]
"""How a step picks a reposition target: (shape oracle, the state before the step, its grasp
set and its move set, the manipulator that lifts its grip during the move set) → the target
pose of that manipulator, or None when the rule finds none. The planners supply one (the
paper's control law, Algorithm 5); without it the target is the grip's lift pose."""

ListRule = Callable[[Mechanics, State, tuple[ActionSet, ActionSet], str], tuple[str, ...] | None]
"""Which references to align while a grip is held at its target: (shape oracle, the state
before the lifting step, its grasp set and its move set, the lifting manipulator) → reference
ids (the paper's Algorithm 4 list), or None. Without it there are no reference chains."""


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


@dataclass
class GeometricOracle:
    """Evaluates certificates for one problem; memoised on the certificate, counted.

    Mutable on purpose (it is the cache of a planning run), like :class:`Mechanics`.
    ``calls`` counts evaluations, ``hits`` answers served from the memo; ``mech`` holds the
    shape solver's own counters. ``reposition`` is the :data:`RepositionRule` of
    ``safe_lifting`` (default: the lift pose); ``ref_list`` the :data:`ListRule` of the
    reference chains (default: none). Once ``stop()`` (e.g. a deadline) is true, chains end
    early and are not memoised: the run's answers are incomplete and it must end.
    """

    problem: Problem
    reposition: RepositionRule | None = None
    ref_list: ListRule | None = None
    stop: Callable[[], bool] | None = None
    mech: Mechanics = field(init=False)
    calls: int = 0
    hits: int = 0
    _memo: dict[Certificate, Verdict] = field(default_factory=dict)
    _states: dict[tuple[str, ...], State | str] = field(default_factory=dict)
    _lift: dict[str, Pose | None] = field(default_factory=dict)
    _lifting: dict[tuple[str, str], Pose | None] = field(default_factory=dict)
    _initial: State | None = None
    _steps: dict[tuple[str, str], tuple[State, tuple[ActionSet, ActionSet], str]] = field(
        default_factory=dict
    )
    _chains: dict[str, dict[tuple[str, str], tuple[str, ...]]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.mech = Mechanics(self.problem)

    def stopped(self) -> bool:
        """True once ``stop()`` is (the answers of long computations are then partial)."""
        return self.stop is not None and self.stop()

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

    def chain(self, ref_id: str, grip_id: str) -> tuple[str, ...]:
        """The reference chain of the lifting step that aligns ``ref_id`` while ``grip_id`` is
        repositioned: the references of the :data:`ListRule`'s list, in the order that lets
        each be aligned once the earlier ones are clamped (a reference that fails goes to the
        end; one failing again with no success in between ends the chain, as in Algorithm 1).
        Empty when there is no rule, the lifting step is invalid or the list is empty."""
        lifting: tuple[tuple[str, ...], ...] = (("lifting", ref_id, grip_id),)
        if self.ref_list is None or not self._final(*lifting).holds:
            return ()
        before, step, manipulator = self._steps[(ref_id, grip_id)]
        queue = list(self.ref_list(self.mech, before, step, manipulator) or ())
        path, done, failed = lifting, [], set[str]()
        while queue and queue[0] not in failed and not self.stopped():
            r = queue.pop(0)
            if self._final(*path, ("align", r)).holds:
                path, failed = (*path, ("align", r)), set()
                done.append(r)
            else:
                failed.add(r)
                queue.append(r)
        return tuple(done)

    def chain_certificates(self, grip_id: str) -> tuple[Certificate, ...]:
        """The candidate ``safe_next`` / ``safe_done`` facts of the chains of ``grip_id``, one
        chain per reference of a neighbouring cable that may be aligned while lifting it."""
        index = self._chain_index(grip_id)
        out = [Certificate("safe_next", (grip_id, *key)) for key in index if key[1]]
        out += [Certificate("safe_done", (grip_id, key[0])) for key in index if not key[1]]
        return tuple(sorted(out))

    def _chain_index(self, grip_id: str) -> dict[tuple[str, str], tuple[str, ...]]:
        """(previous reference, next reference) → the chain's references up to the previous
        one, led by the lifting reference; (last reference, '') → the whole chain. A pair met
        in two chains keeps the first (by lifting reference id), so a fact has one meaning."""
        if grip_id not in self._chains:
            cable = self._cable_of_grip(grip_id)
            index: dict[tuple[str, str], tuple[str, ...]] = {}
            lifting_refs = sorted(
                r.id
                for d in neighbours(self.problem, cable.id)
                for r in self.problem.cable(d).reference_points
            )
            for r0 in lifting_refs:
                if self.stopped():
                    return index
                seq = (r0, *self.chain(r0, grip_id))
                if len(seq) > 1:
                    for i in range(1, len(seq)):
                        index.setdefault((seq[i - 1], seq[i]), seq[:i])
                    index.setdefault((seq[-1], ""), seq)
            if self.stopped():
                return index
            self._chains[grip_id] = index
        return self._chains[grip_id]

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
        return self.problem.grip_owner(grip_id)[0]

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
        if cert.stream in ("safe_next", "safe_done"):
            key = (a[1], a[2] if len(a) > 2 else "")
            seq = self._chain_index(a[0]).get(key)
            if seq is None:
                return Verdict(False, f"no reference chain of {a[0]} has {', '.join(a[1:])}")
            path = (("lifting", seq[0], a[0]), *(("align", r) for r in seq[1:]))
            return self._final(*path, ("align", a[2]) if len(a) > 2 else ("release", a[0]))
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
            holder = state.holder_of(self._cable_of_grip(ids[0]).id, ids[0])
            if holder is None:
                return f"nobody holds {ids[0]}"
            return ((ReleaseManipulator(holder),),)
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
                self._steps[(ids[0], grip_id)] = (state, (tuple(grasps), tuple(second)), choice[0])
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
