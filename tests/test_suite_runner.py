"""The benchmark runner: rows and tasks pickle, the executors agree on the facts, a killed
run resumes without losing or repeating a row, a torn last line is dropped, and a hung,
crashing or memory-hungry task becomes a row instead of a lost suite."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from domain import InputError, load_problem
from tamp.cli import main
from tamp.planner import PLANNERS, PlannerConfig
from tamp.suite import (
    ExecutorOptions,
    ExecutorUnavailable,
    ResultsWriter,
    Row,
    RowStatus,
    in_task_order,
    load_suites,
    make_tasks,
    pending_tasks,
    read_results,
    run_task,
    run_tasks,
    suite_files,
)
from tamp.suite.executors import get_executor
from tamp.suite.rows import row_from_data

ROOT = Path(__file__).parents[1]
TESTS = Path(__file__).parent
SMALL = ("two_cables.yaml", "tutorial.yaml", "ring3.yaml")


@pytest.fixture
def suite(problems_dir: Path, tmp_path: Path) -> Path:
    """A suite folder of three small shipped problems."""
    folder = tmp_path / "suite"
    folder.mkdir()
    for name in SMALL:
        (folder / name).write_bytes((problems_dir / name).read_bytes())
    return folder


@pytest.fixture
def fake_planners(monkeypatch: pytest.MonkeyPatch) -> None:
    """The misbehaving planners of tests/fake_planners.py in the registry (workers find
    the module through sys.path, which spawned processes inherit)."""
    monkeypatch.syspath_prepend(str(TESTS))
    for name in ("sleep_forever", "crash", "hog", "slow"):
        monkeypatch.setitem(PLANNERS, name, ("fake_planners", name))


def tasks_of(folder: Path, planners: list[str], limit: float = 60.0) -> list:  # type: ignore[type-arg]
    files = suite_files([folder])
    return make_tasks(files, load_suites(files), planners, PlannerConfig(time_limit_s=limit))


def test_rows_and_tasks_pickle_and_round_trip_through_json(suite: Path) -> None:
    (task,) = [t for t in tasks_of(suite, ["heuristic"]) if t.file.endswith(SMALL[0])]
    back = pickle.loads(pickle.dumps(task))
    assert back == task and back.entry == PLANNERS["heuristic"]
    row = run_task(back)
    assert row.status is RowStatus.SOLVED and row.valid and row.action_sets > 0
    assert pickle.loads(pickle.dumps(row)) == row
    carried = pickle.loads(pickle.dumps(row)).plan  # the plan crosses the process boundary
    assert carried is not None and len(carried.action_sets) == row.action_sets
    assert "plan" not in row.to_data()
    assert row_from_data(json.loads(json.dumps(row.to_data())), "x") == row
    with pytest.raises(ValueError, match="x: status: 'done' is not one of"):
        row_from_data({**row.to_data(), "status": "done"}, "x")
    with pytest.raises(ValueError, match="unknown row field 'colour'"):
        row_from_data({**row.to_data(), "colour": 1}, "x")


def facts(rows: list[Row], tasks: list) -> list[tuple[object, ...]]:  # type: ignore[type-arg]
    ordered = in_task_order(rows, tasks)
    assert len(ordered) == len(tasks) == len(rows)
    return [r.facts() for r in ordered]


@pytest.mark.slow
def test_serial_and_process_rows_have_the_same_facts(suite: Path) -> None:
    tasks = tasks_of(suite, ["heuristic"])
    serial = facts(list(run_tasks(tasks, "serial")), tasks)
    process = facts(list(run_tasks(tasks, "process", ExecutorOptions(jobs=2))), tasks)
    assert process == serial
    assert {f[4] for f in serial} == {RowStatus.SOLVED, RowStatus.NO_PLAN}  # ring3: no plan


@pytest.mark.slow
def test_dask_rows_have_the_same_facts_as_serial(suite: Path) -> None:
    pytest.importorskip("distributed")
    tasks = tasks_of(suite, ["heuristic", "tamp"])
    serial = facts(list(run_tasks(tasks, "serial")), tasks)
    dask = facts(list(run_tasks(tasks, "dask", ExecutorOptions(jobs=2))), tasks)
    assert dask == serial


@pytest.mark.slow
def test_hung_crashing_and_hungry_tasks_become_rows(suite: Path, fake_planners: None) -> None:
    """One worker: each bad task kills or breaks it, a fresh one runs the next task. The
    grace is long enough for a fresh worker to start within its task's hard limit (the
    clock runs from submission; a spawn that imports the planners took over 1 s once on a
    loaded CI machine, and the crash became a timeout)."""
    planners = ["sleep_forever", "crash", "hog", "heuristic"]
    tasks = [t for t in tasks_of(suite, planners, limit=0.5) if t.file.endswith(SMALL[0])]
    options = ExecutorOptions(jobs=1, grace_s=3.5, memory_mb=4096)
    rows = {r.planner: r for r in run_tasks(tasks, "process", options)}
    assert rows["sleep_forever"].status is RowStatus.TIMEOUT
    assert "hard wall limit of 4 s" in rows["sleep_forever"].reason
    assert rows["crash"].status is RowStatus.ERROR and "code 3" in rows["crash"].reason
    assert rows["hog"].status is RowStatus.OUT_OF_MEMORY
    assert rows["heuristic"].status is RowStatus.SOLVED and rows["heuristic"].valid


def test_a_planner_exception_is_an_error_row(suite: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(PLANNERS, "missing", ("no_such_module_here", "plan"))
    (task,) = [t for t in tasks_of(suite, ["missing"]) if t.file.endswith(SMALL[0])]
    (row,) = run_tasks([task], "serial")
    assert row.status is RowStatus.ERROR and "ModuleNotFoundError" in row.reason


def test_executor_registry_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(ValueError, match="unknown executor 'ray'; known executors: serial"):
        get_executor("ray", ExecutorOptions())
    with pytest.raises(ValueError, match="needs the dask executor"):
        get_executor("process", ExecutorOptions(scheduler="tcp://127.0.0.1:8786"))
    with pytest.raises(ValueError, match="memory limit needs the process or dask"):
        get_executor("serial", ExecutorOptions(memory_mb=100))
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    with pytest.raises(ExecutorUnavailable, match=r"install dlotamp\[dask\]"):
        get_executor("dask", ExecutorOptions())


def test_bench_without_dask_exits_2_naming_the_extra(
    suite: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["bench", str(suite), "--executor", "dask"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("dlotamp: error: --executor dask: ") and "dlotamp[dask]" in err


def test_a_torn_last_line_is_dropped_and_the_run_appends_after_it(suite: Path) -> None:
    out = suite.parent / "r.jsonl"
    tasks = tasks_of(suite, ["heuristic"])
    row = run_task(tasks[0])
    with ResultsWriter(out, {"planners": ["heuristic"]}) as writer:
        writer.write(row)
    whole = out.read_bytes()
    out.write_bytes(whole + json.dumps(row.to_data()).encode()[:40])  # killed mid-write
    results = read_results(out)
    assert results.torn and results.rows == (row,) and results.whole_bytes == len(whole)
    assert [t.key for t in pending_tasks(tasks, results.rows)] == [t.key for t in tasks[1:]]
    with ResultsWriter(out, {}, resume=True) as writer:
        writer.write(row)
    again = read_results(out)
    assert not again.torn and again.rows == (row, row)
    lines = out.read_bytes().split(b"\n")
    out.write_bytes(b"\n".join([lines[0], b"{oops", *lines[2:]]))  # a middle line broken
    with pytest.raises(InputError, match="r.jsonl: line 2: not JSON"):
        read_results(out)


def _bench(*args: str) -> list[str]:
    """The command line of ``dlotamp bench`` with the fake planners registered."""
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import tamp.planner as p; "
        "p.PLANNERS['slow'] = ('fake_planners', 'slow'); from tamp.cli import main; "
        "sys.exit(main(sys.argv[2:]))"
    )
    return [sys.executable, "-c", code, str(TESTS), "bench", *args]


@pytest.mark.slow
def test_a_killed_run_resumes_with_every_row_exactly_once(suite: Path) -> None:
    out = suite.parent / "results.jsonl"
    args = [str(suite), "--planners", "heuristic,slow", "-q", "-o", str(out)]
    proc = subprocess.Popen(_bench(*args), cwd=ROOT, stdout=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and out.read_bytes().count(b"\n") >= 2:  # header + a row
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    first = read_results(out).rows
    assert 1 <= len(first) < 2 * len(SMALL)
    resumed = subprocess.run(_bench(*args, "--resume", "--json"), cwd=ROOT, capture_output=True)
    assert resumed.returncode == 0, resumed.stderr
    rows = read_results(out).rows
    keys = [(Path(r.file).name, r.planner) for r in rows]
    assert sorted(keys) == sorted((f, p) for f in SMALL for p in ("heuristic", "slow"))
    assert rows[: len(first)] == first  # kept, not rerun
    assert len(json.loads(resumed.stdout)["rows"]) == 2 * len(SMALL)
    assert out.read_bytes().count(b'"format"') == 1  # one header


def test_bench_streams_jsonl_and_resume_skips_everything_done(
    suite: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = suite.parent / "r.jsonl"
    assert main(["bench", str(suite), "-o", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [Path(r["file"]).name for r in rows] == sorted(SMALL)
    before = out.read_bytes()
    assert main(["bench", str(suite), "-o", str(out), "--resume", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rows"] == rows and out.read_bytes() == before
    assert main(["bench", str(suite), "--resume"]) == 2
    assert "--resume: needs a JSON Lines results file" in capsys.readouterr().err


def test_a_suite_index_lists_its_files_in_order(suite: Path) -> None:
    (suite / "index.yaml").write_text(
        "format: dlotamp-suite/1\nproblems:\n  - {file: tutorial.yaml}\n  - {file: ring3.yaml}\n"
    )
    assert [p.name for p in suite_files([suite])] == ["tutorial.yaml", "ring3.yaml"]
    (suite / "index.yaml").write_text("format: dlotamp-suite/1\nproblems:\n  - {file: gone.yaml}\n")
    with pytest.raises(InputError, match=r"index.yaml: problems\[0\]: no such problem file"):
        suite_files([suite])


def test_a_row_names_its_problem_metadata(suite: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    problem = load_problem(suite / SMALL[0], geometry=False)
    (task,) = make_tasks([str(suite / SMALL[0])], [problem], ["heuristic"], PlannerConfig())
    labels = {"family": "bay", "expected": "feasible"}
    monkeypatch.setattr(type(problem), "metadata", labels, raising=False)
    row = run_task(task)
    assert (row.family, row.expected, row.cables, row.interlinks) == ("bay", "feasible", 2, 1)


def test_bench_builds_the_compiled_functions_before_any_task_runs(
    suite: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Workers are timed: none may meet an empty cache and compile while it plans."""
    import geometry.warm
    import tamp.suite

    events: list[str] = []
    monkeypatch.setattr(geometry.warm, "build_cache", lambda: events.append("build") or {})
    real_plan = tamp.suite.plan

    def plan(*args: object, **kwargs: object) -> object:
        events.append("plan")
        return real_plan(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(tamp.suite, "plan", plan)
    assert main(["bench", str(suite / SMALL[0]), "-q"]) == 0
    assert events == ["build", "plan"]
