"""The planner memory of paper §V: the system state S with the partial plan P that reaches it.

Every action the planner emits goes through :func:`simulate`, which applies it with
:func:`domain.actions.apply_set` and checks it with :func:`domain.checks.state_violations`,
exactly as :func:`domain.validate.validate_plan` replays a plan. A :class:`Memory` is
immutable, so backtracking is keeping the old one.
"""

from __future__ import annotations

import logging
import random
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import ClassVar

from domain.actions import apply_set
from domain.checks import Violation, ViolationKind, describe, state_violations
from domain.model import Problem
from domain.plan import Action, ActionSet
from domain.shapes import Mechanics
from domain.state import State, initial_state
from tamp.bookkeeping import Counts, RunContext
from tamp.planning import Deadline, PlannerConfig

log = logging.getLogger("tamp.heuristic")


@dataclass(frozen=True, slots=True)
class Memory:
    """System state S (paper eq. 8) and the action sets P (eq. 9) that reach it.

    ``single_steps`` and ``repositions`` count the resolutions of each kind in P.
    """

    state: State
    sets: tuple[ActionSet, ...] = ()
    single_steps: int = 0
    repositions: int = 0

    def free(self) -> tuple[str, ...]:
        """Ids of the manipulators that hold nothing, in problem order."""
        return tuple(self.state.free_manipulators())

    def holders(self) -> dict[str, tuple[str, str]]:
        """Manipulator id → (cable id, grip id) for every occupied manipulator."""
        return {m.id: m.holding for m in self.state.manipulators.values() if m.holding}

    def counted(self, single_steps: int = 0, repositions: int = 0) -> Memory:
        """This memory with the resolution counters raised."""
        return replace(
            self,
            single_steps=self.single_steps + single_steps,
            repositions=self.repositions + repositions,
        )


@dataclass(frozen=True, slots=True)
class Attempt:
    """The result of one of the paper's algorithms: the new memory, or None with the reason
    it failed (the caller's memory is then unchanged: backtracking is free)."""

    memory: Memory | None
    reason: str = ""


@dataclass(frozen=True, slots=True)
class Step:
    """A pending transition: a set of grasps (paper's set k−1) and a set of moves (set k).

    ``AlignReferencePoint`` puts its grasp in ``grasps`` and its clamp in ``moves``
    (paper §III-D); single-step resolutions and repositions add to both.
    """

    grasps: tuple[Action, ...] = ()
    moves: tuple[Action, ...] = ()

    def plus(self, grasps: Iterable[Action] = (), moves: Iterable[Action] = ()) -> Step:
        """This step with more actions."""
        return Step(self.grasps + tuple(grasps), self.moves + tuple(moves))

    def sets(self) -> tuple[ActionSet, ...]:
        """The one or two action sets of the step (no empty set)."""
        return tuple(s for s in (self.grasps, self.moves) if s)


@dataclass(frozen=True, slots=True)
class Trial:
    """The outcome of simulating action sets from a memory.

    ``memory`` is None when a precondition failed (then ``violations`` lists them).
    ``violations`` holds every geometric violation after any of the sets; ``last`` the ones
    of the final state only.
    """

    memory: Memory | None
    violations: tuple[Violation, ...] = ()
    last: tuple[Violation, ...] = ()

    @property
    def ok(self) -> bool:
        """True when every precondition held and no state broke a rule."""
        return self.memory is not None and not self.violations

    def taut_links(self) -> tuple[str, ...]:
        """Ids of the interlinks taut in the final state."""
        return tuple(v.ids[0] for v in self.last if v.kind is ViolationKind.INTERLINK)

    def other_faults(self) -> tuple[Violation, ...]:
        """Violations that are not taut interlinks (taut cables, reach, instability…)."""
        return tuple(v for v in self.violations if v.kind is not ViolationKind.INTERLINK)


@dataclass
class HeuristicCounts(Counts):
    """The heuristic's counters: alignments tried (Alg. 1) and backtracks over the list
    (Alg. 2's order), Alg. 5 control-law iterations, resolutions abandoned for want of a
    manipulator, alignments answered from the memory, repositions (Alg. 3) and single-step
    pairs tried, and action sets simulated in planner memory."""

    alignments_tried: int = 0
    backtracks: int = 0
    control_iterations: int = 0
    manipulator_shortage: int = 0
    memory_alignments: int = 0
    reposition_tried: int = 0
    simulated_sets: int = 0
    single_step_tried: int = 0


@dataclass(kw_only=True)
class Context(RunContext[HeuristicCounts]):
    """What a heuristic run shares (:class:`tamp.bookkeeping.RunContext`: problem, options,
    clock, trace, counters), with its shape oracle ``mech`` and its seeded ``rng``."""

    mech: Mechanics
    rng: random.Random

    log: ClassVar[logging.Logger] = log

    @classmethod
    def create(
        cls,
        problem: Problem,
        config: PlannerConfig,
        deadline: Deadline | None = None,
        mech: Mechanics | None = None,
    ) -> Context:
        """A fresh context (a new shape oracle unless ``mech`` is given, a seeded RNG)
        ending at ``deadline`` (default: ``config.time_limit_s`` from now)."""
        return cls(
            problem,
            config,
            deadline if deadline is not None else config.deadline(),
            HeuristicCounts(),
            mech=mech if mech is not None else Mechanics(problem),
            rng=random.Random(config.seed),
        )


@dataclass
class Replay:
    """The committed plan replayed exactly as :func:`domain.validate.validate_plan` does it:
    a fresh :class:`Mechanics` that sees only the committed sets, in order, from the initial
    state. Shapes depend on the solver's history (warm starts, similarity cache), so a step
    accepted in planner memory is accepted for good only if its replay is valid too.

    ``deadline`` stops a replay between sets; ``progress`` is told how many more goal
    references each commit clamps (the top-level progress stage); ``elapsed_s`` sums the
    time spent replaying (what validating the whole plan costs, roughly).
    """

    problem: Problem
    mech: Mechanics
    state: State
    deadline: Deadline = field(default_factory=Deadline.never)
    progress: Callable[[int], None] | None = None
    elapsed_s: float = 0.0

    @classmethod
    def create(
        cls,
        problem: Problem,
        deadline: Deadline | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> Replay:
        """The replay of the empty plan (the solved initial state)."""
        mech = Mechanics(problem)
        limit = deadline if deadline is not None else Deadline.never()
        return cls(problem, mech, initial_state(problem, mech), limit, progress)

    def commit(self, before: Memory, after: Memory) -> tuple[Memory | None, str]:
        """Replay the sets ``after`` adds to ``before`` (whose state must be this replay's).
        Returns ``after`` with the replayed state, or None with the violations found (or the
        time limit, when the deadline passes between two sets)."""
        t0 = time.perf_counter()
        try:
            state = self._replay(before, after)
        finally:
            self.elapsed_s += time.perf_counter() - t0
        if isinstance(state, str):
            return None, state
        if self.progress is not None:
            goal = {g.reference for g in self.problem.goal}
            self.progress(len(goal & state.clamped.keys()) - len(goal & self.state.clamped.keys()))
        self.state = state
        return replace(after, state=state), ""

    def _replay(self, before: Memory, after: Memory) -> State | str:
        state = self.state
        for k in range(len(before.sets), len(after.sets)):
            if self.deadline.expired():
                return "time limit reached while replaying"
            out = apply_set(self.problem, self.mech, state, after.sets[k], k)
            if out.state is None:
                return describe(out.violations)
            state = out.state
            broken = state_violations(self.problem, state, k)
            if broken:
                return describe(broken)
        return state


def simulate(ctx: Context, memory: Memory, sets: Iterable[ActionSet]) -> Trial:
    """Apply ``sets`` one after the other from ``memory`` and check every resulting state.

    Returns the :class:`Trial`; its memory has the sets appended even when a state breaks a
    rule (the planner inspects such states), and is None only if a precondition fails.
    """
    state: State = memory.state
    done = list(memory.sets)
    found: list[Violation] = []
    last: list[Violation] = []
    for actions in sets:
        ctx.counters.simulated_sets += 1
        out = apply_set(ctx.problem, ctx.mech, state, actions, len(done))
        if out.state is None:
            return Trial(None, out.violations, out.violations)
        state = out.state
        done.append(tuple(actions))
        last = state_violations(ctx.problem, state, len(done) - 1)
        found += last
    return Trial(replace(memory, state=state, sets=tuple(done)), tuple(found), tuple(last))
