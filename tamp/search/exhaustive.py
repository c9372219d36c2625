"""Exhaustive breadth-first search over the same successors as the best-first search (the
same macros, samplers, repairs, oracle and duplicate key), with no estimate and no
preview: ground truth for small instances.

Level by level, every candidate of every node at depth g is judged before any at g + 1, so
the first goal it accepts has the fewest action sets the strategy set allows; when the
levels run out, no plan exists within the strategy set.
"""

from __future__ import annotations

from collections.abc import Callable

from domain.model import Problem
from domain.progress import stage
from tamp.planning import PlannerConfig, PlanResult
from tamp.search.context import Search, describe_set
from tamp.search.node import Key, Node
from tamp.search.options import SearchOptions
from tamp.search.successors import Candidate, candidates, resolved


def breadth_first(search: Search, root: Node, accept: Callable[[Node], bool]) -> Node | None:
    """Breadth-first search from ``root`` for a goal node that ``accept`` takes. Returns it,
    or None when every level is exhausted or the time limit passed (``search.counters``)."""
    problem, options = search.problem, search.options
    seen: dict[Key, int] = {root.key: 0}
    first = candidates(problem, root, options, search.index)
    level: list[tuple[Candidate, int]] = [(c, 0) for c in first]
    search.counters.expansions += 1
    with stage("tamp exhaustive search") as advance:
        while level:
            upcoming: list[tuple[Candidate, int]] = []
            i = 0
            while i < len(level):
                if search.out_of_time():
                    search.counters.timed_out = 1
                    return None
                popped, depth = level[i]
                i += 1
                cand = resolved(problem, popped, options, search.index)
                if cand is None or cand.actions is None or cand.key is None:
                    search.counters.sampler_failed += 1
                    continue
                search.counters.generated += 1
                if cand.key in seen:
                    search.counters.duplicates += 1
                    continue
                parent = cand.parent
                verdict = search.oracle.judge(parent.id, parent.state, cand.actions, parent.g)
                if verdict.state is None:
                    fixes = search.repairs(cand, verdict, depth)
                    search.counters.repairs += len(fixes)
                    level.extend(fixes)
                    continue
                node = search.node(verdict.state, parent, cand.actions, cand.h, cand.reps)
                seen[cand.key] = node.g
                search.note(f"accept g={node.g} {describe_set(cand.actions, cand.labels)}")
                if node.h == 0:
                    if accept(node):
                        return node
                    continue
                search.counters.expansions += 1
                advance()
                upcoming += [(c, 0) for c in candidates(problem, node, options, search.index)]
            level = upcoming
    return None


def plan_exhaustive(
    problem: Problem, config: PlannerConfig, options: SearchOptions | None = None
) -> PlanResult:
    """Plan ``problem`` by :func:`breadth_first`: a plan with the fewest action sets within
    the strategy set (SOLVED), NO_PLAN with what blocks, TIMEOUT or INFEASIBLE, exactly as
    :func:`tamp.search.plan_tamp` reports them."""
    from tamp.search.run import run_search

    return run_search(problem, config, options, lambda s, root, ok: breadth_first(s, root, ok))
