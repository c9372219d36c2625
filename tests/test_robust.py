"""Ensembles, robust validation and robust planning (docs/robustness.md)."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from domain import load_plan, load_problem, save_plan, validate_plan
from domain.ensemble import Member, MemberKind, corners, ensemble, samples
from domain.model import CableUncertainty, Problem, Uncertainty
from domain.plan import ClampCable, GraspCable, Plan, RepositionManipulator
from domain.shapes import Mechanics
from domain.state import initial_state
from geometry import Pose
from tamp.robust import robust_validate
from tamp.robust.replay import member_pool, replay_all, replay_member

ROOT = Path(__file__).parents[1]
TWO = ROOT / "problems" / "two_cables.yaml"
TWO_PLAN = ROOT / "problems" / "two_cables.plan.json"
EI = Uncertainty(cables=CableUncertainty(bending_stiffness=0.2))
ALL = Uncertainty(
    cables=CableUncertainty(0.2, 0.1, 0.05),
    per_cable=(("c2", CableUncertainty(0.3, 0.1, 0.05)),),
    interlink_length=0.01,
    clamp_position=0.003,
    grip_position=0.002,
)


@pytest.fixture(scope="module")
def two() -> Problem:
    return load_problem(TWO)


def test_ensemble_is_deterministic_per_seed(two: Problem) -> None:
    a, b = ensemble(two, ALL, 6, seed=3), ensemble(two, ALL, 6, seed=3)
    assert [m.draw for m in a] == [m.draw for m in b]
    assert [m.problem for m in a] == [m.problem for m in b]
    other = ensemble(two, ALL, 6, seed=4)
    assert [m.draw for m in other[4:]] != [m.draw for m in a[4:]]
    # the corners do not depend on the seed; four of them: EI low/high x w low/high
    assert [m.draw for m in other[:4]] == [m.draw for m in a[:4]]
    assert [m.kind for m in a] == [MemberKind.CORNER] * 4 + [MemberKind.SAMPLE] * 6


def test_members_stay_within_the_tolerances(two: Problem) -> None:
    for m in samples(two, ALL, 8, seed=0):
        for nominal, c in zip(two.cables, m.problem.cables, strict=True):
            tol = ALL.of(c.id)
            assert abs(c.bending_stiffness / nominal.bending_stiffness - 1) <= tol.bending_stiffness
            assert abs(c.torsional_stiffness / nominal.torsional_stiffness - 1) <= 0.1 + 1e-12
            assert abs(c.weight / nominal.weight - 1) <= 0.05 + 1e-12
            for g0, g in zip(nominal.grip_points, c.grip_points, strict=True):
                assert g0.id == g.id and abs(g.s - g0.s) <= 0.002 + 1e-12
        for k0, k in zip(two.clamps, m.problem.clamps, strict=True):
            assert np.max(np.abs(k.pose.position - k0.pose.position)) <= 0.003 + 1e-12
        (link,) = m.problem.interlinks
        assert abs(link.length - 0.4) <= 0.01 + 1e-12
    low_low = corners(two, ALL)[0]
    assert low_low.name == "corner EI low, w low, interlinks -0.01 m"
    c1, c2 = low_low.problem.cables
    assert c1.bending_stiffness == pytest.approx(0.2 * 0.8)
    assert c2.bending_stiffness == pytest.approx(0.2 * 0.7)  # c2's own tolerance
    assert low_low.problem.interlinks[0].length == pytest.approx(0.39)


def test_members_and_their_results_pickle(two: Problem) -> None:
    plan = load_plan(TWO_PLAN)
    member = ensemble(two, ALL, 1, seed=0)[-1]
    again: Member = pickle.loads(pickle.dumps(member))
    assert again.draw == member.draw and again.problem == member.problem
    result = replay_member((member, plan, 0))
    assert pickle.loads(pickle.dumps(result)) == result


def ei_corner_plan(problem: Problem) -> Plan:
    """A plan valid at the nominal EI that tears l1 when every EI is 20 % low: c1's
    midpoint is held above c2's, l1 just short of its length, and a softer c2 sags more.
    The height comes from the model (the sag of c2 at nominal and at the low corner)."""
    low = corners(problem, EI)[0].problem
    mid = {
        key: initial_state(p, Mechanics(p)).shapes["c2"].point(1.5)
        for key, p in (("nominal", problem), ("low", low))
    }
    sag = float(mid["nominal"][2] - mid["low"][2])
    assert sag > 1e-4  # a softer cable sags more
    target = mid["nominal"] + np.array([0.0, 0.0, 0.4 - sag / 2])
    return Plan(
        problem.name,
        (
            (GraspCable("m1", "c1", "c1g1"),),
            (RepositionManipulator("m1", Pose(target, np.array([1.0, 0.0, 0.0]))),),
            (GraspCable("m2", "c2", "c2g1"),),
            (ClampCable("m1", "c1", "k1"), ClampCable("m2", "c2", "k2")),
        ),
    )


def test_a_plan_failing_at_the_low_ei_corner_is_caught_and_named(two: Problem) -> None:
    plan = ei_corner_plan(two)
    assert validate_plan(two, plan).valid
    report = robust_validate(two, plan, uncertainty=EI, members=2, seed=0, jobs=1)
    assert report.nominal_valid and not report.robust
    assert report.valid < len(report.members)
    first = report.failures[0]
    assert first.step == 1 and first.member == "corner EI low"
    assert first.parameters == ("bending_stiffness",)
    assert first.violation.kind == "interlink" and first.violation.ids[0] == "l1"
    worst = report.worst[2]  # the state after set 1
    assert worst.member == "corner EI low" and worst.slack is not None and worst.slack < 0
    assert pickle.loads(pickle.dumps(report)).to_data() == report.to_data()


def cli(*args: str | Path) -> subprocess.CompletedProcess[str]:
    """``python -m tamp ARGS`` with a timeout for a loaded machine (ensembles replay often)."""
    command = [sys.executable, "-m", "tamp", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, cwd=ROOT, timeout=600)


def test_validate_robust_json_names_the_corner(two: Problem, tmp_path: Path) -> None:
    problem_file = tmp_path / "two.yaml"
    problem_file.write_text(TWO.read_text() + "uncertainty: {bending_stiffness: 0.2}\n")
    plan_file = tmp_path / "plan.json"
    save_plan(ei_corner_plan(two), plan_file)
    out = cli(
        "validate",
        problem_file,
        plan_file,
        "--robust",
        "--members",
        "0",
        "--robust-jobs",
        "1",
        "--json",
    )
    assert out.returncode == 1, out.stderr
    data = json.loads(out.stdout)
    assert data["valid"] is True and data["robust"]["robust"] is False
    assert data["robust"]["members"] == ["corner EI low", "corner EI high"]
    (fail, *_) = data["robust"]["failures"]
    assert (fail["step"], fail["member"], fail["parameters"]) == (
        1,
        "corner EI low",
        ["bending_stiffness"],
    )


@pytest.mark.slow
def test_members_replay_alike_in_worker_processes(two: Problem) -> None:
    plan = ei_corner_plan(two)
    crowd = ensemble(two, EI, 2, seed=0)
    here = replay_all(crowd, plan)
    with member_pool(2) as pool:
        there = replay_all(crowd, plan, pool=pool)
    assert [(r.member, r.valid, r.failing_steps()) for r in here] == [
        (r.member, r.valid, r.failing_steps()) for r in there
    ]


def test_a_margin_plan_has_at_least_that_slack_everywhere(two: Problem) -> None:
    from tamp.planning import PlannerConfig
    from tamp.robust.plan import plan_robust, with_margin

    margin = 0.08
    out = plan_robust(two, "heuristic", PlannerConfig(), uncertainty=None, margin=margin)
    assert out.result.plan is not None, out.result.reason
    report = validate_plan(two, out.result.plan, motion_samples=5)
    assert report.valid
    assert all(m.slack is not None and m.slack >= margin for m in report.margins)
    # along the motion too: the validator at the raised margin accepts every sample
    assert validate_plan(with_margin(two, margin), out.result.plan, motion_samples=5).valid


def test_a_margin_beyond_the_initial_slack_finds_no_plan(two: Problem) -> None:
    from tamp.planning import PlannerConfig
    from tamp.robust.plan import plan_robust

    out = plan_robust(two, "heuristic", PlannerConfig(), uncertainty=None, margin=0.15)
    assert out.result.plan is None and not out.result.success


@pytest.mark.parametrize("planner", ["tamp", "heuristic"])
def test_a_robust_plan_holds_at_every_corner(two: Problem, planner: str) -> None:
    from tamp.planning import PlannerConfig
    from tamp.robust.plan import plan_robust

    out = plan_robust(two, planner, PlannerConfig(), uncertainty=ALL, members=0)
    plan = out.result.plan
    assert plan is not None, out.result.reason
    assert out.report is not None and out.report.robust
    if planner == "tamp":  # judged inside the search: every accepted set at every corner
        assert out.result.stats["corner_replays"] >= 4 * len(plan.action_sets)
    else:  # generate and test: the first attempt that holds is the last
        assert out.attempts[-1].endswith("holds at every corner")
    for member in corners(two, ALL):  # checked by the validator, not by the search
        assert validate_plan(member.problem, plan).valid, member.name


def test_no_robust_plan_names_the_corner(two: Problem) -> None:
    from tamp.planning import PlannerConfig, PlanStatus
    from tamp.robust.plan import plan_robust

    # l1 0.15 m shorter at its shortest: the initial 0.3 m tears it (0.25 m usable)
    short = Uncertainty(interlink_length=0.15)
    for planner in ("tamp", "heuristic"):
        out = plan_robust(two, planner, PlannerConfig(), uncertainty=short, members=0)
        assert out.result.status is PlanStatus.NO_PLAN
        assert "corner interlinks -0.15 m" in out.result.reason
        assert "interlink l1" in out.result.reason


def test_rows_carry_the_robust_share_and_read_without_it() -> None:
    from tamp.suite.rows import Row, RowStatus, format_table, row_from_data

    row = Row("f.yaml", "p", "tamp", 0, RowStatus.SOLVED, True, True, True, 1.0)
    robust = Row(
        "f.yaml",
        "p",
        "tamp",
        0,
        RowStatus.SOLVED,
        True,
        True,
        True,
        1.0,
        robust_share=0.75,
        worst_slack=-0.002,
    )
    assert row_from_data(robust.to_data(), "here") == robust
    old = {k: v for k, v in row.to_data().items() if k not in ("robust_share", "worst_slack")}
    assert row_from_data(old, "here") == row and row.robust_share is None
    assert "75%" in format_table([robust]) and "-0.002" in format_table([robust])
    assert "robust" not in format_table([row])
    assert pickle.loads(pickle.dumps(robust)) == robust
    with pytest.raises(ValueError, match="worst_slack"):
        row_from_data({**robust.to_data(), "worst_slack": "low"}, "here")


def test_bench_robust_rows_and_report_figure(tmp_path: Path) -> None:
    out = tmp_path / "rows.jsonl"
    ran = cli("bench", TWO, "--planners", "heuristic", "--robust", "--members", "1", "-o", out)
    assert ran.returncode == 0, ran.stderr
    (line,) = [json.loads(x) for x in out.read_text().splitlines()[1:]]
    assert line["robust_share"] == 1.0
    assert line["worst_slack"] is not None and 0 < line["worst_slack"] <= 0.4
    report = cli("report", out, "-o", tmp_path / "report")
    assert report.returncode == 0, report.stderr
    assert (tmp_path / "report" / "worst_slack.png").stat().st_size > 1000
    assert "worst_slack.png" in (tmp_path / "report" / "report.md").read_text()
