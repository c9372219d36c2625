"""Nothing lost: outputs never overwrite inputs, a failed write changes nothing and names the
file; ``bench`` exit codes and rows; ``render --step K`` through the command line."""

from __future__ import annotations

import json
import os
import resource
import stat
from pathlib import Path

import pytest
from conftest import CliRunner

import tamp.suite
from domain import Plan, Problem, ReleaseManipulator
from tamp.cli import main
from tamp.planning import PlannerConfig, PlanResult, PlanStatus


@pytest.fixture
def example(problems_dir: Path, tmp_path: Path) -> Path:
    """A copy of the shipped two-cable problem in ``tmp_path``."""
    path = tmp_path / "X.yaml"
    path.write_bytes((problems_dir / "two_cables.yaml").read_bytes())
    return path


def error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert err, "no message on stderr"
    return err[-1]


@pytest.mark.parametrize("command", ["plan", "bench"])
@pytest.mark.parametrize("link", ["same", "symlink", "hardlink"])
def test_an_output_that_is_an_input_is_refused(
    example: Path, capsys: pytest.CaptureFixture[str], command: str, link: str
) -> None:
    before = example.read_bytes()
    out = example
    if link == "symlink":
        out = example.with_name("link.yaml")
        out.symlink_to(example.name)
    elif link == "hardlink":
        out = example.with_name("hard.yaml")
        os.link(example, out)
    assert main([command, str(example), "-o", str(out)]) == 2
    line = error_line(capsys)
    assert line.startswith(f"dlotamp: error: {out}: ") and "is the input problem file" in line
    assert example.read_bytes() == before


def test_render_refuses_to_draw_over_its_input(
    example: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    problem = example.rename(example.with_suffix(".png"))  # YAML under a picture's name
    before = problem.read_bytes()
    assert main(["render", str(problem), "-o", str(problem)]) == 2
    assert "is the input problem file" in error_line(capsys)
    assert problem.read_bytes() == before


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("command", ["plan", "bench"])
def test_a_full_device_names_the_file(
    example: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    assert main([command, str(example), "-o", "/dev/full"]) == 2
    assert error_line(capsys) == "dlotamp: error: /dev/full: No space left on device"
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # written in place, never replaced


def test_a_device_output_is_written_in_place(example: Path) -> None:
    assert main(["plan", str(example), "-o", os.devnull]) == 0
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


def _limit_file_size() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (64, 64))


@pytest.mark.parametrize(
    ("command", "name"), [("plan", "out.json"), ("bench", "out.json"), ("render", "out.png")]
)
def test_a_failed_write_leaves_the_previous_output(
    run_cli: CliRunner, example: Path, command: str, name: str
) -> None:
    """Under ``ulimit -f`` (64 bytes) every output is too large: exit 2, the file named, the
    previous file byte for byte, no temporary file left."""
    out = example.parent / name
    out.write_bytes(b"previous")
    proc = run_cli(command, example, "-o", out, preexec_fn=_limit_file_size)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.strip().splitlines()[-1] == f"dlotamp: error: {out}: File too large"
    assert out.read_bytes() == b"previous"
    assert sorted(p.name for p in example.parent.iterdir()) == sorted(["X.yaml", name])


def _invalid_planner(problem: Problem, planner: str, config: PlannerConfig) -> PlanResult:
    """A planner that returns a plan the validator rejects (m1 releases nothing)."""
    plan = Plan(problem.name, ((ReleaseManipulator("m1"),),))
    return PlanResult(plan, PlanStatus.SOLVED)


def test_bench_exits_1_when_a_returned_plan_is_invalid(
    example: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(tamp.suite, "plan", _invalid_planner)
    assert main(["bench", str(example), "--json"]) == 1
    (row,) = json.loads(capsys.readouterr().out)["rows"]
    assert row["status"] == "invalid-plan" and row["success"] and not row["valid"]


def test_bench_rows_of_an_infeasible_and_a_feasible_problem(
    example: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    taut = example.with_name("taut.yaml")
    text = example.read_text().replace("length: 0.4}", "length: 0.25}", 1)
    taut.write_text(text.replace("name: two-cables", "name: taut-link", 1))
    assert main(["bench", str(example.parent), "--json"]) == 0
    rows = {r["problem"]: r for r in json.loads(capsys.readouterr().out)["rows"]}
    assert rows["two-cables"]["status"] == "solved" and rows["two-cables"]["valid"]
    bad = rows["taut-link"]
    assert bad["status"] == "infeasible" and not bad["success"]
    assert "interlinks[0]" in bad["reason"] and "taut in the initial state" in bad["reason"]


def test_bench_refuses_a_malformed_file_before_running_anything(
    example: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    calls: list[str] = []

    def recording(problem: Problem, planner: str, config: PlannerConfig) -> PlanResult:
        calls.append(problem.name)
        return PlanResult(None, PlanStatus.NO_PLAN, "not run")

    monkeypatch.setattr(tamp.suite, "plan", recording)
    (example.parent / "zz_broken.yaml").write_text("format: dlotamp-problem/1\nname: x\n")
    assert main(["bench", str(example.parent)]) == 2
    assert "zz_broken.yaml" in error_line(capsys) and calls == []


def test_render_step_through_the_command_line(
    problems_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import domain.render

    titles: list[str] = []

    def recording(problem: Problem, state: object, title: str = "", **kw: object) -> bytes:
        titles.append(title)
        return b"png"

    monkeypatch.setattr(domain.render, "png_bytes", recording)
    problem, plan = problems_dir / "two_cables.yaml", problems_dir / "two_cables.plan.json"
    for step in ("0", "1", "-1"):
        out = tmp_path / f"s{step}.png"
        assert main(["render", str(problem), str(plan), "-o", str(out), "--step", step]) == 0
        assert out.read_bytes() == b"png"
    assert "after set 0:" in titles[0] and "grasp(m1, c1g1)" in titles[0]
    assert "after set 1:" in titles[1] and "clamp(m1→k1)" in titles[1]
    assert "initial state" in titles[2]
