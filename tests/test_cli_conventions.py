"""Command-line conventions: --version, -v/-q anywhere, --json documents, progress only on a
terminal, a closed pipe, SIGINT / SIGTERM. Process-level facts run ``python -m tamp``."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from importlib.metadata import version
from pathlib import Path

import pytest
from conftest import ROOT, CliRunner

from tamp.cli import build_parser, main

EXAMPLE = ROOT / "problems" / "two_cables.yaml"


def test_version_is_the_distribution_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.split() == ["dlotamp", version("dlotamp")]


@pytest.mark.parametrize("flag", ["-v", "--verbose", "-q", "--quiet", "--debug"])
def test_common_flags_go_before_or_after_the_subcommand(flag: str) -> None:
    dest = {"-v": "verbose", "-q": "quiet"}.get(flag, flag.lstrip("-"))
    parser = build_parser()
    for argv in ([flag, "check", "p.yaml"], ["check", "p.yaml", flag], ["check", flag, "p.yaml"]):
        args = parser.parse_args(argv)
        assert getattr(args, dest) is True, argv
        others = {"verbose", "quiet", "debug"} - {dest}
        assert not any(getattr(args, o) for o in others), argv
    assert getattr(parser.parse_args(["check", "p.yaml"]), dest) is False


def test_verbose_and_quiet_exclude_each_other(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["-v", "check", str(EXAMPLE), "-q"])
    assert done.value.code == 2
    assert "exclude each other" in capsys.readouterr().err


def test_quiet_silences_stderr_and_verbose_logs_each_stage(run_cli: CliRunner) -> None:
    quiet = run_cli("-q", "bench", EXAMPLE)
    assert quiet.returncode == 0, quiet.stderr
    assert quiet.stderr == ""
    assert "two-cables" in quiet.stdout
    loud = run_cli("bench", EXAMPLE, "--verbose")
    assert loud.returncode == 0, loud.stderr
    assert "bench (1) ..." in loud.stderr  # the suite's stage, one line at its start
    assert "\r" not in loud.stderr  # stderr is not a terminal: no bar frames
    table = [line.split()[:4] for line in loud.stdout.splitlines()]  # the same table
    assert table == [line.split()[:4] for line in quiet.stdout.splitlines()]
    assert table == [
        ["problem", "planner", "status", "valid"],
        ["two-cables", "heuristic", "solved", "yes"],
    ]


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_is_a_live_bar_only_on_a_terminal(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert main(["bench", str(EXAMPLE)]) == 0
    drawn = terminal.getvalue()
    assert "bench" in drawn and "\r" in drawn  # tqdm frames, the stage named
    assert "0/1" in drawn  # drawn when the bar is made; later frames follow tqdm's interval
    assert "\r" not in capsys.readouterr().out  # the table stays clean
    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    assert main(["bench", str(EXAMPLE)]) == 0
    assert "\r" not in pipe.getvalue() and "bench" not in pipe.getvalue()


def test_check_json_is_one_document(run_cli: CliRunner) -> None:
    proc = run_cli("check", EXAMPLE, "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["problem"] == "two-cables"
    assert data["counts"]["cables"] == 2 and data["counts"]["interlinks"] == 1
    (link,) = data["interlinks"]
    assert link["id"] == "l1" and link["limit"] == pytest.approx(0.4)
    assert link["distance"] == pytest.approx(0.3, abs=1e-3)
    assert link["slack"] == pytest.approx(link["limit"] - link["distance"])
    assert [c["id"] for c in data["cables"]] == ["c1", "c2"]


def test_plan_json_is_one_document_and_messages_go_to_stderr(
    run_cli: CliRunner, tmp_path: Path
) -> None:
    out = tmp_path / "p.json"
    proc = run_cli("plan", EXAMPLE, "-o", out, "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["status"] == "solved" and data["planner"] == "heuristic"
    assert data["plan"] == str(out) and out.exists()
    assert data["validator"]["valid"] is True and data["validator"]["violations"] == []
    assert data["action_sets"] == len(json.loads(out.read_text())["action_sets"])
    assert "planning two-cables" in proc.stderr


def test_plan_json_without_a_plan(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "none.json"
    code = main(["plan", str(ROOT / "problems" / "infeasible.yaml"), "-o", str(out), "--json"])
    assert code == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "no-plan" and data["plan"] is None and data["validator"] is None
    assert data["reason"] and not out.exists()


def _bench_json(run_cli: CliRunner, suite: Path, results: Path) -> list[dict[str, object]]:
    proc = run_cli("bench", suite, "--json", "-o", results)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(proc.stdout)
    assert data == json.loads(results.read_text())
    assert f"wrote {results}" in proc.stderr
    rows: list[dict[str, object]] = data["rows"]
    assert all(r["valid"] for r in rows if r["success"])
    return rows


def test_bench_exits_0_when_a_problem_has_no_plan(
    run_cli: CliRunner, problems_dir: Path, tmp_path: Path
) -> None:
    """ "No plan" is a result: a suite with the shipped no-plan scenario exits 0."""
    suite = tmp_path / "suite"
    suite.mkdir()
    for name in ("infeasible.yaml", "two_cables.yaml"):
        (suite / name).write_bytes((problems_dir / name).read_bytes())
    rows = _bench_json(run_cli, suite, tmp_path / "results.json")
    assert {r["problem"]: r["status"] for r in rows} == {
        "infeasible": "no-plan",
        "two-cables": "solved",
    }


@pytest.mark.slow
def test_bench_on_the_shipped_folder_exits_0(
    run_cli: CliRunner, problems_dir: Path, tmp_path: Path
) -> None:
    rows = _bench_json(run_cli, problems_dir, tmp_path / "results.json")
    assert {r["status"] for r in rows} == {"no-plan", "solved"}


def test_a_closed_pipe_ends_quietly() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "tamp", "check", "problems/paper_3x2.yaml"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None
    proc.stdout.close()  # the reader is gone before anything is written
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 141, err
    assert err == b""


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_interrupts_cleanly_and_leaves_no_output(
    tmp_path: Path, sig: signal.Signals, code: int
) -> None:
    out = tmp_path / "plan.json"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tamp", "plan", "problems/paper_3x2.yaml", "--planner", "fd"]
        + ["-o", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stderr is not None
        assert "planning paper-3x2" in proc.stderr.readline()  # the handler is in place
        time.sleep(1.0)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == code, err
    assert err.strip().splitlines()[-1] == "dlotamp: interrupted"
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # no plan, no temporary file


def _busy(seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass


def test_a_swallowed_interrupt_is_raised_again() -> None:
    """casadi clears Python errors while converting arguments: a signal's raise can vanish."""
    from tamp.cli.interrupts import Interrupts as _Interrupts
    from tamp.cli.interrupts import Terminated as _Terminated

    with pytest.raises(_Terminated), _Interrupts():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            _busy(0.05)
        except BaseException:  # what the extension does
            pass
        _busy(5.0)  # the repeat comes within RETRY_S
        pytest.fail("the interrupt was lost")
    with pytest.raises(KeyboardInterrupt), _Interrupts():
        try:
            os.kill(os.getpid(), signal.SIGINT)
            _busy(0.05)
        except BaseException:
            pass
        # the work ends before any repeat: leaving the block still reports the interrupt


def test_an_interrupt_does_not_break_into_its_own_cleanup() -> None:
    from tamp.cli.interrupts import Interrupts as _Interrupts
    from tamp.cli.interrupts import Terminated as _Terminated

    cleaned = False
    with pytest.raises(_Terminated), _Interrupts():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            _busy(5.0)
        finally:
            os.kill(os.getpid(), signal.SIGTERM)  # a second signal, and repeats, meanwhile
            _busy(0.5)
            cleaned = True
    assert cleaned
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored
