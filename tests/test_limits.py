"""Limits and faults of a planning run: the time limit, "no limit", engine processes that
never outlive the run, faithful statuses, progress stages and API type errors (issue 9).

The engine tests put a stand-in Fast Downward driver first on ``PYTHONPATH`` (a package
``up_fast_downward`` whose ``downward/fast-downward.py`` starts a grandchild and sleeps, or
exits with a code), so the real engine child (:mod:`tamp.symbolic.engine_child`) and the real kill
path are exercised on an engine that is still running when the signal comes.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

import tamp.planning
from domain import load_problem
from domain.model import Problem
from domain.progress import reporting
from tamp import PlannerConfig, PlanStatus, plan
from tamp.planning import NO_LIMIT_S, Deadline
from tamp.symbolic.certify import export_pddl
from tamp.symbolic.oracle import GeometricOracle

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(ROOT / "problems" / "two_cables.yaml")


def _fake_fd(root: Path, body: str) -> Path:
    """A package ``up_fast_downward`` under ``root`` whose driver script runs ``body``."""
    driver = root / "up_fast_downward" / "downward" / "fast-downward.py"
    driver.parent.mkdir(parents=True)
    (root / "up_fast_downward" / "__init__.py").write_text("")
    driver.write_text(textwrap.dedent(body))
    return root


_SLEEPING_FD = """
import subprocess, sys, time
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
time.sleep(120)
"""


def _group(pgid: int) -> list[int]:
    """Pids of the live (not zombie) processes of process group ``pgid``, from /proc."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(entry.name))
    return out


def _engine_children(pid: int) -> list[int]:
    """Pids of the engine children (``tamp/symbolic/engine_child.py``) of process ``pid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                cmdline = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(fields[1]) == pid and b"engine_child.py" in cmdline:
                out.append(int(entry.name))
    return out


def _wait_for(condition, timeout: float, what: str):  # type: ignore[no-untyped-def]
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        found = condition()
        if found:
            return found
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def test_large_and_infinite_limits_mean_no_limit() -> None:
    assert Deadline.after(1e7).end == math.inf
    assert Deadline.after(math.inf).timeout() is None
    assert PlannerConfig(time_limit_s=math.inf).deadline().remaining() == math.inf
    finite = Deadline.after(10.0)
    assert not finite.expired() and 0 < finite.remaining() <= 10.0
    timeout = finite.timeout(0.25)
    assert timeout is not None and timeout <= 2.5
    assert Deadline.after(NO_LIMIT_S).timeout() is not None
    assert Deadline(time.perf_counter() - 1).expired()


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"time_limit_s": float("nan")}, ValueError),
        ({"time_limit_s": -1.0}, ValueError),
        ({"time_limit_s": "2"}, TypeError),
        ({"time_limit_s": True}, TypeError),
        ({"seed": 1.5}, TypeError),
        ({"seed": "x"}, TypeError),
        ({"trace": 1}, TypeError),
        ({"max_iterations": 2.0}, TypeError),
        ({"rigidity": float("inf")}, ValueError),
    ],
)
def test_config_rejects_bad_types_and_values(kwargs: dict[str, object], error: type) -> None:
    with pytest.raises(error, match=next(iter(kwargs))):
        PlannerConfig(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("args", "kwargs"),
    [((None,), {}), (("two", 3), {}), (("two",), {"config": "x"}), (("two", ["fd"]), {})],
)
def test_plan_raises_type_error_for_wrong_types(
    two_cables: Problem, args: tuple[object, ...], kwargs: dict[str, object]
) -> None:
    args = tuple(two_cables if a == "two" else a for a in args)
    with pytest.raises(TypeError, match="must be"):
        plan(*args, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(("planner", "limit"), [("fd", math.inf), ("pyperplan", 1e7)])
def test_symbolic_planners_plan_without_a_limit(
    two_cables: Problem, planner: str, limit: float
) -> None:
    result = plan(two_cables, planner, PlannerConfig(time_limit_s=limit))
    assert result.status is PlanStatus.SOLVED, result.reason


def test_certification_stops_at_the_deadline(
    two_cables: Problem, monkeypatch: pytest.MonkeyPatch
) -> None:
    # a clock that moves one second per oracle call: the 10 s limit passes after 10 calls,
    # and the certification loop must stop there, long before the 43 candidates are judged
    now = [0.0]
    monkeypatch.setattr(tamp.planning, "time", SimpleNamespace(perf_counter=lambda: now[0]))
    certify = GeometricOracle.certify

    def ticking(self: GeometricOracle, cert):  # type: ignore[no-untyped-def]
        now[0] += 1.0
        return certify(self, cert)

    monkeypatch.setattr(GeometricOracle, "certify", ticking)
    result = plan(two_cables, "fd", PlannerConfig(time_limit_s=10))
    assert result.status is PlanStatus.TIMEOUT and result.plan is None
    assert result.stats["rounds"] == 0
    assert result.stats["oracle_calls"] <= 10 < result.stats["candidate_facts"]


def test_heuristic_timeout_has_the_timeout_status() -> None:
    paper = load_problem(ROOT / "problems" / "paper_3x2.yaml")
    result = plan(paper, config=PlannerConfig(time_limit_s=1e-6))
    assert result.status is PlanStatus.TIMEOUT and result.plan is None


@pytest.mark.parametrize("planner", ["heuristic", "fd", "pyperplan"])
def test_an_infeasible_initial_state_is_infeasible(two_cables: Problem, planner: str) -> None:
    link = two_cables.interlinks[0]
    short = dataclasses.replace(two_cables, interlinks=(dataclasses.replace(link, length=0.01),))
    result = plan(short, planner)
    assert result.status is PlanStatus.INFEASIBLE, result.reason
    assert link.id in result.reason


def test_an_engine_crash_is_an_error(
    two_cables: Problem, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fake = _fake_fd(tmp_path / "fake", "import sys; sys.exit(37)\n")
    monkeypatch.setenv("PYTHONPATH", str(fake))
    result = plan(two_cables, "fd")
    assert result.status is PlanStatus.ERROR and result.plan is None
    assert "37" in result.reason


def test_an_engine_timeout_kills_its_process_group(
    two_cables: Problem, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from tamp.symbolic import planner as symbolic_planner

    monkeypatch.setenv("PYTHONPATH", str(_fake_fd(tmp_path / "fake", _SLEEPING_FD)))
    engine_tmp = tmp_path / "engine-tmp"
    engine_tmp.mkdir()
    monkeypatch.setattr(symbolic_planner.tempfile, "tempdir", str(engine_tmp))
    started: list[subprocess.Popen[str]] = []
    popen = subprocess.Popen

    def recording(*args, **kwargs):  # type: ignore[no-untyped-def]
        started.append(popen(*args, **kwargs))
        return started[-1]

    monkeypatch.setattr(symbolic_planner.subprocess, "Popen", recording)
    answer = symbolic_planner.child_engine("fast-downward")(_model(two_cables), 1.5)
    assert answer.status is PlanStatus.TIMEOUT and answer.steps is None
    assert len(started) == 1
    _wait_for(lambda: not _group(started[0].pid), 5, "the engine's group to end")
    assert list(engine_tmp.iterdir()) == []


def _model(problem: Problem):  # type: ignore[no-untyped-def]
    from domain.symbolic import build_up_problem, candidate_certificates

    return build_up_problem(problem, candidate_certificates(problem))


_PLAN_FD = """
import os, sys, warnings; warnings.simplefilter("ignore")
if "FAKE_FD" in os.environ:  # for the engine child only: this process has its sys.path
    os.environ["PYTHONPATH"] = os.environ["FAKE_FD"]
from domain import load_problem
from tamp import PlannerConfig, plan
problem = load_problem(sys.argv[1])
print("planning", flush=True)
plan(problem, "fd", PlannerConfig(time_limit_s=600))
"""


def _interrupt_fd_run(
    problem: str, sig: int, env: dict[str, str], wait_s: float, members: int
) -> None:
    """Run ``tamp.plan(problem, "fd")`` in a child python, send it ``sig`` once the engine's
    group has ``members`` processes, and check that no process of that group survives and
    that its temporary directory (under ``env['TMPDIR']``) is gone."""
    run = subprocess.Popen(
        [sys.executable, "-c", _PLAN_FD, problem],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        engine = _wait_for(lambda: _engine_children(run.pid), wait_s, "the engine child")[0]
        # the engine child leads its own group; wait for its engine to run inside it
        _wait_for(lambda: len(_group(engine)) >= members, 60, "the engine's processes")
        run.send_signal(sig)
        run.wait(timeout=30)
        _wait_for(lambda: not _group(engine), 5, "the engine's group to end")
        _wait_for(
            lambda: not list(Path(env["TMPDIR"]).iterdir()),
            5,
            f"the temp files to go: {list(Path(env['TMPDIR']).rglob('*'))}",
        )
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_a_signal_leaves_no_engine_process_or_file(tmp_path: Path, sig: int) -> None:
    # SIGINT raises KeyboardInterrupt in the planner, which kills the group on its way out;
    # SIGTERM (default action) and SIGKILL end it at once, and the orphaned engine child
    # kills the rest of its group and removes its files itself
    fake = _fake_fd(tmp_path / "fake", _SLEEPING_FD)
    engine_tmp = tmp_path / "tmp"
    engine_tmp.mkdir()
    env = {**os.environ, "FAKE_FD": str(fake), "TMPDIR": str(engine_tmp)}
    # the engine child, the stand-in driver and its grandchild
    _interrupt_fd_run(str(ROOT / "problems" / "two_cables.yaml"), sig, env, 60, 3)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_fast_downward_on_the_paper_scenario(tmp_path: Path, sig: int) -> None:
    # the real Fast Downward, started after the eager certification of paper_3x2
    engine_tmp = tmp_path / "tmp"
    engine_tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(engine_tmp)}
    # the engine child and Fast Downward's driver (its translator or search may follow)
    _interrupt_fd_run(str(ROOT / "problems" / "paper_3x2.yaml"), sig, env, 300, 2)


class _Recorder:
    def __init__(self) -> None:
        self.stages: list[tuple[str, int | None]] = []
        self.advanced: dict[str, int] = {}
        self._open: list[str] = []

    def start(self, name: str, total: int | None) -> None:
        self.stages.append((name, total))
        self._open.append(name)
        self.advanced[name] = 0

    def advance(self, n: int) -> None:
        self.advanced[self._open[-1]] += n

    def end(self) -> None:
        self._open.pop()


def test_progress_stages_name_the_long_work(two_cables: Problem, tmp_path: Path) -> None:
    recorder = _Recorder()
    with reporting(recorder):
        symbolic = plan(two_cables, "fd")
        heuristic = plan(two_cables, "heuristic")
    pddl = _Recorder()
    with reporting(pddl):
        export_pddl(two_cables, tmp_path)
    facts = symbolic.stats["candidate_facts"]
    assert [name for name, _ in pddl.stages] == [
        "ordering reference chains",
        f"certifying {facts} facts",
        "writing PDDL",
    ]
    assert pddl.advanced[f"certifying {facts} facts"] == facts
    assert symbolic.success and heuristic.success
    names = [name for name, _ in recorder.stages]
    assert (f"certifying {facts} facts", facts) in recorder.stages
    assert recorder.advanced[f"certifying {facts} facts"] == facts
    for name in ("ordering reference chains", "refinement round 1", "engine search (fd)"):
        assert name in names
    assert "replay/validate" in names
    goal = len(two_cables.goal)
    assert ("aligning reference points", goal) in recorder.stages
    assert recorder.advanced["aligning reference points"] == goal


def test_no_control_flow_branches_on_message_text() -> None:
    # outcomes carry a status enum; a reason or message is for people: no code searches it
    # (geometry's Shape.reason is a code of a fixed vocabulary, which may be compared whole)
    texts = {"reason", "message", "why", "failure"}

    def is_text(node: ast.AST) -> bool:
        name = node.attr if isinstance(node, ast.Attribute) else getattr(node, "id", "")
        return name in texts

    def searches_text(node: ast.AST) -> bool:
        if isinstance(node, ast.Compare):
            ops = node.ops
            substring = any(isinstance(op, ast.In | ast.NotIn) for op in ops)
            whole = any(isinstance(op, ast.Eq | ast.NotEq) for op in ops)
            operands = (node.left, *node.comparators)
            return (substring and any(is_text(n) for n in node.comparators)) or (
                whole
                and any(isinstance(n, ast.Attribute) and n.attr == "message" for n in operands)
            )
        return (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in ("startswith", "endswith", "find", "count", "index")
            and is_text(node.func.value)
        )

    offenders = [
        f"{path.relative_to(ROOT)}:{node.lineno}"
        for folder in ("tamp", "domain")
        for path in sorted((ROOT / folder).rglob("*.py"))
        for node in ast.walk(ast.parse(path.read_text()))
        if searches_text(node)
    ]
    assert offenders == []
