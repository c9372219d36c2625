"""What one search run shares: the run's bookkeeping (:mod:`tamp.bookkeeping`) with the
oracle, the search options, its typed counters and what it proved."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import ClassVar

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.state import State
from tamp.bookkeeping import Counts, RunContext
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
class SearchCounts(Counts):
    """The search's counters: nodes expanded, candidate sets generated, repairs queued,
    duplicates dropped, candidates pruned by the bound, sampler runs that found no set,
    expansions whose sets the beam built and beam refills after every set failed, plans
    found and plans rejected on replay; flags (0/1) for a pass that stopped at the time
    limit or at the expansion cap and for a no-plan proved before searching; and the
    times [ms] from the run's start to the heuristic's incumbent in hand, the search's
    first plan and the first valid plan of either (None until there is one)."""

    expansions: int = 0
    generated: int = 0
    repairs: int = 0
    duplicates: int = 0
    bound_pruned: int = 0
    sampler_failed: int = 0
    beam_expansions: int = 0
    beam_refills: int = 0
    plans_found: int = 0
    rejected_on_replay: int = 0
    timed_out: int = 0
    expansion_cap: int = 0
    proved_before_search: int = 0
    incumbent_ms: int | None = None
    search_plan_ms: int | None = None
    first_plan_ms: int | None = None


@dataclass(kw_only=True)
class Search(RunContext[SearchCounts]):
    """The bookkeeping of one search (:class:`tamp.bookkeeping.RunContext`: problem,
    options, clock, trace, counters), with the search's own (mutable on purpose, like the
    oracle it holds).

    ``options``: the search options; ``oracle``: the geometric oracle.
    ``clamped_ever``: every reference clamped in some accepted state (for the no-plan
    reason). ``index``: the estimate's goal tables (:mod:`tamp.search.index`).
    ``proof``: the necessary condition that settled "no plan" before the search, and why
    in words (:func:`tamp.search.necessary.refutation`), or None.
    ``lower_bound``: the fewest action sets any plan needs, as far as proved (the root's
    admissible estimate; raised when a bounded A* pass exhausts every plan shorter than the
    incumbent).
    """

    options: SearchOptions
    oracle: Oracle
    clamped_ever: set[str] = field(default_factory=set)
    proof: tuple[Proof, str] | None = None
    lower_bound: int = 0
    index: GoalIndex = field(init=False)
    _ids: int = 0

    log: ClassVar[logging.Logger] = log
    level: ClassVar[int] = logging.DEBUG

    def __post_init__(self) -> None:
        self.index = GoalIndex.of(self.problem)

    @classmethod
    def create(
        cls,
        problem: Problem,
        config: PlannerConfig,
        options: SearchOptions,
        oracle: Oracle,
        deadline: Deadline | None = None,
        started: float | None = None,
    ) -> Search:
        """A fresh search of ``problem`` ending at ``deadline`` (default:
        ``config.time_limit_s`` from now), begun at ``started`` (default: now)."""
        return cls(
            problem,
            config,
            deadline if deadline is not None else config.deadline(),
            SearchCounts(),
            started=time.perf_counter() if started is None else started,
            options=options,
            oracle=oracle,
        )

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
