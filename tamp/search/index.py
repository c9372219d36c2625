"""Lookup tables of one problem, built once per search.

:class:`domain.model.Problem` finds cables, clamps and grips by linear scans, and the goal
by another; the successor function asks those questions hundreds of thousands of times per
expansion on a 40-cable problem. :class:`ProblemIndex` answers them from dicts, with the
same results as :mod:`tamp.search.estimate` (which stays the reference: the tests compare).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass

import numpy as np

from domain.model import Cable, Interlink, Problem, ReferencePoint
from tamp.search.estimate import (
    ReachGroup,
    group_terms,
    reach_groups,
    relaxed_bound,
    rounded_bound,
)
from tamp.search.preview import links_by_cable


@dataclass(frozen=True, slots=True)
class ProblemIndex:
    """Dict views of ``problem``.

    ``cables``: id → cable. ``grip_s``: (cable, grip) → arc length [m]. ``owner``: clamp id →
    (cable, reference point). ``clamp_at``: clamp id → position (3,) [m]. ``serving``:
    (cable, grip) → the goal references within ``grip_to_reference`` of the grip, nearest
    first (:func:`tamp.search.estimate.serving_refs` before the clamped ones are dropped).
    ``links_of``: cable id → its interlinks. ``reach``: manipulator id → repr of its reach
    (how the duplicate key names it). ``goal``: the goal reference ids. ``groups``: the
    reach groups of the estimate (:func:`tamp.search.estimate.reach_groups`).
    """

    problem: Problem
    cables: dict[str, Cable]
    grip_s: dict[tuple[str, str], float]
    owner: dict[str, tuple[Cable, ReferencePoint]]
    clamp_at: dict[str, np.ndarray]
    serving: dict[tuple[str, str], tuple[str, ...]]
    links_of: dict[str, list[Interlink]]
    reach: dict[str, str]
    goal: frozenset[str]
    groups: tuple[ReachGroup, ...]

    @classmethod
    def of(cls, problem: Problem) -> ProblemIndex:
        tol = problem.tolerances.grip_to_reference + 1e-12
        goal = frozenset(g.reference for g in problem.goal)
        grip_s: dict[tuple[str, str], float] = {}
        serving: dict[tuple[str, str], tuple[str, ...]] = {}
        owner: dict[str, tuple[Cable, ReferencePoint]] = {}
        for cable in problem.cables:
            for g in cable.grip_points:
                grip_s[(cable.id, g.id)] = g.s
                near = sorted(  # nearest first, then by arc length, then file order
                    (abs(r.s - g.s), r.s, i, r.id)
                    for i, r in enumerate(cable.reference_points)
                    if abs(r.s - g.s) <= tol and r.id in goal
                )
                serving[(cable.id, g.id)] = tuple(near_id for *_, near_id in near)
            for r in cable.reference_points:
                owner.setdefault(r.clamp, (cable, r))
        return cls(
            problem,
            {c.id: c for c in problem.cables},
            grip_s,
            owner,
            {k.id: k.pose.position for k in problem.clamps},
            serving,
            links_by_cable(problem),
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
