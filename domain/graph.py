"""The interlink graph of a problem: cables are nodes, interlinks are edges.

Interlinks tie cables into networks (paper §III-A, Fig. 1): lifting one cable can pull on
every cable an interlink chain reaches, and never on a cable of another component. The graph
is plain data: :func:`adjacency` as dicts (what the planners use on every call, at no import
cost) and :func:`interlink_graph` the same as a networkx graph for networkx's algorithms
(networkx, ~0.1 s to import, is imported only then). It knows nothing of shapes or states.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from domain.model import Problem

if TYPE_CHECKING:
    import networkx as nx

INTERLINKS = "interlinks"
"""Edge attribute: the ids of the interlinks an edge stands for, in file order."""

Adjacency = dict[str, dict[str, tuple[str, ...]]]
"""Cable id → neighbour cable id → the ids of the interlinks between them, in file order."""


def adjacency(problem: Problem, links: Iterable[str] | None = None) -> Adjacency:
    """The interlink graph of ``problem`` as dicts: every cable id (in file order, also
    cables with no interlink) → each cable an interlink ties it to → the ids of those
    interlinks in file order. An interlink with both ends on one cable is a self-loop (the
    cable is its own neighbour). ``links`` restricts the edges to the interlinks with these
    ids (default: every interlink).

    Raises ``TypeError`` when ``problem`` is not a :class:`~domain.model.Problem` and
    ``ValueError`` for an id in ``links`` that is not an interlink of ``problem``.
    """
    if not isinstance(problem, Problem):
        raise TypeError(f"interlink_graph needs a Problem, got {type(problem).__name__}")
    known = {link.id for link in problem.interlinks}
    wanted = known if links is None else set(links)
    unknown = sorted(wanted - known)
    if unknown:
        raise ValueError(
            f"{', '.join(map(repr, unknown))} not an interlink id of problem {problem.name}"
        )
    out: Adjacency = {c.id: {} for c in problem.cables}
    for link in problem.interlinks:
        if link.id not in wanted:
            continue
        a, b = link.ends[0].cable, link.ends[1].cable
        out[a][b] = out[a].get(b, ()) + (link.id,)
        if a != b:
            out[b][a] = out[b].get(a, ()) + (link.id,)
    return out


def interlink_graph(problem: Problem, links: Iterable[str] | None = None) -> nx.Graph:
    """The undirected graph of ``problem``'s cables tied by its interlinks (networkx).

    Returns a :class:`networkx.Graph` with a node per cable id (in file order, also cables
    with no interlink) and an edge between the cables of the two ends of each interlink; the
    edge attribute ``"interlinks"`` (:data:`INTERLINKS`) is the tuple of the ids of the
    interlinks between those two cables, in file order. An interlink with both ends on one
    cable is a self-loop. ``links`` restricts the edges as in :func:`adjacency`, which it is
    built from; it raises as :func:`adjacency` does.
    """
    import networkx as nx

    adj = adjacency(problem, links)
    graph = nx.Graph()
    graph.add_nodes_from(adj)
    for cable, neighbours in adj.items():
        for other, ids in neighbours.items():
            graph.add_edge(cable, other, **{INTERLINKS: ids})
    return graph


def components(problem: Problem) -> list[frozenset[str]]:
    """The cable networks of ``problem``: sets of cable ids that interlink chains connect.

    Two cables are in one set when a chain of interlinks joins them, in different sets when
    none does; a cable without interlinks is a set of its own. Returns the sets ordered by
    their first cable in file order. Raises ``TypeError`` when ``problem`` is not a
    :class:`~domain.model.Problem`.
    """
    adj = adjacency(problem)  # a search over dicts: every plan calls this
    out = []
    seen: set[str] = set()
    for start in adj:
        if start in seen:
            continue
        part, todo = {start}, [start]
        while todo:
            for other in adj[todo.pop()]:
                if other not in part:
                    part.add(other)
                    todo.append(other)
        seen |= part
        out.append(frozenset(part))
    return out
