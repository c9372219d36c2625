"""Every rule of the problem loader (SPEC §2), each with a bad file and the expected message."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
import yaml

from domain import InputError, load_problem
from domain.problem_io import problem_from_data

EXAMPLE = Path(__file__).parents[1] / "problems" / "two_cables.yaml"


def base() -> dict[str, Any]:
    return yaml.safe_load(EXAMPLE.read_text())


def error_of(data: Any) -> InputError:
    with pytest.raises(InputError) as info:
        problem_from_data(data, "p.yaml")
    return info.value


def mutated(path: str, value: Any) -> dict[str, Any]:
    """``base()`` with the field at dotted ``path`` set to ``value`` (``...`` deletes it)."""
    data = base()
    *parents, last = [int(p) if p.isdigit() else p for p in path.split(".")]
    node: Any = data
    for p in parents:
        node = node[p]
    if value is ...:
        del node[last]
    else:
        node[last] = copy.deepcopy(value)
    return data


def test_example_loads_with_sorted_points_and_default_goal() -> None:
    problem = problem_from_data(base(), "p.yaml")
    assert problem.name == "two-cables"
    c1 = problem.cable("c1")
    assert [g.s for g in c1.grip_points] == [0.8, 1.5]
    assert [(g.cable, g.reference) for g in problem.goal] == [("c1", "c1r1"), ("c2", "c2r1")]
    assert problem.tolerances.taut_ratio == 0.98
    assert problem.interlinks[0].ends[1].cable == "c2"


@pytest.mark.parametrize(
    ("path", "value", "field", "words"),
    [
        ("cables", ..., "cables", "required field is missing"),
        ("format", ..., "format", "required field is missing"),
        ("format", "dlotamp-problem/2", "format", "Input should be 'dlotamp-problem/1'"),
        ("cables.0.length", "3.0", "cables[0].length", "valid number"),
        ("cables.0.length", -1.0, "cables[0].length", "greater than 0"),
        ("cables.0.weight", -0.1, "cables[0].weight", "greater than or equal to 0"),
        ("cables.0.bending_stiffness", 0, "cables[0].bending_stiffness", "greater than 0"),
        ("interlinks.0.length", 0.0, "interlinks[0].length", "greater than 0"),
        (
            "cables.0.grip_points.0.s",
            4.5,
            "cables[0].grip_points[0].s",
            "4.5 is beyond the cable length 3.0 of c1",
        ),
        ("cables.0.grip_points.0.s", -0.2, "cables[0].grip_points[0].s", "-0.2 is negative"),
        ("cables.1.reference_points.0.s", 3.5, "cables[1].reference_points[0].s", "beyond"),
        ("cables.0.supports.1.s", 9.0, "cables[0].supports[1].s", "beyond"),
        (
            "cables.0.reference_points.0.clamp",
            "k9",
            "cables[0].reference_points[0].clamp",
            "unknown clamp id 'k9'",
        ),
        (
            "cables.1.reference_points.0.clamp",
            "k1",
            "cables[1].reference_points[0].clamp",
            "clamp 'k1' is already used by c1r1",
        ),
        ("cables.1.id", "c1", "cables[1].id", "duplicate id 'c1' (already used at cables[0].id)"),
        ("cables.1.grip_points.0.id", "k1", "cables[1].grip_points[0].id", "duplicate id 'k1'"),
        ("manipulators.1.id", "l1", "interlinks[0].id", "duplicate id 'l1'"),
        ("cables.0.colour", "red", "cables[0].colour", "unknown field"),
        ("tolerances.taut", 0.9, "tolerances.taut", "unknown field"),
        ("clamps.0.pose.tangent", [0, 0, 0], "clamps[0].pose.tangent", "zero tangent"),
        (
            "cables.0.supports.0.pose.tangent",
            [1, 0],
            "cables[0].supports[0].pose.tangent",
            "at least 3 items",
        ),
        ("cables.0.supports", [], "cables[0].supports", "at least one support"),
        (
            "cables.0.supports.1.s",
            0.0,
            "cables[0].supports[1].s",
            "arc length 0.0 is already a boundary condition at cables[0].supports[0].s",
        ),
        (
            "cables.0.reference_points.0.s",
            3.0,
            "cables[0].reference_points[0].s",
            "already a boundary condition at cables[0].supports[1].s",
        ),
        ("cables.0.grip_points.1.s", 0.0, "cables[0].grip_points[1].s", "sits on supports[0]"),
        ("cables.0.grip_points.1.s", 1.5, "cables[0].grip_points[1].s", "already grip_points"),
        (
            "interlinks.0.between.1.cable",
            "c7",
            "interlinks[0].between[1].cable",
            "unknown cable id 'c7'",
        ),
        ("interlinks.0.between.1.s", 3.2, "interlinks[0].between[1].s", "beyond"),
        (
            "interlinks.0.between",
            [{"cable": "c1", "s": 1.0}],
            "interlinks[0].between",
            "at least 2 items",
        ),
        (
            "goal",
            [{"cable": "c1", "reference": "c2r1"}],
            "goal[0].reference",
            "'c2r1' is not a reference point of cable c1",
        ),
        ("goal", [{"cable": "c3", "reference": "c1r1"}], "goal[0].cable", "unknown cable id"),
        ("tolerances.taut_ratio", 1.5, "tolerances.taut_ratio", "less than or equal to 1"),
        (
            "manipulators.0.reach",
            {"center": [0, 0, 0], "radius": 0.5},
            "manipulators[0].pose.position",
            "outside the reach",
        ),
        ("cables.0.id", "", "cables[0].id", "at least 1 character"),
        ("name", 7, "name", "valid string"),
        ("cables.0", 5, "cables[0]", "expected a mapping of fields (got 5)"),
        ("clamps.0.pose", "up", "clamps[0].pose", "expected a mapping of fields"),
    ],
)
def test_bad_field_names_file_field_and_problem(
    path: str, value: Any, field: str, words: str
) -> None:
    err = error_of(mutated(path, value))
    assert err.field == field, str(err)
    assert words in err.message, str(err)
    assert str(err).startswith(f"p.yaml: {field}: ")
    assert "\n" not in str(err)


def test_top_level_must_be_a_mapping() -> None:
    assert "expected a mapping" in str(error_of_file(b"- 1\n- 2\n"))


def error_of_file(content: bytes, name: str = "bad.yaml") -> InputError:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / name
        path.write_bytes(content)
        with pytest.raises(InputError) as info:
            load_problem(path, geometry=False)
        return info.value


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"", "file is empty"),
        (b"   \n# only a comment\n", "file is empty"),
        (b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", "not UTF-8 text"),
        (b"cables: [1, 2\n", "not valid YAML or JSON at line"),
        (b'x: "unterminated\n', "not valid YAML or JSON at line"),
    ],
)
def test_unreadable_files(content: bytes, words: str) -> None:
    err = error_of_file(content)
    assert words in str(err)
    assert "bad.yaml" in str(err)


def test_json_files_are_read_as_strict_json() -> None:
    err = error_of_file(b'{"format": "dlotamp-problem/1",}', "bad.json")
    assert "not valid JSON at line 1, column 32" in str(err)


def test_missing_file() -> None:
    with pytest.raises(InputError, match="cannot read file"):
        load_problem("/nonexistent/problem.yaml", geometry=False)


def test_json_problem_is_accepted(tmp_path: Path) -> None:
    path = tmp_path / "p.json"
    path.write_text(json.dumps(base()))
    assert load_problem(path, geometry=False).name == "two-cables"


def test_tangent_is_normalised_and_roll_defaults_to_zero() -> None:
    data = mutated("clamps.0.pose.tangent", [3.0, 0.0, 4.0])
    clamp = problem_from_data(data).clamp("k1")
    assert clamp.pose.tangent.tolist() == pytest.approx([0.6, 0.0, 0.8])
    assert clamp.pose.roll == 0.0


def test_published_schema_is_current(tmp_path: Path) -> None:
    from domain.schema import write_schemas

    docs = Path(__file__).parents[1] / "docs" / "schema"
    for path in write_schemas(tmp_path):
        assert (docs / path.name).read_text() == path.read_text(), (
            f"docs/schema/{path.name} is stale: run python -m domain.schema docs/schema"
        )
