"""Best-first search over action sets, judged lazily by the oracle (pyperplan's
``greedy_best_first_search``/``astar_search`` with deferred evaluation).

Candidates enter the frontier with the priority of their symbolic child, g + w·h; the
oracle judges a candidate only when it is popped, and only accepted states become nodes
and are expanded. Duplicates are detected on the discrete key (a state is re-opened only
when reached with fewer sets). Rejected candidates spawn repairs at the same priority.
"""

from __future__ import annotations

import heapq
import itertools
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

from domain.progress import stage
from tamp.search.context import Search, describe_set
from tamp.search.node import Key, Node
from tamp.search.oracle import action_key
from tamp.search.successors import Candidate, expansion, priority, resolved

REFILLS = 2
"""How many times a node whose candidates the beam built, all of which failed, is
expanded again with the sets the conflict memo knows to fail passed over."""


@dataclass(frozen=True, slots=True)
class Bound:
    """The incumbent of an optimising search: a plan of ``sets`` sets and ``actions``
    actions. Candidates that cannot beat it (g + h > sets) are pruned."""

    sets: int
    actions: int

    def beaten_by(self, node: Node) -> bool:
        return (node.g, node.n_actions) < (self.sets, self.actions)


def best_first(
    search: Search,
    root: Node,
    weight: float,
    accept: Callable[[Node], bool],
    bound: Bound | None = None,
    guide: float = 0.0,
    relaxed: bool = False,
    blend: float = 0.0,
) -> Node | None:
    """Search from ``root`` with priority g + ``weight``·h + ``guide``·(interlinks the
    preview predicts taut) for a goal node that ``accept`` takes (it re-validates the plan);
    h is the relaxed estimate moved ``blend`` of the way to the rounded one when
    ``relaxed`` is set (the first, greedy search), else the rounded admissible one.

    Returns that node, or None when the frontier is empty, the time limit passed or the
    expansion cap was hit (``search.counters`` says which)."""
    problem, options = search.problem, search.options
    seq = itertools.count()
    frontier: list[tuple[tuple[float, ...], int, Candidate, int]] = []
    best_g: dict[Key, int] = {root.key: 0}
    live: Counter[int] = Counter()  # node id → its candidates in the frontier
    fruitful: set[int] = set()  # nodes with an accepted child
    refills: dict[int, int] = {}  # node whose sets the beam built → refills left
    tried: dict[int, set[tuple[object, ...]]] = {}  # such a node → the sets it offered

    def push(cand: Candidate, depth: int = 0) -> None:
        g = cand.parent.g + 1
        if bound is not None and g + cand.h > bound.sets:
            search.counters.bound_pruned += 1
            return
        if cand.key is not None and best_g.get(cand.key, 1 << 30) <= g:
            search.counters.duplicates += 1
            return
        search.counters.generated += 1
        live[cand.parent.id] += 1
        first, *rest = priority(cand, weight, guide, relaxed, blend)
        heapq.heappush(frontier, ((g + first, *rest), next(seq), cand, depth))

    def expand(node: Node, refill: bool = False) -> None:
        search.counters.expansions += 1
        doomed = None
        if refill:
            search.counters.beam_refills += 1
            doomed = lambda acts: search.oracle.doomed(node.state, acts)  # noqa: E731
        found, by_beam = expansion(
            problem, node, options, search.index, blend if relaxed else 0.0, doomed
        )
        if by_beam:
            search.counters.beam_expansions += 1
            refills.setdefault(node.id, REFILLS)
            offered = tried.setdefault(node.id, set())
        for cand in found:
            if by_beam:
                assert cand.actions is not None
                sig = action_key(cand.actions)
                if sig in offered:
                    continue
                offered.add(sig)
            push(cand)

    def dead_end(parent: Node) -> None:
        # the beam keeps a few sets of many; when every set it kept from a node failed,
        # build the node's sets again passing over those the conflict memo now rejects
        live[parent.id] -= 1
        if live[parent.id] or parent.id in fruitful or not refills.get(parent.id):
            return
        refills[parent.id] -= 1
        expand(parent, refill=True)

    with stage("tamp search") as advance:
        expand(root)
        advance()
        while frontier:
            if search.out_of_time():
                search.counters.timed_out = 1
                return None
            if options.max_expansions and search.counters.expansions >= options.max_expansions:
                search.counters.expansion_cap = 1
                return None
            pri, _, popped, depth = heapq.heappop(frontier)
            parent = popped.parent
            cand = resolved(problem, popped, options, search.index)
            if cand is None or cand.actions is None:
                search.counters.sampler_failed += 1
                dead_end(parent)
                continue
            g = parent.g + 1
            assert cand.key is not None
            if best_g.get(cand.key, 1 << 30) <= g:
                search.counters.duplicates += 1
                dead_end(parent)
                continue
            if bound is not None and g + cand.h > bound.sets:
                dead_end(parent)
                continue
            verdict = search.oracle.judge(parent.id, parent.state, cand.actions, parent.g)
            if verdict.state is None:
                search.note(
                    f"  reject g={g} {describe_set(cand.actions, cand.labels)}"
                    + (" (remembered): " if verdict.remembered else ": ")
                    + "; ".join(v.message for v in verdict.violations[:2])
                )
                fixes = search.repairs(cand, verdict, depth)
                for fix, fix_depth in fixes:
                    search.counters.repairs += 1
                    push(fix, fix_depth)
                dead_end(parent)
                continue
            live[parent.id] -= 1
            fruitful.add(parent.id)
            node = search.node(verdict.state, parent, cand.actions, cand.h, cand.reps)
            best_g[cand.key] = g
            search.note(
                f"accept g={g} h={cand.h} f={pri[0]:.2f} {describe_set(cand.actions, cand.labels)}"
            )
            if node.h == 0:
                if (bound is None or bound.beaten_by(node)) and accept(node):
                    return node
                continue
            expand(node)
            advance()
    return None
