"""PDDL plans both ways: Fast Downward's ``sas_plan`` and VAL's ``(operator args)`` lines read
into action sets by the operator table, written back, validated; bad plan lines are bad input
naming the file and the line; ``--planner up:NAME`` resolves any installed UP engine."""

from __future__ import annotations

import json
import pickle
import tempfile
from pathlib import Path

import pytest
from unified_planning.environment import get_environment
from unified_planning.io import PDDLReader
from unified_planning.plans import ActionInstance, SequentialPlan

from domain import InputError, load_problem, validate_plan
from domain.model import Problem
from domain.plan import MAX_PLAN_STEPS, Plan, plan_from_data
from domain.symbolic.operators import Step
from domain.symbolic.plan_text import (
    MAX_PDDL_PLAN_BYTES,
    format_pddl_plan,
    is_pddl_plan_file,
    parse_pddl_plan,
    read_pddl_plan,
)
from tamp.cli.main import main
from tamp.planner import get_planner
from tamp.symbolic.action_sets import load_pddl_plan, to_action_sets
from tamp.symbolic.certify import export_pddl
from tamp.symbolic.engine_child import solve_fast_downward
from tamp.symbolic.oracle import GeometricOracle
from tamp.symbolic.planner import UpPlanner, installed_up_engines

ROOT = Path(__file__).resolve().parents[1]
TWO = ROOT / "problems" / "two_cables.yaml"


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(TWO)


@pytest.fixture(scope="module")
def fd_run(two_cables: Problem, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The PDDL files of two_cables and the plan file Fast Downward wrote for them, as the
    engine child runs it."""
    out = tmp_path_factory.mktemp("fd")
    domain, problem = export_pddl(two_cables, out / "pddl")
    work = out / "work"
    work.mkdir()
    answer = solve_fast_downward(domain.read_text(), problem.read_text(), work)
    assert "plan" in answer, answer
    return {"domain": domain, "problem": problem, "sas_plan": work / "plan.txt"}


def _val_accepts(domain: Path, problem: Path, text: str) -> bool:
    """UP's sequential plan validator on the files and the plan text, read as VAL reads it."""
    env = get_environment()
    env.credits_stream = None
    read = PDDLReader(environment=env).parse_problem(str(domain), str(problem))
    actions = []
    for line in text.splitlines():
        body = line.split(";")[0].strip()
        if body:
            name, *values = body.strip("()").split()
            objects = [env.expression_manager.ObjectExp(read.object(v)) for v in values]
            actions.append(ActionInstance(read.action(name), objects))
    with env.factory.PlanValidator(name="sequential_plan_validator") as validator:
        return validator.validate(read, SequentialPlan(actions, env)).status.name == "VALID"


def test_fast_downwards_plan_round_trips_through_vals_format(
    two_cables: Problem, fd_run: dict[str, Path]
) -> None:
    steps, lines = read_pddl_plan(two_cables, fd_run["sas_plan"])
    assert steps and len(lines) == len(steps)
    oracle = GeometricOracle(two_cables)
    converted = to_action_sets(steps, oracle)
    assert not isinstance(converted, str)
    assert validate_plan(two_cables, Plan(two_cables.name, converted.sets)).valid
    # written back: the same lines FD wrote (its comment aside), read back to the same steps
    text = format_pddl_plan(two_cables, steps, "written by a test")
    fd_lines = [ln for ln in fd_run["sas_plan"].read_text().splitlines() if ln.startswith("(")]
    assert [ln for ln in text.splitlines() if not ln.startswith(";")] == fd_lines
    again, _ = parse_pddl_plan(two_cables, text, "<text>")
    assert again == steps
    assert to_action_sets(again, oracle) == converted
    assert _val_accepts(fd_run["domain"], fd_run["problem"], text)


def test_cli_validates_a_sas_plan_without_suffix(fd_run: dict[str, Path]) -> None:
    assert is_pddl_plan_file(fd_run["sas_plan"])
    assert not is_pddl_plan_file(ROOT / "problems" / "two_cables.plan.json")
    assert main(["-q", "validate", str(TWO), str(fd_run["sas_plan"])]) == 0


def test_names_are_case_insensitive_with_comments_and_step_numbers(two_cables: Problem) -> None:
    text = "; a plan\n\n0: (GRASP M1 c1 C1G1)  ; first\n1:(release m1 c1 c1g1)\n"
    steps, lines = parse_pddl_plan(two_cables, text, "p.pddl")
    assert steps == (
        Step.of("grasp", ("m1", "c1", "c1g1")),
        Step.of("release", ("m1", "c1", "c1g1")),
    )
    assert lines == (3, 4)


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("(fly m1 c1)", "unknown operator 'fly'"),
        ("(grasp m1 c1)", "grasp takes 3 arguments (m c g), got 2"),
        ("(grasp m1 c1 c1g9)", "unknown object 'c1g9' (parameter g)"),
        ("(grasp c1 c1 c1g1)", "'c1' is a cable, parameter m of grasp takes a manipulator"),
        ("grasp m1 c1 c1g1", "not a plan step"),
    ],
)
def test_bad_plan_lines_name_the_file_and_the_line(
    two_cables: Problem, tmp_path: Path, line: str, message: str
) -> None:
    path = tmp_path / "bad.plan.pddl"
    path.write_text(f"(grasp m1 c1 c1g1)\n; comment\n{line}\n")
    with pytest.raises(InputError) as caught:
        read_pddl_plan(two_cables, path)
    assert caught.value.source == str(path) and caught.value.field == "line 3"
    assert message in caught.value.message


def test_cli_exits_2_on_a_bad_pddl_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.pddl"
    path.write_text("(grasp m1 c1 c1g1)\n(clamp m1 c1 c1g1 c1r1)\n")
    assert main(["validate", str(TWO), str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "line 2" in err and "clamp takes 5 arguments" in err


def test_steps_that_leave_a_set_open_are_bad_input(two_cables: Problem, tmp_path: Path) -> None:
    path = tmp_path / "open.pddl"
    path.write_text("(grasp m1 c1 c1g1)\n(clamp_first m1 c1 c1g1 c1r1 k1)\n")
    with pytest.raises(InputError, match="not followed by its clamp_second"):
        load_pddl_plan(two_cables, path, GeometricOracle(two_cables))


def test_a_plan_that_tears_the_interlink_is_invalid_not_bad_input(tmp_path: Path) -> None:
    path = tmp_path / "alone.pddl"
    path.write_text("(grasp m1 c1 c1g1)\n(clamp m1 c1 c1g1 c1r1 k1)\n(grasp m1 c2 c2g1)\n")
    assert main(["-q", "validate", str(TWO), str(path)]) == 1


def test_up_engines_resolve_by_name_pattern() -> None:
    installed = installed_up_engines()
    assert "fast-downward" in installed and "pyperplan" in installed
    assert "sequential_plan_validator" not in installed  # not a planner
    planner = get_planner("up:fast-downward")
    assert planner == UpPlanner("fast-downward")
    assert pickle.loads(pickle.dumps(planner)) == planner
    with pytest.raises(ValueError, match="installed engines .*fast-downward"):
        get_planner("up:no-such-engine")


def test_cli_refuses_an_unknown_engine_and_pddl_outside_the_abstraction(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["plan", str(TWO), "--planner", "up:no-such-engine"])
    assert caught.value.code == 2
    assert "installed engines" in capsys.readouterr().err
    # ring3's plans clamp three references in one set, which no operator sequence does
    out = Path(tempfile.gettempdir()) / "never-written.plan.pddl"
    ring3 = str(ROOT / "problems" / "ring3.yaml")
    assert main(["plan", ring3, "--planner", "tamp", "--format", "pddl", "-o", str(out)]) == 2
    assert "has no symbolic steps" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["fd", "up:pyperplan"])
def test_plan_format_pddl_then_validate(planner: str, tmp_path: Path) -> None:
    out = tmp_path / "two.plan.pddl"
    assert (
        main(["-q", "plan", str(TWO), "--planner", planner, "--format", "pddl", "-o", str(out)])
        == 0
    )
    assert out.read_text().startswith("; plan of two-cables by")
    assert main(["-q", "validate", str(TWO), str(out)]) == 0


def _fd_steps(fd_run: dict[str, Path]) -> str:
    """The step lines of Fast Downward's plan (a valid plan of two_cables), one a line."""
    lines = fd_run["sas_plan"].read_text().splitlines()
    return "".join(f"{ln}\n" for ln in lines if ln.startswith("("))


def test_a_byte_order_mark_is_skipped(fd_run: dict[str, Path], tmp_path: Path) -> None:
    path = tmp_path / "sas_plan"  # no suffix: found a PDDL plan by its first character
    path.write_bytes(b"\xef\xbb\xbf" + _fd_steps(fd_run).encode())
    assert is_pddl_plan_file(path)
    assert main(["-q", "validate", str(TWO), str(path)]) == 0


def test_only_newline_return_and_both_end_a_line(two_cables: Problem) -> None:
    text = "(grasp m1 c1 c1g1)\r(release m1 c1 c1g1)\r\n; c\n\n(grasp m1 c1 c1g1)"
    _, lines = parse_pddl_plan(two_cables, text, "p.pddl")
    assert lines == (1, 2, 5)
    for other in ("\u2028", "\u2029", "\x85", "\x0c", "\x1e"):
        with pytest.raises(InputError) as caught:
            parse_pddl_plan(two_cables, f"; ok\n(grasp m1 c1 c1g1){other}(release m1)\n", "p")
        assert caught.value.field == "line 2"


def test_a_non_ascii_blank_does_not_separate_names(two_cables: Problem) -> None:
    with pytest.raises(InputError, match="line 1"):
        parse_pddl_plan(two_cables, "(grasp\u3000m1 c1 c1g1)\n", "p")


@pytest.mark.parametrize("content", [b"", b" \n\r\n\t", b"\xef\xbb\xbf", b"\xef\xbb\xbf\n"])
def test_an_empty_plan_file_is_bad_input(
    content: bytes, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "empty.pddl"
    path.write_bytes(content)
    assert main(["validate", str(TWO), str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"dlotamp: error: {path}: file is empty"


def test_a_plan_of_comments_only_has_no_steps_and_is_invalid(tmp_path: Path) -> None:
    path = tmp_path / "nothing.pddl"
    path.write_text("; cost = 0 (unit cost)\n")
    assert main(["-q", "validate", str(TWO), str(path)]) == 1


def test_a_plan_of_more_steps_than_the_limit_is_refused_at_the_line(
    two_cables: Problem,
) -> None:
    step = "(grasp m1 c1 c1g1)\n"
    steps, _ = parse_pddl_plan(two_cables, "; head\n" + step * MAX_PLAN_STEPS, "p")
    assert len(steps) == MAX_PLAN_STEPS
    with pytest.raises(InputError) as caught:
        parse_pddl_plan(two_cables, "; head\n" + step * (MAX_PLAN_STEPS + 1), "p")
    assert caught.value.field == f"line {MAX_PLAN_STEPS + 2}"
    assert str(MAX_PLAN_STEPS) in caught.value.message


def test_cli_exits_2_at_once_on_a_huge_pddl_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    many = tmp_path / "many.pddl"
    many.write_text("(grasp m1 c1 c1g1)\n(release m1 c1 c1g1)\n" * 100_000)  # 4 MB, 200k steps
    large = tmp_path / "large.pddl"
    large.write_text("; padding\n" * (MAX_PDDL_PLAN_BYTES // 10 + 1))  # no step at all
    for path, message in ((many, "MiB"), (large, "MiB")):
        assert main(["validate", str(TWO), str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"dlotamp: error: {path}:") and "\n" not in err
        assert message in err
    few = tmp_path / "few.pddl"
    few.write_text("(grasp m1 c1 c1g1)\n(release m1 c1 c1g1)\n" * (MAX_PLAN_STEPS // 2 + 1))
    assert main(["validate", str(TWO), str(few)]) == 2
    assert f"line {MAX_PLAN_STEPS + 1}" in capsys.readouterr().err


def _plan_data(sets: list[list[dict[str, str]]]) -> dict[str, object]:
    return {"format": "dlotamp-plan/1", "problem": "two-cables", "action_sets": sets}


def test_a_json_plan_has_the_same_bound_in_sets_and_actions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    release = {"action": "release", "manipulator": "m1"}
    assert len(plan_from_data(_plan_data([[release]] * MAX_PLAN_STEPS)).action_sets) == (
        MAX_PLAN_STEPS
    )
    for sets in ([[]] * (MAX_PLAN_STEPS + 1), [[release] * (MAX_PLAN_STEPS + 1)]):
        with pytest.raises(InputError) as caught:
            plan_from_data(_plan_data(sets), "p.json")
        assert caught.value.field == "action_sets"
        assert str(MAX_PLAN_STEPS) in caught.value.message
    path = tmp_path / "many.plan.json"
    path.write_text(json.dumps(_plan_data([[release]] * (MAX_PLAN_STEPS + 1))))
    assert main(["validate", str(TWO), str(path)]) == 2
    assert "action_sets" in capsys.readouterr().err
