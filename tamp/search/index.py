"""The goal tables of one problem, built once per search.

:class:`domain.model.Problem` answers id look-ups from its own indexes
(:class:`domain.model.Lookup`); what it cannot answer is the estimate's question, which
unclamped goal references a grip serves, asked hundreds of thousands of times per
expansion on a 40-cable problem. :class:`GoalIndex` answers it from dicts, with the same
results as :mod:`tamp.search.estimate` (which stays the reference: the tests compare).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass

from domain.model import Problem
from tamp.search.estimate import (
    ReachGroup,
    group_terms,
    reach_groups,
    relaxed_bound,
    rounded_bound,
)


@dataclass(frozen=True, slots=True)
class GoalIndex:
    """The estimate's tables of ``problem``.

    ``serving``: (cable, grip) → the goal references within ``grip_to_reference`` of the
    grip, nearest first (:func:`tamp.search.estimate.serving_refs` before the clamped ones
    are dropped). ``reach``: manipulator id → repr of its reach (how the duplicate key
    names it). ``goal``: the goal reference ids. ``groups``: the reach groups of the
    estimate (:func:`tamp.search.estimate.reach_groups`).
    """

    problem: Problem
    serving: dict[tuple[str, str], tuple[str, ...]]
    reach: dict[str, str]
    goal: frozenset[str]
    groups: tuple[ReachGroup, ...]

    @classmethod
    def of(cls, problem: Problem) -> GoalIndex:
        tol = problem.tolerances.grip_to_reference + 1e-12
        goal = frozenset(g.reference for g in problem.goal)
        serving: dict[tuple[str, str], tuple[str, ...]] = {}
        for cable in problem.cables:
            for g in cable.grip_points:
                near = sorted(  # nearest first, then by arc length, then file order
                    (abs(r.s - g.s), r.s, i, r.id)
                    for i, r in enumerate(cable.reference_points)
                    if abs(r.s - g.s) <= tol and r.id in goal
                )
                serving[(cable.id, g.id)] = tuple(near_id for *_, near_id in near)
        return cls(
            problem,
            serving,
            {m.id: repr(m.reach) for m in problem.manipulators},
            goal,
            reach_groups(problem),
        )

    def serving_refs(self, cable_id: str, grip_id: str, clamped: Collection[str]) -> list[str]:
        """:func:`tamp.search.estimate.serving_refs` from the tables."""
        return [r for r in self.serving[(cable_id, grip_id)] if r not in clamped]

    def serves(self, cable_id: str, grip_id: str, clamped: Collection[str]) -> bool:
        """True when the grip serves some unclamped goal reference."""
        return any(r not in clamped for r in self.serving[(cable_id, grip_id)])

    def _counts(
        self, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
    ) -> tuple[int, list[int], list[tuple[int, list[int], int]]]:
        left = sum(1 for g in self.problem.goal if g.reference not in clamped)
        held = {m: 1 if self.serves(*g, clamped) else -1 for m, g in holding.items()}
        terms = group_terms(self.groups, clamped, held) if left and self.groups else []
        return left, list(held.values()), terms

    def relaxed_sets(
        self, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
    ) -> float:
        """:func:`tamp.search.estimate.relaxed_sets` from the tables (the same number)."""
        left, bonus, terms = self._counts(clamped, holding)
        return relaxed_bound(left, bonus, len(self.problem.manipulators), bool(holding), terms)

    def bounds(
        self, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
    ) -> tuple[int, float]:
        """(:meth:`remaining_sets`, :meth:`relaxed_sets`) from one count of the state."""
        left, bonus, terms = self._counts(clamped, holding)
        arms = len(self.problem.manipulators)
        return (
            rounded_bound(left, bonus, arms, bool(holding), terms),
            relaxed_bound(left, bonus, arms, bool(holding), terms),
        )

    def remaining_sets(
        self, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
    ) -> int:
        """:func:`tamp.search.estimate.remaining_sets` from the tables (the same number)."""
        left, bonus, terms = self._counts(clamped, holding)
        return rounded_bound(left, bonus, len(self.problem.manipulators), bool(holding), terms)
