"""The schedule chart of a plan (domain.render.schedule, ``dlotamp render --schedule``)."""

from __future__ import annotations

from pathlib import Path

from conftest import ROOT, CliRunner
from PIL import Image

from domain import load_plan, load_problem
from domain.plan import ClampCable, GraspCable, Plan, ReleaseManipulator, RepositionManipulator
from domain.render.schedule import holding_bars, schedule_png
from geometry import Pose

PNG = b"\x89PNG\r\n\x1a\n"


def test_bars_run_from_grasp_to_the_set_that_frees_the_manipulator() -> None:
    pose = Pose([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    plan = Plan(
        "p",
        (
            (GraspCable("m1", "c1", "g1"), GraspCable("m2", "c2", "g2")),
            (RepositionManipulator("m1", pose),),
            (ClampCable("m1", "c1", "k1"), ReleaseManipulator("m2")),
            (GraspCable("m2", "c1", "g3"),),
        ),
    )
    assert sorted(holding_bars(plan)) == [
        ("m1", 0, 2, "c1"),
        ("m2", 0, 2, "c2"),
        ("m2", 3, 3, "c1"),
    ]


def test_schedule_png_of_a_shipped_plan() -> None:
    problem = load_problem(ROOT / "problems" / "paper_3x2.yaml")
    plan = load_plan(ROOT / "problems" / "paper_3x2.plan.json")
    data = schedule_png(problem, plan)
    assert data.startswith(PNG)


def test_render_schedule_command(tmp_path: Path, run_cli: CliRunner) -> None:
    problem = ROOT / "problems" / "paper_3x2.yaml"
    plan = ROOT / "problems" / "paper_3x2.plan.json"
    out = tmp_path / "schedule"
    done = run_cli("render", problem, plan, "-o", out, "--schedule")
    assert done.returncode == 0, done.stderr
    with Image.open(out.with_suffix(".png")) as image:
        assert image.format == "PNG" and image.width > 300
    for args in ((problem,), (problem, plan, "--step", "1"), (problem, plan)):
        target = tmp_path / ("x.gif" if len(args) == 2 else "y.png")
        bad = run_cli("render", *args, "-o", target, "--schedule")
        assert bad.returncode == 2, bad.stderr
        assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
        assert not target.exists()
