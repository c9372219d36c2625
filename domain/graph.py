"""The interlink graph of a problem: cables are nodes, interlinks are edges (networkx).

Interlinks tie cables into networks (paper §III-A, Fig. 1): lifting one cable can pull on
every cable an interlink chain reaches, and never on a cable of another component. The graph
is plain data for networkx's algorithms; it knows nothing of shapes or states.
"""

from __future__ import annotations

from collections.abc import Iterable

import networkx as nx

from domain.model import Problem

INTERLINKS = "interlinks"
"""Edge attribute: the ids of the interlinks an edge stands for, in file order."""


def interlink_graph(problem: Problem, links: Iterable[str] | None = None) -> nx.Graph:
    """The undirected graph of ``problem``'s cables tied by its interlinks.

    Returns a :class:`networkx.Graph` with a node per cable id (in file order, also cables
    with no interlink) and an edge between the cables of the two ends of each interlink; the
    edge attribute ``"interlinks"`` (:data:`INTERLINKS`) is the tuple of the ids of the
    interlinks between those two cables, in file order. An interlink with both ends on one
    cable is a self-loop. ``links`` restricts the edges to the interlinks with these ids
    (default: every interlink). Raises ``TypeError`` when ``problem`` is not a
    :class:`~domain.model.Problem` and ``ValueError`` for an id in ``links`` that is not an
    interlink of ``problem``.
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
    graph = nx.Graph()
    graph.add_nodes_from(c.id for c in problem.cables)
    for link in problem.interlinks:
        if link.id not in wanted:
            continue
        a, b = link.ends[0].cable, link.ends[1].cable
        if graph.has_edge(a, b):
            graph.edges[a, b][INTERLINKS] += (link.id,)
        else:
            graph.add_edge(a, b, **{INTERLINKS: (link.id,)})
    return graph


def components(problem: Problem) -> list[frozenset[str]]:
    """The cable networks of ``problem``: sets of cable ids that interlink chains connect.

    Two cables are in one set when a chain of interlinks joins them, in different sets when
    none does; a cable without interlinks is a set of its own. Returns the sets ordered by
    their first cable in file order. Raises ``TypeError`` when ``problem`` is not a
    :class:`~domain.model.Problem`.
    """
    graph = interlink_graph(problem)
    order = {c.id: i for i, c in enumerate(problem.cables)}
    found = nx.connected_components(graph)
    return sorted((frozenset(c) for c in found), key=lambda comp: min(order[c] for c in comp))
