"""Judging a candidate action set at the ensemble's corners too (robust TAMP search).

With ``SearchOptions.robust`` set, the search's oracle (:mod:`tamp.search.oracle`) hands
every set it accepts at the nominal parameters to a :class:`CornerJudge`, which applies the
same set to each corner problem (:func:`domain.ensemble.corners`) from that corner's own
state after the same earlier sets, exactly as the validator would replay the plan on the
corner, and rejects the set when any corner breaks a rule. Each accepted nominal state is
paired with its corner states, so a node's children start from the right corner shapes.
The violations of a corner are reported with the corner's name in their message.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace

from domain.actions import apply_set
from domain.checks import Violation, state_violations
from domain.ensemble import Member, corners
from domain.model import Problem, Uncertainty
from domain.plan import ActionSet
from domain.shapes import Mechanics
from domain.state import State, initial_state
from domain.validate import MOTION_SAMPLES


@dataclass
class CornerJudge:
    """The corners of one search and their states (mutable on purpose: the search's cache).

    ``rejections``: sets rejected by corner name; ``calls``: corner replays of a set.
    """

    problem: Problem
    uncertainty: Uncertainty
    motion_samples: int = MOTION_SAMPLES
    members: tuple[Member, ...] = field(init=False)
    mechs: tuple[Mechanics, ...] = field(init=False)
    calls: int = 0
    rejections: Counter[str] = field(default_factory=Counter)
    _states: dict[int, tuple[State, tuple[State, ...]]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.members = corners(self.problem, self.uncertainty)
        self.mechs = tuple(Mechanics(m.problem) for m in self.members)

    def initial_violations(self) -> list[Violation]:
        """What the corners' initial states break (each message names its corner)."""
        out: list[Violation] = []
        for member, mech in zip(self.members, self.mechs, strict=True):
            state = initial_state(member.problem, mech)
            out += _named(member, state_violations(member.problem, state))
        return out

    def _of(self, state: State) -> tuple[State, ...]:
        """The corner states paired with nominal ``state``; the corners' initial states for
        a state never seen (the root's)."""
        known = self._states.get(id(state))
        if known is not None and known[0] is state:
            return known[1]
        here = tuple(
            initial_state(m.problem, mech) for m, mech in zip(self.members, self.mechs, strict=True)
        )
        self._states[id(state)] = (state, here)
        return here

    def judge(self, state: State, reached: State, actions: ActionSet, step: int) -> list[Violation]:
        """The violations of ``actions`` from ``state`` at the corners (empty: every corner
        holds, and ``reached``, the nominal state the set reached, is paired with the corner
        states it reached)."""
        children = []
        for member, mech, before in zip(self.members, self.mechs, self._of(state), strict=True):
            self.calls += 1
            out = apply_set(member.problem, mech, before, actions, step, self.motion_samples)
            broken = list(out.violations)
            if out.state is not None:
                broken += state_violations(member.problem, out.state, step)
            if broken:
                self.rejections[member.name] += 1
                return _named(member, broken)
            assert out.state is not None
            children.append(out.state)
        self._states[id(reached)] = (reached, tuple(children))
        return []

    def stats(self) -> dict[str, object]:
        return {
            "corners": len(self.members),
            "corner_replays": self.calls,
            "corner_rejections": dict(sorted(self.rejections.items())),
        }


def _named(member: Member, violations: list[Violation]) -> list[Violation]:
    return [replace(v, message=f"at the {member.name}: {v.message}") for v in violations]
