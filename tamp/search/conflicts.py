"""The conflict memo: geometric failures remembered by what caused them.

Cables are mechanically independent (interlinks carry no load), and the shape of a cable at
arc length s depends only on the boundary conditions adjacent to s. So a taut interlink is
caused by the motion of the conditions around its two ends, and a taut segment by the
motion of its two end conditions. The memo keys each failure on exactly that
(:func:`end_signature`); a later set whose motion around the same points is the same fails
the same way and is rejected without solving. Nothing else of the set matters.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

from domain.checks import Violation, ViolationKind
from domain.effects import effects
from domain.model import Problem
from domain.plan import ActionSet
from domain.state import State
from geometry import Pose

PoseSig = tuple[float, ...]
Cond = tuple[float, str, str, PoseSig, PoseSig]
"""A boundary condition in motion: (s, kind, owner, start pose, end pose)."""
Conds = tuple[Cond, ...]
Motion = dict[str, tuple[Conds, Conds]]
"""Cable id → (its conditions before the set, after it), sorted by arc length."""
Key = tuple[object, ...]


def _pose_sig(pose: Pose) -> PoseSig:
    return (*map(float, pose.position), *map(float, pose.frame.ravel()))


def boundary_motion(problem: Problem, state: State, actions: ActionSet) -> Motion:
    """The conditions of every cable before and after ``actions`` (docs/format.md's effects,
    :func:`domain.effects.effects`): the end pose is where the set leaves a condition, the
    start pose where its motion begins."""
    before: dict[str, list[Cond]] = {
        c: [(bc.s, bc.kind, bc.owner, _pose_sig(bc.pose), _pose_sig(bc.pose)) for bc in bcs]
        for c, bcs in state.bcs.items()
    }
    after = {c: list(b) for c, b in before.items()}
    for e in effects(problem, state, actions):
        m = e.action.manipulator
        if e.drops is not None:
            after[e.cable] = [b for b in after[e.cable] if not (b[1] == "grasp" and b[2] == m)]
        if e.adds is not None:
            pose = _pose_sig(state.shapes[e.cable].pose(e.adds))
            after[e.cable].append((e.adds, "grasp", m, pose, pose))
        if e.moves is not None:
            mv = e.moves
            start = _pose_sig(
                mv.start if mv.start is not None else state.shapes[e.cable].pose(mv.s)
            )
            after[e.cable].append((mv.s, mv.kind, mv.owner, start, _pose_sig(mv.end)))
    return {c: (tuple(before[c]), tuple(sorted(after[c]))) for c in before}


def adjacent(conds: Conds, s: float) -> Conds:
    """The conditions adjacent to arc length ``s`` (the one at ``s`` alone, if any)."""
    at = tuple(b for b in conds if abs(b[0] - s) < 1e-9)
    if at:
        return at
    left = [b for b in conds if b[0] < s]
    right = [b for b in conds if b[0] > s]
    return tuple(left[-1:] + right[:1])


def end_signature(state: State, motion: Motion, cable_id: str, s: float) -> Key:
    """What the trajectory of point ``s`` of ``cable_id`` depends on in this set: its position
    when nothing around it moves (a grasp at the current pose moves nothing), else the
    adjacent conditions before and after, with their motions."""
    before, after = motion[cable_id]
    near = adjacent(after, s)
    lo = min((b[0] for b in near if b[0] <= s), default=-math.inf)
    hi = max((b[0] for b in near if b[0] >= s), default=math.inf)
    kept = set(after)
    still = all(b[3] == b[4] for b in near) and all(b in kept for b in before if lo <= b[0] <= hi)
    if still:
        p = state.shapes[cable_id].point(s)
        return ("still", *(round(float(x), 9) for x in p))
    return (adjacent(before, s), near)


def conflict_key(problem: Problem, state: State, motion: Motion, v: Violation) -> Key | None:
    """The memo key of violation ``v`` of a set with ``motion`` from ``state``; None for a
    violation the memo does not learn (preconditions, reach)."""
    if v.kind is ViolationKind.INTERLINK:
        link = problem.interlink(v.ids[0])
        return (
            "interlink",
            link.id,
            *(end_signature(state, motion, e.cable, e.s) for e in link.ends),
        )
    if v.kind is ViolationKind.TAUT and "a" in v.values:
        c = v.ids[0]
        mid = 0.5 * (float(v.values["a"]) + float(v.values["b"]))
        return ("taut", c, *(adjacent(x, mid) for x in motion[c]))
    return None


def candidate_keys(problem: Problem, state: State, motion: Motion) -> Iterator[Key]:
    """Every memo key a set with ``motion`` could repeat: each interlink and each segment."""
    for link in problem.interlinks:
        yield (
            "interlink",
            link.id,
            *(end_signature(state, motion, e.cable, e.s) for e in link.ends),
        )
    for c, (before, after) in motion.items():
        ss = sorted({b[0] for b in after})
        if not ss:
            continue
        bounds = [0.0, *ss, problem.cable(c).length]
        for a, b in zip(bounds, bounds[1:], strict=False):
            if b > a:
                mid = 0.5 * (a + b)
                yield ("taut", c, adjacent(before, mid), adjacent(after, mid))


@dataclass
class ConflictMemo:
    """Failures seen so far, by :func:`conflict_key` (mutable: the search's memory)."""

    problem: Problem
    hits: int = 0
    _seen: dict[Key, Violation] = field(default_factory=dict)

    def recall(self, state: State, motion: Motion) -> Violation | None:
        """A violation a set with ``motion`` from ``state`` is known to repeat, or None."""
        if not self._seen:
            return None
        for key in candidate_keys(self.problem, state, motion):
            hit = self._seen.get(key)
            if hit is not None:
                self.hits += 1
                return hit
        return None

    def learn(self, state: State, motion: Motion, violations: tuple[Violation, ...]) -> None:
        """Remember the geometric violations of a set with ``motion`` from ``state``."""
        for v in violations:
            key = conflict_key(self.problem, state, motion, v)
            if key is not None:
                self._seen.setdefault(key, v)
