"""Plan files (SPEC §3): round trip and error quality."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from domain import (
    ClampCable,
    GraspCable,
    InputError,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
    load_plan,
    save_plan,
)
from domain.plan import plan_from_data
from geometry import Pose

PROBLEMS = Path(__file__).parents[1] / "problems"


def sample_plan() -> Plan:
    pose = Pose(np.array([1.0, 0.2, 1.4]), np.array([0.0, 0.0, 2.0]), 0.3)
    return Plan(
        "paper-3x2",
        (
            (GraspCable("m1", "c1", "c1g1"),),
            (ClampCable("m1", "c1", "k1"), RepositionManipulator("m2", pose)),
            (ReleaseManipulator("m2"),),
        ),
        {"planner": "heuristic", "time_s": 0.8},
    )


def test_round_trip_keeps_every_action(tmp_path: Path) -> None:
    plan = sample_plan()
    path = tmp_path / "plan.json"
    save_plan(plan, path)
    back = load_plan(path)
    assert back == plan
    assert back.stats == plan.stats
    assert back.n_actions == 4
    reposition = back.action_sets[1][1]
    assert isinstance(reposition, RepositionManipulator)
    assert reposition.pose.tangent.tolist() == [0.0, 0.0, 1.0]
    assert json.loads(path.read_text())["format"] == "dlotamp-plan/1"


def test_shipped_plans_load() -> None:
    plan = load_plan(PROBLEMS / "two_cables.plan.json")
    assert plan.problem == "two-cables"
    assert [a.action for a in plan.action_sets[1]] == ["clamp", "clamp"]


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        (
            {"format": "dlotamp-plan/9", "problem": "p", "action_sets": []},
            "format",
            "'dlotamp-plan/1'",
        ),
        ({"format": "dlotamp-plan/1", "action_sets": []}, "problem", "required field"),
        (
            {
                "format": "dlotamp-plan/1",
                "problem": "p",
                "action_sets": [[{"action": "jump", "manipulator": "m1"}]],
            },
            "action_sets[0][0]",
            "does not match any of the expected tags",
        ),
        (
            {
                "format": "dlotamp-plan/1",
                "problem": "p",
                "action_sets": [[{"action": "grasp", "manipulator": "m1", "cable": "c1"}]],
            },
            "action_sets[0][0].grip",
            "required field",
        ),
        (
            {
                "format": "dlotamp-plan/1",
                "problem": "p",
                "action_sets": [[{"action": "release", "manipulator": "m1", "force": 3}]],
            },
            "action_sets[0][0].force",
            "unknown field",
        ),
        (
            {
                "format": "dlotamp-plan/1",
                "problem": "p",
                "action_sets": [
                    [
                        {
                            "action": "reposition",
                            "manipulator": "m1",
                            "pose": {"position": [0, 0, 0], "tangent": [0, 0, 0]},
                        }
                    ]
                ],
            },
            "action_sets[0][0].pose.tangent",
            "zero tangent",
        ),
    ],
)
def test_bad_plan_data(data: dict[str, object], field: str, words: str) -> None:
    with pytest.raises(InputError) as info:
        plan_from_data(data, "plan.json")
    assert info.value.field == field, str(info.value)
    assert words in info.value.message, str(info.value)
