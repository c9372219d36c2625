"""The interlink graph (domain/graph.py) against components worked out by hand from the files."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from domain.graph import INTERLINKS, adjacency, components, interlink_graph
from domain.model import Problem
from domain.problem_io import problem_from_data

PROBLEMS = Path(__file__).parents[1] / "problems"


def raw(name: str) -> dict[str, Any]:
    data = yaml.safe_load((PROBLEMS / name).read_text())
    assert isinstance(data, dict)
    return data


def problem(data: dict[str, Any]) -> Problem:
    return problem_from_data(data, "<test>")


def self_loop(link_id: str, cable: str, a: float, b: float) -> dict[str, Any]:
    """An interlink with both ends on ``cable``."""
    ends = [{"cable": cable, "s": a}, {"cable": cable, "s": b}]
    return {"id": link_id, "between": ends, "length": 2.0}


def without(data: dict[str, Any], *link_ids: str) -> dict[str, Any]:
    out = copy.deepcopy(data)
    out["interlinks"] = [link for link in out["interlinks"] if link["id"] not in link_ids]
    return out


# Read off each file's interlinks section: every shipped scenario is one network.
BY_HAND = {
    "two_cables.yaml": [{"c1", "c2"}],  # l1: c1-c2
    "single_step.yaml": [{"c1", "c2"}],  # l1, l2: c1-c2
    "three_cables.yaml": [{"c1", "c2", "c3"}],  # l1, l3: c1-c2; l2: c2-c3
    "paper_3x2.yaml": [{"c1", "c2", "c3"}],  # l1, l3: c1-c2; l2, l4, l5: c2-c3
    "infeasible.yaml": [{"c1", "c2", "c3"}],  # a triangle l12, l23, l13
    "six_cables.yaml": [{"c1", "c2", "c3", "c4", "c5", "c6"}],  # the chain l12 ... l56
    "tutorial.yaml": [{"c1", "c2"}],  # l1: c1-c2
    "ring3.yaml": [{"c1", "c2", "c3"}],  # the ring l12, l23, l13
    "two_on_one.yaml": [{"c1", "c2"}],  # l1, l2: c1-c2
    "hold_part_way.yaml": [{"a", "b", "c"}],  # lab: a-b; lac: a-c
}


@pytest.mark.parametrize("name", sorted(BY_HAND))
def test_components_of_the_shipped_problems(name: str) -> None:
    assert components(problem(raw(name))) == [frozenset(c) for c in BY_HAND[name]]


def test_every_shipped_problem_is_in_the_hand_table() -> None:
    assert sorted(p.name for p in PROBLEMS.glob("*.yaml")) == sorted(BY_HAND)


def test_cutting_the_chain_of_six_cables_splits_it() -> None:
    data = raw("six_cables.yaml")
    assert components(problem(without(data, "l34"))) == [
        frozenset({"c1", "c2", "c3"}),
        frozenset({"c4", "c5", "c6"}),
    ]
    assert components(problem(without(data, "l12", "l56"))) == [
        frozenset({"c1"}),
        frozenset({"c2", "c3", "c4", "c5"}),
        frozenset({"c6"}),
    ]
    # without interlinks every cable is a network of its own, in file order
    assert components(problem(without(data, "l12", "l23", "l34", "l45", "l56"))) == [
        frozenset({c}) for c in ("c1", "c2", "c3", "c4", "c5", "c6")
    ]


def test_a_triangle_stays_one_network_without_any_one_side() -> None:
    data = raw("infeasible.yaml")
    for side in ("l12", "l23", "l13"):
        assert components(problem(without(data, side))) == [frozenset({"c1", "c2", "c3"})]


def test_edges_carry_the_interlink_ids_in_file_order() -> None:
    graph = interlink_graph(problem(raw("paper_3x2.yaml")))
    assert list(graph.nodes) == ["c1", "c2", "c3"]
    assert {frozenset(e): graph.edges[e][INTERLINKS] for e in graph.edges} == {
        frozenset({"c1", "c2"}): ("l1", "l3"),
        frozenset({"c2", "c3"}): ("l2", "l4", "l5"),
    }


def test_links_restricts_the_edges() -> None:
    graph = interlink_graph(problem(raw("paper_3x2.yaml")), ["l4", "l3"])
    assert list(graph.nodes) == ["c1", "c2", "c3"]
    assert graph.edges["c2", "c3"][INTERLINKS] == ("l4",)
    assert graph.edges["c1", "c2"][INTERLINKS] == ("l3",)
    assert interlink_graph(problem(raw("paper_3x2.yaml")), []).number_of_edges() == 0


def test_an_interlink_on_one_cable_is_a_self_loop_and_joins_nothing() -> None:
    data = without(raw("six_cables.yaml"), "l34")
    data["interlinks"].append(self_loop("l33", "c3", 0.5, 2.5))
    p = problem(data)
    assert interlink_graph(p).edges["c3", "c3"][INTERLINKS] == ("l33",)
    assert components(p) == [frozenset({"c1", "c2", "c3"}), frozenset({"c4", "c5", "c6"})]


def test_bad_arguments_are_named() -> None:
    p = problem(raw("two_cables.yaml"))
    with pytest.raises(ValueError, match="'nope' not an interlink id of problem two-cables"):
        interlink_graph(p, ["l1", "nope"])
    with pytest.raises(TypeError, match="needs a Problem, got NoneType"):
        components(None)  # type: ignore[arg-type]


def test_corresponding_cables_are_the_neighbours_in_the_taut_graph() -> None:
    from domain.shapes import Mechanics
    from domain.state import initial_state
    from tamp.heuristic.corresponding import corresponding_cables

    data = raw("paper_3x2.yaml")
    data["interlinks"].append(self_loop("l22", "c2", 0.5, 2.0))
    p = problem(data)
    state = initial_state(p, Mechanics(p))

    def found(taut: list[str], clamped: str) -> list[tuple[str, tuple[str, ...]]]:
        return [(cc.cable, cc.links) for cc in corresponding_cables(p, state, taut, clamped)]

    # l2 ties c2 to c3: both are corresponding unless clamped; links in file order
    assert found(["l2", "l1"], "c1") == [("c2", ("l1", "l2")), ("c3", ("l2",))]
    assert found(["l5", "l4"], "c3") == [("c2", ("l4", "l5"))]
    # a self-loop ties a cable to nothing else
    assert found(["l22"], "c1") == []
    assert found(["l22", "l3"], "c2") == [("c1", ("l3",))]


def test_adjacency_is_the_networkx_graph_and_components_its_components() -> None:
    import networkx as nx

    files = sorted((PROBLEMS / "suites").glob("*/*.yaml"))
    files = [f for f in files if f.name != "index.yaml"]
    assert len(files) > 40
    for path in files:
        p = problem_from_data(yaml.safe_load(path.read_text()), str(path))
        graph = interlink_graph(p)
        adj = adjacency(p)
        assert list(adj) == list(graph.nodes)
        assert {c: {o: e[INTERLINKS] for o, e in graph.adj[c].items()} for c in graph} == adj
        want = sorted(sorted(c) for c in nx.connected_components(graph))
        assert sorted(sorted(c) for c in components(p)) == want


def test_planning_a_one_network_problem_does_not_import_networkx() -> None:
    """networkx takes ~0.1 s to import: the planners' paths use the dict adjacency."""
    code = (
        "import sys; from domain import load_problem; import tamp; "
        "r = tamp.plan(load_problem('problems/paper_3x2.yaml'), 'heuristic'); "
        "print(r.success, 'networkx' in sys.modules)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=PROBLEMS.parent,
        timeout=120,
        check=True,
    )
    assert done.stdout.split() == ["True", "False"]
