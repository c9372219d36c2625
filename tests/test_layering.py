"""Who imports whom (STYLE.md): geometry imports nothing of ours, domain never imports tamp,
nothing but ``python -m tamp`` imports the CLI; within a layer, the symbolic domain and the
pictures know nothing of each other, and the hybrid search and the symbolic planners neither."""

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


@pytest.mark.parametrize(
    ("package", "forbidden"),
    [
        ("domain/symbolic", ("domain.render",)),
        ("domain/render", ("domain.symbolic",)),
        ("tamp/search", ("tamp.symbolic",)),
        ("tamp/symbolic", ("tamp.search",)),
    ],
)
def test_sibling_subpackages_stay_apart(package: str, forbidden: tuple[str, ...]) -> None:
    assert modules_of(package)
    for path in modules_of(package):
        bad = {
            m
            for m in imported_modules(path)
            if any(m == f or m.startswith(f + ".") for f in forbidden)
        }
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_the_oracle_lives_with_the_planners() -> None:
    # the oracle makes planning choices (manipulators, lift poses, chains): the domain only
    # names the facts it certifies (domain.symbolic.streams), tamp.symbolic evaluates them
    for path in modules_of("domain"):
        classes = {
            n.name for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.ClassDef)
        }
        assert not {c for c in classes if "Oracle" in c}, path.relative_to(ROOT)
    oracle = ast.parse((ROOT / "tamp" / "symbolic" / "oracle.py").read_text())
    assert "GeometricOracle" in {n.name for n in oracle.body if isinstance(n, ast.ClassDef)}


def test_the_flat_prefixes_became_subpackages() -> None:
    flat = [
        p.name
        for p in (ROOT / "domain").glob("*.py")
        if p.name.startswith(("symbolic", "render", "pddl"))
    ]
    flat += [p.name for p in (ROOT / "tamp").glob("*.py") if p.name.startswith("symbolic")]
    assert not flat
