"""Who imports whom (STYLE.md): geometry imports nothing of ours, domain never imports tamp,
nothing but ``python -m tamp`` imports the CLI."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
OURS = ("geometry", "domain", "tamp")


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def modules_of(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize(
    ("package", "forbidden"), [("geometry", ("domain", "tamp")), ("domain", ("tamp",))]
)
def test_lower_layers_do_not_import_upper_ones(package: str, forbidden: tuple[str, ...]) -> None:
    assert modules_of(package)
    for path in modules_of(package):
        bad = {m for m in imported_modules(path) if m.split(".")[0] in forbidden}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_nothing_imports_the_cli() -> None:
    for package in OURS:
        for path in modules_of(package):
            if path.name == "__main__.py" or path.is_relative_to(ROOT / "tamp" / "cli"):
                continue
            assert "tamp.cli" not in imported_modules(path), path
