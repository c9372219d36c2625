"""Running planners over scenario suites (``dlotamp bench``): one row per problem × planner.

A suite is a problem file or a directory of problem files (``*.yaml``, ``*.yml``,
``*.json`` that are problems; plan files beside them are skipped).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from domain import InputError, load_problem, validate_plan
from domain.errors import read_document
from domain.schema import PROBLEM_FORMAT
from tamp.planner import PlannerConfig, plan

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class Row:
    """One benchmark result. ``valid`` is the validator's verdict on the returned plan."""

    problem: str
    planner: str
    success: bool
    valid: bool
    time_s: float
    action_sets: int
    actions: int
    shape_solves: int
    reason: str

    def to_data(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__slots__}


def suite_files(suites: list[str]) -> list[Path]:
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
            raise InputError(suite, "", "no such problem file or suite directory")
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


def run_suites(
    files: list[Path],
    planners: list[str],
    config: PlannerConfig,
    progress: Callable[[int, int, str], None] | None = None,
) -> Iterator[Row]:
    """Plan every problem in ``files`` with every planner in ``planners``; yields rows.

    Raises :class:`InputError` for a file that is not a valid problem.
    """
    total = len(files) * len(planners)
    done = 0
    for path in files:
        problem = load_problem(path)
        for name in planners:
            if progress is not None:
                progress(done, total, f"{problem.name} / {name}")
            t0 = time.perf_counter()
            result = plan(problem, planner=name, config=config)
            elapsed = time.perf_counter() - t0
            valid = False
            if result.plan is not None:
                valid = validate_plan(problem, result.plan).valid
            done += 1
            n_sets = len(result.plan.action_sets) if result.plan is not None else 0
            n_actions = result.plan.n_actions if result.plan is not None else 0
            yield Row(
                problem.name,
                name,
                result.success,
                valid,
                round(elapsed, 3),
                n_sets,
                n_actions,
                int(result.stats.get("shape_solves", 0)),
                result.reason,
            )
    if progress is not None:
        progress(total, total, "done")
