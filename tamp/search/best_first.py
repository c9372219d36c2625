"""Best-first search over a :class:`~tamp.search.space.SearchSpace`, judged lazily
(pyperplan's ``greedy_best_first_search``/``astar_search`` with deferred evaluation).

Candidates enter the frontier with the priority of their symbolic child, g + w·h; the
space judges a candidate only when it is popped, and only accepted states become nodes
and are expanded. Duplicates are detected on the discrete key (a state is re-opened only
when reached with fewer sets). Rejected candidates spawn repairs at the same priority.
"""

from __future__ import annotations

import heapq
import itertools
from collections import Counter
from dataclasses import dataclass

from domain.progress import stage
from tamp.search.context import Search
from tamp.search.node import Key, Node
from tamp.search.space import SearchSpace, T

REFILLS = 2
"""How many times a node whose candidates the beam built, all of which failed, is
expanded again with the sets the conflict memo knows to fail passed over."""

_NEVER = 1 << 30
"""A depth beyond any search's: the best g of a key not reached yet."""


@dataclass(frozen=True, slots=True)
class Bound:
    """The incumbent of an optimising search: a plan of ``sets`` sets and ``actions``
    actions. Candidates that cannot beat it (g + h > sets) are pruned."""

    sets: int
    actions: int

    def beaten_by(self, node: Node) -> bool:
        return (node.g, node.n_actions) < (self.sets, self.actions)


def best_first(search: Search, space: SearchSpace[T], bound: Bound | None = None) -> Node | None:
    """Search ``space`` best first, in the order of its :meth:`~SearchSpace.priority` plus
    the depth g, for a goal node it accepts; with ``bound``, only for one that beats it.

    Returns that node, or None when the frontier is empty, the time limit passed or the
    expansion cap was hit (``search.counters`` says which)."""
    counters, cap = search.counters, search.options.max_expansions
    seq = itertools.count()
    frontier: list[tuple[tuple[float, ...], int, T, int]] = []
    root = space.root()
    best_g: dict[Key, int] = {root.key: 0}
    live: Counter[int] = Counter()  # node id → its candidates in the frontier
    fruitful: set[int] = set()  # nodes with an accepted child
    refills: dict[int, int] = {}  # node whose successors can be asked again → asks left

    def push(cand: T, depth: int = 0) -> None:
        g = cand.parent.g + 1
        if bound is not None and g + cand.h > bound.sets:
            counters.bound_pruned += 1
            return
        if cand.key is not None and best_g.get(cand.key, _NEVER) <= g:
            counters.duplicates += 1
            return
        counters.generated += 1
        live[cand.parent.id] += 1
        first, *rest = space.priority(cand)
        heapq.heappush(frontier, ((g + first, *rest), next(seq), cand, depth))

    def expand(node: Node, retry: bool = False) -> None:
        counters.expansions += 1
        if retry:
            counters.beam_refills += 1
        found, again = space.successors(node, retry)
        if again:
            refills.setdefault(node.id, REFILLS)
        for cand in found:
            push(cand)

    def dead_end(parent: Node) -> None:
        # the beam keeps a few sets of many; when every set it kept from a node failed,
        # ask for the node's successors again (passing over those now known to fail)
        live[parent.id] -= 1
        if live[parent.id] or parent.id in fruitful or not refills.get(parent.id):
            return
        refills[parent.id] -= 1
        expand(parent, retry=True)

    with stage("tamp search") as advance:
        expand(root)
        advance()
        while frontier:
            if search.out_of_time():
                counters.timed_out = 1
                return None
            if cap and counters.expansions >= cap:
                counters.expansion_cap = 1
                return None
            pri, _, popped, depth = heapq.heappop(frontier)
            parent = popped.parent
            cand = space.realise(popped)
            if cand is None:
                counters.sampler_failed += 1
                dead_end(parent)
                continue
            g = parent.g + 1
            assert cand.key is not None
            if best_g.get(cand.key, _NEVER) <= g:
                counters.duplicates += 1
                dead_end(parent)
                continue
            if bound is not None and g + cand.h > bound.sets:
                dead_end(parent)
                continue
            judged = space.judge(cand, depth)
            if judged.node is None:
                for fix, fix_depth in judged.repairs:
                    counters.repairs += 1
                    push(fix, fix_depth)
                dead_end(parent)
                continue
            node = judged.node
            live[parent.id] -= 1
            fruitful.add(parent.id)
            best_g[cand.key] = g
            search.note(f"accept g={g} h={cand.h} f={pri[0]:.2f} {space.describe(cand)}")
            if space.is_goal(node):
                if (bound is None or bound.beaten_by(node)) and space.accept(node):
                    return node
                continue
            expand(node)
            advance()
    return None
