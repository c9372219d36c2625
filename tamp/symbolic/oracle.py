"""The geometric oracle of the symbolic planners: one function per stream of
:data:`domain.symbolic.streams.STREAMS`, evaluated by replaying representative macro steps.

A certificate is evaluated by replaying a short representative action-set sequence with
:func:`domain.actions.apply_set` from the initial state and checking the final state with
:func:`domain.checks.state_violations`; the representative state of a certificate is the
initial state plus the certificate's own premises (other cables at rest). The oracle makes
planning choices (which free manipulator aligns a reference or lifts a grip, the lift pose,
the reposition target and the reference chains, through the planner's rules), so it belongs
to the planner, not to the domain. Evaluations are pure in their inputs, memoised on them
and counted; every memo is filled only by the function it memoises, and what a replay finds
(the state, a lifting step's target) is its return value (:class:`Replayed`).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

from domain.actions import apply_set
from domain.checks import state_violations
from domain.model import Cable, Problem, ReferencePoint
from domain.plan import ActionSet, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.shapes import BC, BCKind, Mechanics
from domain.state import State, initial_state, with_shapes
from domain.symbolic.streams import Certificate
from domain.symbolic.topology import flank_refs, near_grips, neighbours
from geometry import Pose

log = logging.getLogger(__name__)

RepositionRule = Callable[[Mechanics, State, tuple[ActionSet, ActionSet], str], Pose | None]
"""How a step picks a reposition target: (shape oracle, the state before the step, its grasp
set and its move set, the manipulator that lifts its grip during the move set) → the target
pose of that manipulator, or None when the rule finds none. The planners supply one (the
paper's control law, Algorithm 5); without it the target is the grip's lift pose."""

ListRule = Callable[[Mechanics, State, tuple[ActionSet, ActionSet], str], tuple[str, ...] | None]
"""Which references to align while a grip is held at its target: (shape oracle, the state
before the lifting step, its grasp set and its move set, the lifting manipulator) → reference
ids (the paper's Algorithm 4 list), or None. Without it there are no reference chains."""

MacroStep = tuple[str, ...]
"""A representative macro step: ``("align", r)``, ``("pair", r1, r2)``, ``("reposition", g)``,
``("beside", r, g)``, ``("lifting", r, g)`` or ``("release", g)``."""


@dataclass(frozen=True, slots=True)
class Verdict:
    """The oracle's answer: ``holds``, and when it does not, the first reason why."""

    holds: bool
    reason: str = ""


@dataclass(frozen=True, slots=True)
class LiftingStep:
    """The action sets of a lifting step (``("lifting", r, g)``): the state ``before`` it, its
    grasp and move ``sets``, the ``manipulator`` that lifts g and its ``target`` (None when
    the reposition rule finds none)."""

    before: State
    sets: tuple[ActionSet, ActionSet]
    manipulator: str
    target: Pose | None


@dataclass(frozen=True, slots=True)
class Replayed:
    """What replaying a path gives: the ``state`` after it, or None and the ``reason`` why it
    cannot be had; ``lifting`` the last step's :class:`LiftingStep` when it is one."""

    state: State | None
    reason: str = ""
    lifting: LiftingStep | None = None


def _reach(ok: bool, what: str, who: str) -> Verdict:
    return Verdict(ok, "" if ok else f"{what} is out of reach of {who}")


def _reach_grip(o: GeometricOracle, a: tuple[str, ...]) -> Verdict:
    cable = o.problem.grip_owner(a[1])[0]
    pos = o.initial.shapes[cable.id].point(cable.grip(a[1]).s)
    return _reach(o.problem.manipulator(a[0]).can_reach(pos), a[1], a[0])


def _reach_clamp(o: GeometricOracle, a: tuple[str, ...]) -> Verdict:
    reach = o.problem.manipulator(a[0]).can_reach(o.problem.clamp(a[1]).pose.position)
    return _reach(reach, a[1], a[0])


def _reach_lift(o: GeometricOracle, a: tuple[str, ...]) -> Verdict:
    pose = o.lift_pose(a[1])
    ok = pose is not None and o.problem.manipulator(a[0]).can_reach(pose.position)
    return _reach(ok, f"the lift pose of {a[1]}", a[0])


def _safe_release(o: GeometricOracle, a: tuple[str, ...]) -> Verdict:
    flanks = flank_refs(o.problem, o.problem.grip_owner(a[0])[0], a[0])
    if flanks is None:
        return Verdict(False, f"no reference flanks {a[0]}")
    aligned = tuple(("align", r) for r in dict.fromkeys(flanks))
    return o.final(("lifting", a[1], a[0]), *aligned, ("release", a[0]))


def _safe_chain(o: GeometricOracle, a: tuple[str, ...]) -> Verdict:
    """``safe_next(g, r0, r)`` and ``safe_done(g, r0)``: the step of g's chain after r0."""
    seq = o.chain_index(a[0]).get((a[1], a[2] if len(a) > 2 else ""))
    if seq is None:
        return Verdict(False, f"no reference chain of {a[0]} has {', '.join(a[1:])}")
    path = (("lifting", seq[0], a[0]), *(("align", r) for r in seq[1:]))
    return o.final(*path, ("align", a[2]) if len(a) > 2 else ("release", a[0]))


STREAM_FUNCTIONS: dict[str, Callable[[GeometricOracle, tuple[str, ...]], Verdict]] = {
    "reach_grip": _reach_grip,
    "reach_clamp": _reach_clamp,
    "reach_lift": _reach_lift,
    "safe": lambda o, a: o.final(("align", a[0])),
    "safe_pair": lambda o, a: o.final(("pair", *sorted(a))),
    "safe_after": lambda o, a: o.final(("align", a[1]), ("align", a[0])),
    "safe_pair_after": lambda o, a: o.final(("align", a[2]), ("pair", *sorted(a[:2]))),
    "safe_lift": lambda o, a: o.final(("reposition", a[0])),
    "safe_beside": lambda o, a: o.final(("beside", a[0], a[1])),
    "safe_lifting": lambda o, a: o.final(("lifting", a[0], a[1])),
    "safe_held": lambda o, a: o.final(("lifting", a[2], a[1]), ("align", a[0])),
    "safe_release": _safe_release,
    "safe_next": _safe_chain,
    "safe_done": _safe_chain,
}
"""Stream name → its evaluation (oracle, inputs) → the :class:`Verdict` on the certified fact
(what each fact states: :data:`domain.symbolic.streams.STREAMS`). The geometric streams
replay their representative path from the initial state and judge its last state."""


@dataclass
class GeometricOracle:
    """Evaluates certificates for one problem; memoised on the certificate, counted.

    Mutable on purpose (it holds the memos of a planning run), like :class:`Mechanics`.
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
    _verdicts: dict[Certificate, Verdict] = field(default_factory=dict)
    _replays: dict[tuple[MacroStep, ...], Replayed] = field(default_factory=dict)
    _lift_poses: dict[str, Pose | None] = field(default_factory=dict)
    _chains: dict[str, dict[tuple[str, str], tuple[str, ...]]] = field(default_factory=dict)
    _initial: State | None = None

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
        evaluate = STREAM_FUNCTIONS[cert.stream]
        hit = self._verdicts.get(cert)
        if hit is not None:
            self.hits += 1
            return hit
        self.calls += 1
        verdict = evaluate(self, cert.args)
        log.debug("oracle %s: %s %s", cert, verdict.holds, verdict.reason)
        self._verdicts[cert] = verdict
        return verdict

    def lift_pose(self, grip_id: str) -> Pose | None:
        """The reposition target of a lift of ``grip_id``: the pose of its cable at the grip
        in the cable's goal configuration (every goal reference of the cable clamped), or None
        when that configuration has a taut or unsolved piece."""
        if grip_id not in self._lift_poses:
            self._lift_poses[grip_id] = self._goal_pose(grip_id)
        return self._lift_poses[grip_id]

    def lifting_pose(self, ref_id: str, grip_id: str) -> Pose | None:
        """The reposition target of ``grip_id`` in the set that aligns ``ref_id`` (the target
        ``safe_lifting(ref_id, grip_id)`` was judged with), or None when there is none."""
        lifting = self.replay((("lifting", ref_id, grip_id),)).lifting
        return None if lifting is None else lifting.target

    def chain(self, ref_id: str, grip_id: str) -> tuple[str, ...]:
        """The reference chain of the lifting step that aligns ``ref_id`` while ``grip_id`` is
        repositioned: the references of the :data:`ListRule`'s list, in the order that lets
        each be aligned once the earlier ones are clamped (a reference that fails goes to the
        end; one failing again with no success in between ends the chain, as in Algorithm 1).
        Empty when there is no rule, the lifting step is invalid or the list is empty."""
        lifting: tuple[MacroStep, ...] = (("lifting", ref_id, grip_id),)
        step = self.replay(lifting).lifting
        if self.ref_list is None or step is None or not self.final(*lifting).holds:
            return ()
        queue = list(self.ref_list(self.mech, step.before, step.sets, step.manipulator) or ())
        path, done, failed = lifting, [], set[str]()
        while queue and queue[0] not in failed and not self.stopped():
            r = queue.pop(0)
            if self.final(*path, ("align", r)).holds:
                path, failed = (*path, ("align", r)), set()
                done.append(r)
            else:
                failed.add(r)
                queue.append(r)
        return tuple(done)

    def chain_certificates(self, grip_id: str) -> tuple[Certificate, ...]:
        """The candidate ``safe_next`` / ``safe_done`` facts of the chains of ``grip_id``, one
        chain per reference of a neighbouring cable that may be aligned while lifting it."""
        index = self.chain_index(grip_id)
        out = [Certificate("safe_next", (grip_id, *key)) for key in index if key[1]]
        out += [Certificate("safe_done", (grip_id, key[0])) for key in index if not key[1]]
        return tuple(sorted(out))

    def chain_index(self, grip_id: str) -> dict[tuple[str, str], tuple[str, ...]]:
        """(previous reference, next reference) → the chain's references up to the previous
        one, led by the lifting reference; (last reference, '') → the whole chain. A pair met
        in two chains keeps the first (by lifting reference id), so a fact has one meaning.
        Partial (and not memoised) once the oracle is stopped."""
        if grip_id in self._chains:
            return self._chains[grip_id]
        cable = self.problem.grip_owner(grip_id)[0]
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
        if not self.stopped():
            self._chains[grip_id] = index
        return index

    def final(self, *path: MacroStep) -> Verdict:
        """Replay the representative ``path`` from the initial state; judge its last state."""
        replayed = self.replay(tuple(path))
        if replayed.state is None:
            return Verdict(False, replayed.reason)
        bad = state_violations(self.problem, replayed.state)
        return Verdict(not bad, str(bad[0].message) if bad else "")

    def replay(self, path: tuple[MacroStep, ...]) -> Replayed:
        """What the representative macro steps ``path`` lead to from the initial state
        (memoised on the path)."""
        if path in self._replays:
            return self._replays[path]
        if not path:
            return Replayed(self.initial)
        before = self.replay(path[:-1])
        if before.state is None:
            result = Replayed(None, before.reason)
        else:
            sets = self._sets(before.state, path[-1])
            if isinstance(sets, str):
                result = Replayed(None, sets)
            else:
                after = self._apply(before.state, sets[0])
                if isinstance(after, str):
                    result = Replayed(None, after, sets[1])
                else:
                    result = Replayed(after, "", sets[1])
        self._replays[path] = result
        return result

    def _goal_pose(self, grip_id: str) -> Pose | None:
        cable = self.problem.grip_owner(grip_id)[0]
        goal_refs = {g.reference for g in self.problem.goal if g.cable == cable.id}
        bcs = list(self.initial.bcs[cable.id])
        for r in cable.reference_points:
            if r.id in goal_refs:
                bcs.append(BC(r.s, self.problem.clamp(r.clamp).pose, BCKind.CLAMP, r.clamp))
        bcs.sort(key=lambda b: b.s)
        all_bcs = {**self.initial.bcs, cable.id: tuple(bcs)}
        state = with_shapes(
            self.problem, self.mech, all_bcs, self.initial.manipulators, {}, self.initial
        )
        if any(p.taut for p in state.shapes[cable.id].pieces):
            return None
        return state.shapes[cable.id].pose(cable.grip(grip_id).s)

    def _apply(self, state: State, sets: tuple[ActionSet, ...]) -> State | str:
        for actions in sets:
            out = apply_set(self.problem, self.mech, state, actions)
            if out.state is None:
                return out.violations[0].message if out.violations else "precondition failed"
            state = out.state
        return state

    def _sets(
        self, state: State, step: MacroStep
    ) -> tuple[tuple[ActionSet, ...], LiftingStep | None] | str:
        """The representative action sets of one macro step in ``state`` (with the lifting
        step when it is one), or why there are none."""
        kind, *ids = step
        if kind == "release":
            holder = state.holder_of(self.problem.grip_owner(ids[0])[0].id, ids[0])
            if holder is None:
                return f"nobody holds {ids[0]}"
            return ((ReleaseManipulator(holder),),), None
        lifts = kind in ("beside", "lifting")
        refs = [i for i in ids if kind != "reposition" and not (lifts and i == ids[1])]
        grips = [ids[0]] if kind == "reposition" else [ids[1]] if lifts else []
        free = list(state.free_manipulators())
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
        lifting = None
        for grip_id in grips:
            cable = self.problem.grip_owner(grip_id)[0]
            pose = self.lift_pose(grip_id)
            if pose is None and kind != "lifting":
                return f"{cable.id} has no valid goal configuration to lift {grip_id} towards"
            choice = self._pick(state, free, cable, (grip_id,), None, pose)
            if choice is None:
                return f"no free manipulator can lift {grip_id}"
            free.remove(choice[0])
            grasps.append(GraspCable(choice[0], cable.id, grip_id))
            if kind == "lifting":
                sets = (tuple(grasps), tuple(second))
                pose = self._lifting_target(state, sets, choice[0])
                lifting = LiftingStep(state, sets, choice[0], pose)
                if pose is None:
                    return f"the reposition rule finds no target for {grip_id} beside {ids[0]}"
            assert pose is not None
            second.append(RepositionManipulator(choice[0], pose))
        return (tuple(grasps), tuple(second)), lifting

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
