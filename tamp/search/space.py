"""The search space behind a small interface, as pyperplan puts its task behind one.

pyperplan's searches see a task (an initial state, a goal test, a successor function) and a
heuristic; here :class:`SearchSpace` is that task for action sets judged lazily by an
oracle: a search pushes the candidates :meth:`~SearchSpace.successors` offers in the order
of :meth:`~SearchSpace.priority`, and only when it pops one does it ask the space to
:meth:`~SearchSpace.realise` it (run a deferred repair sampler) and :meth:`~SearchSpace.judge`
it (the oracle's verdict: an accepted child node, or the repairs of a rejected set). The
searches (:mod:`tamp.search.best_first`, :mod:`tamp.search.exhaustive`) know nothing else of
cables: a third one is one file.

:class:`TampSpace` is the space of the hybrid search: the macros and the beam
(:mod:`tamp.search.successors`), the estimate and preview, the oracle and the repairs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Generic, Protocol, TypeVar

from tamp.search.context import Search, describe_set
from tamp.search.node import Key, Node
from tamp.search.oracle import action_key
from tamp.search.successors import Candidate, expansion, priority, resolved


class Transition(Protocol):
    """What a search reads of a candidate: the node it leaves, its child's duplicate key
    (None until a deferred sampler has built its set) and the child's estimate."""

    @property
    def parent(self) -> Node: ...

    @property
    def key(self) -> Key | None: ...

    @property
    def h(self) -> int: ...


T = TypeVar("T", bound=Transition)


@dataclass(frozen=True, slots=True)
class Judged(Generic[T]):
    """The verdict on a candidate: the accepted child ``node``, or None with the
    ``repairs`` of the rejected set (each with its repair depth)."""

    node: Node | None
    repairs: Sequence[tuple[T, int]] = ()


class SearchSpace(Protocol[T]):
    """What a search asks of the space it searches. Every transition costs one action set
    (a candidate's child has depth ``parent.g + 1``)."""

    def root(self) -> Node:
        """The initial node."""
        ...

    def is_goal(self, node: Node) -> bool:
        """True when ``node`` reaches the goal (its estimate is 0)."""
        ...

    def accept(self, node: Node) -> bool:
        """True when a goal ``node``'s plan holds (it is replayed before it is returned)."""
        ...

    def successors(self, node: Node, retry: bool = False) -> tuple[Sequence[T], bool]:
        """The candidates from ``node``, each with its symbolic child's estimate ``h`` and
        duplicate key; and whether asking again (``retry``) can offer others (a beam kept a
        few of many: the retry passes over those known to fail)."""
        ...

    def priority(self, cand: T) -> tuple[float, ...]:
        """The order of ``cand`` in the frontier, less its depth g (which the search adds to
        the first component)."""
        ...

    def realise(self, cand: T) -> T | None:
        """``cand`` with its set built (a deferred repair sampler run), or None when the
        sampler found none."""
        ...

    def judge(self, cand: T, depth: int) -> Judged[T]:
        """The oracle's verdict on a realised ``cand``; ``depth``: how many repairs led to
        it (repairs stop at a limit)."""
        ...

    def describe(self, cand: T) -> str:
        """A short text of ``cand`` for the trace."""
        ...


@dataclass
class TampSpace:
    """The hybrid search's space over ``search`` (its problem, options, oracle, counters).

    ``accept`` re-validates a goal node's plan. The frontier order is g + ``weight``·h +
    ``guide``·(interlinks the preview predicts taut), with h the relaxed estimate moved
    ``blend`` of the way to the rounded one when ``relaxed`` is set, else the rounded one
    (:func:`tamp.search.successors.priority`); the beam ranks its partial sets with the
    same ``blend`` when ``relaxed``.
    """

    search: Search
    start: Node
    accept_plan: Callable[[Node], bool]
    weight: float = 1.0
    guide: float = 0.0
    relaxed: bool = False
    blend: float = 0.0
    _offered: dict[int, set[tuple[object, ...]]] = field(default_factory=dict)

    def root(self) -> Node:
        return self.start

    def is_goal(self, node: Node) -> bool:
        return node.h == 0

    def accept(self, node: Node) -> bool:
        return self.accept_plan(node)

    def successors(self, node: Node, retry: bool = False) -> tuple[Sequence[Candidate], bool]:
        search = self.search
        doomed = None
        if retry:
            doomed = lambda acts: search.oracle.doomed(node.state, acts)  # noqa: E731
        found, by_beam = expansion(
            search.problem,
            node,
            search.options,
            search.index,
            self.blend if self.relaxed else 0.0,
            doomed,
        )
        if not by_beam:
            return found, False
        search.counters.beam_expansions += 1
        offered = self._offered.setdefault(node.id, set())
        fresh = []
        for cand in found:  # a retry offers only the sets not offered before
            assert cand.actions is not None
            sig = action_key(cand.actions)
            if sig not in offered:
                offered.add(sig)
                fresh.append(cand)
        return fresh, True

    def priority(self, cand: Candidate) -> tuple[float, ...]:
        return priority(cand, self.weight, self.guide, self.relaxed, self.blend)

    def realise(self, cand: Candidate) -> Candidate | None:
        found = resolved(self.search.problem, cand, self.search.options, self.search.index)
        return None if found is None or found.actions is None else found

    def judge(self, cand: Candidate, depth: int) -> Judged[Candidate]:
        search = self.search
        parent, actions = cand.parent, cand.actions
        assert actions is not None
        verdict = search.oracle.judge(parent.id, parent.state, actions, parent.g)
        if verdict.state is None:
            search.note(
                f"  reject g={parent.g + 1} {self.describe(cand)}"
                + (" (remembered): " if verdict.remembered else ": ")
                + "; ".join(v.message for v in verdict.violations[:2])
            )
            return Judged(None, search.repairs(cand, verdict, depth))
        return Judged(search.node(verdict.state, parent, actions, cand.h, cand.reps))

    def describe(self, cand: Candidate) -> str:
        assert cand.actions is not None
        return describe_set(cand.actions, cand.labels)
