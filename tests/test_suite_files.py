"""Results files under concurrency and resume (issue 20): one writer at a time, appends with
O_APPEND, rows keyed by a path that does not depend on the working directory, error rows
retried, an empty file resumable, values a run cannot produce refused with their line;
out-of-memory rows; a Dask scheduler that is not one refused in one line before the results
file is touched; every returned plan kept with ``--plans``."""

from __future__ import annotations

import fcntl
import json
import os
import re
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from domain import InputError, load_plan, validate_plan
from tamp.cli import main
from tamp.planner import PLANNERS, PlannerConfig
from tamp.suite import ResultsWriter, Row, RowStatus, make_tasks, read_results, run_task
from tamp.suite import dask as suite_dask

TESTS = Path(__file__).parent
ONE = "two_cables.yaml"


@pytest.fixture
def suite(problems_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A suite folder of one small shipped problem, and the ``instant`` planner."""
    folder = tmp_path / "suite"
    folder.mkdir()
    (folder / ONE).write_bytes((problems_dir / ONE).read_bytes())
    monkeypatch.syspath_prepend(str(TESTS))
    monkeypatch.setitem(PLANNERS, "instant", ("fake_planners", "instant"))
    return folder


def _row(file: str, status: RowStatus, planner: str = "instant") -> Row:
    return Row(file, "two_cables", planner, 0, status, False, False, False, 0.5)


def test_a_second_writer_is_refused_in_one_line(
    suite: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = suite.parent / "r.jsonl"
    with ResultsWriter(out, {"planners": ["instant"]}) as first:
        assert first.fd is not None and fcntl.fcntl(first.fd, fcntl.F_GETFL) & os.O_APPEND
        code = main(["bench", str(suite), "--planners", "instant", "-q", "-o", str(out)])
        assert code == 2
        err = capsys.readouterr().err.strip()
        assert err == f"dlotamp: error: {out}: another dlotamp bench is writing this results file"
        code = main(["bench", str(suite), "--planners", "instant", "-o", str(out), "--resume"])
        assert code == 2
        first.write(_row(str(suite / ONE), RowStatus.NO_PLAN))
    results = read_results(out)  # the first writer's file, whole
    assert results.header["planners"] == ["instant"] and len(results.rows) == 1


def test_resume_from_another_directory_runs_nothing_again(
    suite: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(suite.parent)
    out = suite.parent / "r.jsonl"
    assert main(["bench", "suite", "--planners", "instant", "-q", "-o", "r.jsonl"]) == 0
    capsys.readouterr()
    before = out.read_bytes()
    elsewhere = suite.parent / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    args = ["bench", "../suite", "--planners", "instant", "-q", "-o", "../r.jsonl", "--resume"]
    assert main([*args, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert len(rows) == 1 and out.read_bytes() == before  # nothing ran again


def test_resume_retries_error_rows_and_the_report_keeps_the_last(
    suite: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(suite.parent)
    out = suite.parent / "r.jsonl"
    with ResultsWriter(out, {"cwd": str(suite.parent)}) as writer:
        writer.write(_row(f"suite/{ONE}", RowStatus.ERROR))  # a worker killed mid-task
    args = ["bench", "suite", "--planners", "instant", "-q", "-o", "r.jsonl", "--resume"]
    assert main([*args, "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)["rows"]
    assert row["status"] == "no-plan"
    results = read_results(out)
    assert [r.status for r in results.rows] == [RowStatus.ERROR, RowStatus.NO_PLAN]
    assert [r.status for r in results.latest()] == [RowStatus.NO_PLAN]
    assert main(["report", str(out), "-o", "rep", "-q"]) == 0
    assert "| instant | 1 |" in Path("rep/report.md").read_text()  # one run, not two
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    usage = " ".join(capsys.readouterr().out.split())
    assert "whose row is an error (a crashed or killed worker) run again" in usage


def test_an_empty_results_file_is_resumable(suite: Path) -> None:
    out = suite.parent / "r.jsonl"
    out.touch()  # a run killed before its header
    args = ["bench", str(suite), "--planners", "instant", "-q", "-o", str(out), "--resume"]
    assert main(args) == 0
    results = read_results(out)
    assert results.header["planners"] == ["instant"] and len(results.rows) == 1


@pytest.mark.parametrize(
    ("value", "message"),
    [("NaN", "time_s: expected 0 to 1e+09, got nan"), ("-1.5", "time_s: expected 0 to 1e+09")],
)
def test_nan_or_negative_times_are_refused_with_their_line(
    suite: Path, value: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    out = suite.parent / "r.jsonl"
    with ResultsWriter(out, {}) as writer:
        writer.write(_row("a.yaml", RowStatus.NO_PLAN))
        writer.write(_row("b.yaml", RowStatus.NO_PLAN))
    lines = out.read_text().splitlines()
    lines[2] = lines[2].replace('"time_s":0.5', f'"time_s":{value}')
    out.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=re.escape(f"line 3: {message}")):
        read_results(out)  # the last line, whole: not mistaken for a torn write
    assert main(["report", str(out), "-o", str(suite.parent / "rep")]) == 2
    assert capsys.readouterr().err.startswith(f"dlotamp: error: {out}: line 3: time_s: ")


def test_running_out_of_memory_anywhere_is_an_out_of_memory_row(
    suite: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import tamp.suite.task

    def no_memory(problem: object) -> None:
        raise MemoryError

    monkeypatch.setattr(tamp.suite.task, "check_initial_state", no_memory)
    problem_file = suite / ONE
    from domain import load_problem

    problem = load_problem(problem_file, geometry=False)
    (task,) = make_tasks([problem_file], [problem], ["instant"], PlannerConfig())
    row = run_task(task)
    assert row.status is RowStatus.OUT_OF_MEMORY and row.reason == "out of memory"


@pytest.mark.slow
def test_a_memory_limit_gives_out_of_memory_rows_without_a_traceback(suite: Path) -> None:
    out = suite.parent / "r.jsonl"
    args = ["bench", str(suite), "--planners", "heuristic", "--executor", "process"]
    args += ["--memory-limit", "300", "-q", "-o", str(out)]
    code = "import sys; sys.path.insert(0, sys.argv[1]); from tamp.cli import main; "
    code += "sys.exit(main(sys.argv[2:]))"
    proc = subprocess.run([sys.executable, "-c", code, str(TESTS), *args], capture_output=True)
    assert proc.returncode == 0, proc.stderr.decode()[-2000:]
    assert b"Traceback" not in proc.stderr
    (row,) = read_results(out).rows
    assert row.status in (RowStatus.OUT_OF_MEMORY, RowStatus.SOLVED), row


@pytest.fixture
def listener(request: pytest.FixtureRequest) -> Iterator[str]:
    """A local TCP listener that never answers (``silent``) or answers HTTP (``http``)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    stop = threading.Event()
    held: list[socket.socket] = []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            held.append(conn)
            if request.param == "http":
                try:
                    conn.recv(65536)
                    conn.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello" * 50)
                except OSError:
                    pass

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    stop.set()
    thread.join(5)
    for conn in held:
        conn.close()
    server.close()


@pytest.mark.parametrize(
    "listener", [pytest.param("silent", marks=pytest.mark.slow), "http"], indirect=True
)
def test_a_scheduler_that_is_not_one_is_refused_before_the_file_is_touched(
    suite: Path,
    listener: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    pytest.importorskip("distributed")
    monkeypatch.setattr(suite_dask, "CONNECT_TIMEOUT_S", 2.0)
    out = suite.parent / "r.jsonl"
    out.write_text("precious\n")
    args = ["bench", str(suite), "--planners", "instant", "-o", str(out), "--resume"]
    assert main([*args, "--executor", "dask", "--scheduler", listener]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"dlotamp: error: --scheduler {listener}: cannot connect") and (
        "\n" not in err
    )
    assert out.read_text() == "precious\n"


def test_a_scheduler_address_of_no_dask_scheme_is_refused(
    suite: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("distributed")
    out = suite.parent / "r.jsonl"
    args = ["bench", str(suite), "--planners", "instant", "-o", str(out)]
    assert main([*args, "--executor", "dask", "--scheduler", "garbage://x"]) == 2
    err = capsys.readouterr().err.strip()
    assert "not a Dask scheduler address: 'garbage://x'" in err and "\n" not in err
    assert not out.exists()


def test_bench_keeps_every_returned_plan(suite: Path, problems_dir: Path) -> None:
    (suite / "tutorial.yaml").write_bytes((problems_dir / "tutorial.yaml").read_bytes())
    plans = suite.parent / "plans"
    args = ["bench", str(suite), "--planners", "heuristic,instant", "--seed", "3", "-q"]
    assert main([*args, "--plans", str(plans), "-o", str(suite.parent / "r.jsonl")]) == 0
    rows = read_results(suite.parent / "r.jsonl").rows
    solved = {(Path(r.file).stem, r.planner) for r in rows if r.success}
    assert solved  # the heuristic solves these two
    kept = sorted(p.name for p in plans.iterdir())
    assert kept == sorted(f"{stem}--{planner}--seed3.json" for stem, planner in solved)
    for stem, planner in solved:
        from domain import load_problem

        problem = load_problem(suite / f"{stem}.yaml")
        plan = load_plan(plans / f"{stem}--{planner}--seed3.json")
        assert validate_plan(problem, plan).valid_at_set_ends


def test_every_plan_status_is_a_row_status_of_the_same_value() -> None:
    # RowStatus extends PlanStatus by value (a row's status is the planner's, or one the
    # runner adds): a new PlanStatus without its row status fails here, not in a worker
    from tamp.planning import PlanStatus
    from tamp.suite.rows import RowStatus

    for status in PlanStatus:
        assert RowStatus.of(status).value == status.value
    extra = {s.value for s in RowStatus} - {s.value for s in PlanStatus}
    assert extra == {"invalid-plan", "out-of-memory"}
