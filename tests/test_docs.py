"""The user docs cannot go stale: the tutorial file, the schema fields, the limits, the links."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from domain import load_problem, validate_plan
from domain.schema import TolerancesIn
from tamp import plan

ROOT = Path(__file__).parents[1]
FORMAT = ROOT / "docs" / "format.md"
USER_DOCS = [ROOT / "README.md", FORMAT, ROOT / "docs" / "model.md"]


def yaml_blocks(text: str) -> list[str]:
    return re.findall(r"^```yaml\n(.*?)^```$", text, flags=re.DOTALL | re.MULTILINE)


def schema_fields(node: Any) -> set[str]:
    """Every property name anywhere in a JSON Schema."""
    found: set[str] = set()
    if isinstance(node, dict):
        found |= set(node.get("properties", {}))
        for value in node.values():
            found |= schema_fields(value)
    elif isinstance(node, list):
        for value in node:
            found |= schema_fields(value)
    return found


def test_the_walk_through_ends_in_the_shipped_tutorial_file() -> None:
    final = yaml.safe_load(yaml_blocks(FORMAT.read_text())[-1])
    shipped = ROOT / "problems" / "tutorial.yaml"
    assert final == yaml.safe_load(shipped.read_text())
    problem = load_problem(shipped)
    assert (problem.name, len(problem.cables), len(problem.interlinks)) == ("tutorial", 2, 1)


def test_the_tutorial_problem_plans_and_the_plan_is_valid() -> None:
    problem = load_problem(ROOT / "problems" / "tutorial.yaml")
    result = plan(problem)
    assert result.plan is not None, result.reason
    assert validate_plan(problem, result.plan).valid


@pytest.mark.parametrize("name", ["problem", "plan"])
def test_every_schema_field_is_documented(name: str) -> None:
    schema = json.loads((ROOT / "docs" / "schema" / f"{name}.schema.json").read_text())
    fields = schema_fields(schema)
    assert len(fields) > 5
    text = FORMAT.read_text()
    assert sorted(f for f in fields if f"`{f}`" not in text) == []


def test_tolerance_defaults_in_the_doc_are_the_schema_defaults() -> None:
    text = FORMAT.read_text()
    defaults = TolerancesIn().model_dump()
    for field, value in defaults.items():
        row = re.search(rf"^\| `{field}` \| number \| [^|]+ \| `([^`]+)` \|", text, re.MULTILINE)
        assert row is not None, f"no table row for tolerances.{field}"
        assert float(row.group(1)) == value, field


def test_the_limits_in_the_doc_are_the_enforced_ones() -> None:
    from domain import reading as errors

    section = FORMAT.read_text().split("## Limits", 1)[1].split("\n## ", 1)[0]
    assert f"**{errors.MAX_FILE_BYTES // 2**20} MiB** (`MAX_FILE_BYTES`)" in section
    assert f"**{errors.MAX_DEPTH} levels** deep (`MAX_DEPTH`" in section
    assert f"**{errors.MAX_INT_DIGITS} digits** (`MAX_INT_DIGITS`)" in section
    assert f"**{errors.MAX_VALUES:,} values** (`MAX_VALUES`" in section


def anchors(markdown: str) -> set[str]:
    """The heading anchors GitHub makes: lower case, punctuation dropped, spaces to '-'."""
    prose = re.sub(r"^```.*?^```$", "", markdown, flags=re.DOTALL | re.MULTILINE)
    headings = re.findall(r"^#+ (.+)$", prose, flags=re.MULTILINE)
    return {re.sub(r"[^\w\- ]", "", h).strip().lower().replace(" ", "-") for h in headings}


@pytest.mark.parametrize("doc", USER_DOCS, ids=lambda p: p.name)
def test_user_docs_stand_alone(doc: Path) -> None:
    text = doc.read_text()
    assert "SPEC" not in text
    assert "/work/" not in text and "shared folder" not in text
    for target, anchor in re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]*))?\)", text):
        if "://" in target:
            continue
        path = doc.parent / target if target else doc
        assert path.exists(), f"{doc.name} links to missing {target}"
        if anchor:
            assert anchor in anchors(path.read_text()), f"{doc.name}: no #{anchor} in {path.name}"
