"""Slack and chord margins of the validator's report, and the render's slack colour scale."""

from __future__ import annotations

import json
import math
import pickle
from pathlib import Path

import numpy as np
import pytest
from conftest import CliRunner

from domain import load_plan, load_problem, validate_plan
from domain.margins import state_margins
from domain.render.scene import (
    NEAR_COLOR,
    SLACK_COLOR,
    SLACK_FULL,
    TAUT_COLOR,
    LinkView,
    slack_color,
)
from domain.state import interlink_status

ROOT = Path(__file__).parents[1]
TWO = ROOT / "problems" / "two_cables.yaml"
TWO_PLAN = ROOT / "problems" / "two_cables.plan.json"


def test_report_has_the_margins_of_every_state_checked_against_the_distances() -> None:
    problem = load_problem(TWO)
    report = validate_plan(problem, load_plan(TWO_PLAN))
    assert len(report.margins) == len(report.states) == 3
    assert [m.step for m in report.margins] == [-1, 0, 1]
    for m, state in zip(report.margins, report.states, strict=True):
        (st,) = interlink_status(problem, state.shapes)
        assert m.interlink == "l1"
        assert m.slack == pytest.approx(0.4 - st.distance, abs=1e-12)
        assert m.chord_ratio is not None and 0 < m.chord_ratio < problem.tolerances.taut_ratio
        assert m.cable in ("c1", "c2") and m.segment is not None
    # both midpoints end on their clamps, 0.3 m apart: 0.1 m of slack
    assert report.margins[-1].slack == pytest.approx(0.1, abs=1e-9)
    assert pickle.loads(pickle.dumps(report)).margins == report.margins


def test_chord_ratio_is_the_largest_over_the_held_pieces() -> None:
    problem = load_problem(TWO)
    report = validate_plan(problem, load_plan(TWO_PLAN))
    state = report.states[0]
    ratios = [
        p.chord / (p.b - p.a)
        for c in problem.cables
        for p in state.shapes[c.id].pieces
        if p.end is not None
    ]
    assert state_margins(problem, state, -1).chord_ratio == pytest.approx(max(ratios))
    # the initial pieces span the supports: chord 2 m over arc 3 m
    assert max(ratios) == pytest.approx(2 / 3)


def test_validate_json_and_text_report_the_slack(run_cli: CliRunner) -> None:
    out = run_cli("validate", TWO, TWO_PLAN, "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    margins = data["margins"]
    assert [m["step"] for m in margins] == [-1, 0, 1]
    assert all(m["interlink"] == "l1" and 0 < m["slack"] < 0.4 for m in margins)
    assert margins[-1]["slack"] == pytest.approx(0.1, abs=1e-9)
    text = run_cli("validate", TWO, TWO_PLAN)
    assert text.returncode == 0
    assert "set 1: slack 0.100 m (l1)" in text.stdout


def test_slack_colour_scale_runs_from_orange_to_green_and_red_marks_the_limit() -> None:
    assert slack_color(0.0) == NEAR_COLOR
    assert slack_color(SLACK_FULL) == SLACK_COLOR == slack_color(0.9)
    mid = slack_color(SLACK_FULL / 2)
    assert mid not in (NEAR_COLOR, SLACK_COLOR, TAUT_COLOR)
    a, b = np.zeros(3), np.array([0.0, 0.0, 0.3])
    assert LinkView("l", a, b, 0.4, 0.4).color == TAUT_COLOR  # on the limit: taut
    assert LinkView("l", a, b, 0.399, 0.4).color != TAUT_COLOR
    assert LinkView("l", a, b, 0.1, 0.4).color == SLACK_COLOR
    red = (int(NEAR_COLOR[1:3], 16) + int(SLACK_COLOR[1:3], 16)) / 2
    assert math.isclose(int(mid[1:3], 16), red, abs_tol=1)
