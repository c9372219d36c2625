"""bench/out_of_plane_verdicts.py, the count of suite verdicts with the out-of-plane check on
and off (issue 21): the default it sets reaches the solver, rows are matched by file."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

import geometry.solve

ROOT = Path(__file__).resolve().parents[1]


def _tool() -> ModuleType:
    path = ROOT / "bench" / "out_of_plane_verdicts.py"
    spec = importlib.util.spec_from_file_location("verdicts", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _write(path: Path, rows: list[dict[str, object]]) -> Path:
    path.write_text("\n".join(json.dumps(r) for r in [{"format": "dlotamp-results/1"}, *rows]))
    return path


def _row(file: str, valid: bool, sets: int) -> dict[str, object]:
    verdicts = {"status": "solved", "valid": valid, "motion_valid": valid, "action_sets": sets}
    return {"file": file, "problem": Path(file).stem, "planner": "heuristic", "seed": 0, **verdicts}


def test_rows_are_matched_by_file_and_verdict_changes_counted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the same problem name in two suites is two rows; one verdict changes, one plan length
    on = _write(tmp_path / "on.jsonl", [_row("a/p.yaml", True, 4), _row("b/p.yaml", True, 4)])
    off = _write(tmp_path / "off.jsonl", [_row("a/p.yaml", False, 4), _row("b/p.yaml", True, 5)])
    assert _tool().compare(on, off) == 0
    out = capsys.readouterr().out
    assert "a/p" in out and "b/p" in out
    assert out.count("VERDICT differs") == 1 and out.count("<- differs") == 1
    assert "2 rows; 1 differ in status or verdict" in out


def test_the_check_setting_reaches_the_solvers_default(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(geometry.solve, "DEFAULT_OPTIONS", geometry.solve.DEFAULT_OPTIONS)
    tool = _tool()
    assert tool.run("maybe", []) == 2
    rows = tmp_path / "rows.jsonl"
    problem = ROOT / "problems/suites/smoke/infeasible-0.yaml"
    assert tool.run("off", ["-q", "-o", str(rows), str(problem)]) == 0
    assert geometry.solve.DEFAULT_OPTIONS.out_of_plane is False
    assert "infeasible" in rows.read_text()
