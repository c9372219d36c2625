"""Two runs of the same tasks side by side: their rows matched by task, and what changed.

A row's verdict is its status and the validator's two verdicts (:data:`VERDICT`); its facts
add the plan's action sets (:data:`FACTS`). Rows are matched by (problem file, planner,
seed), so the same problem name in two suites stays two tasks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from tamp.suite.results import read_results
from tamp.suite.rows import Row

VERDICT = ("status", "valid", "motion_valid")
"""The row fields that make its verdict."""

FACTS = (*VERDICT, "action_sets")
"""The row fields compared: the verdict and the plan's length."""


def read_rows(path: str | Path, suffix: str = "") -> list[Row]:
    """The rows of a results file (:func:`tamp.suite.results.read_results`), each planner's
    name suffixed with ``suffix`` (to set two runs of one planner side by side, e.g. one
    with ``--optimize``)."""
    rows = read_results(path).rows
    return [replace(r, planner=r.planner + suffix) for r in rows] if suffix else list(rows)


def facts(row: Row | None) -> tuple[Any, ...]:
    """The :data:`FACTS` of ``row`` (the status by value); all None for a missing row."""
    if row is None:
        return (None,) * len(FACTS)
    return tuple(getattr(row, f).value if f == "status" else getattr(row, f) for f in FACTS)


@dataclass(frozen=True, slots=True)
class Paired:
    """The rows of one task (``key``: file, planner, seed) in run ``a`` and run ``b``
    (None where that run has none)."""

    key: tuple[str, str, int]
    a: Row | None
    b: Row | None

    @property
    def verdict_differs(self) -> bool:
        """True when the status or a verdict differs (or one run lacks the task)."""
        return facts(self.a)[: len(VERDICT)] != facts(self.b)[: len(VERDICT)]

    @property
    def differs(self) -> bool:
        """True when any of the :data:`FACTS` differs."""
        return facts(self.a) != facts(self.b)


def paired(a: Sequence[Row], b: Sequence[Row]) -> list[Paired]:
    """Every task of either run, sorted by key, with its row in each (the last one when a
    run repeats a task)."""
    left = {r.key: r for r in a}
    right = {r.key: r for r in b}
    return [Paired(k, left.get(k), right.get(k)) for k in sorted(left.keys() | right.keys())]


@dataclass(frozen=True, slots=True)
class SideBySide:
    """Rows of one or more runs as a table: ``planners`` and ``files`` in order of first
    appearance, ``cells`` the row of each (file, planner)."""

    planners: list[str]
    files: list[str]
    cells: dict[tuple[str, str], Row]

    def of(self, file: str, planner: str) -> Row | None:
        """The row of ``file`` by ``planner``, None when it has none."""
        return self.cells.get((file, planner))

    def any(self, file: str) -> Row:
        """A row of ``file`` (for the problem's size)."""
        return next(r for (f, _), r in self.cells.items() if f == file)


def side_by_side(rows: Sequence[Row]) -> SideBySide:
    """:class:`SideBySide` of ``rows`` (the last row of a (file, planner) wins)."""
    return SideBySide(
        list(dict.fromkeys(r.planner for r in rows)),
        list(dict.fromkeys(r.file for r in rows)),
        {(r.file, r.planner): r for r in rows},
    )
