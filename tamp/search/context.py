"""What one search run shares: problem, oracle, options, clock, counters and trace."""

from __future__ import annotations

import logging
from collections import Counter
from dataclasses import dataclass, field

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.state import State
from tamp.planning import Deadline, PlannerConfig, Proof
from tamp.search.estimate import remaining_sets
from tamp.search.index import GoalIndex
from tamp.search.node import Node, state_key
from tamp.search.options import SearchOptions
from tamp.search.oracle import Judgement, Oracle
from tamp.search.repairs import repair_candidates
from tamp.search.successors import Candidate

log = logging.getLogger("tamp.search")

_WHAT = {
    "interlink": "interlink",
    "taut": "a taut segment of",
    "unstable": "an unstable equilibrium of",
    "reach": "the reach of",
}


@dataclass
class Search:
    """The bookkeeping of one search (mutable on purpose, like the oracle it holds).

    ``counters``: expansions, generated candidates, repairs, duplicates, bound prunes.
    ``clamped_ever``: every reference clamped in some accepted state (for the no-plan
    reason). ``trace``: decisions, one line each, when ``config.trace`` is set.
    ``index``: the problem's lookup tables (:mod:`tamp.search.index`).
    ``proof``: the necessary condition that settled "no plan" before the search, and why
    in words (:func:`tamp.search.necessary.refutation`), or None.
    ``lower_bound``: the fewest action sets any plan needs, as far as proved (the root's
    admissible estimate; raised when a bounded A* pass exhausts every plan shorter than the
    incumbent).
    """

    problem: Problem
    config: PlannerConfig
    options: SearchOptions
    oracle: Oracle
    deadline: Deadline
    counters: Counter[str] = field(default_factory=Counter)
    clamped_ever: set[str] = field(default_factory=set)
    trace: list[str] = field(default_factory=list)
    started: float = 0.0
    proof: tuple[Proof, str] | None = None
    lower_bound: int = 0
    index: GoalIndex = field(init=False)
    _ids: int = 0

    def __post_init__(self) -> None:
        self.index = GoalIndex.of(self.problem)

    def note(self, message: str) -> None:
        """Record one decision (DEBUG log; kept when tracing)."""
        log.debug("%s", message)
        if self.config.trace:
            self.trace.append(message)

    def out_of_time(self) -> bool:
        return self.deadline.expired()

    def repairs(
        self, cand: Candidate, verdict: Judgement, depth: int
    ) -> list[tuple[Candidate, int]]:
        """:func:`tamp.search.repairs.repair_candidates` of rejected ``cand`` under this
        search's options, config, oracle and deadline."""
        return repair_candidates(
            cand, verdict, self.options, self.config, self.oracle.mech, self.deadline, depth
        )

    def node(
        self,
        state: State,
        parent: Node | None,
        actions: tuple[Action, ...] | None,
        h: int,
        reps: tuple[tuple[str, int], ...] = (),
    ) -> Node:
        """A new node for an accepted ``state`` (its key is recomputed from the state)."""
        self._ids += 1
        holding = {m.id: m.holding for m in state.manipulators.values() if m.holding}
        poses = {m: state.manipulators[m].pose for m in holding}
        key = state_key(self.problem, state.clamped, holding, poses, self.options.pose_resolution)
        g = 0 if parent is None else parent.g + 1
        n = 0 if parent is None or actions is None else parent.n_actions + len(actions)
        self.clamped_ever |= set(state.clamped)
        return Node(self._ids, state, parent, actions, g, n, h, key, reps)

    def root(self, state: State) -> Node:
        holding = {m.id: m.holding for m in state.manipulators.values() if m.holding}
        return self.node(state, None, None, remaining_sets(self.problem, state.clamped, holding))

    def blocking_reason(self) -> str:
        """Why no plan was found, in words (:meth:`blockers`, or that no candidate set
        applied when there are none)."""
        return "; ".join(self.blockers()) or "no candidate action set applies"

    def blockers(self) -> list[str]:
        """What blocked the search: the interlinks and cables the rejected sets broke,
        counted, and the goal references no accepted state clamped (empty when no candidate
        set was ever judged and every reference was clamped)."""
        parts = []
        top = self.oracle.blocking.most_common(6)
        if top:
            parts.append(
                "every explored branch breaks "
                + ", ".join(f"{_WHAT[kind]} {ident} ({n}x)" for (kind, ident), n in top)
            )
        never = [g.reference for g in self.problem.goal if g.reference not in self.clamped_ever]
        if never:
            parts.append("references never clamped: " + ", ".join(never))
        return parts


def describe_set(actions: tuple[Action, ...], labels: tuple[str, ...] = ()) -> str:
    """A short text of an action set for the trace: 'grasp m1 c1g1 [align-grasp], …'."""
    parts = []
    for i, a in enumerate(actions):
        if isinstance(a, GraspCable):
            text = f"grasp {a.manipulator} {a.grip}"
        elif isinstance(a, ClampCable):
            text = f"clamp {a.manipulator} {a.clamp}"
        elif isinstance(a, ReleaseManipulator):
            text = f"release {a.manipulator}"
        elif isinstance(a, RepositionManipulator):
            pos = ", ".join(f"{float(x):.2f}" for x in a.pose.position)
            text = f"reposition {a.manipulator} [{pos}]"
        else:
            text = str(a)
        if i < len(labels):
            text += f" [{labels[i]}]"
        parts.append(text)
    return ", ".join(parts)
