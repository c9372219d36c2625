"""Running planners over scenario suites (``dlotamp bench``): one row per problem × planner.

A suite is a problem file or a directory of problem files (``*.yaml``, ``*.yml``,
``*.json`` that are problems; plan files and bench results beside them are skipped).

Every file is read and checked (SPEC §2 without the geometry) by :func:`load_suites` before
anything runs, so a malformed file stops a run before it starts. A problem whose initial
state is infeasible (a taut interlink or segment) is a result, not bad input: each planner
gets a row with status ``infeasible`` and the reason. The run is a progress stage
(:func:`domain.progress.stage`, one unit per row), with a nested stage per row.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from domain import InputError, load_problem, validate_plan
from domain.errors import read_document
from domain.initial import check_initial_state
from domain.model import Problem
from domain.progress import stage
from domain.schema import PROBLEM_FORMAT
from tamp.planner import PlannerConfig, PlanResult, PlanStatus, plan

log = logging.getLogger(__name__)

BENCH_FORMAT = "dlotamp-bench/1"
"""The ``format`` of a results file (``dlotamp bench -o RESULTS.json``)."""


@dataclass(frozen=True, slots=True)
class Row:
    """One benchmark result.

    ``status`` is the planner's :class:`~tamp.planner.PlanStatus` value (``infeasible`` also
    when the initial state already breaks a rule and no planner ran); ``success`` is True
    when a plan was returned and ``valid`` is the validator's verdict on it (False when there
    is no plan). ``time_s`` is the planner's wall time [s].
    """

    problem: str
    planner: str
    status: str
    success: bool
    valid: bool
    time_s: float
    action_sets: int
    actions: int
    shape_solves: int
    reason: str

    @property
    def invalid_plan(self) -> bool:
        """True when the planner returned a plan that the validator rejects."""
        return self.success and not self.valid

    def to_data(self) -> dict[str, Any]:
        """The row as plain JSON data (one object of a results file's ``rows``)."""
        return {k: getattr(self, k) for k in self.__slots__}


def suite_files(suites: Sequence[str | Path]) -> list[Path]:
    """The problem files of ``suites``, sorted per suite; InputError for a missing path."""
    files: list[Path] = []
    for suite in suites:
        path = Path(suite)
        if path.is_dir():
            candidates = sorted(p for p in path.iterdir() if p.suffix in (".yaml", ".yml", ".json"))
            files += [p for p in candidates if _is_problem_file(p)]
        elif path.is_file():
            files.append(path)
        else:
            raise InputError(str(suite), "", "no such problem file or suite directory")
    return files


def _is_problem_file(path: Path) -> bool:
    """False for files of another dlotamp format (plans, bench results) in a suite
    directory; everything else is kept, so that loading a broken problem reports it."""
    try:
        data = read_document(path)
    except InputError:
        return True
    fmt = data.get("format")
    return not (isinstance(fmt, str) and fmt.startswith("dlotamp-") and fmt != PROBLEM_FORMAT)


def load_suites(files: Sequence[Path]) -> list[Problem]:
    """Read and check every problem file of a run, without solving any shape.

    Returns the problems in order. Raises :class:`InputError` for the first file that is not
    a valid problem (the initial-state geometry is checked by :func:`run_suites`).
    """
    return [load_problem(path, geometry=False) for path in files]


def run_suites(
    problems: Sequence[Problem], planners: Sequence[str], config: PlannerConfig
) -> Iterator[Row]:
    """Plan every problem with every planner in ``planners``; yields a :class:`Row` each.

    A problem whose initial state is infeasible yields one ``infeasible`` row per planner.
    Raises ValueError for an unknown planner name.
    """
    with stage("bench", total=len(problems) * len(planners)) as advance:
        for problem in problems:
            try:
                check_initial_state(problem)
            except InputError as exc:
                reason = f"{exc.field}: {exc.message}" if exc.field else exc.message
                log.info("%s: infeasible initial state: %s", problem.name, reason)
                for name in planners:
                    advance()
                    yield Row(
                        problem=problem.name,
                        planner=name,
                        status=PlanStatus.INFEASIBLE.value,
                        success=False,
                        valid=False,
                        time_s=0.0,
                        action_sets=0,
                        actions=0,
                        shape_solves=0,
                        reason=reason,
                    )
                continue
            for name in planners:
                with stage(f"{problem.name} / {name}"):
                    row = _row(problem, name, config)
                advance()
                yield row


def _row(problem: Problem, name: str, config: PlannerConfig) -> Row:
    t0 = time.perf_counter()
    result: PlanResult = plan(problem, planner=name, config=config)
    elapsed = time.perf_counter() - t0
    valid = result.plan is not None and validate_plan(problem, result.plan).valid
    n_sets = len(result.plan.action_sets) if result.plan is not None else 0
    n_actions = result.plan.n_actions if result.plan is not None else 0
    return Row(
        problem.name,
        name,
        result.status.value,
        result.success,
        valid,
        round(elapsed, 3),
        n_sets,
        n_actions,
        int(result.stats.get("shape_solves", 0)),
        result.reason,
    )


def results_data(rows: Sequence[Row]) -> dict[str, Any]:
    """The results file of a run: ``{"format": "dlotamp-bench/1", "rows": [...]}``."""
    return {"format": BENCH_FORMAT, "rows": [r.to_data() for r in rows]}


def format_table(rows: Sequence[Row]) -> str:
    """The rows as a fixed-width text table, one line per row under a header.

    ``valid`` reads ``-`` when there is no plan to validate.
    """
    lines = [
        f"{'problem':<16}{'planner':<11}{'status':<12}{'valid':>5}{'time s':>8}{'sets':>6}"
        f"{'actions':>8}{'solves':>8}  reason"
    ]
    for r in rows:
        valid = "-" if not r.success else "yes" if r.valid else "NO"
        lines.append(
            f"{r.problem:<16}{r.planner:<11}{r.status:<12}{valid:>5}{r.time_s:>8.2f}"
            f"{r.action_sets:>6}{r.actions:>8}{r.shape_solves:>8}  {r.reason}"
        )
    return "\n".join(lines)
