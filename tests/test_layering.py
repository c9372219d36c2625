"""Who imports whom (STYLE.md): geometry imports nothing of ours, domain never imports tamp,
nothing but ``python -m tamp`` imports the CLI; within a layer, the symbolic domain and the
pictures know nothing of each other, and the hybrid search and the symbolic planners neither."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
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


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> nx.DiGraph:
    """Module → the modules of ours it imports, anywhere in its body (deferred imports
    too, not those under ``if TYPE_CHECKING``); a module importing its own package's
    ``__init__`` (or a package importing its own modules' names) is no edge."""
    paths = {module_name(p): p for package in OURS for p in modules_of(package)}

    def ours(name: str) -> str | None:
        parts = name.split(".")
        for k in range(len(parts), 0, -1):
            if ".".join(parts[:k]) in paths:
                return ".".join(parts[:k])
        return None

    graph: nx.DiGraph = nx.DiGraph()
    for name, path in paths.items():
        tree = ast.parse(path.read_text(), str(path))
        typing_only = {
            id(sub)
            for node in ast.walk(tree)
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
            for sub in ast.walk(node)
        }
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            for target in filter(None, map(ours, targets)):
                if target != name and not name.startswith(target + "."):
                    graph.add_edge(name, target)
    return graph


PAPER_RECURSION = {
    "tamp.heuristic.align_list",
    "tamp.heuristic.resolve",
    "tamp.heuristic.reposition",
}
"""Algorithms 1-3 of the paper call each other: their one circle, closed by the deferred
import in tamp/heuristic/reposition.py."""


def test_no_import_circles_but_the_papers_recursion() -> None:
    graph = import_graph()
    assert graph.number_of_edges() > 100  # the walk found the imports
    assert "tamp.decompose" in graph and "tamp.planning" in graph["tamp.decompose"]
    circles = [c for c in nx.simple_cycles(graph) if set(c) != PAPER_RECURSION]
    assert not circles, circles
