"""Two runs side by side (tamp.suite.compare, which bench/out_of_plane_verdicts.py prints):
rows are matched by file, planner and seed, and a verdict change is told from a change of
length; and the solver's default options, which that bench sets, are read at call time."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import geometry.solve
from geometry import Pose, RodParams, SolverOptions, solve_segment
from tamp.suite.compare import facts, paired, read_rows
from tamp.suite.results import ResultsWriter
from tamp.suite.rows import Row, RowStatus


def _row(file: str, valid: bool, sets: int, planner: str = "heuristic") -> Row:
    return Row(
        file=file,
        problem=Path(file).stem,
        planner=planner,
        seed=0,
        status=RowStatus.SOLVED,
        success=True,
        valid=valid,
        motion_valid=valid,
        time_s=1.0,
        action_sets=sets,
    )


def test_rows_are_matched_by_file_and_verdict_changes_told_from_length_changes() -> None:
    # the same problem name in two suites is two tasks; one verdict changes, one length
    on = [_row("a/p.yaml", True, 4), _row("b/p.yaml", True, 4)]
    off = [_row("a/p.yaml", False, 4), _row("b/p.yaml", True, 5)]
    pairs = paired(on, off)
    assert [p.key[0] for p in pairs] == ["a/p.yaml", "b/p.yaml"]
    assert [p.verdict_differs for p in pairs] == [True, False]
    assert [p.differs for p in pairs] == [True, True]
    assert facts(pairs[1].b) == ("solved", True, True, 5)


def test_a_task_only_one_run_has_differs_in_verdict() -> None:
    (pair,) = paired([_row("a/p.yaml", True, 4)], [])
    assert pair.b is None and facts(None) == (None,) * 4
    assert pair.verdict_differs and pair.differs
    same = paired([_row("a/p.yaml", True, 4)], [_row("a/p.yaml", True, 4)])
    assert not same[0].differs


def test_rows_read_back_with_their_planner_suffixed(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    with ResultsWriter(path, {"suites": ["synthetic"]}) as out:
        out.write(_row("a/p.yaml", True, 4))
    (row,) = read_rows(path, "-opt")
    assert row.planner == "heuristic-opt" and row.action_sets == 4
    assert read_rows(path)[0].planner == "heuristic"


def test_the_solvers_default_options_are_read_at_call_time(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # issue 21's light tilted case: stable in its plane, unstable out of it; with the
    # default's out-of-plane check off, a call without options returns the planar shape
    rod = RodParams(2.0, 0.5, 0.375, 8.0 * 0.5 / 8.0)
    th0, th1, ratio, phi = 0.576, -1.663, 0.542, 0.512
    start = Pose([0, 0, 0], [math.cos(th0), 0, math.sin(th0)])
    chord = [ratio * 2 * math.cos(phi), 0, ratio * 2 * math.sin(phi)]
    end = Pose(chord, [math.cos(th1), 0, math.sin(th1)], math.pi)
    assert not solve_segment(start, end, rod).planar
    monkeypatch.setattr(geometry.solve, "DEFAULT_OPTIONS", SolverOptions(out_of_plane=False))
    assert solve_segment(start, end, rod).planar
