"""What one planning run keeps, for every planner: its clock, its trace, its counters, and
the stats it reports.

:class:`RunContext` is the bookkeeping the heuristic (:class:`tamp.heuristic.memory.Context`)
and the search (:class:`tamp.search.context.Search`) share: the problem and the options,
the run's :class:`~tamp.planning.Deadline`, the trace of decisions (:meth:`RunContext.note`)
and a typed record of counters (a :class:`Counts` each planner declares). Its stats
(:func:`run_stats`) are assembled in one place: the planner, the wall time, the plan's size,
the shape solver's counters and the planner's own. Whether the run succeeded is its
:class:`~tamp.planning.PlanStatus`, not a stat; shape memo hits are ``shape_memo_hits``.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass, field
from typing import Any, ClassVar, Generic, TypeVar

from domain.model import Problem
from domain.plan import Plan
from tamp.planning import Deadline, PlannerConfig


@dataclass
class Counts:
    """A planner's counters, declared as fields (ints; a timing that may not exist, such as
    the time to a first plan, is ``int | None``, None until it does)."""

    def as_stats(self) -> dict[str, int]:
        """The counters as stats entries, in declaration order; None ones left out."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is not None:
                out[f.name] = int(value)
        return out


C = TypeVar("C", bound=Counts)


@dataclass
class RunContext(Generic[C]):
    """The bookkeeping of one planning run (mutable on purpose).

    ``deadline``: the run's clock, which every loop asks (:meth:`out_of_time`). ``counters``:
    the planner's :class:`Counts`. ``trace``: its decisions, one line each, kept when
    ``config.trace`` is set, indented by ``depth`` (the heuristic's recursion).
    ``started``: when the run began (``time.perf_counter``).
    """

    problem: Problem
    config: PlannerConfig
    deadline: Deadline
    counters: C
    trace: list[str] = field(default_factory=list)
    depth: int = 0
    started: float = field(default_factory=time.perf_counter)

    log: ClassVar[logging.Logger] = logging.getLogger("tamp")
    """Where :meth:`note` logs."""
    level: ClassVar[int] = logging.INFO
    """At which level :meth:`note` logs."""

    def note(self, message: str) -> None:
        """Record one planner decision (logged at :attr:`level`; kept when tracing)."""
        line = "  " * self.depth + message
        self.log.log(self.level, "%s", line)
        if self.config.trace:
            self.trace.append(line)

    def out_of_time(self) -> bool:
        """True once the run's deadline has passed."""
        return self.deadline.expired()

    def time_left(self) -> float:
        """Seconds left before the deadline (``inf`` without a limit)."""
        return self.deadline.remaining()

    def time_reason(self) -> str:
        """The reason of a run that ran out of time."""
        return f"time limit of {self.config.time_limit_s:g} s reached"


def run_stats(
    planner: str,
    plan: Plan | None,
    started: float,
    shapes: dict[str, int],
    counters: Counts | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """The stats of a run: ``planner``, ``time_s`` since ``started``, the plan's
    ``action_sets`` and ``actions`` (0 without one), the shape solver's counters
    (:meth:`domain.shapes.Mechanics.stats`), then ``extra`` and the planner's ``counters``."""
    return {
        "planner": planner,
        "time_s": round(time.perf_counter() - started, 4),
        "action_sets": len(plan.action_sets) if plan else 0,
        "actions": plan.n_actions if plan else 0,
        **shapes,
        **extra,
        **(counters.as_stats() if counters is not None else {}),
    }
