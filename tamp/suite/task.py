"""One task of a run, as a worker receives it, and the function that turns it into a row.

A :class:`Task` carries everything a worker needs (the problem, the planner's name and its
registry entry, the config), so that it pickles to a fresh process or a remote Dask worker
and :func:`run_task` there returns the same :class:`~tamp.suite.rows.Row` as in the parent.
"""

from __future__ import annotations

import logging
import resource
import sys
import time
from dataclasses import dataclass
from typing import Any

from domain import InputError, validate_plan
from domain.initial import check_initial_state
from domain.model import Problem, Uncertainty
from domain.validate import MOTION_SAMPLES
from tamp.planner import PLANNERS, Answer, PlannerConfig, PlanResult, PlanStatus, get_planner
from tamp.sim import DEFAULT_ELEMENTS, DEFAULT_SPEED
from tamp.suite.rows import Row, RowStatus

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class Task:
    """Plan ``problem`` (read from ``file``) with ``planner`` under ``config``.

    ``entry`` is the planner's :data:`~tamp.planner.PLANNERS` entry (module path, function
    name) in the process that made the task; a worker whose registry lacks the name learns
    it from here, so a planner registered at run time (a test's) runs in workers too. It is
    None for a name of a :data:`~tamp.planner.PLANNER_PATTERNS` prefix (``up:NAME``), which
    every process resolves alike.
    """

    file: str
    problem: Problem
    planner: str
    entry: tuple[str, str] | None
    config: PlannerConfig
    robust: RobustCheck | None = None
    simulate: SimCheck | None = None

    @property
    def key(self) -> tuple[str, str, int]:
        """(problem file, planner, seed), as :attr:`Row.key`."""
        return (self.file, self.planner, self.config.seed)


@dataclass(frozen=True, slots=True)
class RobustCheck:
    """``bench --robust``: validate a task's plan on an ensemble of ``members`` samples
    (seed ``seed``) beside the corners of ``uncertainty`` (None: the problem's block, else
    the default one), in the worker."""

    uncertainty: Uncertainty | None = None
    members: int = 16
    seed: int = 0


@dataclass(frozen=True, slots=True)
class SimCheck:
    """``bench --simulate``: execute a task's plan, when it is valid at set ends, in MuJoCo
    (:func:`tamp.sim.run.simulate_plan`, ending at the first violation) with ``elements``
    per cable at least and peak speed ``speed`` [m/s], in the worker. ``budget_s`` is added
    to the task's hard wall limit (a simulation has no time limit of its own)."""

    elements: int = DEFAULT_ELEMENTS
    speed: float = DEFAULT_SPEED
    budget_s: float = 900.0


def make_task(file: str, problem: Problem, planner: str, config: PlannerConfig) -> Task:
    """The task of one problem × planner; ValueError for a planner name that is neither
    registered nor of a registered pattern (:func:`tamp.planner.get_planner` decides)."""
    if planner not in PLANNERS:
        get_planner(planner)
        return Task(file, problem, planner, None, config)
    return Task(file, problem, planner, PLANNERS[planner], config)


def run_task(task: Task) -> Row:
    """Run one task in this process and return its row; never raises for what the planner
    or the problem's checks do: an exception becomes an ``error`` row, a MemoryError
    (anywhere: the initial-state check, the planner, the validator) an ``out-of-memory``
    row.

    The initial state is checked first (an infeasible one gives an ``infeasible`` row and no
    planner runs); a returned plan is validated once, here.
    """
    if task.entry is not None:
        PLANNERS.setdefault(task.planner, task.entry)
    t0 = time.perf_counter()
    try:
        return _run(task)
    except MemoryError:
        return _row(task, RowStatus.OUT_OF_MEMORY, time.perf_counter() - t0, reason=OOM_REASON)
    except Exception as exc:  # any failure is a row, not a lost suite
        log.debug("%s / %s failed", task.problem.name, task.planner, exc_info=True)
        reason = f"{type(exc).__name__}: {exc}"
        return _row(task, RowStatus.ERROR, time.perf_counter() - t0, reason=reason)


OOM_REASON = "out of memory"


def _run(task: Task) -> Row:
    problem = task.problem
    peak_before = _peak_rss_mb()
    try:
        check_initial_state(problem)
    except InputError as exc:
        reason = f"{exc.field}: {exc.message}" if exc.field else exc.message
        log.info("%s: infeasible initial state: %s", problem.name, reason)
        return _row(
            task, RowStatus.INFEASIBLE, 0.0, reason=reason, answer=Answer.UNSOLVABLE_PROVEN.value
        )
    t0 = time.perf_counter()
    result = _planner_entry_point()(problem, task.planner, task.config)
    elapsed = time.perf_counter() - t0
    return _result_row(task, result, elapsed, peak_before)


def _planner_entry_point() -> Any:
    """``tamp.suite.plan``, looked up at each call so that a test can substitute it."""
    import tamp.suite

    return tamp.suite.plan


def _result_row(task: Task, result: PlanResult, elapsed: float, peak_before: float) -> Row:
    plan = result.plan
    # one replay gives both verdicts: motion samples never change the states at set ends
    report = (
        None if plan is None else validate_plan(task.problem, plan, motion_samples=MOTION_SAMPLES)
    )
    valid = report is not None and report.valid_at_set_ends
    motion_valid = report is not None and report.valid
    if plan is not None and not valid:
        status = RowStatus.INVALID_PLAN
        reason = result.reason or "the validator rejects the plan"
    else:
        status, reason = RowStatus.of(result.status), result.reason
    checks: dict[str, Any] = {}
    if task.robust is not None and plan is not None and report is not None and report.valid:
        from tamp.robust import robust_validate

        check = task.robust
        ensemble = robust_validate(
            task.problem,
            plan,
            uncertainty=check.uncertainty,
            members=check.members,
            seed=check.seed,
        )
        checks = {"robust_share": ensemble.share, "worst_slack": ensemble.worst_slack}
    if task.simulate is not None and plan is not None and valid:
        checks["sim_valid"] = _sim_valid(task.problem, plan, task.simulate)
    peak = _peak_rss_mb()
    return _row(
        task,
        status,
        elapsed,
        success=result.status is PlanStatus.SOLVED,
        valid=valid,
        motion_valid=motion_valid,
        action_sets=len(plan.action_sets) if plan is not None else 0,
        actions=plan.n_actions if plan is not None else 0,
        shape_solves=int(result.stats.get("shape_solves", 0)),
        oracle_calls=int(result.stats.get("oracle_calls", 0)),
        peak_rss_mb=round(peak, 1),
        rss_growth_mb=round(max(peak - peak_before, 0.0), 1),
        reason=reason,
        counters=integer_counters(result.stats),
        answer=result.answer.value,
        plan=plan,
        **checks,
    )


def _sim_valid(problem: Problem, plan: Any, check: SimCheck) -> bool:
    """Whether ``plan`` is valid in MuJoCo (:class:`tamp.sim.report.SimStatus`)."""
    from tamp.sim.report import SimStatus
    from tamp.sim.run import SimOptions, simulate_plan

    opts = SimOptions(elements=check.elements, speed=check.speed, stop_at_first=True)
    return simulate_plan(problem, plan, opts).status is SimStatus.VALID


def integer_counters(stats: dict[str, Any], prefix: str = "") -> dict[str, int]:
    """Every integer value of ``stats``, nested dicts flattened to ``outer.inner`` names
    (booleans are not counters)."""
    out: dict[str, int] = {}
    for key, value in stats.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(integer_counters(value, f"{name}."))
        elif isinstance(value, int) and not isinstance(value, bool):
            out[name] = value
    return out


def _row(task: Task, status: RowStatus, elapsed: float, **values: Any) -> Row:
    """A row of ``task`` with the problem's size and metadata filled in."""
    problem = task.problem
    family, expected = problem_labels(problem)
    values.setdefault("success", False)
    values.setdefault("valid", False)
    values.setdefault("motion_valid", False)
    return Row(
        file=task.file,
        problem=problem.name,
        planner=task.planner,
        seed=task.config.seed,
        status=status,
        time_s=round(elapsed, 3),
        cables=len(problem.cables),
        interlinks=len(problem.interlinks),
        manipulators=len(problem.manipulators),
        family=family,
        expected=expected,
        **values,
    )


def failed_row(task: Task, status: RowStatus, elapsed: float, reason: str) -> Row:
    """The row of a task that never returned (killed at its hard limit, worker crashed)."""
    return _row(task, status, elapsed, reason=reason)


def problem_labels(problem: Problem) -> tuple[str, str]:
    """(family, expected) from the problem's metadata; '' where it has none."""
    meta = getattr(problem, "metadata", None)
    if meta is None:
        return "", ""
    if isinstance(meta, dict):
        family, expected = meta.get("family"), meta.get("expected")
    else:
        family, expected = getattr(meta, "family", None), getattr(meta, "expected", None)
    expected = getattr(expected, "value", expected)
    return (
        family if isinstance(family, str) else "",
        expected if isinstance(expected, str) else "",
    )


def _peak_rss_mb() -> float:
    """This process's resident-memory high-water mark [MB] (``ru_maxrss``: KiB on Linux,
    bytes on macOS)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024 * 1024) if sys.platform == "darwin" else peak / 1024
