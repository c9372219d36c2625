"""The report of a results file: the growth-exponent fit recovers a known exponent, the
coverage counts follow the rows, and ``dlotamp report`` writes the page and its figures."""

from __future__ import annotations

from pathlib import Path

import pytest

from tamp.cli import main
from tamp.suite import ResultsWriter, Row, RowStatus, read_results
from tamp.suite.figures import fit_exponent
from tamp.suite.report import coverage, write_report

PNG = b"\x89PNG\r\n\x1a\n"


def synthetic(planner: str, n: int, status: RowStatus, **kw: object) -> Row:
    """A row of a problem with ``n`` cables and ``2n`` interlinks, time 0.01·n^2.5 s."""
    values: dict = dict(  # type: ignore[type-arg]
        file=f"p{n}.yaml",
        problem=f"p{n}",
        planner=planner,
        seed=0,
        status=status,
        success=status in (RowStatus.SOLVED, RowStatus.INVALID_PLAN),
        valid=status is RowStatus.SOLVED,
        motion_valid=status is RowStatus.SOLVED,
        time_s=0.01 * n**2.5,
        action_sets=n,
        actions=2 * n,
        shape_solves=10 * n,
        oracle_calls=n,
        cables=n,
        interlinks=2 * n,
        family="bay" if n % 2 else "chain",
        expected="feasible",
    )
    values.update(kw)
    return Row(**values)  # type: ignore[arg-type]


def test_the_fit_recovers_a_known_exponent() -> None:
    sizes = [2, 4, 8, 16, 32]
    fit = fit_exponent(sizes, [0.003 * n**1.7 for n in sizes])
    assert fit is not None and fit.points == 5
    assert fit.exponent == pytest.approx(1.7, abs=1e-9)
    assert fit.prefactor == pytest.approx(0.003, rel=1e-9)
    assert fit_exponent([3, 3, 3], [1.0, 2.0, 3.0]) is None  # one size: no slope
    assert fit_exponent([1, 2], [0.0, 1.0]) is None  # a zero time is left out


def rows() -> list[Row]:
    out = [synthetic("heuristic", n, RowStatus.SOLVED, motion_valid=n < 8) for n in (2, 3, 4, 6, 8)]
    out += [synthetic("tamp", n, RowStatus.SOLVED, action_sets=max(n - 1, 1)) for n in (2, 3, 4)]
    out.append(synthetic("tamp", 6, RowStatus.TIMEOUT, time_s=60.0))
    out.append(
        synthetic("tamp", 8, RowStatus.NO_PLAN, expected="infeasible", file="q.yaml", problem="q")
    )
    return out


def test_coverage_counts_follow_the_rows() -> None:
    c = coverage(rows(), "tamp")
    assert (c.tasks, c.solved, c.valid, c.motion_valid) == (5, 3, 3, 3)
    assert coverage(rows(), "heuristic").motion_valid == 4
    assert (c.feasible_solved, c.feasible) == (3, 4)
    assert (c.infeasible_proven, c.infeasible) == (1, 1)
    assert c.by_status["timeout"] == 1 and c.by_status["error"] == 0


def test_report_writes_the_page_and_figures(tmp_path: Path) -> None:
    results = tmp_path / "r.jsonl"
    with ResultsWriter(results, {"suites": ["synthetic"], "time_limit_s": 60.0}) as w:
        for row in rows():
            w.write(row)
    out = tmp_path / "report"
    written = write_report(read_results(results), out, source=str(results))
    names = sorted(p.name for p in written)
    assert names == sorted(
        ["report.md", "report.html", "time_vs_size.png", "plan_quality.png", "effort.png"]
        + ["coverage_by_family.png"]
    )
    for path in written:
        if path.suffix == ".png":
            assert path.read_bytes().startswith(PNG)
    md = (out / "report.md").read_text()
    assert "| heuristic | 5 | 5 | 5 | 4 | 5/5 | - |" in md
    assert "| tamp | 5 | 3 | 3 | 3 | 3/4 | 1/1 | 1 | 1 | 0 | 0 | 0 |" in md
    assert "heuristic against cables: t ∝ n^2.50 (5 runs)" in md
    for name in ("time_vs_size.png", "plan_quality.png", "effort.png", "coverage_by_family.png"):
        assert f"]({name})" in md and f'src="{name}"' in (out / "report.html").read_text()


def test_report_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    results = tmp_path / "r.jsonl"
    with ResultsWriter(results, {}) as w:
        for row in rows():
            w.write(row)
    assert main(["report", str(results), "-o", str(tmp_path / "out")]) == 0
    assert f"wrote {tmp_path / 'out' / 'report.md'}" in capsys.readouterr().out
    (tmp_path / "bad.jsonl").write_text('{"format": "dlotamp-bench/1"}\n')
    assert main(["report", str(tmp_path / "bad.jsonl"), "-o", str(tmp_path / "x")]) == 2
    assert "bad.jsonl: line 1: not a dlotamp-results/1 header" in capsys.readouterr().err


def _report_of(tmp_path: Path, rows: list[Row], header: dict[str, object]) -> str:
    """The report.md of ``rows`` written through the CLI (exit 0 asserted)."""
    results = tmp_path / "r.jsonl"
    with ResultsWriter(results, header) as w:
        for row in rows:
            w.write(row)
    assert main(["report", str(results), "-o", str(tmp_path / "out"), "-q"]) == 0
    for name in ("time_vs_size.png", "plan_quality.png", "effort.png"):
        assert (tmp_path / "out" / name).read_bytes().startswith(PNG)
    return (tmp_path / "out" / "report.md").read_text()


@pytest.mark.parametrize("status", [RowStatus.INFEASIBLE, RowStatus.TIMEOUT, RowStatus.NO_PLAN])
def test_a_results_file_without_a_valid_plan_gets_a_report(
    tmp_path: Path, status: RowStatus
) -> None:
    rows = [
        synthetic(p, n, status, time_s=0.0 if status is RowStatus.INFEASIBLE else 60.0)
        for p in ("heuristic", "tamp")
        for n in (2, 3)
    ]
    md = _report_of(tmp_path, rows, {"suites": ["x"]})
    assert "No valid plans: nothing to draw." in md
    assert "No valid plans of heuristic and another planner on one problem." in md


def test_the_largest_values_the_reader_accepts_get_a_report(tmp_path: Path) -> None:
    from tamp.suite.rows import MAX_COUNT, MAX_MEASURE

    big = dict(
        action_sets=MAX_COUNT, actions=MAX_COUNT, shape_solves=MAX_COUNT, oracle_calls=MAX_COUNT
    )
    rows = [
        synthetic("heuristic", 1, RowStatus.SOLVED, time_s=1e-3, **big),
        synthetic("heuristic", 2, RowStatus.SOLVED, time_s=MAX_MEASURE, cables=MAX_COUNT, **big),
        synthetic(
            "tamp",
            2,
            RowStatus.SOLVED,
            time_s=MAX_MEASURE,
            cables=MAX_COUNT - 1,
            interlinks=MAX_COUNT,
            peak_rss_mb=MAX_MEASURE,
            **big,
        ),
    ]
    assert "| heuristic | 2 | 2 | 2 |" in _report_of(tmp_path, rows, {})


def test_a_header_of_other_types_is_reported_as_it_is(tmp_path: Path) -> None:
    md = _report_of(tmp_path, rows(), {"suites": 5, "jobs": "two"})
    assert "(suites: 5;" in md and "with two jobs" in md


def test_the_report_keeps_one_row_per_task(tmp_path: Path) -> None:
    twice = [*rows(), *rows()]  # a run repeated onto the same file
    md = _report_of(tmp_path, twice, {})
    assert "| tamp | 5 | 3 | 3 | 3 | 3/4 | 1/1 | 1 | 1 | 0 | 0 | 0 |" in md


def test_a_simulated_run_gets_a_coverage_column_of_its_sim_verdicts(tmp_path: Path) -> None:
    rows = [
        synthetic("heuristic", 2, RowStatus.SOLVED, sim_valid=True),
        synthetic("heuristic", 3, RowStatus.SOLVED, sim_valid=False),
        synthetic("tamp", 2, RowStatus.SOLVED),  # not simulated
        synthetic("tamp", 3, RowStatus.NO_PLAN),
    ]
    md = _report_of(tmp_path, rows, {"suites": ["x"]})
    header = next(line for line in md.splitlines() if line.startswith("| planner"))
    assert "valid in MuJoCo / simulated" in header
    cells = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("|")}
    assert cells["heuristic"].rstrip(" |").endswith("1/2")
    assert cells["tamp"].rstrip(" |").endswith("-")
    # without --simulate the column is absent
    plain = _report_of(tmp_path / "plain", [synthetic("heuristic", 2, RowStatus.SOLVED)], {})
    assert "MuJoCo" not in plain
