"""Exhaustive breadth-first search over a :class:`~tamp.search.space.SearchSpace` (for
tamp, the same macros, samplers, repairs, oracle and duplicate key as the best-first
search), with no estimate and no preview: ground truth for small instances.

Level by level, every candidate of every node at depth g is judged before any at g + 1, so
the first goal it accepts has the fewest action sets the strategy set allows; when the
levels run out, no plan exists within the strategy set.
"""

from __future__ import annotations

from domain.model import Problem
from domain.progress import stage
from tamp.planning import PlannerConfig, PlanResult
from tamp.search.context import Search
from tamp.search.node import Key, Node
from tamp.search.options import SearchOptions
from tamp.search.space import SearchSpace, T, TampSpace


def breadth_first(search: Search, space: SearchSpace[T]) -> Node | None:
    """Breadth-first search of ``space`` for a goal node it accepts. Returns it, or None
    when every level is exhausted or the time limit passed (``search.counters``)."""
    counters = search.counters
    root = space.root()
    seen: dict[Key, int] = {root.key: 0}
    level: list[tuple[T, int]] = [(c, 0) for c in space.successors(root)[0]]
    counters.expansions += 1
    with stage("tamp exhaustive search") as advance:
        while level:
            upcoming: list[tuple[T, int]] = []
            i = 0
            while i < len(level):
                if search.out_of_time():
                    counters.timed_out = 1
                    return None
                popped, depth = level[i]
                i += 1
                cand = space.realise(popped)
                if cand is None or cand.key is None:
                    counters.sampler_failed += 1
                    continue
                counters.generated += 1
                if cand.key in seen:
                    counters.duplicates += 1
                    continue
                judged = space.judge(cand, depth)
                if judged.node is None:
                    counters.repairs += len(judged.repairs)
                    level.extend(judged.repairs)
                    continue
                node = judged.node
                seen[cand.key] = node.g
                search.note(f"accept g={node.g} {space.describe(cand)}")
                if space.is_goal(node):
                    if space.accept(node):
                        return node
                    continue
                counters.expansions += 1
                advance()
                upcoming += [(c, 0) for c in space.successors(node)[0]]
            level = upcoming
    return None


def plan_exhaustive(
    problem: Problem, config: PlannerConfig, options: SearchOptions | None = None
) -> PlanResult:
    """Plan ``problem`` by :func:`breadth_first` over :class:`TampSpace`: a plan with the
    fewest action sets within the strategy set (SOLVED), NO_PLAN with what blocks, TIMEOUT
    or INFEASIBLE, exactly as :func:`tamp.search.plan_tamp` reports them."""
    from tamp.search.run import run_search

    return run_search(
        problem, config, options, lambda s, root, ok: breadth_first(s, TampSpace(s, root, ok))
    )
