"""What every planner shares, and nothing of any planner: the run's options
(:class:`PlannerConfig`), its clock (:class:`Deadline`), how it ended (:class:`PlanStatus`,
:class:`Answer`, :class:`Proof`), its result (:class:`PlanResult`) and the planner protocol
(:data:`Planner`). The registry and the dispatcher (:mod:`tamp.planner`), the decomposition
(:mod:`tamp.decompose`) and the planners stand above it; it imports none of them.
"""

from __future__ import annotations

import enum
import math
import operator
import time
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Any, Protocol

from domain.model import Problem
from domain.plan import Plan
from domain.validate import MAX_MOTION_SAMPLES
from geometry.arguments import integer

NO_LIMIT_S = 1e6
"""A time limit [s] beyond this (about 11.6 days) means "no limit": engines get no timeout."""


@dataclass(frozen=True, slots=True)
class Deadline:
    """A point on the monotonic clock (``time.perf_counter``) by which a run must end.

    One deadline is made per planning run (:meth:`after`) and handed to everything that
    loops, so every part of the run shares one budget. ``end`` is ``math.inf`` for no limit.
    """

    end: float

    @classmethod
    def after(cls, seconds: float) -> Deadline:
        """The deadline ``seconds`` from now; none (``end = inf``) beyond :data:`NO_LIMIT_S`."""
        if seconds > NO_LIMIT_S:
            return cls(math.inf)
        return cls(time.perf_counter() + seconds)

    @classmethod
    def never(cls) -> Deadline:
        """A deadline that never expires."""
        return cls(math.inf)

    def remaining(self) -> float:
        """Seconds left (negative once expired, ``inf`` without a limit)."""
        return self.end - time.perf_counter()

    def expired(self) -> bool:
        """True once the deadline has passed."""
        return time.perf_counter() >= self.end

    def share(self, fraction: float) -> Deadline:
        """The deadline ``fraction`` of the remaining time from now, at least a millisecond
        away (a sub-run's share of the budget); itself without a limit."""
        if math.isinf(self.end):
            return self
        return Deadline(time.perf_counter() + max(self.remaining() * fraction, 1e-3))

    def within(self, seconds: float) -> Deadline:
        """The earlier of this deadline and ``seconds`` from now."""
        return Deadline(min(self.end, time.perf_counter() + seconds))

    def timeout(self, share: float = 1.0) -> float | None:
        """The timeout [s] to give an engine: ``share`` of the remaining time, at least a
        millisecond; None (no timeout) when that is beyond :data:`NO_LIMIT_S`."""
        left = max(self.remaining() * share, 1e-3)
        return None if left > NO_LIMIT_S else left


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Options of a planning run, shared by every planner (a planner ignores what it lacks).

    ``time_limit_s``: wall-clock budget [s] of the whole run, > 0; ``math.inf`` (or anything
    beyond :data:`NO_LIMIT_S`) means no limit. A planner that runs out returns
    ``PlanStatus.TIMEOUT``.
    ``seed``: seed of every random choice (grip sampling), so runs are reproducible.
    ``trace``: collect a readable log of the planner's decisions in ``PlanResult.trace``.
    ``max_iterations``: iterations of the heuristic planner's control law (paper Alg. 5)
    per geometric resolution, >= 1.
    ``rigidity``: the heuristic planner's k of paper eq. (18) [1/m], finite and >= 0.
    ``compact``: merge adjacent action sets that touch disjoint cables and manipulators.
    ``optimize``: an anytime planner (``tamp``) keeps improving its first plan until the time
    limit: fewest action sets, then fewest actions. Planners that are not anytime ignore it.
    ``decompose``: plan each component of the interlink graph alone and merge the plans
    into shared action sets (:mod:`tamp.decompose`); a problem of one component is planned
    as it is either way.
    ``motion_samples``: the motion samples a planner that checks inside motions (``tamp``:
    its oracle, its replays, its incumbent) uses, from 0 to
    :data:`domain.validate.MAX_MOTION_SAMPLES`; it overrides
    ``SearchOptions.motion_samples``. None (default): each planner's own
    (:data:`domain.validate.MOTION_SAMPLES` for tamp). The heuristic checks set ends only.

    Raises TypeError for a value of the wrong type (a bool is not a number here) and
    ValueError for one out of range (NaN included).
    """

    time_limit_s: float = 60.0
    seed: int = 0
    trace: bool = False
    max_iterations: int = 40
    rigidity: float = 1.0
    compact: bool = True
    optimize: bool = False
    decompose: bool = True
    motion_samples: int | None = None

    def __post_init__(self) -> None:
        for name, kind, what in _FIELD_KINDS:
            value = getattr(self, name)
            if isinstance(value, bool) != (kind is bool) or not isinstance(value, kind):
                raise TypeError(f"{name} must be {what}, got {type(value).__name__}")
            # numpy scalars become Python numbers (a seed goes to random.Random)
            if isinstance(value, Integral) and not isinstance(value, bool):
                object.__setattr__(self, name, operator.index(value))
            if isinstance(value, Real) and kind is Real:
                object.__setattr__(self, name, float(value))
        if not self.time_limit_s > 0:  # NaN fails too
            raise ValueError(f"time_limit_s must be > 0 seconds, got {self.time_limit_s}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations}")
        if not (self.rigidity >= 0 and math.isfinite(self.rigidity)):
            raise ValueError(f"rigidity must be finite and >= 0, got {self.rigidity}")
        if self.motion_samples is not None:
            object.__setattr__(
                self,
                "motion_samples",
                integer(self.motion_samples, "motion_samples", 0, MAX_MOTION_SAMPLES),
            )

    def deadline(self) -> Deadline:
        """The :class:`Deadline` of a run starting now."""
        return Deadline.after(self.time_limit_s)


_FIELD_KINDS: tuple[tuple[str, type, str], ...] = (
    ("time_limit_s", Real, "a number of seconds"),
    ("seed", Integral, "an integer"),
    ("trace", bool, "True or False"),
    ("max_iterations", Integral, "an integer"),
    ("rigidity", Real, "a number"),
    ("compact", bool, "True or False"),
    ("optimize", bool, "True or False"),
    ("decompose", bool, "True or False"),
)
"""PlannerConfig field → accepted type (bool is never a number here) and its description."""


class PlanStatus(enum.Enum):
    """How a planning run ended; code branches on this, never on ``PlanResult.reason``.

    ``SOLVED``: a plan was found. ``NO_PLAN``: the planner's search ended without one (its
    strategy set is exhausted, or an engine proved the symbolic model unsolvable).
    ``TIMEOUT``: the time limit was reached first. ``INFEASIBLE``: the problem cannot be
    solved by any plan (the initial state already breaks a rule). ``ERROR``: an engine or
    solver failed (a crash, an unsupported model), which says nothing about the problem.
    """

    SOLVED = "solved"
    NO_PLAN = "no-plan"
    TIMEOUT = "timeout"
    INFEASIBLE = "infeasible"
    ERROR = "error"


class Proof(enum.Enum):
    """The necessary condition whose failure proves that no plan exists (within the strategy
    set: only goal references are clamped, every manipulator ends free), so a "no plan"
    answer is a proof, not the end of a search (:class:`Answer`).

    ``INITIAL_STATE``: the initial state breaks a rule (status ``INFEASIBLE``).
    ``NO_GRIP``: a goal reference has no grip point close enough to clamp it.
    ``GOAL_CLAMPS``: two goal clamps, or neighbouring supports and goal clamps of one
    cable, are too far apart for an interlink or the cable's arc (no shape needed).
    ``GOAL_STATE``: the goal state, solved once from its supports and goal clamps, tears an
    interlink or makes a cable taut.
    ``FIRST_CLAMP``: the first set that clamps anything needs more manipulators than there
    are (:mod:`tamp.search.necessary`).
    """

    INITIAL_STATE = "initial-state"
    NO_GRIP = "no-grip"
    GOAL_CLAMPS = "goal-clamps"
    GOAL_STATE = "goal-state"
    FIRST_CLAMP = "first-clamp"


class Answer(enum.Enum):
    """What kind of answer a run gave, in unified-planning's terms
    (``PlanGenerationResultStatus``): a plan (``SOLVED_SATISFICING``, or
    ``SOLVED_OPTIMALLY`` when its gap to the proved lower bound is 0); no plan, proved
    (``UNSOLVABLE_PROVEN``: a :class:`Proof` failed); no plan within the strategy set at the
    planner's resolution (``UNSOLVABLE_INCOMPLETELY``: a search or engine ended without one,
    which proves nothing of finer resolutions); gave up (``TIMEOUT``); or an engine failed
    (``INTERNAL_ERROR``)."""

    SOLVED_SATISFICING = "solved-satisficing"
    SOLVED_OPTIMALLY = "solved-optimally"
    UNSOLVABLE_PROVEN = "unsolvable-proven"
    UNSOLVABLE_INCOMPLETELY = "unsolvable-incompletely"
    TIMEOUT = "timeout"
    INTERNAL_ERROR = "internal-error"


@dataclass(frozen=True, slots=True)
class PlanResult:
    """What a planner returns.

    ``plan`` is the plan (None unless ``status`` is ``SOLVED``); ``status`` says how the run
    ended and ``reason`` says why in words ('' on success); ``stats`` holds counters (time,
    shape solves, cache hits, action sets, actions, resolutions...; a planner that proves
    bounds adds ``lower_bound``, the fewest action sets any plan needs, and ``gap``, the
    plan's sets minus it); ``trace`` the planner's decisions, one line each, when
    ``PlannerConfig.trace`` is set. ``proof``: for a "no plan" that is proved, the
    condition that failed (``INFEASIBLE`` always carries ``Proof.INITIAL_STATE``).
    """

    plan: Plan | None
    status: PlanStatus
    reason: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    trace: tuple[str, ...] = ()
    proof: Proof | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.status, PlanStatus):
            raise TypeError(f"status must be a PlanStatus, got {self.status!r}")
        if (self.plan is not None) != (self.status is PlanStatus.SOLVED):
            raise ValueError(f"a {self.status.value} result cannot carry plan={self.plan!r}")
        if self.status is PlanStatus.INFEASIBLE and self.proof is None:
            object.__setattr__(self, "proof", Proof.INITIAL_STATE)
        if self.proof is not None and self.status not in (
            PlanStatus.NO_PLAN,
            PlanStatus.INFEASIBLE,
        ):
            raise ValueError(f"a {self.status.value} result cannot carry a proof")

    @property
    def answer(self) -> Answer:
        """The kind of answer (:class:`Answer`), from ``status``, ``proof`` and the
        ``gap`` stat."""
        if self.status is PlanStatus.SOLVED:
            optimal = self.stats.get("gap") == 0
            return Answer.SOLVED_OPTIMALLY if optimal else Answer.SOLVED_SATISFICING
        if self.proof is not None:
            return Answer.UNSOLVABLE_PROVEN
        return {
            PlanStatus.NO_PLAN: Answer.UNSOLVABLE_INCOMPLETELY,
            PlanStatus.TIMEOUT: Answer.TIMEOUT,
        }.get(self.status, Answer.INTERNAL_ERROR)

    @property
    def success(self) -> bool:
        """True when a plan was found (``status is PlanStatus.SOLVED``)."""
        return self.status is PlanStatus.SOLVED


class Planner(Protocol):
    """A planner: ``planner(problem, config, deadline=...)`` → :class:`PlanResult`.

    ``deadline`` is the run's clock (:class:`Deadline`), made once by whoever starts the run
    (:func:`tamp.planner.plan`) and shared by every part of it: a planner that runs others
    (the decomposition, tamp's heuristic incumbent, the robust planner) hands them a share
    of it (:meth:`Deadline.share`), never seconds. None (a direct call): the planner makes
    ``config.deadline()``. ``config.time_limit_s`` names the run's whole budget in reasons
    ("time limit of 60 s reached").
    """

    def __call__(
        self, problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
    ) -> PlanResult: ...
