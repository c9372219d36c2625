"""The command line (SPEC §5): exit codes 0 / 1 / 2, one-line errors, no tracebacks."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT, CliRunner

from domain.validate import MOTION_SAMPLES

PROBLEMS = ROOT / "problems"
EXAMPLE = PROBLEMS / "two_cables.yaml"


def assert_bad_input(proc: subprocess.CompletedProcess[str], *words: str) -> None:
    assert proc.returncode == 2, proc.stderr + proc.stdout
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_check_valid_problem_prints_summary_and_slack(run_cli: CliRunner) -> None:
    proc = run_cli("check", EXAMPLE)
    assert proc.returncode == 0, proc.stderr
    assert "c1: L=3 m" in proc.stdout
    assert "l1: c1@1.5 -- c2@1.5, length 0.4 m" in proc.stdout
    assert "l1: distance 0.300 m < limit 0.400 m" in proc.stdout


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("format: dlotamp-problem/1\nname: x\n", ("cables", "required field is missing")),
        ("", ("file is empty",)),
        ("format: [unclosed\n", ("not valid YAML",)),
    ],
)
def test_check_bad_files_exit_2(
    run_cli: CliRunner, tmp_path: Path, text: str, words: tuple[str, ...]
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert_bad_input(run_cli("check", path), "bad.yaml", *words)


def test_check_non_yaml_bytes_exit_2(run_cli: CliRunner, tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_bytes(bytes(range(256)))
    assert_bad_input(run_cli("check", path), "bad.yaml", "not UTF-8")


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("length: 3.0\n", "length: three\n", ("cables[0].length", "valid number")),
        ("s: 0.8}", "s: 4.5}", ("cables[0].grip_points[1].s", "beyond the cable length 3.0")),
        ("clamp: k2}", "clamp: k7}", ("cables[1].reference_points[0].clamp", "unknown clamp")),
        ("id: c2\n", "id: c1\n", ("cables[1].id", "duplicate id 'c1'")),
        ("weight: 1.0\n", "weight: 1.0\n    colour: red\n", ("cables[0].colour", "unknown field")),
        (
            "tangent: [1, 0, 0]}}\n  - {id: k2",
            "tangent: [0, 0, 0]}}\n  - {id: k2",
            ("clamps[0].pose.tangent", "zero tangent"),
        ),
        (
            "length: 0.4}",
            "length: 0.25}",
            ("interlinks[0]", "interlink l1 is taut in the initial state: 0.300 m >= 0.250 m"),
        ),
        ("[2.0, 0.0, 1.0]", "[2.95, 0.0, 1.0]", ("cables[0].supports", "taut")),
        ("length: 3.0\n", "length: .inf\n", ("cables[0].length", "finite number")),
        ("weight: 1.0\n", "weight: 1.0e+300\n", ("cables[0].weight", "less than or equal")),
        ("name: two-cables\n", "name: two-cables\nname: again\n", ("duplicate key 'name'",)),
        ("interlink_margin: 0.0", "interlink_margin: 0.5", ("tolerances.interlink_margin",)),
        ("clamp: k2}", "clamp: 5}", ("cables[1].reference_points[0].clamp", "valid string")),
    ],
)
def test_check_rule_violations_exit_2(
    run_cli: CliRunner, tmp_path: Path, old: str, new: str, words: tuple[str, ...]
) -> None:
    text = EXAMPLE.read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    assert_bad_input(run_cli("check", path), *words)


def test_unknown_option_and_subcommand_exit_2(run_cli: CliRunner) -> None:
    assert_bad_input(run_cli("check", EXAMPLE, "--frobnicate"), "unrecognized arguments")
    assert_bad_input(run_cli("fly"), "invalid choice")


def test_missing_file_exit_2(run_cli: CliRunner) -> None:
    assert_bad_input(run_cli("check", "nope.yaml"), "nope.yaml", "cannot read file")


def test_validate_exit_codes(run_cli: CliRunner) -> None:
    good = run_cli("validate", EXAMPLE, PROBLEMS / "two_cables.plan.json")
    assert good.returncode == 0, good.stdout + good.stderr
    bad = run_cli("validate", EXAMPLE, PROBLEMS / "two_cables.invalid.plan.json")
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert "interlink l1" in bad.stdout


def test_validate_unknown_id_is_bad_input(run_cli: CliRunner, tmp_path: Path) -> None:
    text = (
        (PROBLEMS / "two_cables.plan.json").read_text().replace('"grip": "c2g1"', '"grip": "c9g1"')
    )
    path = tmp_path / "plan.json"
    path.write_text(text)
    assert_bad_input(
        run_cli("validate", EXAMPLE, path), "action_sets[0][1].grip", "unknown grip point"
    )


def test_validate_malformed_json_is_bad_input(run_cli: CliRunner, tmp_path: Path) -> None:
    path = tmp_path / "plan.json"
    path.write_text('{"format": "dlotamp-plan/1", ')
    assert_bad_input(run_cli("validate", EXAMPLE, path), "plan.json", "not valid JSON")


@pytest.mark.parametrize("limit", ["-1", "0", "nan", "-inf", "soon"])
def test_bad_time_limit_exit_2(run_cli: CliRunner, limit: str) -> None:
    assert_bad_input(run_cli("plan", EXAMPLE, "--time-limit", limit), "--time-limit")


def test_negative_motion_samples_exit_2(run_cli: CliRunner) -> None:
    plan = PROBLEMS / "two_cables.plan.json"
    assert_bad_input(run_cli("validate", EXAMPLE, plan, "--motion-samples", "-3"), "between 0 and")


def test_huge_roll_in_a_plan_neither_hangs_nor_crashes(run_cli: CliRunner, tmp_path: Path) -> None:
    path = tmp_path / "roll.plan.json"
    pose = '{"position": [1.0, -0.6, 1.5], "tangent": [1, 0, 0], "roll": 1000000.0}'
    path.write_text(
        '{"format": "dlotamp-plan/1", "problem": "two-cables", "action_sets": [[{"action": '
        f'"reposition", "manipulator": "m1", "pose": {pose}}}]]}}'
    )
    proc = run_cli("validate", EXAMPLE, path)
    assert proc.returncode == 1, proc.stderr  # valid motion, goal unmet
    assert "goal reference c1r1" in proc.stdout and "Traceback" not in proc.stderr


def test_plan_exit_codes(run_cli: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "plan.json"
    good = run_cli("plan", EXAMPLE, "-o", out)
    assert good.returncode == 0, good.stdout + good.stderr
    assert "validator: valid" in good.stdout and out.exists()
    assert run_cli("validate", EXAMPLE, out).returncode == 0
    none = run_cli("plan", PROBLEMS / "infeasible.yaml", "--time-limit", "20")
    assert none.returncode == 1, none.stdout + none.stderr
    assert "no plan found for infeasible" in none.stdout and "manipulator" in none.stdout


def test_plan_motion_samples_reach_tamp_and_the_validator(
    run_cli: CliRunner, tmp_path: Path
) -> None:
    out = tmp_path / "plan.json"
    proc = run_cli(
        "plan", EXAMPLE, "--planner", "tamp", "--motion-samples", "3", "-o", out, "--json"
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(proc.stdout)
    assert data["stats"]["motion_samples"] == 3
    assert data["validator"]["valid"] is True
    default = json.loads(run_cli("plan", EXAMPLE, "--planner", "tamp", "-o", out, "--json").stdout)
    assert default["stats"]["motion_samples"] == MOTION_SAMPLES
    bad = run_cli("plan", EXAMPLE, "--motion-samples", "-1")
    assert_bad_input(bad, "--motion-samples")


def test_render_and_pddl_commands(run_cli: CliRunner, tmp_path: Path) -> None:
    png = tmp_path / "figs" / "state.png"
    proc = run_cli("render", EXAMPLE, PROBLEMS / "two_cables.plan.json", "-o", png, "--step", "1")
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert_bad_input(
        run_cli("render", EXAMPLE, PROBLEMS / "two_cables.plan.json", "-o", png, "--step", "9"),
        "step",
    )
    proc = run_cli("pddl", EXAMPLE, "-o", tmp_path / "pddl")
    assert proc.returncode == 0, proc.stderr
    assert "(:action" in (tmp_path / "pddl" / "domain.pddl").read_text()
    assert "(:goal" in (tmp_path / "pddl" / "problem.pddl").read_text()


def test_bench_skips_plans_and_results_in_a_suite(run_cli: CliRunner, tmp_path: Path) -> None:
    for name in ("two_cables.yaml", "two_cables.plan.json"):
        (tmp_path / name).write_text((PROBLEMS / name).read_text())
    results = tmp_path / "results.json"
    first = run_cli("bench", tmp_path, "-o", results)
    assert first.returncode == 0, first.stdout + first.stderr
    again = run_cli("bench", tmp_path, "--planners", "heuristic")  # results.json is now beside
    assert again.returncode == 0, again.stdout + again.stderr
    assert again.stdout.count("two-cables") == 1
    assert_bad_input(run_cli("bench", tmp_path, "--planners", "magic"), "unknown planner 'magic'")
