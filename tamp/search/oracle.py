"""The geometric oracle of the search: judges a candidate action set exactly as the
validator replays it (``preconditions`` + ``apply_set`` + ``state_violations``, with the
motion checked at the validator's ``motion_samples``), with one memoised, warm-started
:class:`domain.shapes.Mechanics` per search.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from domain.actions import apply_set
from domain.checks import Violation, ViolationKind, state_violations
from domain.model import Problem
from domain.plan import ActionSet, ClampCable, GraspCable, RepositionManipulator
from domain.shapes import Mechanics
from domain.state import State
from domain.validate import MOTION_SAMPLES
from tamp.search.conflicts import ConflictMemo, boundary_motion

if TYPE_CHECKING:
    from domain.model import Uncertainty
    from tamp.robust.corners import CornerJudge


@dataclass(frozen=True, slots=True)
class Judgement:
    """The oracle's verdict on one set: ``state`` is the state reached when every rule holds,
    else None and ``violations`` say why; ``reached`` is the state the set reached even when
    it breaks a geometric rule (None if a precondition failed), for the repair samplers;
    ``remembered`` marks a rejection the conflict memo gave without solving."""

    state: State | None
    violations: tuple[Violation, ...] = ()
    reached: State | None = None
    remembered: bool = False

    @property
    def ok(self) -> bool:
        return self.state is not None


def action_key(actions: ActionSet) -> tuple[object, ...]:
    """A hashable identity of an action set (poses by their exact numbers)."""
    out: list[object] = []
    for a in sorted(actions, key=lambda x: x.manipulator):
        if isinstance(a, RepositionManipulator):
            p = a.pose
            out.append(
                (
                    "reposition",
                    a.manipulator,
                    *map(float, p.position),
                    *map(float, p.tangent),
                    p.roll,
                )
            )
        elif isinstance(a, GraspCable):
            out.append(("grasp", a.manipulator, a.grip))
        elif isinstance(a, ClampCable):
            out.append(("clamp", a.manipulator, a.clamp))
        else:
            out.append(("release", a.manipulator))
    return tuple(out)


@dataclass
class Oracle:
    """Judges action sets for one search and counts what it did.

    Mutable on purpose (the search's cache). ``calls``: sets judged; ``memo_hits``: sets
    answered from the memo (same node, same set); ``pruned``: rejections by violation kind;
    ``blocking``: rejections by (kind, id) — the interlinks, cables and manipulators that
    broke, which the no-plan reason reports. ``conflicts``: the failures seen, by cause
    (:mod:`tamp.search.conflicts`); a set that repeats one is rejected without solving.
    ``robust``: an uncertainty whose corners every set must hold at too
    (:class:`tamp.robust.corners.CornerJudge`, in ``corners``); None judges nominally.
    """

    problem: Problem
    mech: Mechanics
    motion_samples: int = MOTION_SAMPLES
    calls: int = 0
    memo_hits: int = 0
    pruned: Counter[str] = field(default_factory=Counter)
    blocking: Counter[tuple[str, str]] = field(default_factory=Counter)
    conflicts: ConflictMemo = field(init=False)
    robust: Uncertainty | None = None
    corners: CornerJudge | None = field(init=False, default=None)
    _memo: dict[tuple[int, tuple[object, ...]], Judgement] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.conflicts = ConflictMemo(self.problem)
        if self.robust is not None:
            from tamp.robust.corners import CornerJudge

            self.corners = CornerJudge(self.problem, self.robust, self.motion_samples)

    def judge(self, node_id: int, state: State, actions: ActionSet, step: int) -> Judgement:
        """The verdict on ``actions`` applied to ``state`` (the state of node ``node_id``)
        as set number ``step``. Never raises on geometry: failures are in the verdict."""
        key = (node_id, action_key(actions))
        hit = self._memo.get(key)
        if hit is not None:
            self.memo_hits += 1
            return hit
        motion = boundary_motion(self.problem, state, actions)
        known = self.conflicts.recall(state, motion)
        if known is not None:
            verdict = Judgement(None, (known,), None, remembered=True)
            self._count(verdict.violations)
            self._memo[key] = verdict
            return verdict
        self.calls += 1
        out = apply_set(self.problem, self.mech, state, actions, step, self.motion_samples)
        if out.state is None:
            verdict = Judgement(None, out.violations, None)
        else:
            broken = list(out.violations) + state_violations(self.problem, out.state, step)
            verdict = Judgement(None if broken else out.state, tuple(broken), out.state)
            self.conflicts.learn(state, motion, tuple(broken))
            if verdict.ok and self.corners is not None:
                at_corners = self.corners.judge(state, out.state, actions, step)
                if at_corners:
                    verdict = Judgement(None, tuple(at_corners), out.state)
        if not verdict.ok:
            self._count(verdict.violations)
        self._memo[key] = verdict
        return verdict

    def doomed(self, state: State, actions: ActionSet) -> bool:
        """True when the conflict memo already knows that ``actions`` from ``state`` fail
        (a set it would reject without solving); counts nothing."""
        known = self.conflicts.recall(state, boundary_motion(self.problem, state, actions))
        if known is not None:
            self.conflicts.hits -= 1  # a look-ahead, not a judgement
        return known is not None

    def _count(self, violations: tuple[Violation, ...]) -> None:
        for kind in {v.kind for v in violations}:
            self.pruned[kind] += 1
        for v in violations:
            if (
                v.kind
                in (
                    ViolationKind.INTERLINK,
                    ViolationKind.TAUT,
                    ViolationKind.UNSTABLE,
                    ViolationKind.REACH,
                )
                and v.ids
            ):
                self.blocking[(v.kind, v.ids[0])] += 1
